"""
``escooter-stability modes --speed V``: the mode shapes at one speed.

JSON (``--format json``): {"speed", "modes": [{"name", "eigenvalue": [re, im],
"frequency_hz", "damping_ratio", "time_to_halve", "time_to_double", "shape":
{"<state>": [re, im], ...}}], "units"}, one entry per real mode and one per complex
pair (the member with the positive imaginary part); see
:func:`~escooter_stability.analysis.mode_shapes`.
"""

from __future__ import annotations

import cmath
import math
import sys

from . import common
from ..analysis import mode_shapes

__all__ = ['register']


#: The coordinates of a mode shown, with their units: lean, steer and yaw angles; for
#: a suspension mode the fork travel and the swing-arm angle. The amplitudes are
#: normalised among these for display (the JSON keeps the eigenvector as computed).
SHOWN = {'phi_b': 'rad', 'delta': 'rad', 'psi_b': 'rad'}
SUSPENSION_SHOWN = {'s': 'm', 'theta_SR': 'rad'}


def _number(x, unit=''):
    return 'n/a' if x is None else f'{x:.4g}{unit}'


def cmd_modes(args) -> int:
    """Print (or write as JSON / plot) the mode shapes at ``--speed``."""
    model = common.linearized_model(args)
    result = mode_shapes(model, args.speed)
    if args.plot:
        from ..plotting.insight import plot_modes
        common.plot(plot_modes, result, args.plot,
                    title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if args.format == 'json':
        sys.stdout.write(common.to_json(result.as_dict()))
        return 0
    print(f'v = {result.speed:g} m/s; each shape: amplitude relative to the largest of the '
          'coordinates shown (1), and phase')
    for m in result.modes:
        z = m.eigenvalue
        print(f'{m.name:<17} lambda = {z.real:.6g} {z.imag:+.6g}i 1/s, '
              f'{m.frequency_hz:.4g} Hz, damping ratio {_number(m.damping_ratio)}, '
              f'halves in {_number(m.time_to_halve, " s")}, '
              f'doubles in {_number(m.time_to_double, " s")}')
        shown = SUSPENSION_SHOWN if 'suspension' in m.name else SHOWN
        components = [m.component(state) for state in shown]
        scale = max(abs(c) for c in components) or 1.0
        for (state, unit), c in zip(shown.items(), components):
            label = f'{state} [{unit}]'
            print(f'    {label:<14} {abs(c) / scale:.4g}, phase {_degrees(c):+.1f} deg')
    return 0


def _degrees(c):
    return math.degrees(cmath.phase(c)) if c != 0 else 0.0


def register(sub, shared) -> None:
    """Add the ``modes`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('modes', parents=[shared],
                       help='mode shapes at one speed: eigenvalue, frequency, damping, '
                       'eigenvector')
    p.add_argument('--speed', type=common.speed_arg, required=True,
                   help=common.SPEED_HELP)
    p.add_argument('--plot', metavar='PNG', help='write phasor diagrams and mode time '
                   'histories to this PNG')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_modes)
