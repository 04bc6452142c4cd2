"""
The weave's Hopf point and its branch of limit cycles, against the normal form.

* the period tends to 2 pi / omega of the linear model's weave pair at v_H, with a gap
  of second order in the lean amplitude A;
* the amplitude grows like |v - v_H|^p with p = 0.5 +- 0.05 (fitted);
* the branch's curvature dv/d(A^2) from the shooting has the sign, and the value
  within 1 %, that the first Lyapunov coefficient l_1 predicts (computed from the
  multilinear forms of the vector field at the straight motion, not from the
  shooting): c = -omega l_1 / (4 |q_phi|^2 beta');
* the third cycle comes from a pseudo-arclength step (not at a requested amplitude)
  and closes like the others; supercritical (l_1 < 0) cycles are stable.

The rigid benchmark bicycle (Meijaard et al. 2007): v_H = 4.292 m/s, T = 1.83 s.
"""

import math

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.simulation.hopf import (hopf_fit, hopf_point, limit_cycle_branch,
                                                lyapunov_coefficient)
from escooter_stability.simulation.periodic import Shooter
import numpy as np
import pytest


@pytest.fixture(scope='module')
def bicycle():
    return preset('meijaard2007-bicycle')


@pytest.fixture(scope='module')
def branch(bicycle):
    return limit_cycle_branch(bicycle, start=(0.005, 0.01), max_orbits=3)


def test_hopf_point_is_the_weave_crossing(bicycle):
    hopf = hopf_point(bicycle)
    # Meijaard et al. (2007), Table 2: v_w = 4.2924 m/s.
    assert hopf.speed == pytest.approx(4.2924, abs=1e-4)
    assert hopf.growth < 0  # the weave stabilizes with speed
    with pytest.raises(ValueError, match='no Hopf point'):
        hopf_point(bicycle, 'capsize')


@pytest.mark.parametrize('vehicle, pairs', [
    (('meijaard2007-bicycle', {'tyres.model': 'linear'}), 3),
    (('seat-exs-es2', {'handlebar.inertia_scale': 0.1, 'suspension.enabled': True}), 3),
])
def test_the_hopf_pair_is_the_weave_not_a_faster_pair(vehicle, pairs):
    # Tyres (their modes near 10 and 14 Hz) and suspensions (near 5 and 9 Hz)
    # put faster pairs in J(v_H) besides the weave: the Hopf pair is the one on the
    # imaginary axis at v_H.
    p = preset(vehicle[0], **vehicle[1])
    hopf = hopf_point(p)
    lam = np.linalg.eigvals(LinearizedModel(p).jacobian(hopf.speed))
    found = lam[lam.imag > 1e-6]  # the complex pairs (not a zero with round-off)
    assert len(found) == pairs
    on_axis = found[np.argmin(np.abs(found.real))]
    assert abs(on_axis.real) < 1e-9 and np.sort(np.abs(found.real))[1] > 1.0
    assert hopf.omega == pytest.approx(on_axis.imag, rel=1e-9)
    assert hopf.eigenvector['phi_b'] == 1.0


def test_branch_closes_and_follows_the_hopf_limit(branch):
    hopf, orbits = branch.hopf, branch.orbits
    assert branch.complete and len(orbits) == 3, branch.end
    for o in orbits:
        assert o.residual <= 1e-10 and o.closure <= 1e-9
        assert o.trivial.count('phase') == 1
    A = np.array([o.initial_state['phi_b'] for o in orbits])
    assert A[:2] == pytest.approx([0.005, 0.01], abs=1e-15)
    assert 0.012 < A[2] < 0.03  # a pseudo-arclength step beyond the start cycles
    T0 = 2 * math.pi / hopf.omega
    gaps = np.array([o.period - T0 for o in orbits])
    np.testing.assert_allclose(gaps / gaps[0], (A / A[0]) ** 2, rtol=0.02)
    curvature, exponent = hopf_fit(orbits, hopf.speed)
    assert exponent == pytest.approx(0.5, abs=0.05)


def test_branch_curvature_agrees_with_the_first_lyapunov_coefficient(bicycle, branch):
    curvature, _ = hopf_fit(branch.orbits, branch.hopf.speed)
    l1, predicted = lyapunov_coefficient(Shooter(bicycle, branch.hopf.speed), branch.hopf)
    assert l1 == branch.lyapunov and l1 < 0 and branch.criticality == 'supercritical'
    # Cycles where the straight motion is unstable: beta' (v - v_H) > 0.
    assert np.sign(curvature) == -np.sign(l1 * branch.hopf.growth)
    assert curvature == pytest.approx(predicted, rel=0.01)
    assert all(o.is_stable for o in branch.orbits)


def test_a_branch_that_ends_says_how_far_it_got(bicycle):
    # Start cycles past the fall limit (pi / 3): the first one falls.
    short = limit_cycle_branch(bicycle, start=(1.1, 1.2), max_orbits=3)
    assert not short.complete and not short.orbits
    assert 'fell' in short.end and 'phi_b' in short.end, short.end
