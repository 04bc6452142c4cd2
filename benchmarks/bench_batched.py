"""
Benchmark the batched models: many parameter sets at once against the per-set loop.

The baseline, measured in the same run on the same sets: ``stability(LinearizedModel(p))``
for each set.  Each path runs in a fresh process of its own after a warm-up on other
designs, so that none inherits another's heap, and the three paths take turns for
``--repeat`` rounds; the best time of each path counts (the least disturbed, as timeit
takes it) and the ratios of every round are printed too.  Figures are sets per CPU
second of this process (one core: BLAS threads off), which a machine shared with other
work disturbs less than wall time, and the ratio to that loop.
Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_batched.py [--sets N]``.
"""

import argparse
import gc
import json
import os
import subprocess
import sys
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
# One core: no BLAS threads.
for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_name, '1')

from escooter_stability.analysis import stability  # noqa: E402
from escooter_stability.analysis.batched.stability import batched_stability  # noqa: E402
from escooter_stability.model import LinearizedModel, ModelError  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
import numpy as np  # noqa: E402


def design_sets(count, seed=0):
    """Return ``count`` ES2 variants: steer axis tilt, handlebar inertia, rear body CoM."""
    rng = np.random.default_rng(seed)
    base = preset('seat-exs-es2')
    return [base.updated({
        'geometry.steer_axis_tilt': rng.uniform(0.2, 0.6),
        'handlebar.inertia_scale': rng.uniform(0.05, 1.5),
        'rear_body.com': [rng.uniform(0.3, 0.5), rng.uniform(0.8, 1.0)],
        'front_wheel.torus_aspect_ratio': rng.uniform(0.0, 0.4),
        'front_wheel.ellipse_aspect_ratio': rng.uniform(0.8, 1.2)}) for _ in range(count)]


def loop(sets):
    """
    Run the per-set loop: one model and one stability() per set.

    Keeps the figures the batched path returns (not each result's sweep, whose
    gigabytes would slow whatever runs next in the same process).
    """
    out = []
    for p in sets:
        try:
            r = stability(LinearizedModel(p))
        except ModelError:
            out.append(None)
            continue
        out.append((r.stable_ranges, r.weave_speed, r.capsize_speed))
    return out


def timed(fn, *args, **kwargs):
    """Return (CPU seconds of this process, result) of one call, after a collection."""
    gc.collect()
    start = time.process_time()
    result = fn(*args, **kwargs)
    return time.process_time() - start, result


def measure(what, count):
    """
    Time one path on ``count`` designs in this process; return (CPU s, stable ranges).

    First a warm-up on other designs (seed 1), so that the process's one-off costs
    (imports, the compiled loop's load, the first large allocations) are not timed:
    the loop on 200 of them, the batched path on as many as it is timed on.
    """
    sets = design_sets(count)
    others = design_sets(count, seed=1)
    if what == 'loop':
        loop(others[:200])
    else:
        batched_stability(others, modes=what == 'full')
    del others
    gc.freeze()  # the sets are long-lived input: keep the collector's full passes off them
    if what == 'loop':
        seconds, out = timed(loop, sets)
        return seconds, [None if r is None else r[0] for r in out]
    seconds, out = timed(batched_stability, sets, modes=what == 'full')
    return seconds, out.stable_ranges


def main():
    """Print the batched-model benchmark: each path in a fresh process of its own."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--sets', type=int, default=10000, help='parameter sets (10000)')
    parser.add_argument('--measure', choices=('loop', 'full', 'ranges'),
                        help=argparse.SUPPRESS)  # one path, for the driver below
    parser.add_argument('--repeat', type=int, default=2,
                        help='rounds of the three paths; the best time of each counts (2)')
    args = parser.parse_args()
    if args.measure:
        seconds, ranges = measure(args.measure, args.sets)
        json.dump({'seconds': seconds, 'ranges': ranges}, sys.stdout)
        return
    times = {'loop': [], 'full': [], 'ranges': []}
    runs = {}
    for _ in range(max(1, args.repeat)):  # rounds: each path in turn, so noise hits all
        for what in times:
            out = subprocess.run([sys.executable, __file__, '--sets', str(args.sets),
                                  '--measure', what], capture_output=True, text=True,
                                 check=True)
            runs[what] = json.loads(out.stdout)
            times[what].append(runs[what]['seconds'])
    t_loop, t_full, t_ranges = (min(times[k]) for k in ('loop', 'full', 'ranges'))
    worst = 0.0
    for r, got in zip(runs['loop']['ranges'], runs['full']['ranges']):
        if r is not None and len(r) == len(got):
            for a, b in zip(np.ravel(r), np.ravel(got)):
                worst = max(worst, abs(a - b))
    n = args.sets
    print(f'{n} ES2 designs, speeds 0-10 m/s step 0.01, one core, each path in a fresh '
          f'process after a warm-up, best of {len(times["loop"])} rounds (machine shared: '
          'ratios are the figures)')
    print(f'  per-set loop stability(LinearizedModel(p)) {n / t_loop:9.0f} sets/s  '
          f'({t_loop / n * 1e6:7.1f} us/set)  = 1.00 x')
    print(f'  batched, ranges + weave/capsize            {n / t_full:9.0f} sets/s  '
          f'({t_full / n * 1e6:7.1f} us/set)  = {t_loop / t_full:5.2f} x')
    print(f'  batched, stable ranges only                {n / t_ranges:9.0f} sets/s  '
          f'({t_ranges / n * 1e6:7.1f} us/set)  = {t_loop / t_ranges:5.2f} x')
    print(f'  largest difference of a range end from the loop: {worst:.2e} m/s')
    for label, key in (('ranges + weave/capsize', 'full'), ('ranges only', 'ranges')):
        each = [a / b for a, b in zip(times['loop'], times[key])]
        print(f'  ratio in each round ({label}): '
              + ', '.join(f'{r:.2f} x' for r in each))
    for label, seconds in (('ranges + weave/capsize', t_full), ('ranges only', t_ranges)):
        ratio = t_loop / seconds
        print(f'target >= 20 x the loop ({label}): {"met" if ratio >= 20 else "NOT met"} '
              f'({ratio:.1f} x)')


if __name__ == '__main__':
    main()
