"""
Benchmark the arms study: the default 21 x 21 (k_a, c_a) grid on the alpha = 0.1 ES2.

Baseline in the same run: the same cells, each judged by the one-set
``stability(LinearizedModel(p))`` in a loop (stable ranges, weave and capsize speeds),
so the ratio is what the batched path saves; the equivalent alphas come on top of the
study's time.  Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_arms_study.py``.
"""

import os

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.analysis import stability  # noqa: E402
from escooter_stability.analysis.batched.arms import (arms_study, DAMPING,  # noqa: E402
                                                      STIFFNESS)
from escooter_stability.model import LinearizedModel  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
import numpy as np  # noqa: E402
from timing import timed  # noqa: E402


def main():
    """Print the arms study benchmark."""
    base = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
    arms_study(base, STIFFNESS[:2], DAMPING[:2])  # warm the caches of both paths
    sets = [base.updated({'arms.stiffness': k, 'arms.damping': c})
            for c in DAMPING for k in STIFFNESS]
    loop, t_loop, c_loop = timed(lambda: [stability(LinearizedModel(p), 0.0, 10.0, 0.01)
                                          for p in sets])
    print(f'baseline: {len(sets)} cells, one-set stability() each   {t_loop:6.2f} s wall '
          f'({c_loop:5.2f} s CPU)')
    study, t_study, c_study = timed(lambda: arms_study(base))
    print(f'study arms, {len(sets)} cells + equivalent alphas      {t_study:6.2f} s wall '
          f'({c_study:5.2f} s CPU) = {t_loop / t_study:4.1f} x faster than the baseline')
    weave = np.array([np.nan if r.weave_speed is None else r.weave_speed for r in loop])
    diff = np.nanmax(np.abs(weave - study.weave_speed.ravel()))
    print(f'{int(np.count_nonzero(study.width > 0))} of {study.width.size} cells self-stable,'
          f' {int(np.count_nonzero(np.isfinite(study.equivalent_alpha)))} with an equivalent '
          f'alpha; weave speeds differ from the baseline by at most {diff:.1e} m/s')


if __name__ == '__main__':
    main()
