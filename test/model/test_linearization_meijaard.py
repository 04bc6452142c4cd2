"""
The multibody model against Meijaard et al. (2007) and the paper's results.

With hoop wheels, rigid suspensions and no damping, the lean and steer equations of
the 15-coordinate model must equal Meijaard's closed form (test/support/meijaard2007.py, an
independent implementation); the benchmark bicycle must reproduce the published
numbers; the e-scooter must give the self-stable ranges the paper reports.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.optimize import brentq
from support import meijaard2007 as mj
from support.escooter_meijaard import random_parameters, to_meijaard


def assert_matrices_match(model, p, rel=1e-10):
    ours = model.lean_steer_matrices()
    theirs = mj.benchmark_matrices(to_meijaard(p))
    for name, a, b in zip(('M', 'C1', 'K0', 'K2'), ours, theirs):
        scale = np.max(np.abs(b))
        assert np.max(np.abs(a - b)) <= rel * scale, (name, a, b)


def test_escooter_lean_steer_equals_meijaard_closed_form():
    p = preset('seat-exs-es2')
    assert_matrices_match(LinearizedModel(p), p)


@pytest.mark.parametrize('seed', range(120))
def test_random_vehicles_lean_steer_equal_meijaard_closed_form(seed):
    p = random_parameters(np.random.default_rng(seed))
    assert_matrices_match(LinearizedModel(p), p)


def test_benchmark_bicycle_matrices_equal_published():
    model = LinearizedModel(preset('meijaard2007-bicycle'))
    for name, ours in zip(('M', 'C1', 'K0', 'K2'), model.lean_steer_matrices()):
        published = mj.PUBLISHED[name]
        np.testing.assert_allclose(ours, published, rtol=1e-12, atol=1e-12, err_msg=name)


def lateral_abscissa(model, v):
    i = model.lateral_indices
    return np.linalg.eigvals(model.jacobian(v)[np.ix_(i, i)]).real.max()


def test_benchmark_bicycle_weave_and_capsize_speeds():
    model = LinearizedModel(preset('meijaard2007-bicycle'))
    weave = brentq(lambda v: lateral_abscissa(model, v), 3.0, 5.0, xtol=1e-14)
    capsize = brentq(lambda v: lateral_abscissa(model, v), 5.5, 7.0, xtol=1e-14)
    assert weave == pytest.approx(mj.PUBLISHED['v_w'], abs=1e-8)
    assert capsize == pytest.approx(mj.PUBLISHED['v_c'], abs=1e-8)


@pytest.mark.parametrize('v', range(0, 11))
def test_benchmark_bicycle_published_eigenvalues(v):
    model = LinearizedModel(preset('meijaard2007-bicycle'))
    i = model.lateral_indices
    ours = np.sort_complex(np.linalg.eigvals(model.jacobian(float(v))[np.ix_(i, i)]))
    np.testing.assert_allclose(ours, mj.published_eigenvalues(v), rtol=0, atol=1e-10)
    # The other six eigenvalues (ignorable coordinates) vanish.
    others = np.linalg.eigvals(model.jacobian(float(v)))
    assert len(others) == 10 and np.sum(np.abs(others) < 1e-9) == 6
    np.testing.assert_allclose(np.sort_complex(others[np.abs(others) >= 1e-9]), ours,
                               rtol=0, atol=1e-10)


def escooter_ranges(**changes):
    """Self-stable speed intervals in (0, 10] m/s, refined with brentq."""
    model = LinearizedModel(preset('seat-exs-es2', **changes))
    idx = model.lateral_indices + model.suspension_indices
    speeds = np.linspace(0.01, 10.0, 2000)
    blocks = model.jacobians(speeds)[:, idx][:, :, idx]
    margin = np.linalg.eigvals(blocks).real.max(axis=1)

    def f(v):
        return np.linalg.eigvals(model.jacobian(v)[np.ix_(idx, idx)]).real.max()

    edges = [brentq(f, a, b, xtol=1e-12) for a, b, ma, mb in
             zip(speeds[:-1], speeds[1:], margin[:-1], margin[1:]) if ma * mb < 0]
    return edges, margin


def test_escooter_alpha_1_has_no_self_stable_speed():
    edges, margin = escooter_ranges()
    assert edges == [] and margin.min() > 0


def test_escooter_alpha_0_1_self_stable_range_as_published():
    edges, _ = escooter_ranges(**{'handlebar.inertia_scale': 0.1})
    assert len(edges) == 2
    assert edges[0] == pytest.approx(4.56, abs=0.01)
    assert edges[1] == pytest.approx(9.18, abs=0.01)


def test_escooter_alpha_0_5_range_matches_closed_form():
    # The paper prints 6.22 < v < 9.18; the closed form of Meijaard gives 6.17 < v < 9.18
    # with the conventions the paper states (see docs/model.md), and so must the model.
    p = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.5})
    edges, _ = escooter_ranges(**{'handlebar.inertia_scale': 0.5})
    M, C1, K0, K2 = mj.benchmark_matrices(to_meijaard(p))
    weave, capsize = mj.weave_capsize_speeds(M, C1, K0, K2, p.gravity, method='determinant',
                                             weave_bracket=(5.5, 7.5),
                                             capsize_bracket=(8.5, 9.8))
    assert edges == pytest.approx([weave, capsize], abs=1e-8)
    assert edges[1] == pytest.approx(9.18, abs=0.01)


def test_alternative_rider_alpha_0_1_range_as_published():
    from escooter_stability.parameters import ALTERNATIVE_RIDER_INERTIA
    edges, _ = escooter_ranges(**{'handlebar.inertia_scale': 0.1,
                                  'rear_body.inertia': ALTERNATIVE_RIDER_INERTIA})
    assert edges == pytest.approx([4.53, 9.18], abs=0.01)


@pytest.mark.parametrize('alpha', [1.0, 0.1])
def test_toroidal_wheels_remove_the_self_stable_range(alpha):
    edges, margin = escooter_ranges(**{
        'handlebar.inertia_scale': alpha,
        'rear_wheel.torus_aspect_ratio': 0.3, 'rear_wheel.ellipse_aspect_ratio': 1.0,
        'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0})
    assert edges == [] and margin.min() > 0.5
