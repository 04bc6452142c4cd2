"""
The node's answer to one speed, without ROS (:mod:`escooter_stability.ros.core.answer`).

References: the published eigenvalues of the Meijaard et al. (2007) benchmark
bicycle (``test/support/meijaard2007.py``, Table 2) and, for the Jacobian, its own
eigenvalues computed here by numpy.
"""

from types import SimpleNamespace

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.ros.core.answer import answer
from escooter_stability.ros.core.answer import ANSWER_ERRORS
from escooter_stability.ros.core.answer import warm
import numpy as np
import pytest
from support import meijaard2007 as mj

BICYCLE = LinearizedModel(preset('meijaard2007-bicycle'))


def physical(eigenvalues):
    """Return the non-zero eigenvalues, sorted (the lean-steer ones of the bicycle)."""
    z = np.asarray(eigenvalues)
    return np.sort_complex(z[np.abs(z) > 1e-9])


@pytest.mark.parametrize('v', [2, 5, 8])
def test_straight_running_is_the_published_benchmark(v):
    a = answer(BICYCLE, float(v))
    np.testing.assert_allclose(physical(a.eigenvalues), mj.published_eigenvalues(v),
                               rtol=0, atol=1e-8)
    published_margin = max(z.real for z in mj.published_eigenvalues(v))
    assert a.result.margin == pytest.approx(published_margin, abs=1e-8)
    assert a.eigenvalues.dtype == np.complex128
    assert a.jacobian.shape == (BICYCLE.size, BICYCLE.size)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a.jacobian)),
                               np.sort_complex(a.eigenvalues), atol=1e-8)


@pytest.mark.parametrize('v', [2, 5])
def test_a_warm_up_computes_the_published_margin_and_j_of_v(v):
    margin, jacobian = warm(BICYCLE, float(v))
    assert margin == pytest.approx(max(z.real for z in mj.published_eigenvalues(v)), abs=1e-8)
    np.testing.assert_array_equal(jacobian, BICYCLE.jacobian(float(v)))


def test_a_turn_is_answered_with_its_own_eigenvalues():
    turn = SimpleNamespace(eigenvalues=[complex(-1, 2), complex(-1, -2), -0.5], margin=-0.5)
    a = answer(BICYCLE, 5.0, turn)
    assert a.result is turn
    np.testing.assert_array_equal(a.eigenvalues, np.array([-1 + 2j, -1 - 2j, -0.5]))
    # the Jacobian stays straight running's at that speed
    np.testing.assert_array_equal(a.jacobian, BICYCLE.jacobian(5.0))


def test_non_finite_eigenvalues_have_no_answer():
    turn = SimpleNamespace(eigenvalues=[complex(float('nan'), 0.0), -1.0], margin=float('nan'))
    with pytest.raises(ArithmeticError, match='not finite'):
        answer(BICYCLE, 5.0, turn)


@pytest.mark.filterwarnings('ignore::RuntimeWarning')
def test_an_absurd_speed_has_no_answer():
    """1e300 m/s overflows the model: refused (the node counts it as dropped_unusable)."""
    with pytest.raises(ANSWER_ERRORS):
        answer(BICYCLE, 1e300)
