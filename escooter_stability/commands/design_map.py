"""``escooter-stability map``: the self-stable interval over a grid of two parameters."""

from __future__ import annotations

import csv
import io
import json
import math
import sys

import numpy as np

from .common import (check_long, parameter_set, parse_axis, parse_speeds, plot, Progress,
                     speed_step, SPEEDS_HELP, to_json, write)
from ..analysis import design_map

__all__ = ['register']


def cmd_map(args) -> int:
    name_x, values_x = parse_axis(args.x)
    name_y, values_y = parse_axis(args.y)
    base = parameter_set(args)
    speeds = parse_speeds(args.speeds)
    check_long(args, 'map', len(values_x) * len(values_y), lambda n: design_map(
        base, name_x, values_x[:n], name_y, values_y[:n], speeds[0], speeds[-1],
        speed_step(args.speeds)))
    progress = Progress('map', args.quiet)
    dmap = design_map(base, name_x, values_x, name_y, values_y, speeds[0], speeds[-1],
                      speed_step(args.speeds), progress=progress)
    if args.plot:
        from ..plotting.sweeps import plot_design_map
        plot(plot_design_map, dmap, args.plot)
    if args.json:
        write(args.json, to_json(dmap.as_dict()))
    if args.csv:
        write(args.csv, map_csv(dmap))
    if args.format == 'json':
        sys.stdout.write(to_json(dmap.as_dict()))
        return 0
    stable = int(np.count_nonzero(dmap.width > 0))
    print(f'{dmap.name_y} x {dmap.name_x}: {len(values_y)} x {len(values_x)} cells, '
          f'{stable} with a self-stable interval in {dmap.v_min:g}-{dmap.v_max:g} m/s, '
          f'{int(np.count_nonzero(~dmap.valid))} invalid')
    if dmap.errors:
        (i, j), reason = sorted(dmap.errors.items())[0]
        print(f'invalid, e.g. at {dmap.name_x} = {values_x[j]}, {dmap.name_y} = '
              f'{values_y[i]}: {reason}')
    if stable:
        i, j = np.unravel_index(int(np.argmax(dmap.width)), dmap.width.shape)
        print(f'widest: {dmap.lower[i, j]:.4f}-{dmap.upper[i, j]:.4f} m/s at '
              f'{dmap.name_x} = {values_x[j]}, {dmap.name_y} = {values_y[i]}')
    return 0


def map_csv(dmap) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow([dmap.name_x, dmap.name_y, 'lower [m/s]', 'upper [m/s]', 'width [m/s]',
                'total_width [m/s]', 'n_ranges', 'valid'])
    for i, y in enumerate(dmap.values_y):
        for j, x in enumerate(dmap.values_x):
            def num(a):
                value = float(a[i, j])
                return '' if math.isnan(value) else repr(value)
            w.writerow([json.dumps(x), json.dumps(y), num(dmap.lower), num(dmap.upper),
                        num(dmap.width), num(dmap.total_width), int(dmap.n_ranges[i, j]),
                        'true' if dmap.valid[i, j] else 'false'])
    return buf.getvalue()


def register(sub, shared) -> None:
    """Add the ``map`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('map', parents=[shared],
                       help='self-stable interval over a grid of two parameters')
    p.add_argument('--x', required=True, metavar='NAME=START:STOP:COUNT',
                   help='first parameter and its values (or NAME=v1,v2,...)')
    p.add_argument('--y', required=True, metavar='NAME=START:STOP:COUNT',
                   help='second parameter and its values')
    p.add_argument('--speeds', default='0:10:0.01', help=SPEEDS_HELP)
    p.add_argument('--plot', metavar='PNG', help='write heat maps to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write the map as CSV')
    p.add_argument('--json', metavar='FILE', help='write the map as JSON')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.add_argument('--allow-long', action='store_true',
                   help='run a map estimated to take over 5 min (refused otherwise, with '
                   'the estimate)')
    p.set_defaults(func=cmd_map)
