"""
Mode shapes (analysis/modes.py) against independent references.

References: the eigen-equation J w = lambda w itself, the steer/lean ratio of the
benchmark bicycle's modes from Meijaard's M, C1, K0, K2 (test/support/meijaard2007.py, the
null vector of lambda^2 M + lambda v C1 + g K0 + v^2 K2), the published eigenvalues
of Table 2 and scipy's matrix exponential for the free motion.
"""

import math

from escooter_stability.analysis import AnalysisError, eigenvalues, mode_shapes
import numpy as np
import pytest
from scipy.linalg import expm
from support import meijaard2007 as mj
from support.analysis_models import model_of, TORUS

CASES = [('seat-exs-es2', {'handlebar.inertia_scale': 0.1}), ('seat-exs-es2-full', {}),
         ('meijaard2007-bicycle', {}), ('seat-exs-es2', TORUS)]


@pytest.mark.parametrize('name, changes', CASES)
def test_eigenvectors_satisfy_the_eigen_equation(name, changes):
    model = model_of(name, **changes)
    for v in (0.2, 2.0, 6.0, 9.5):
        J = model.jacobian(v)
        result = mode_shapes(model, v)
        for mode in result.modes:
            w, lam = mode.shape, mode.eigenvalue
            residual = np.linalg.norm(J @ w - lam * w)
            assert residual <= 1e-12 * np.linalg.norm(J, 2) * np.linalg.norm(w), \
                (name, v, mode.name)
            coords = [result.states.index(s) for s in result.coordinates]
            assert np.max(np.abs(w[coords])) == 1.0
            assert 1.0 + 0j in w[coords].tolist()


@pytest.mark.parametrize('name, changes', CASES)
def test_one_mode_per_real_eigenvalue_and_per_pair_named_as_eigenvalues(name, changes):
    model = model_of(name, **changes)
    for v in (0.2, 3.0, 7.0):
        e = eigenvalues(model, v)
        expected = sorted((m, z.real, z.imag) for z, m, t in
                          zip(e.eigenvalues, e.modes, e.trivial) if not t and z.imag >= 0)
        ours = sorted((m.name, m.eigenvalue.real, m.eigenvalue.imag)
                      for m in mode_shapes(model, v).modes)
        assert [m for m, *_ in ours] == [m for m, *_ in expected]
        np.testing.assert_allclose([x[1:] for x in ours], [x[1:] for x in expected],
                                   atol=1e-9)


def oracle_steer_lean_ratios(v):
    """Eigenvalue and delta/phi of each mode (Im >= 0) from Meijaard's matrices."""
    M, C1, K0, K2 = mj.benchmark_matrices(mj.BENCHMARK_PARAMETERS)
    g = mj.BENCHMARK_PARAMETERS['g']
    out = []
    for lam in mj.eigenvalues(M, C1, K0, K2, v, g):
        if lam.imag < 0:
            continue
        A = lam ** 2 * M + lam * v * C1 + g * K0 + v ** 2 * K2
        row = int(np.argmax(np.abs(A[:, 1])))
        out.append((lam, -A[row, 0] / A[row, 1]))  # A q = 0, q = (phi, delta)
    return out


@pytest.mark.parametrize('v', [2.0, 5.0, 8.0])
def test_benchmark_steer_lean_ratios_equal_the_oracle(bicycle, v):
    modes = mode_shapes(bicycle, v).modes
    oracle = oracle_steer_lean_ratios(v)
    assert len(modes) == len(oracle) == 3
    for mode in modes:
        lam, ratio = min(oracle, key=lambda o: abs(o[0] - mode.eigenvalue))
        assert abs(lam - mode.eigenvalue) < 1e-9 * abs(lam)
        # Meijaard's steer angle turns right, delta turns left: the ratio changes sign.
        ours = -mode.component('delta') / mode.component('phi_b')
        assert abs(ours - ratio) <= 1e-10 * abs(ratio), (mode.name, ours, ratio)


def test_weave_frequency_damping_and_halving_time_from_table_2(bicycle):
    re, im = mj.PUBLISHED['weave'][5]
    weave = next(m for m in mode_shapes(bicycle, 5.0).modes if m.name == 'weave')
    assert weave.frequency_hz == pytest.approx(im / (2 * math.pi), rel=1e-10)
    assert weave.damping_ratio == pytest.approx(-re / math.hypot(re, im), rel=1e-10)
    assert weave.time_to_halve == pytest.approx(math.log(2) / -re, rel=1e-10)
    assert weave.time_to_double is None
    capsize = next(m for m in mode_shapes(bicycle, 8.0).modes if m.name == 'capsize')
    assert capsize.time_to_double == pytest.approx(
        math.log(2) / mj.PUBLISHED['capsize'][8], rel=1e-9)
    assert capsize.damping_ratio == -1.0 and capsize.frequency_hz == 0.0


def test_history_is_the_free_motion(bicycle):
    J = bicycle.jacobian(5.0)
    times = np.array([0.0, 0.37, 1.5])
    for mode in mode_shapes(bicycle, 5.0).modes:
        x0 = mode.history([0.0])[0]
        np.testing.assert_allclose(x0, mode.shape.real, atol=0)
        for t, x in zip(times, mode.history(times)):
            np.testing.assert_allclose(x, expm(J * t) @ x0, atol=1e-11)


def test_json_form_and_bad_speed(bicycle):
    doc = mode_shapes(bicycle, 5.0).as_dict()
    assert doc['speed'] == 5.0 and len(doc['modes']) == 3
    assert set(doc['modes'][0]) >= {'name', 'eigenvalue', 'frequency_hz', 'damping_ratio',
                                    'shape'}
    assert list(doc['modes'][0]['shape']) == list(bicycle.states)
    with pytest.raises(AnalysisError, match='finite'):
        mode_shapes(bicycle, math.inf)
