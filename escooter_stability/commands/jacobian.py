"""``escooter-stability jacobian``: the Jacobian J(v) and the input matrix."""

from __future__ import annotations

import csv
import sys

import numpy as np

from . import common
from .common import linearized_model, to_json
from ..analysis import check_speed

__all__ = ['register']


def cmd_jacobian(args) -> int:
    model = linearized_model(args)
    v = check_speed(args.speed)  # the analysis bound, also for callers without argparse
    J = model.jacobian(v) + 0.0  # + 0.0: no negative zeros in the output
    if args.format == 'json':
        sys.stdout.write(to_json({'speed': v, 'states': list(model.states),
                                  'matrix': J.tolist(), 'inputs': list(model.inputs),
                                  'input_matrix': (model.input_matrix() + 0.0).tolist(),
                                  'units': {'speed': 'm/s', 'matrix': 'SI, d/dt of each '
                                            'state per unit of each state',
                                            'input_matrix': 'SI, d/dt of each state per '
                                            'N m of each input'}}))
    elif args.format == 'csv':
        w = csv.writer(sys.stdout, lineterminator='\n')
        w.writerow(['state'] + list(model.states))
        for name, row in zip(model.states, J):
            w.writerow([name] + [repr(float(x)) for x in row])
    else:
        print(f'J(v = {v:g} m/s), rows and columns: {", ".join(model.states)}')
        with np.printoptions(linewidth=200, precision=5, suppress=True):
            print(np.round(J, 5) + 0.0)  # what rounds to 0 prints as 0, not -0.
    return 0


def register(sub, shared) -> None:
    """Add the ``jacobian`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('jacobian', parents=[shared], help='the Jacobian J(v)')
    p.add_argument('--speed', type=common.speed_arg, required=True,
                   help=common.SPEED_HELP)
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_jacobian)
