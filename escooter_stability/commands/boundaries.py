"""``escooter-stability boundaries``: exact self-stable speed ranges and their boundaries."""

from __future__ import annotations

import sys

from .common import (linearized_model, parse_speeds, plot, ranges_text, speed_step, SPEEDS_HELP,
                     title, to_json)
from ..analysis import stability

__all__ = ['register']


def cmd_boundaries(args) -> int:
    model = linearized_model(args)
    speeds = parse_speeds(args.speeds)
    step = speed_step(args.speeds)
    result = stability(model, speeds[0], speeds[-1], step)
    if args.plot:
        from ..plotting.sweeps import plot_stability
        plot(plot_stability, result, args.plot,
             title=title(args))
    doc = result.as_dict()
    doc['step'] = step
    doc['units'] = {'speed': 'm/s'}
    if args.format == 'json':
        sys.stdout.write(to_json(doc))
        return 0
    print(f'self-stable: {ranges_text(result.stable_ranges)} (m/s)')
    for b in result.boundaries:
        print(f'  {b.speed:.9f} m/s  {b.mode:<16} {b.direction}')
    for name, value in (('weave speed', result.weave_speed),
                        ('capsize speed', result.capsize_speed)):
        print(f'{name}: ' + (f'{value:.9f} m/s' if value is not None else 'none'))
    return 0


def register(sub, shared) -> None:
    """Add the ``boundaries`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('boundaries', parents=[shared],
                       help='exact self-stable speed ranges and their boundaries')
    p.add_argument('--speeds', default='0:10:0.01', help=SPEEDS_HELP)
    p.add_argument('--plot', metavar='PNG', help='also plot the sweep to this PNG')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_boundaries)
