"""
Eigenvalues at one speed and sweeps (analysis/sweeps.py).

References: numpy's eigenvalues of the full Jacobian and the closed-form benchmark
bicycle of test/support/meijaard2007.py.
"""

from escooter_stability.analysis import eigenvalues, stability_margin, sweep, TRIVIAL
import numpy as np
from support import meijaard2007 as mj
from support.analysis_models import model_of


def test_eigenvalues_are_those_of_the_full_jacobian(bicycle):
    for name in ('meijaard2007-bicycle', 'seat-exs-es2-full'):
        model = model_of(name)
        for v in (0.3, 2.0, 5.0, 9.0):
            e = eigenvalues(model, v)
            assert len(e.eigenvalues) == model.size
            full = np.linalg.eigvals(model.jacobian(v))
            for z in e.eigenvalues[~e.trivial]:
                assert np.min(np.abs(full - z)) < 1e-8 * max(1.0, abs(z))
            assert np.all(e.eigenvalues[e.trivial] == 0)
            assert list(e.modes).count(TRIVIAL) == 6 == int(e.trivial.sum())
            margin = max(z.real for z in full if abs(z) > 1e-4)
            assert abs(e.margin - margin) < 1e-8
            assert abs(stability_margin(model, v) - margin) < 1e-8
            assert e.is_stable == (margin < 0)


def test_sweep_matches_the_oracle_at_every_speed(bicycle):
    M, C1, K0, K2 = mj.benchmark_matrices(mj.BENCHMARK_PARAMETERS)
    speeds = np.linspace(0.0, 10.0, 201)
    sw = sweep(bicycle, speeds)
    assert sw.eigenvalues.shape == (201, 10) and sw.margin.shape == (201,)
    for k, v in enumerate(speeds):
        ref = mj.eigenvalues(M, C1, K0, K2, v, 9.81)
        ours = np.sort_complex(sw.eigenvalues[k, ~sw.trivial])
        # Near the weave double root (0.684 m/s) both are only sqrt(eps)-accurate.
        tol = 1e-6 if abs(v - mj.PUBLISHED['v_d']) < 0.05 else 1e-9
        assert np.max(np.abs(ours - ref)) < tol * max(1.0, np.max(np.abs(ref))), v
        assert abs(sw.margin[k] - ref.real.max()) < tol * 10
