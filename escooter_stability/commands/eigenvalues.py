"""``escooter-stability eigenvalues``: eigenvalues at one speed."""

from __future__ import annotations

import sys

from . import common
from .common import linearized_model, pair, to_json, UNITS
from ..analysis import eigenvalues

__all__ = ['register']


def cmd_eigenvalues(args) -> int:
    model = linearized_model(args)
    r = eigenvalues(model, args.speed)
    if args.format == 'json':
        sys.stdout.write(to_json({
            'speed': r.speed, 'eigenvalues': [pair(z) for z in r.eigenvalues],
            'modes': list(r.modes), 'trivial': r.trivial.tolist(), 'margin': r.margin,
            'is_stable': r.is_stable, 'units': dict(UNITS)}))
        return 0
    print(f'v = {r.speed:g} m/s, margin = {r.margin:.6g} 1/s, '
          f'{"stable" if r.is_stable else "unstable"}')
    print(f'{"mode":<18}{"Re [1/s]":>16}{"Im [1/s]":>16}')
    for z, m in zip(r.eigenvalues, r.modes):
        print(f'{m:<18}{z.real:>16.8f}{z.imag:>16.8f}')
    return 0


def register(sub, shared) -> None:
    """Add the ``eigenvalues`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('eigenvalues', parents=[shared], help='eigenvalues at one speed')
    p.add_argument('--speed', type=common.speed_arg, required=True,
                   help=common.SPEED_HELP)
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_eigenvalues)
