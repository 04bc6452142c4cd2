"""
Periodic orbits by shooting, against references that do not use the shooting code.

* the straight motion seen as a T-periodic orbit: its Floquet multipliers are
  exp(lambda_i T) of the linear model's eigenvalues (Floquet theory of a constant
  system);
* small forcing: the orbit's first harmonic is the linear frequency response
  G(i w) = (i w I - J)^-1 B computed here from J(v) and B of the linear model, with a
  gap of second order in the forcing amplitude (the mirror symmetry removes the even
  orders);
* symmetry: mirrored forcing gives the mirrored orbit, a sine forcing gives an orbit
  with x(t + T/2) = -x(t), whose heading returns;
* direct simulation: a perturbation along the leading Floquet vector shrinks by the
  leading multiplier per period.

The rigid benchmark bicycle (Meijaard et al. 2007) at 5 m/s, above its weave speed
4.29 m/s, with a 1 Hz steer torque (T = 1 s) keeps the test time short.
"""

import math

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.simulation.periodic import (first_harmonic, IGNORABLE,
                                                    PeriodicError, Shooter, sine)
import numpy as np
import pytest

V, FREQUENCY = 5.0, 1.0
T = 1.0 / FREQUENCY


@pytest.fixture(scope='module')
def bicycle():
    return preset('meijaard2007-bicycle')


@pytest.fixture(scope='module')
def straight(bicycle):
    """Return the shooter and the monodromy matrix of the straight motion over T."""
    shooter = Shooter(bicycle, V)
    y_T, phi, _ = shooter.flow(shooter.state(np.zeros(shooter.m)), T)
    assert np.max(np.abs(shooter.reduced(y_T))) < 1e-13
    return shooter, phi[:shooter.m, :shooter.m]


@pytest.fixture(scope='module')
def slalom(bicycle, straight):
    shooter = Shooter(bicycle, V, inputs={'steer_torque': sine(0.2, FREQUENCY)})
    return shooter, shooter.forced(T, jacobian=straight[1])


def test_straight_motion_multipliers_are_exp_lambda_T(bicycle, straight):
    lam = np.linalg.eigvals(LinearizedModel(bicycle).jacobian(V))
    physical = lam[np.abs(lam) > 1e-9]  # the zeros: ignorable coordinates, v_xb
    assert len(physical) == 4
    expected = np.sort_complex(np.exp(physical * T))
    mu = np.sort_complex(np.linalg.eigvals(straight[1]))
    np.testing.assert_allclose(mu, expected, atol=1e-8)


def test_small_forcing_follows_the_linear_frequency_response(bicycle, straight):
    model = LinearizedModel(bicycle)
    w = 2 * math.pi * FREQUENCY
    G = np.linalg.solve(1j * w * np.eye(model.size) - model.jacobian(V),
                        model.input_matrix())
    shooter = Shooter(bicycle, V)
    gaps = []
    for a in (0.01, 0.02):
        shooter.set_inputs({'steer_torque': sine(a, FREQUENCY)})
        orbit = shooter.forced(T, jacobian=straight[1], multipliers=False)
        assert orbit.residual <= 1e-10
        gap = 0.0
        for name in ('phi_b', 'delta'):
            linear = G[list(model.states).index(name), 1]
            # a sin(w t) -> x = Im(G a e^{i w t}): first harmonic c_1 = -i a G.
            c1 = first_harmonic(orbit.time, orbit.trajectory[name], T) / (-1j * a)
            gap = max(gap, abs(c1 - linear) / abs(linear))
        gaps.append(gap)
    assert gaps[0] < 1e-3, gaps
    assert gaps[1] / gaps[0] == pytest.approx(4.0, rel=0.05), gaps


def test_forced_orbit_closes_and_is_symmetric(slalom):
    shooter, orbit = slalom
    assert orbit.residual <= 1e-10 and orbit.closure <= 1e-9
    half = (len(orbit.time) - 1) // 2
    assert orbit.time[half] == pytest.approx(T / 2)
    for name in shooter.names:
        x = orbit.trajectory[name]
        np.testing.assert_allclose(x[half:], -x[:half + 1], atol=1e-9, err_msg=name)
    assert abs(orbit.drift['heading']) < 1e-9 and abs(orbit.drift['across']) < 1e-9
    assert orbit.drift['along'] == pytest.approx(V * T, rel=1e-3)
    assert orbit.amplitudes['lean'] > 0.005 and orbit.amplitudes['yaw'] > 0.005
    # Mirrored forcing, mirrored orbit.
    mirror = Shooter(shooter.parameters, V, inputs={'steer_torque': sine(-0.2, FREQUENCY)})
    other = mirror.forced(T, jacobian=orbit.monodromy, multipliers=False)
    for name in shooter.names:
        assert other.initial_state[name] == pytest.approx(-orbit.initial_state[name],
                                                          abs=1e-10)


def test_multipliers_trivial_ones_and_the_verdict(slalom, straight):
    _, orbit = slalom
    assert orbit.trivial[-len(IGNORABLE):] == list(IGNORABLE)
    assert orbit.trivial[:-len(IGNORABLE)] == [None] * 4
    np.testing.assert_allclose(orbit.exponents, np.log(orbit.multipliers.astype(complex)) / T)
    assert orbit.is_stable == bool(np.all(np.abs(orbit.nontrivial()) < 1))
    assert orbit.is_stable
    # 0.2 N m moves the multipliers off exp(lambda T) measurably (issue 22: ~1e-2 at
    # 0.5 Hz), but not beyond the nonlinear range.
    gap = np.max(np.abs(np.sort_complex(orbit.nontrivial())
                        - np.sort_complex(np.linalg.eigvals(straight[1]))))
    assert 1e-5 < gap < 0.1, gap


def test_a_perturbation_decays_by_the_leading_multiplier(slalom):
    shooter, orbit = slalom
    mu, vectors = np.linalg.eig(orbit.monodromy)
    k = int(np.argmax(np.abs(mu)))
    assert abs(mu[k].imag) < 1e-12
    vector = vectors[:, k].real
    r0 = np.array([orbit.initial_state[n] for n in shooter.names])
    eps, periods = 1e-5, 5
    y, _, _ = shooter.flow(shooter.state(r0 + eps * vector), periods * T,
                           variational=False)
    deviation = shooter.reduced(y) - r0
    ratio = np.linalg.norm(deviation) / eps
    assert ratio == pytest.approx(abs(mu[k]) ** periods, rel=0.01)


def test_a_forcing_that_makes_it_fall_is_a_clear_error(bicycle):
    shooter = Shooter(bicycle, V, inputs={'steer_torque': sine(40.0, 0.5)})
    with pytest.raises(PeriodicError, match='fell'):
        shooter.forced(2.0)
    with pytest.raises(ValueError, match='period'):
        shooter.forced(-1.0)
