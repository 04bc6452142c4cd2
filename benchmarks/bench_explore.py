"""
Benchmark the exploration: samples per second, one at a time, batched, on Dask.

One 4-D Sobol design over ES2 variants, computed four ways in the same run: the
per-set loop (``stability(LinearizedModel(p))`` for each sample, the baseline), the
batched chunks in this process (``--scheduler serial``, one core), and a
dask.distributed LocalCluster on 127.0.0.1 with 1 and with 2 single-threaded worker
processes (the run goes to the address of a cluster started before).  The batched
path is warmed up first (a 64-sample run), in this process and on each LocalCluster's
workers, so the rows are throughput; the cluster's start-up and warm-up are printed
apart.  Parquet writing is included in all but the baseline; the last rows repeat the
batched runs with ``--no-modes`` (stable ranges only).  Run: ``make bench`` or
``.venv/bin/python benchmarks/bench_explore.py [--samples N]``.
"""

import argparse
import os
import tempfile
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_name, '1')

from escooter_stability.analysis import stability  # noqa: E402
from escooter_stability.exploration.chunks import RunSpec  # noqa: E402
from escooter_stability.exploration.run import _local_cluster, explore  # noqa: E402
from escooter_stability.exploration.sampling import (Design, parameter_sets,  # noqa: E402
                                                     parse_vary)
from escooter_stability.model import LinearizedModel, ModelError  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402

VARY = ('geometry.steer_axis_tilt=0.2:0.6', 'handlebar.inertia_scale=0.05:1.5',
        'rear_body.com[1]=0.8:1.0', 'front_wheel.torus_aspect_ratio=0:0.4')


def main():
    """Print the exploration benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--samples', type=int, default=2048)
    parser.add_argument('--chunk-size', type=int, default=256)
    args = parser.parse_args()
    base = preset('seat-exs-es2', **{'front_wheel.ellipse_aspect_ratio': 1.0})
    axes = tuple(parse_vary(v, base) for v in VARY)
    design = Design(axes, 'sobol', args.samples, 0)
    spec = RunSpec(preset='seat-exs-es2', changes=(('front_wheel.ellipse_aspect_ratio', 1.0),),
                   axes=axes, v_min=0.0, v_max=10.0, step=0.01)
    sets, _ = parameter_sets(base, axes, design.values(0, design.size))

    start = time.perf_counter()
    for p in sets:
        if p is not None:
            try:
                stability(LinearizedModel(p))
            except ModelError:
                pass
    rows = [('per-set loop, one core (baseline)', time.perf_counter() - start)]
    startup = []
    with tempfile.TemporaryDirectory() as tmp:
        # This process's one-off costs (pandas, pyarrow, the compiled loop's load) are
        # not timed, nor are those of each LocalCluster's workers (below).
        explore(spec, Design(axes, 'sobol', 64, 1), os.path.join(tmp, 'warm-up'),
                chunk_size=64, scheduler='serial')
        for modes in (True, False):
            run = RunSpec(**{**spec.__dict__, 'modes': modes})
            tag = '' if modes else ', --no-modes'
            for label, workers in (('batched chunks, one core (serial)', None),
                                   ('LocalCluster, 1 worker', 1),
                                   ('LocalCluster, 2 workers', 2)):
                scheduler, cluster = 'serial', None
                if workers:
                    begin = time.perf_counter()
                    cluster = _local_cluster(workers)
                    scheduler = cluster.scheduler_address
                    # The workers' one-off imports and loads, as this process's above.
                    explore(run, Design(axes, 'sobol', 64 * workers, 2),
                            os.path.join(tmp, f'warm-up{modes}{workers}'), chunk_size=64,
                            scheduler=scheduler)
                    startup.append(time.perf_counter() - begin)
                start = time.perf_counter()
                explore(run, design, os.path.join(tmp, f'{modes}{workers}'),
                        chunk_size=args.chunk_size, scheduler=scheduler)
                rows.append((label + tag, time.perf_counter() - start))
                if cluster is not None:
                    cluster.close()
    n = design.size
    print(f'{n} samples (4-D Sobol, ES2, 0-10 m/s step 0.01), chunks of {args.chunk_size}; '
          f'{os.cpu_count()} cores, machine shared: the ratios are the figures')
    loop = rows[0][1]
    for label, seconds in rows:
        print(f'  {label:48s} {n / seconds:9.0f} samples/s  ({seconds:6.2f} s)  '
              f'= {loop / seconds:5.2f} x the loop')
    one, two = rows[2][1], rows[3][1]
    print(f'  LocalCluster 2 workers / 1 worker: {one / two:.2f} x; --no-modes: '
          f'{rows[5][1] / rows[6][1]:.2f} x')
    print(f'  LocalCluster start-up and warm-up (not in the rows above): {min(startup):.2f}-'
          f'{max(startup):.2f} s')


if __name__ == '__main__':
    main()
