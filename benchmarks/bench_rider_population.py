"""
Benchmark the rider-population study: a 20 x 20 map of yeadon riders (target < 60 s).

Baseline in the same run: the same 20 x 20 design map, 1001 speeds per cell, with the
Table 1 rider (``rider.model: table``) over rear_body.mass x handlebar.inertia_scale, so
the ratio is what building, scaling and posing 400 yeadon riders costs on top of the
analysis.  Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_rider_population.py``.
"""

import os

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.analysis import design_map  # noqa: E402
from escooter_stability.analysis.rider_population import rider_population  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
import numpy as np  # noqa: E402
from timing import timed  # noqa: E402


def main():
    """Print the rider-population benchmark."""
    base = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
    _, t_base, c_base = timed(lambda: design_map(
        base, 'rear_body.mass', np.linspace(50, 110, 20).tolist(),
        'handlebar.inertia_scale', np.linspace(0.05, 1.0, 20).tolist(), 0.0, 10.0, 0.01))
    print(f'baseline: 20x20 design map, Table 1 rider        {t_base:7.2f} s wall '
          f'({c_base:6.2f} s CPU)')
    dmap, t_rp, c_rp = timed(lambda: rider_population(v_min=0.0, v_max=10.0, step=0.01))
    print(f'study rider-population, 20x20 yeadon riders       {t_rp:7.2f} s wall '
          f'({c_rp:6.2f} s CPU) = {t_rp / t_base:5.1f} x baseline; '
          f'{t_rp / dmap.valid.size * 1e3:.1f} ms per cell')
    print(f'target: under 60 s: {"met" if t_rp < 60 else "NOT met"}; '
          f'{int(dmap.valid.sum())} of {dmap.valid.size} cells valid, '
          f'{int(np.count_nonzero(dmap.width > 0))} self-stable')


if __name__ == '__main__':
    main()
