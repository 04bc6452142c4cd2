"""
``escooter-stability sensitivity``: which parameter moves the self-stable range.

JSON (``--format json``): {"boundaries": [{"speed", "mode", "direction", "kind",
"sensitivities": {"<param>": {"derivative", "elasticity"}}}], "stable_range",
"ranking": [{"parameter", "width_change_per_percent"}], "skipped", "units"}; see
:func:`~escooter_stability.analysis.sensitivities`.  The text output is the ranked
table: the change of the width of the widest stable range per +1 % of each parameter.
"""

from __future__ import annotations

import sys

from . import common
from ..analysis import sensitivities

__all__ = ['register']


def cmd_sensitivity(args) -> int:
    """Compute, rank and print (or write as JSON / plot) the sensitivities."""
    if args.top < 1:
        raise common.InputError(f'--top must be at least 1, got {args.top}')
    model = common.linearized_model(args)
    speeds = common.parse_speeds(args.speeds)
    result = sensitivities(model, speeds[0], speeds[-1], common.speed_step(args.speeds))
    if args.plot:
        from ..plotting.insight import plot_sensitivities
        common.plot(plot_sensitivities, result, args.plot,
                    top=args.top, title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if args.format == 'json':
        sys.stdout.write(common.to_json(result.as_dict()))
        return 0
    for b in result.boundaries:
        print(f'{b.label}: {b.speed:.9f} m/s')
    if result.stable_range is None:
        print('no self-stable range: nothing to widen')
        return 0
    lo, hi = result.stable_range
    print(f'widest self-stable range {lo:.6f}-{hi:.6f} m/s; width change per +1 % of '
          'each parameter:')
    print(f'  {"parameter":<36}{"d width [m/s]":>16}')
    ranking = result.ranking
    widening = [r for r in ranking if r[1] > 0][:args.top]
    narrowing = [r for r in ranking if r[1] < 0][::-1][:args.top]
    for title, rows in (('widens', widening), ('narrows', narrowing)):
        print(f' {title}:')
        for name, change in rows:
            print(f'  {name:<36}{change:>16.6g}')
    if result.skipped:
        print(f'not differentiable here (at a bound of the valid set): '
              f'{", ".join(result.skipped)}')
    return 0


def register(sub, shared) -> None:
    """Add the ``sensitivity`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('sensitivity', parents=[shared],
                       help='derivatives and elasticities of the boundaries for every '
                       'parameter, ranked')
    p.add_argument('--speeds', default='0:10:0.01',
                   help='speed range v_min:v_max[:step] in m/s (default 0:10:0.01)')
    p.add_argument('--top', type=int, default=15, help='rows of the ranked table and '
                   'bars per chart (default 15)')
    p.add_argument('--plot', metavar='PNG', help='write bar charts of the elasticities')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_sensitivity)
