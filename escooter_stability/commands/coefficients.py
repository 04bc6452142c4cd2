"""
``escooter-stability coefficients``: the model's coefficients and the reference motion.

rho_k, gamma_p of Eqs. (60)-(68), Meijaard's M, C1, K0, K2 and the reference motion.
"""

from __future__ import annotations

import sys

import numpy as np

from .common import linearized_model, to_json

__all__ = ['register']


def cmd_coefficients(args) -> int:
    model = linearized_model(args)
    ref = model.reference
    M, C1, K0, K2 = model.lean_steer_matrices()
    doc = {
        'coefficients': model.coefficients(),
        'lean_steer': {'M': M.tolist(), 'C1': C1.tolist(), 'K0': K0.tolist(),
                       'K2': K2.tolist()},
        'reference': {'theta_0': ref.theta_0, 'theta_SR0': ref.theta_SR0, 's_0': ref.s_0,
                      'z_0': ref.z_0, 'zeta_R': ref.zeta_R, 'zeta_F': ref.zeta_F,
                      'Lambda_1': ref.multipliers[0], 'Lambda_2': ref.multipliers[1]},
        'units': {'coefficients': 'SI (rho_k, gamma_p of Eqs. 60-68; the v and v^2 '
                  'factors are not included)',
                  'lean_steer': 'Meijaard et al. (2007) Eq. (69) convention: q = (phi, '
                  'delta), lean and steer to the right positive; M kg m^2, C1 kg m, '
                  'K0 kg m, K2 kg', 'reference': 'rad, m, N'},
    }
    if args.format == 'json':
        sys.stdout.write(to_json(doc))
        return 0
    for name, value in doc['coefficients'].items():
        print(f'{name:9s} {value: .10g}')
    for name, mat in doc['lean_steer'].items():
        print(f'{name} = {np.array2string(np.array(mat), precision=10)}')
    for name, value in doc['reference'].items():
        print(f'{name:9s} {value: .10g}')
    return 0


def register(sub, shared) -> None:
    """Add the ``coefficients`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('coefficients', parents=[shared],
                       help="rho_k, gamma_p (Eqs. 60-68), Meijaard's M, C1, K0, K2 and "
                       'the reference motion')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_coefficients)
