"""
Benchmark the stability analysis against two baselines measured in the same run.

Figures: one operating point (J(v) and its named eigenvalues), a 1001-speed sweep with
exact self-stability boundaries, and a 50 x 50 design map.  Baselines: a plain
per-speed ``numpy.linalg.eig`` loop on the full Jacobian, and bicycleparameters'
``Meijaard2007Model.calc_eigen`` over the same 1001 speeds for the benchmark bicycle
(benchmark-only dependency, requirements-bench.txt).  Run: ``make bench`` or
``.venv/bin/python benchmarks/bench_analysis.py [--quick]``.
"""

import argparse
import math
import os
import statistics
import timeit

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.analysis import (design_map, eigenvalues, stability,  # noqa: E402
                                         stability_margin)
from escooter_stability.model import LinearizedModel  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
import numpy as np  # noqa: E402

SPEEDS = np.linspace(0.0, 10.0, 1001)
# Meijaard et al. (2007) Table 1 in bicycleparameters' keys (z down).
MEIJAARD_TABLE_1 = {
    'IBxx': 9.2, 'IBxz': 2.4, 'IByy': 11.0, 'IBzz': 2.8, 'IFxx': 0.1405, 'IFyy': 0.28,
    'IHxx': 0.05892, 'IHxz': -0.00756, 'IHyy': 0.06, 'IHzz': 0.00708, 'IRxx': 0.0603,
    'IRyy': 0.12, 'c': 0.08, 'g': 9.81, 'lam': math.pi / 10, 'mB': 85.0, 'mF': 3.0,
    'mH': 4.0, 'mR': 2.0, 'rF': 0.35, 'rR': 0.3, 'v': 5.0, 'w': 1.02, 'xB': 0.3,
    'xH': 0.9, 'zB': -0.9, 'zH': -0.7}


def per_call(fn, number, repeat=7):
    """Return the median seconds per call of ``fn`` over ``repeat`` batches."""
    return statistics.median(t / number for t in timeit.repeat(fn, number=number,
                                                               repeat=repeat))


def fresh_per_call(make, fn, count, repeat=5):
    """Median seconds of ``fn(obj)`` on objects from ``make()`` never analysed before."""
    times = []
    for _ in range(repeat):
        objs = [make() for _ in range(count)]
        start = timeit.default_timer()
        for obj in objs:
            fn(obj)
        times.append((timeit.default_timer() - start) / count)
    return statistics.median(times)


def eig_loop(model):
    """Baseline: numpy.linalg.eig of the full J(v) at each of the 1001 speeds."""
    return [np.linalg.eig(model.jacobian(v)) for v in SPEEDS]


def bicycleparameters_sweep():
    """Return a callable running bicycleparameters' sweep, or None if not installed."""
    try:
        from bicycleparameters.models import Meijaard2007Model
        from bicycleparameters.parameter_sets import Meijaard2007ParameterSet
    except ImportError:
        return None
    bp = Meijaard2007Model(Meijaard2007ParameterSet(MEIJAARD_TABLE_1, True))

    def run():
        return bp.calc_eigen(v=SPEEDS)
    evals, _ = run()
    ours = stability(LinearizedModel(preset('meijaard2007-bicycle')), 0, 10, 0.01)
    lat = ours.sweep.eigenvalues[:, ~ours.sweep.trivial]
    diff = max(np.abs(np.sort_complex(a) - np.sort_complex(b)).max()
               for a, b in zip(evals[100:], lat[100:]))
    print(f'check: bicycleparameters and ours agree on the bicycle to {diff:.1e} 1/s '
          '(v >= 1 m/s)')
    return run


