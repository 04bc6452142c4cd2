"""
``escooter-stability study tyres``: the self-stable range and the wobble speed over the tyres.

The ES2 with linear tyres (:mod:`..analysis.tyre_study`) on a grid of the cornering
coefficient and the relaxation length of both tyres, at alpha = 1 and 0.1, hoop and
torus (mu = 0.3) wheels, each scenario with its nonholonomic ranges for comparison.

Options of ``study`` used here: ``--preset``/``--set`` (the base: its other tyre
coefficients, such as the pneumatic trails, are kept; each scenario sets alpha and the
wheels), ``--speeds``, ``--cornering`` and ``--relaxation`` (``START:STOP:COUNT`` or
``v1,v2,...``; default 10 log-spaced values in 5-50 /rad and 0-0.3 m in 11),
``--plot`` (heat maps of the stable interval's ends and the wobble speed per scenario),
``--csv`` (one row per scenario and cell), ``--json``, ``--format json``,
``--allow-long``.
"""

from __future__ import annotations

import csv
import io
import math
import sys

import numpy as np

from . import common
from .study_arms import _axis

__all__ = ['NAME', 'cmd_study', 'OPTIONS', 'register', 'study_csv']

#: Name of the study on the command line (``escooter-stability study tyres``).
NAME = 'tyres'
#: The options of ``study`` that belong to this study.
OPTIONS = ('cornering', 'relaxation', 'allow_long')


def cmd_study(args) -> int:
    """Run the tyre study and write its outputs."""
    from ..analysis import tyre_study as ts
    cornering = _axis('cornering', f'rear_tyre.{ts.X_NAME}', args.cornering, ts.CORNERING)
    relaxation = _axis('relaxation', f'rear_tyre.{ts.Y_NAME}', args.relaxation,
                       ts.RELAXATION)
    speeds = common.parse_speeds(args.speeds)
    step = common.speed_step(args.speeds)
    base = common.parameter_set(args)
    for name, values in ((ts.X_NAME, cornering), (ts.Y_NAME, relaxation)):
        for wheel in ('rear', 'front'):  # a refused value: one line, before any work
            base.updated({f'{wheel}_tyre.{name}': min(values)})
    # A cell of check_long's corner is one (C_alpha, sigma) in every scenario.
    common.check_long(args, f'study {NAME}', len(cornering) * len(relaxation),
                      lambda n: ts.tyre_study(base, cornering[:n], relaxation[:n],
                                              speeds[0], speeds[-1], step))
    progress = common.Progress(f'study {NAME}', args.quiet)
    study = ts.tyre_study(base, cornering, relaxation, speeds[0], speeds[-1], step,
                          progress=progress)
    if args.plot:
        from ..plotting.tyres import plot_tyre_study
        common.plot(plot_tyre_study, study, args.plot, title=common.title(args))
    doc = {'study': NAME, 'preset': args.preset,
           'changes': common.parse_assignments(args.set), **study.as_dict()}
    if args.json:
        common.write(args.json, common.to_json(doc))
    if args.csv:
        common.write(args.csv, study_csv(study))
    if args.format == 'json':
        sys.stdout.write(common.to_json(doc))
        return 0
    _print_text(study)
    return 0


def _print_text(study):
    print(f'{NAME}: {len(study.relaxation)} relaxation lengths x {len(study.cornering)} '
          f'cornering coefficients (both tyres), {study.v_min:g}-{study.v_max:g} m/s')
    for s, label in enumerate(study.scenarios):
        width = study.width[s]
        stable = int(np.count_nonzero(width > 0))
        rolling = study.nonholonomic[s]
        ranges = 'invalid' if rolling is None else common.ranges_text([list(r) for r in
                                                                       rolling])
        print(f'  {label}: {stable} of {width.size} cells self-stable; nonholonomic: '
              f'{ranges}')
        if stable:
            i, j = np.unravel_index(int(np.argmax(width)), width.shape)
            print(f'    widest: {study.lower[s, i, j]:.4f}-{study.upper[s, i, j]:.4f} m/s '
                  f'at C_alpha = {study.cornering[j]:.4g} /rad, '
                  f'sigma = {study.relaxation[i]:g} m')
        wobble = study.wobble_speed[s]
        if np.any(np.isfinite(wobble)):
            i, j = np.unravel_index(int(np.nanargmin(wobble)), wobble.shape)
            print(f'    wobble in {int(np.count_nonzero(np.isfinite(wobble)))} of {wobble.size} '
                  f'cells, lowest '
                  f'{wobble[i, j]:.4f} m/s at C_alpha = {study.cornering[j]:.4g} /rad, '
                  f'sigma = {study.relaxation[i]:g} m')
        elif np.any(study.valid[s]):
            print('    no wobble')
    for (s, i, j), reason in sorted(study.errors.items())[:3]:
        print(f'  invalid in {study.scenarios[s]} at C_alpha = {study.cornering[j]:g}, '
              f'sigma = {study.relaxation[i]:g}: {reason}')


def study_csv(study) -> str:
    """Return the study as CSV: one row per (scenario, sigma, C_alpha), speeds in m/s."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(['scenario', 'handlebar.inertia_scale', 'torus_aspect_ratio',
                'cornering_coefficient [1/rad]', 'relaxation_length [m]', 'lower [m/s]',
                'upper [m/s]', 'width [m/s]', 'total_width [m/s]', 'n_ranges',
                'wobble_speed [m/s]', 'weave_speed [m/s]', 'capsize_speed [m/s]', 'valid'])
    for s, (label, changes) in enumerate(zip(study.scenarios, study.changes)):
        for i, sigma in enumerate(study.relaxation):
            for j, c in enumerate(study.cornering):
                def num(a):
                    value = float(a[s, i, j])
                    return '' if math.isnan(value) else repr(value)
                w.writerow([label, repr(float(changes['handlebar.inertia_scale'])),
                            repr(float(changes['rear_wheel.torus_aspect_ratio'])),
                            repr(float(c)), repr(float(sigma)), num(study.lower),
                            num(study.upper), num(study.width), num(study.total_width),
                            int(study.n_ranges[s, i, j]), num(study.wobble_speed),
                            num(study.weave_speed), num(study.capsize_speed),
                            'true' if study.valid[s, i, j] else 'false'])
    return buf.getvalue()


def register(sub, shared) -> None:
    """Add the tyre study's options to the ``study`` subcommand (which dispatches here)."""
    p = sub.choices['study']
    p.add_argument('--cornering', metavar='START:STOP:COUNT',
                   help=f'{NAME} only: cornering_coefficient of both tyres, 1/rad (or '
                   'v1,v2,...; default 10 log-spaced values in 5-50)')
    p.add_argument('--relaxation', metavar='START:STOP:COUNT',
                   help=f'{NAME} only: relaxation_length of both tyres, m (default 0:0.3:11)')
