"""
``escooter-stability study rider-population``: self-stable range against rider mass and height.

Options of ``study`` used here: ``--preset``/``--set`` (the base, on top of
:data:`~escooter_stability.analysis.rider_population.BASE_CHANGES`), ``--speeds``,
``--grid MxH`` (default 20x20 over 50-110 kg and 1.50-1.95 m), ``--plot`` (heat maps of
the lower and upper bound and width of the widest self-stable interval), ``--csv`` and
``--json`` (the map, as ``escooter-stability map`` writes them), ``--format json``.
"""

from __future__ import annotations

import sys

import numpy as np

from . import common
from .design_map import map_csv
from ..analysis.rider_population import (BASE_CHANGES, HEIGHTS, MASSES, NAME,
                                         rider_population)

__all__ = ['NAME', 'cmd_study', 'OPTIONS', 'register']

#: The options of ``study`` that belong to this study.
OPTIONS = ('grid', 'allow_long')


def _grid(text):
    if not text:
        return MASSES, HEIGHTS
    m, sep, h = text.lower().partition('x')
    try:
        n_m, n_h = int(m), int(h)
    except ValueError:
        n_m = n_h = 0
    if not sep or n_m < 1 or n_h < 1:
        raise common.InputError(f'--grid expects MxH with two positive integers, got {text!r}')
    return (np.linspace(MASSES[0], MASSES[-1], n_m).tolist(),
            np.linspace(HEIGHTS[0], HEIGHTS[-1], n_h).tolist())


def cmd_study(args) -> int:
    """Run the rider-population study and write its outputs."""
    masses, heights = _grid(args.grid)
    speeds = common.parse_speeds(args.speeds)
    changes = common.parse_assignments(args.set)
    common.check_long(args, f'study {NAME}', len(masses) * len(heights),
                      lambda n: rider_population(masses[:n], heights[:n], speeds[0],
                                                 speeds[-1], common.speed_step(args.speeds),
                                                 base_preset=args.preset,
                                                 base_changes=changes))
    progress = common.Progress(f'study {NAME}', args.quiet)
    dmap = rider_population(masses, heights, speeds[0], speeds[-1], common.speed_step(args.speeds),
                            base_preset=args.preset, base_changes=changes,
                            progress=progress)
    if args.plot:
        from ..plotting.sweeps import plot_design_map
        common.plot(plot_design_map, dmap, args.plot)
    doc = dmap.as_dict()
    doc.update({'study': NAME, 'base_preset': args.preset,
                'base_changes': {**BASE_CHANGES, **changes}})
    if args.json:
        common.write(args.json, common.to_json(doc))
    if args.csv:
        common.write(args.csv, map_csv(dmap))
    if args.format == 'json':
        sys.stdout.write(common.to_json(doc))
        return 0
    print(f'{NAME}: {len(heights)} statures x {len(masses)} masses; widest self-stable '
          f'interval in {dmap.v_min:g}-{dmap.v_max:g} m/s at the lightest and heaviest rider')
    for i, h in enumerate(heights):
        ends = [_interval(dmap, i, j) for j in (0, len(masses) - 1)]
        print(f'  {h:.3f} m: {masses[0]:g} kg {ends[0]}, {masses[-1]:g} kg {ends[1]}; '
              f'{int(np.count_nonzero(dmap.width[i] > 0))} of {len(masses)} masses '
              'self-stable')
    for (i, j), reason in sorted(dmap.errors.items())[:3]:
        print(f'  invalid at {masses[j]:g} kg, {heights[i]:g} m: {reason}')
    return 0


def _interval(dmap, i, j):
    if not dmap.valid[i, j]:
        return 'invalid'
    if dmap.width[i, j] > 0:
        return f'{dmap.lower[i, j]:.4f}-{dmap.upper[i, j]:.4f} m/s'
    return 'none'


def register(sub, shared) -> None:
    """Add ``--grid`` to the ``study`` subcommand (which dispatches here for this study)."""
    sub.choices['study'].add_argument(
        '--grid', metavar='MxH', help=f'{NAME} only: numbers of rider masses (50-110 kg) '
        'and statures (1.50-1.95 m), default 20x20')
    sub.choices['study'].add_argument(
        '--allow-long', action='store_true',
        help=f'{NAME}, arms and tyres only: run a grid estimated to take over '
        f'{common.LONG_RUN / 60:.0f} min (refused otherwise, with the estimate)')