def main():
    """Print the analysis benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    args = parser.parse_args()
    rep = 3 if args.quick else 7

    bicycle_params, full_params = preset('meijaard2007-bicycle'), preset('seat-exs-es2-full')
    bicycle, full = LinearizedModel(bicycle_params), LinearizedModel(full_params)
    rows = []

    # Yardsticks and baselines.
    J = full.jacobian(5.0)
    eig14 = per_call(lambda: np.linalg.eig(J), 5000, rep)
    print(f'yardstick: numpy.linalg.eig of one 14x14 J{"":18s}{eig14 * 1e6:10.1f} us')
    loop14 = per_call(lambda: eig_loop(full), 3, rep)
    loop10 = per_call(lambda: eig_loop(bicycle), 3, rep)
    print(f'baseline: eig loop, full 14x14 J, 1001 speeds{"":15s}{loop14 * 1e3:10.2f} ms')
    print(f'baseline: eig loop, full 10x10 J (bicycle), 1001 speeds{"":5s}'
          f'{loop10 * 1e3:10.2f} ms')
    bp_run = bicycleparameters_sweep()
    bp = per_call(bp_run, 3, rep) if bp_run else None
    if bp:
        print(f'baseline: bicycleparameters calc_eigen, bicycle, 1001 speeds{"":1s}'
              f'{bp * 1e3:10.2f} ms')
    else:
        print('baseline: bicycleparameters not installed (pip install -r '
              'requirements-bench.txt)')

    # One operating point.
    eigenvalues(full, 5.0)
    one = per_call(lambda: (full.jacobian(5.0), eigenvalues(full, 5.0)), 20000, rep)
    one_bicycle = per_call(lambda: (bicycle.jacobian(5.0), eigenvalues(bicycle, 5.0)),
                           20000, rep)
    margin = per_call(lambda: stability_margin(full, 5.0), 20000, rep)
    full_eig = per_call(lambda: np.linalg.eig(full.jacobian(5.0)), 20000, rep)
    print()
    print('one operating point')
    for label, t in (('J(v) + named eigenvalues, 14 states', one),
                     ('J(v) + named eigenvalues, bicycle (10 states)', one_bicycle),
                     ('stability margin only, 14 states', margin),
                     ('baseline: J(v) + numpy.linalg.eig of the full J', full_eig)):
        print(f'  {label:52s}{t * 1e6:9.1f} us   {full_eig / t:6.2f}x vs baseline')
    rows.append(('one operating point (J + eigenvalues) < 30 us', one < 30e-6,
                 f'{one * 1e6:.1f} us'))

    # 1001 speeds with exact boundaries.
    print()
    print('1001-speed sweep with exact boundaries (0-10 m/s, step 0.01)')
    warm_b = per_call(lambda: stability(bicycle, 0, 10, 0.01), 20, rep)
    fresh_b = fresh_per_call(lambda: LinearizedModel(bicycle_params),
                             lambda m: stability(m, 0, 10, 0.01), 20, rep)
    warm_f = per_call(lambda: stability(full, 0, 10, 0.01), 20, rep)
    fresh_f = fresh_per_call(lambda: LinearizedModel(full_params),
                             lambda m: stability(m, 0, 10, 0.01), 20, rep)
    build = per_call(lambda: LinearizedModel(bicycle_params), 50, rep)
    for label, t, loop in (
            ('bicycle, first analysis of a new model', fresh_b, loop10),
            ('bicycle, model analysed before', warm_b, loop10),
            ('bicycle, incl. building the model', fresh_b + build, loop10),
            ('e-scooter 14 states, first analysis', fresh_f, loop14),
            ('e-scooter 14 states, analysed before', warm_f, loop14)):
        vs_bp = f'{bp / t:6.1f}x vs bicycleparameters' if bp else ''
        print(f'  {label:48s}{t * 1e3:8.2f} ms {loop / t:7.1f}x vs eig loop {vs_bp}')
    if bp:
        rows.append(('1001-speed sweep + boundaries >= 10x faster than bicycleparameters',
                     bp / fresh_b >= 10, f'{bp / fresh_b:.1f}x (first analysis), '
                     f'{bp / warm_b:.1f}x (analysed before)'))

    # 50 x 50 design map.
    print()
    n = 20 if args.quick else 50
    start = timeit.default_timer()
    dmap = design_map(preset('seat-exs-es2'), 'handlebar.inertia_scale',
                      np.linspace(0.05, 1.0, n), 'geometry.steer_axis_tilt',
                      np.radians(np.linspace(10.0, 30.0, n)), 0.0, 10.0, 0.01)
    t_map = timeit.default_timer() - start
    per_cell = t_map / n ** 2
    print(f'{n}x{n} design map (alpha x nu, 1001 speeds each){"":8s}{t_map:8.2f} s  '
          f'= {per_cell * 1e3:.2f} ms per cell ({loop10 / per_cell:.1f}x vs an eig loop '
          f'per cell, {build * 1e3:.2f} ms of it is building the model); '
          f'{int(np.count_nonzero(dmap.width > 0))} cells self-stable')

    print()
    for label, ok, detail in rows:
        print(f'target: {label}: {"met" if ok else "NOT met"} ({detail})')


if __name__ == '__main__':
    main()
