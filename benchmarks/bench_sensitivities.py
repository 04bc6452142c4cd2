"""
Benchmark the sensitivities of the self-stable range against finite differences.

Figures: ``sensitivities()`` (one stability() call, dJ/dp by the complex step for
every parameter, eigenvalue perturbation at each boundary) for the ES2 at alpha = 0.1
(also with linear tyres, whose coefficients are parameters too) and the benchmark
bicycle; baseline measured in the same run: the finite-difference
route, two stability() calls on re-built models per parameter (central differences).
Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_sensitivities.py``.
"""

import os
import statistics
import timeit

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.analysis import sensitivities, stability  # noqa: E402
from escooter_stability.model import LinearizedModel  # noqa: E402
from escooter_stability.model.derivatives import parameter_names  # noqa: E402
from escooter_stability.model.derivatives import parameter_value  # noqa: E402
from escooter_stability.model.derivatives import with_value  # noqa: E402
from escooter_stability.parameters import ParameterError, preset  # noqa: E402


def per_call(fn, number, repeat=5):
    """Return the median seconds per call of ``fn`` over ``repeat`` batches."""
    return statistics.median(t / number for t in timeit.repeat(fn, number=number,
                                                               repeat=repeat))


def finite_differences(p):
    """Boundaries of stability() on models with each parameter moved by -h and +h."""
    out = {}
    for name in parameter_names(p):
        q = parameter_value(p, name)
        h = 1e-4 * max(abs(q), 0.01)
        try:
            plus = stability(LinearizedModel(with_value(p, name, q + h)))
            minus = stability(LinearizedModel(with_value(p, name, q - h)))
        except ParameterError:
            continue
        out[name] = [(a.speed - b.speed) / (2 * h)
                     for a, b in zip(plus.boundaries, minus.boundaries)]
    return out


def main():
    """Print the timings and their ratio for both vehicles."""
    print('sensitivities of every boundary to every parameter (machine shared: ratios '
          'are the figures)')
    for name, changes in (('seat-exs-es2', {'handlebar.inertia_scale': 0.1}),
                          ('seat-exs-es2', {'handlebar.inertia_scale': 0.1,
                                            'tyres.model': 'linear'}),
                          ('meijaard2007-bicycle', {})):
        p = preset(name, **changes)
        model = LinearizedModel(p)
        count = len(parameter_names(p))
        ours = per_call(lambda: sensitivities(model), number=5)
        baseline = per_call(lambda: finite_differences(p), number=1, repeat=3)
        print(f'{name} {changes or ""}: {count} parameters; sensitivities() '
              f'{ours * 1e3:.1f} ms, finite differences of stability() '
              f'{baseline * 1e3:.0f} ms; ratio {ours / baseline:.3f} '
              f'({baseline / ours:.0f}x faster), under 50 ms: {ours < 0.05}')


if __name__ == '__main__':
    main()
