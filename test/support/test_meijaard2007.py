"""Check the Meijaard et al. (2007) oracle against the published benchmark."""

import importlib.util
import itertools
import math
import pathlib

import numpy as np
import pytest

try:
    import meijaard2007 as oracle
except ImportError:  # e.g. pytest --import-mode=importlib: load it by path
    _spec = importlib.util.spec_from_file_location(
        'meijaard2007', pathlib.Path(__file__).with_name('meijaard2007.py'))
    oracle = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(oracle)

P = oracle.BENCHMARK_PARAMETERS
PUB = oracle.PUBLISHED
G = P['g']
NAMES = ('M', 'C1', 'K0', 'K2')
SPEEDS = tuple(range(11))


def _matrices():
    return dict(zip(NAMES, oracle.benchmark_matrices(P)))


def _max_matched_error(computed, expected):
    """Return the largest |computed - expected| under the best pairing."""
    computed = np.asarray(computed)
    expected = np.asarray(expected)
    assert computed.shape == expected.shape == (4,)
    return min(float(np.max(np.abs(computed[list(perm)] - expected)))
               for perm in itertools.permutations(range(4)))


def test_parameters_are_table_1():
    """Check the Table 1 parameters and the z-down convention."""
    assert len(P) == 26
    assert P['lam'] == math.pi / 10.0
    assert P['zB'] == -0.9 and P['zH'] == -0.7  # z axis points down
    total_mass = P['mR'] + P['mB'] + P['mH'] + P['mF']
    assert total_mass == 94.0


@pytest.mark.parametrize('name', NAMES)
def test_matrices_match_published(name):
    """Check M, C1, K0, K2 against the published values."""
    computed = _matrices()[name]
    expected = PUB[name]
    assert computed.shape == (2, 2)
    # 1e-12 relative, entry by entry; the published zeros must be exact.
    np.testing.assert_allclose(computed, expected, rtol=1e-12, atol=0.0)
    # and to the printed precision (14 decimals) in absolute terms
    np.testing.assert_allclose(computed, expected, rtol=0.0, atol=2e-14)


def test_mass_and_gravity_stiffness_are_symmetric():
    """Check the structural zeros and symmetries."""
    m = _matrices()
    assert m['M'][0, 1] == pytest.approx(m['M'][1, 0], rel=1e-15)
    assert m['K0'][0, 1] == pytest.approx(m['K0'][1, 0], rel=1e-15)
    assert m['K2'][0, 0] == 0.0 and m['K2'][1, 0] == 0.0
    assert m['C1'][0, 0] == 0.0


@pytest.mark.parametrize('v', SPEEDS)
def test_eigenvalues_match_table_2(v):
    """Check the oracle eigenvalues against Table 2 at 0..10 m/s."""
    computed = oracle.eigenvalues(*oracle.benchmark_matrices(P), v, G)
    expected = oracle.published_eigenvalues(v)
    assert _max_matched_error(computed, expected) < 1e-10


@pytest.mark.parametrize('v', SPEEDS)
def test_published_matrices_give_table_2(v):
    """Check the published matrices reproduce Table 2."""
    mats = [PUB[name] for name in NAMES]
    computed = oracle.eigenvalues(*mats, v, G)
    assert _max_matched_error(computed, oracle.published_eigenvalues(v)) < 1e-10


def test_eigenvalues_at_5_mps_by_mode():
    """Check castering, capsize and weave at 5 m/s one by one."""
    evals = oracle.eigenvalues(*oracle.benchmark_matrices(P), 5.0, G)
    real = np.sort(evals[np.abs(evals.imag) < 1e-12].real)
    cplx = evals[evals.imag > 1e-12]
    assert real.shape == (2,) and cplx.shape == (1,)
    assert abs(real[0] - PUB['castering'][5]) < 1e-10
    assert abs(real[1] - PUB['capsize'][5]) < 1e-10
    assert abs(cplx[0].real - PUB['weave'][5][0]) < 1e-10
    assert abs(cplx[0].imag - PUB['weave'][5][1]) < 1e-10


