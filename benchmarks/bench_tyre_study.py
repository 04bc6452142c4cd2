"""
Benchmark ``study tyres``: the default grid, and a larger one (linear tyres, one by one).

Sets with tyres are not batchable: every cell is one ``stability(LinearizedModel(p))``.
Figures: the default grid (10 C_alpha x 11 sigma in 4 scenarios, the command's
``study tyres``) and a 31 x 31 grid on the ES2 at alpha = 0.1 with hoop wheels, whose
widest range and lowest wobble speed are printed.  Baseline in the same run: the same
number of nonholonomic cells, one-set ``stability()`` each, so the ratio is the cost of
the tyres' states (14 instead of 10) and of their fast modes.
Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_tyre_study.py``.
"""

import os

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.analysis import stability  # noqa: E402
from escooter_stability.analysis.tyre_study import SCENARIOS, tyre_study  # noqa: E402
from escooter_stability.model import LinearizedModel  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
import numpy as np  # noqa: E402
from timing import timed  # noqa: E402


def main():
    """Print the tyre study benchmark."""
    base = preset('seat-exs-es2')
    tyre_study(base, [15.0], [0.1])  # warm the caches
    study, t_study, c_study = timed(lambda: tyre_study(base))
    cells = study.width.size
    sets = [base.updated(changes) for _, changes in SCENARIOS]
    sets = [sets[k % len(sets)] for k in range(cells)]
    _, t_loop, c_loop = timed(lambda: [stability(LinearizedModel(p), 0.0, 10.0, 0.01)
                                       for p in sets])
    print(f'baseline: {cells} nonholonomic cells, one-set stability() each {t_loop:6.2f} s '
          f'wall ({c_loop:5.2f} s CPU)')
    print(f'study tyres, default grid: {cells} cells                       {t_study:6.2f} s '
          f'wall ({c_study:5.2f} s CPU), {t_study / cells * 1e3:.1f} ms per cell; ratio '
          f'{t_study / t_loop:.2f} to the baseline')
    hoop = SCENARIOS[2:3]  # alpha = 0.1, hoop
    large, t_large, _ = timed(lambda: tyre_study(
        base, np.geomspace(5.0, 50.0, 31), np.linspace(0.0, 0.3, 31), scenarios=hoop))
    i, j = np.unravel_index(int(np.argmax(large.width[0])), large.width[0].shape)
    wobble = large.wobble_speed[0]
    k, m = np.unravel_index(int(np.nanargmin(np.where(wobble > 0, wobble, np.nan))),
                            wobble.shape)
    print(f'31 x 31 grid, {hoop[0][0]}: {t_large:6.2f} s wall; widest '
          f'{large.lower[0, i, j]:.4f}-{large.upper[0, i, j]:.4f} m/s at C_alpha = '
          f'{large.cornering[j]:.3g} /rad, sigma = {large.relaxation[i]:.3g} m; '
          f'{int(np.count_nonzero(wobble == 0))} cells wobble from rest, the lowest '
          f'positive wobble speed {wobble[k, m]:.4f} m/s at C_alpha = '
          f'{large.cornering[m]:.3g} /rad, sigma = {large.relaxation[k]:.3g} m')


if __name__ == '__main__':
    main()
