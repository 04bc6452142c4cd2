r"""
``escooter-stability explore``: an N-D design exploration into a Parquet dataset.

Example (4-D, 4096 Sobol samples on a LocalCluster)::

    escooter-stability explore --vary geometry.steer_axis_tilt=0.2:0.6 \
        --vary handlebar.inertia_scale=0.05:1.5 --vary rear_body.com[1]=0.8:1.0 \
        --vary front_wheel.torus_aspect_ratio=0:0.4 --method sobol --samples 4096 \
        --out results/explore --plot explore.png

Exit codes as for every subcommand: 0 success, 2 bad input, 1 when the work could not
be done (an unusable result directory, no scheduler at the address); 130 after Ctrl-C,
with every finished partition kept (``--resume`` completes the run).
"""

from __future__ import annotations

import json
import math
import os
import sys

from . import common
from ..exploration.sampling import Design, DesignError, METHODS, parse_vary
from ..parameters import preset

__all__ = ['auto_scheduler', 'register']

_SCHEDULER_HELP = ("'auto' (default: serial, or local for at least "
                   '{AUTO_LOCAL_SAMPLES} samples on {AUTO_LOCAL_CORES} or more cores), '
                   "'serial' (this process), 'local' (a dask.distributed LocalCluster on "
                   '127.0.0.1, one worker per core) or the address of a Dask scheduler, '
                   'tcp://host:8786')

#: When ``--scheduler auto`` starts a LocalCluster. Measured on the 2-core development
#: machine (docs/exploration.md): a LocalCluster of 2 workers computes no more samples per
#: second than one process (4 820-5 350 against 5 140-5 590) and costs 1.3-1.9 s to
#: start, so on 2 cores it never pays (the docs' 2048-sample example: 3.5 s serial,
#: 15-17 s local). With 4 or more cores it can, once the run is long enough to hide the
#: start-up: 100 000 samples take about 20 s in one process.
AUTO_LOCAL_SAMPLES, AUTO_LOCAL_CORES = 100_000, 4


def auto_scheduler(samples: int, cores: int) -> str:
    """Return the scheduler ``--scheduler auto`` picks for ``samples`` on ``cores``."""
    return 'local' if samples >= AUTO_LOCAL_SAMPLES and cores >= AUTO_LOCAL_CORES \
        else 'serial'