def test_eigenvalues_are_roots_of_characteristic_polynomial():
    """Check the eigenvalues against the characteristic polynomial roots."""
    mats = oracle.benchmark_matrices(P)
    for v in (0.0, 2.5, 5.0, 7.5):
        roots = np.roots(oracle.characteristic_polynomial(*mats, v, G))
        assert _max_matched_error(oracle.eigenvalues(*mats, v, G), roots) < 1e-9


@pytest.mark.parametrize('method', ('eigenvalues', 'determinant'))
def test_weave_and_capsize_speeds(method):
    """Check v_w and v_c found by root finding."""
    v_w, v_c = oracle.weave_capsize_speeds(*oracle.benchmark_matrices(P), G,
                                           method=method)
    assert abs(v_w - PUB['v_w']) < 1e-10
    assert abs(v_c - PUB['v_c']) < 1e-10


def test_capsize_speed_closed_form():
    """Check v_c from det(g K0 + v**2 K2) = 0."""
    mats = oracle.benchmark_matrices(P)
    assert abs(oracle.capsize_speed_closed_form(mats[2], mats[3], G) - PUB['v_c']) < 1e-10


def test_weave_frequency_at_weave_speed():
    """Check the weave eigenvalue +/- i omega_w at v_w."""
    evals = oracle.eigenvalues(*oracle.benchmark_matrices(P), PUB['v_w'], G)
    weave = evals[np.argmax(evals.imag)]
    assert abs(weave.real) < 1e-10
    assert abs(weave.imag - PUB['omega_w']) < 1e-10


def test_weave_double_root():
    """Check the speed and value of the weave double root."""
    v_d, lam_d = oracle.weave_double_root(*oracle.benchmark_matrices(P), G)
    assert abs(v_d - PUB['v_d']) < 1e-10
    assert abs(lam_d - PUB['lambda_d']) < 1e-10


def test_self_stable_exactly_between_weave_and_capsize_speeds():
    """Check the bicycle is stable only between v_w and v_c."""
    mats = oracle.benchmark_matrices(P)
    inside = np.linspace(PUB['v_w'] + 1e-6, PUB['v_c'] - 1e-6, 50)
    outside = np.concatenate([np.linspace(0.0, PUB['v_w'] - 1e-6, 50),
                              np.linspace(PUB['v_c'] + 1e-6, 10.0, 50)])
    assert all(oracle.spectral_abscissa(*mats, v, G) < 0.0 for v in inside)
    assert all(oracle.spectral_abscissa(*mats, v, G) > 0.0 for v in outside)


# The remaining tests show that the comparisons above can fail: a wrong
# parameter, sign convention or formula is detected.

USED = sorted(set(P) - {'g', 'IByy', 'IHyy'})  # IByy, IHyy, g do not enter


@pytest.mark.parametrize('key', USED)
def test_every_used_parameter_changes_the_matrices(key):
    """Check a 1e-6 relative change of any used parameter is detected."""
    p = dict(P)
    p[key] = p[key] * (1.0 + 1e-6) if p[key] != 0.0 else 1e-6
    worst = max(float(np.max(np.abs(a - PUB[n]) / np.maximum(np.abs(PUB[n]), 1.0)))
                for a, n in zip(oracle.benchmark_matrices(p), NAMES))
    assert worst > 1e-11


@pytest.mark.parametrize('key', ('g', 'IByy', 'IHyy'))
def test_unused_parameters_do_not_change_the_matrices(key):
    """Check g, IByy and IHyy do not enter the matrices."""
    p = dict(P)
    p[key] *= 2.0
    for a, n in zip(oracle.benchmark_matrices(p), NAMES):
        np.testing.assert_allclose(a, PUB[n], rtol=1e-12, atol=0.0)


def test_z_up_convention_is_rejected():
    """Check a z-up sign convention error is detected."""
    p = dict(P, zB=-P['zB'], zH=-P['zH'])
    m, _, k0, _ = oracle.benchmark_matrices(p)
    assert not np.allclose(k0, PUB['K0'], rtol=1e-3)
    assert not np.allclose(m, PUB['M'], rtol=1e-3)


def test_wrong_speed_is_detected():
    """Check a 1e-8 m/s speed error is detected."""
    mats = oracle.benchmark_matrices(P)
    evals = oracle.eigenvalues(*mats, 5.0 + 1e-8, G)
    assert _max_matched_error(evals, oracle.published_eigenvalues(5)) > 1e-10
