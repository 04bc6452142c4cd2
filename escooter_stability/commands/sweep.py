"""``escooter-stability sweep``: tracked eigenvalues over a speed range."""

from __future__ import annotations

import sys

from .common import (linearized_model, parse_speeds, plot, ranges_text, speed_step, SPEEDS_HELP,
                     sweep_csv, sweep_json, title, to_json, write)
from ..analysis import stability, sweep

__all__ = ['register']


def cmd_sweep(args) -> int:
    model = linearized_model(args)
    speeds = parse_speeds(args.speeds)
    if args.plot or args.format == 'text':
        result = stability(model, speeds[0], speeds[-1], speed_step(args.speeds))
        sw = result.sweep
    else:
        result, sw = None, sweep(model, speeds)
    if args.csv:
        write(args.csv, sweep_csv(sw))
    if args.json:
        write(args.json, to_json(sweep_json(sw)))
    if args.plot:
        from ..plotting.sweeps import plot_stability
        plot(plot_stability, result, args.plot,
             title=title(args))
    if args.format == 'json':
        sys.stdout.write(to_json(sweep_json(sw)))
    elif args.format == 'csv':
        sys.stdout.write(sweep_csv(sw))
    else:
        print(f'{len(sw.speeds)} speeds {sw.speeds[0]:g}-{sw.speeds[-1]:g} m/s; modes: '
              f'{", ".join(m for m, t in zip(sw.modes, sw.trivial) if not t)}')
        print(f'self-stable: {ranges_text(result.stable_ranges)} (m/s)')
    return 0


def register(sub, shared) -> None:
    """Add the ``sweep`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('sweep', parents=[shared], help='tracked eigenvalues over speeds')
    p.add_argument('--speeds', default='0:10:0.01', help=SPEEDS_HELP)
    p.add_argument('--plot', metavar='PNG', help='write Re/Im vs v to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write the tracked eigenvalues as CSV')
    p.add_argument('--json', metavar='FILE', help='write the tracked eigenvalues as JSON')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_sweep)