def register(sub, shared) -> None:
    """Add the ``explore`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('explore', parents=[shared],
                       help='N-D design exploration (batched, Dask) into Parquet')
    p.add_argument('--vary', action='append', required=True, metavar='NAME=LOW:HIGH[:N]',
                   help='a varied parameter or component (rear_body.inertia[3]) and its '
                   'range; N values per axis for --method grid; repeatable')
    p.add_argument('--method', choices=METHODS, default='sobol',
                   help='grid, sobol (scrambled, default) or lhs (Latin hypercube)')
    p.add_argument('--samples', type=int, default=1024,
                   help='samples for sobol/lhs (default 1024)')
    p.add_argument('--seed', type=int, default=0, help='seed of sobol/lhs (default 0)')
    p.add_argument('--speeds', default='0:10:0.01',
                   help='speed range v_min:v_max[:step] in m/s (default 0:10:0.01)')
    p.add_argument('--out', required=True, metavar='DIR', help='Parquet dataset directory')
    p.add_argument('--chunk-size', type=int, default=1000,
                   help='samples per chunk and partition (default 1000)')
    p.add_argument('--scheduler', default='auto', help=_SCHEDULER_HELP.format(
        AUTO_LOCAL_SAMPLES=AUTO_LOCAL_SAMPLES, AUTO_LOCAL_CORES=AUTO_LOCAL_CORES))
    p.add_argument('--workers', type=int, default=None,
                   help='LocalCluster workers (default: one per core)')
    p.add_argument('--resume', action='store_true',
                   help='complete the run in DIR: compute only the missing partitions')
    p.add_argument('--no-modes', action='store_true',
                   help='stable ranges only (no weave/capsize speeds): several times faster')
    p.add_argument('--plot', metavar='PNG', help='marginals and pairwise heat maps to PNG')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_explore)


def cmd_explore(args) -> int:
    """Run the exploration; exit codes as in the module docstring."""
    base = common.parameter_set(args)
    # name[k] folded into whole vectors: the workers rebuild the set from these.
    changes = common.with_components(preset(args.preset), common.parse_assignments(args.set))
    axes = tuple(parse_vary(text, base) for text in args.vary)
    design = Design(axes=axes, method=args.method, samples=args.samples, seed=args.seed)
    grid = common.parse_speeds(args.speeds)
    v_min, v_max, step = float(grid[0]), float(grid[-1]), common.speed_step(args.speeds)
    if args.chunk_size < 1:
        raise DesignError(f'--chunk-size must be at least 1, got {args.chunk_size}')
    if args.workers is not None and args.workers < 1:
        raise DesignError(f'--workers must be at least 1, got {args.workers}')
    scheduler = args.scheduler
    if scheduler not in ('auto', 'serial', 'local') and '://' not in scheduler:
        raise DesignError(f'--scheduler: {_SCHEDULER_HELP}; got {scheduler!r}'.format(
            AUTO_LOCAL_SAMPLES=AUTO_LOCAL_SAMPLES, AUTO_LOCAL_CORES=AUTO_LOCAL_CORES))
    if scheduler == 'auto':
        scheduler = auto_scheduler(design.size, os.cpu_count() or 1)
    from ..exploration.chunks import RunSpec
    from ..exploration.dataset import DatasetError, read_dataset
    from ..exploration.run import explore, Progress
    spec = RunSpec(preset=args.preset, changes=tuple(sorted(changes.items())), axes=axes,
                   v_min=v_min, v_max=v_max, step=step, modes=not args.no_modes)
    chunks = math.ceil(design.size / args.chunk_size)
    progress = Progress(chunks, design.size, quiet=args.quiet)

    def announce(text):
        print(text, file=sys.stderr, flush=True)
    try:
        summary = explore(spec, design, args.out, chunk_size=args.chunk_size,
                          scheduler=scheduler, workers=args.workers, resume=args.resume,
                          progress=lambda done, samples: progress(done, samples),
                          announce=announce)
    except DatasetError as exc:
        raise common.RunError(str(exc)) from None
    except (OSError, TimeoutError) as exc:
        raise common.RunError(f'scheduler {scheduler}: {exc}') from None
    except KeyboardInterrupt:
        print(f'{common.PROG}: interrupted; the finished partitions are in {args.out}: rerun '
              'with --resume to complete the run', file=sys.stderr)
        return 130
    frame, meta = read_dataset(args.out)
    valid = frame['valid'] if len(frame) else frame
    stable = int(frame['self_stable'].sum()) if len(frame) else 0
    if args.plot:
        from ..plotting.exploration import plot_exploration
        common.plot(plot_exploration, frame, [a.name for a in axes], args.plot,
                    title=f'{args.preset}, {design.method} x {design.size}')
    report = {'out': os.fspath(args.out), 'samples': int(len(frame)),
              'valid': int(valid.sum()) if len(frame) else 0, 'self_stable': stable,
              'chunks': summary.chunks, 'computed': summary.computed,
              'skipped': summary.skipped, 'model_version': meta['model_version'],
              'dashboard': summary.dashboard}
    if args.format == 'json':
        sys.stdout.write(json.dumps(report, indent=2) + '\n')
    else:
        print(f"{report['samples']} samples in {args.out} ({summary.computed} of "
              f'{summary.chunks} partitions computed now, {summary.skipped} kept): '
              f"{report['valid']} valid, {stable} self-stable somewhere in "
              f'{v_min:g}-{v_max:g} m/s')
    return 0
