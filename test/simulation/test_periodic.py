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
* the multipliers tend to exp(lambda_i T) of the linear model's eigenvalues as the
  forcing shrinks, with a gap of second order in its amplitude (three amplitudes here;
  2, 5 and 8 m/s for the bicycle and the ES2 in ``benchmarks/bench_periodic.py``);
* direct simulation (the time stepping of ``simulate``, not the shooting's flow): a
  stable orbit attracts a run started near it, and the perturbation's coordinate along
  the largest multiplier's eigenvector changes by that multiplier per period, over 10
  periods of a stable orbit and 5 of an unstable one, within 1 %.

* the suspended ES2 (the full preset: torus wheels and both suspensions, 8 reduced
  states): its orbit closes under direct simulation, its lateral multipliers tend to
  exp(lambda_i T) of the suspended linear model's lateral modes like the amplitude
  squared (the in-plane suspension modes are not the linear model's: the ideal motor
  holds theta_R', which the linear model leaves free, and the suspensions' heave and
  pitch couple with the forward speed), and the verdict (unstable: a capsize-like real
  multiplier ~7.9) is the growth of a direct simulation's perturbation;
* the two engines (compiled and scipy) shoot the same orbit.

The rigid benchmark bicycle (Meijaard et al. 2007) at 5 m/s, above its weave speed
4.29 m/s, with a 1 Hz steer torque (T = 1 s) keeps the test time short; the unstable
orbit is at 3 m/s, below it.
"""

import math

from escooter_stability.model import LinearizedModel
from escooter_stability.model.linearization import SPEED_NAMES
from escooter_stability.parameters import preset
from escooter_stability.simulation.integrator import Simulator
from escooter_stability.simulation.periodic import (first_harmonic, IGNORABLE,
                                                    PeriodicError, Shooter, sine)
import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import linear_sum_assignment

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


def exp_lambda_T(parameters, speed, period):
    """Return exp(lambda_i T) of the linear model's non-zero eigenvalues, sorted."""
    lam = np.linalg.eigvals(LinearizedModel(parameters).jacobian(speed))
    return np.sort_complex(np.exp(lam[np.abs(lam) > 1e-9] * period))


def test_multipliers_tend_to_exp_lambda_T_like_the_amplitude_squared(bicycle, slalom):
    expected = exp_lambda_T(bicycle, V, T)
    shooter = Shooter(bicycle, V)
    gaps = []
    for a in (0.05, 0.1):
        shooter.set_inputs({'steer_torque': sine(a, FREQUENCY)})
        orbit = shooter.forced(T)
        gaps.append(np.max(np.abs(np.sort_complex(orbit.nontrivial()) - expected)))
    orbit = slalom[1]  # 0.2 N m
    gaps.append(np.max(np.abs(np.sort_complex(orbit.nontrivial()) - expected)))
    # 1e-9: the monodromy matrix's accuracy (exp(lambda T) of the straight motion).
    assert gaps[0] > 1e3 * 1e-9, gaps
    assert gaps[1] / gaps[0] == pytest.approx(4.0, rel=0.03), gaps
    assert gaps[2] / gaps[1] == pytest.approx(4.0, rel=0.03), gaps


def run_for(parameters, speed, forcing, r0, duration, coordinates=('phi_b', 'delta')):
    """
    Return the reduced states of a direct simulation (simulate's stepping) at t.

    Deviations of ``coordinates`` from the reference motion, then their rates (the
    order of ``Shooter.names``).
    """
    names = tuple(coordinates) + tuple(SPEED_NAMES[c] for c in coordinates)
    dq, u, sim = stepped(parameters, speed, dict(zip(names, r0)), forcing, duration)
    k = sim.eq.index
    return np.array([dq[k[c]] for c in coordinates] + [u[k[c]] for c in coordinates])


def stepped(parameters, speed, start, forcing, duration):
    """
    Return (x - x_reference, x', simulator) at t of simulate's stepping from ``start``.

    The ideal motor holds the speed; DOP853 at 1e-11, as the shooting.
    """
    sim = Simulator(parameters, speed, initial=start, inputs=forcing, speed_hold='ideal',
                    method='DOP853', rtol=1e-11, atol=1e-11)
    reference = sim.reference_state(speed)[0]
    sim.stop_at(duration)
    while not sim.stopped:
        sim.step()
    _, q, u, _ = sim.position
    return q - reference, u, sim


def leading(orbit):
    """Return (mu, left eigenvector) of the largest non-trivial multiplier."""
    mu, vectors = np.linalg.eig(orbit.monodromy)
    k = int(np.argmax(np.abs(mu)))
    return mu[k], np.linalg.inv(vectors)[k]


def test_a_stable_orbit_attracts_at_the_rate_of_its_largest_multiplier(bicycle, slalom):
    shooter, orbit = slalom
    r0 = np.array([orbit.initial_state[n] for n in shooter.names])
    mu, left = leading(orbit)
    assert abs(mu) < 1
    kick = np.array([0.0, 0.0, 1e-4, 0.0])  # a generic perturbation: omega_phi
    forcing = {'steer_torque': sine(0.2, FREQUENCY)}
    end = run_for(bicycle, V, forcing, r0 + kick, 10 * T) - r0
    assert np.linalg.norm(end) < 0.1 * np.linalg.norm(kick)  # attracted
    ratio = abs(left @ end) / abs(left @ kick)
    assert ratio == pytest.approx(abs(mu) ** 10, rel=0.01)


def test_an_unstable_orbit_is_left_at_the_rate_of_its_largest_multiplier(bicycle):
    v, forcing = 3.0, {'steer_torque': sine(0.2, FREQUENCY)}
    shooter = Shooter(bicycle, v, inputs=forcing)
    orbit = shooter.forced(T)
    assert orbit.residual <= 1e-10 and not orbit.is_stable
    mu, left = leading(orbit)
    assert abs(mu) > 1
    r0 = np.array([orbit.initial_state[n] for n in shooter.names])
    kick = np.array([0.0, 0.0, 1e-7, 0.0])
    end = run_for(bicycle, v, forcing, r0 + kick, 5 * T) - r0
    ratio = abs(left @ end) / abs(left @ kick)
    assert ratio == pytest.approx(abs(mu) ** 5, rel=0.01)


def test_a_forcing_that_makes_it_fall_is_a_clear_error(bicycle):
    shooter = Shooter(bicycle, V, inputs={'steer_torque': sine(40.0, 0.5)})
    with pytest.raises(PeriodicError, match='fell'):
        shooter.forced(2.0)
    with pytest.raises(ValueError, match='period'):
        shooter.forced(-1.0)


@pytest.mark.parametrize('tyres', ['nonholonomic', 'linear'])
def test_a_fall_within_the_period_is_a_clear_error_on_either_engine(bicycle, tyres):
    # From rest under 40 N m the flow itself falls (the compiled engine rolling, the
    # scipy engine on tyres): the message says when.
    shooter = Shooter(bicycle.updated({'tyres.model': tyres}), V,
                      inputs={'steer_torque': sine(40.0, 0.5)})
    assert shooter.engine == ('compiled' if tyres == 'nonholonomic' else 'scipy')
    with pytest.raises(PeriodicError, match=r'fell .*at t = [0-9.]+ s'):
        shooter.forced(2.0, guess=np.zeros(shooter.m))


def test_a_shooting_that_does_not_converge_says_how_far_it_got(bicycle):
    shooter = Shooter(bicycle, V, inputs={'steer_torque': sine(0.2, FREQUENCY)})
    with pytest.raises(PeriodicError, match=r'did not converge in 1 Newton iterations '
                       r'\(residual .* at the start, .* at the end; tolerance 1e-10\)'):
        shooter.forced(T, guess=np.zeros(4), max_iterations=1)


def test_the_compiled_and_scipy_engines_shoot_the_same_orbit(bicycle, straight):
    # The same equations, DOP853 and variational equations on both engines: the flows
    # agree to round-off, Phi to the accuracy of its central differences (~1e-9: the
    # round-off 1e-16 |f| / h of each engine's field); so do the orbits.
    forcing = {'steer_torque': sine(0.2, FREQUENCY)}
    runs = {e: Shooter(bicycle, V, inputs=forcing, engine=e) for e in ('scipy', 'compiled')}
    assert runs['compiled'].engine == 'compiled'
    assert Shooter(bicycle, V).engine == 'compiled'  # the default where it can
    flows = {e: s.flow(s.state(np.full(s.m, 1e-3)), T, variational=False, dense=True)
             for e, s in runs.items()}
    np.testing.assert_allclose(flows['compiled'][0], flows['scipy'][0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(flows['compiled'][2][0], flows['scipy'][2][0])
    np.testing.assert_allclose(flows['compiled'][2][1], flows['scipy'][2][1], rtol=0,
                               atol=1e-12)
    orbits = {e: s.forced(T, jacobian=straight[1]) for e, s in runs.items()}
    a, b = orbits['scipy'], orbits['compiled']
    for name in a.initial_state:
        assert b.initial_state[name] == pytest.approx(a.initial_state[name], abs=1e-12)
    np.testing.assert_allclose(np.sort_complex(b.multipliers),
                               np.sort_complex(a.multipliers), rtol=0, atol=1e-8)
    np.testing.assert_allclose(b.trajectory['motor_torque'], a.trajectory['motor_torque'],
                               rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match='engine'):
        Shooter(bicycle, V, engine='fortran')


def test_an_upper_body_falls_back_to_the_scipy_engine_and_is_a_reduced_state():
    p = preset('seat-exs-es2', **{'upper_body.mass': 30.0, 'handlebar.inertia_scale': 0.1})
    shooter = Shooter(p, 6.0)
    assert shooter.engine == 'scipy'
    assert Shooter(preset('seat-exs-es2'), 6.0,
                   inputs={'steer_torque': lambda t: 0.0}).engine == 'scipy'
    # The upper body's lean phi_U is a reduced state like phi_b: the straight motion's
    # monodromy is exp(J T) of the linear upper-body model's lateral block.
    names = ('phi_b', 'delta', 'phi_U', 'omega_phi', 'omega_delta', 'omega_phi_U')
    assert shooter.names == names
    y_T, phi, _ = shooter.flow(shooter.state(np.zeros(shooter.m)), T)
    expected = linear_monodromy(p, 6.0, names, T)
    assert np.max(np.abs(phi - expected)) < 1e-9 * np.max(np.abs(expected))


def test_the_arms_act_on_the_orbits_as_in_the_linear_model():
    # The arms' steer stiffness and damping: no new state, and the straight motion's
    # monodromy is exp(J T) of the linear model with the arms (compiled engine).
    p = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1, 'arms.stiffness': 20.0,
                                  'arms.damping': 2.0})
    shooter = Shooter(p, 6.0)
    names = ('phi_b', 'delta', 'omega_phi', 'omega_delta')
    assert shooter.names == names and shooter.engine == 'compiled'
    y_T, phi, _ = shooter.flow(shooter.state(np.zeros(shooter.m)), T)
    expected = linear_monodromy(p, 6.0, names, T)
    rolling = linear_monodromy(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}),
                               6.0, names, T)
    assert np.max(np.abs(expected - rolling)) > 1e-2 * np.max(np.abs(expected))
    assert np.max(np.abs(phi - expected)) < 1e-9 * np.max(np.abs(expected))


def linear_monodromy(parameters, speed, names, period):
    """
    Return exp(J T) of the linear model on the states ``names``, which no other feeds.

    The others (x_b, y_b, psi_b, the wheels' angles, v_xb) are the ignorable coordinates
    and the forward speed, which the ideal motor holds.
    """
    model = LinearizedModel(parameters)
    J = model.jacobian(speed)
    rows = [model.states.index(n) for n in names]
    others = [i for i in range(model.size) if i not in rows]
    assert np.max(np.abs(J[np.ix_(rows, others)])) < 1e-12 * np.max(np.abs(J))
    return expm(J[np.ix_(rows, rows)] * period)


def lateral_exp_lambda_T(parameters, speed, period):
    """
    Return exp(lambda_i T) of the linear model's lateral modes (non-zero eigenvalues).

    Lateral: the eigenvector has no part in the in-plane states (the suspensions and
    the forward speed), which the mirror symmetry decouples at first order.
    """
    model = LinearizedModel(parameters)
    lam, vectors = np.linalg.eig(model.jacobian(speed))
    plane = [model.states.index(n) for n in ('s', 'theta_SR', 'v_s', 'omega_theta_SR',
                                             'v_xb')]
    keep = [k for k in range(len(lam)) if abs(lam[k]) > 1e-9 and np.max(np.abs(
        vectors[plane, k])) < 1e-9 * np.max(np.abs(vectors[:, k]))]
    return np.exp(lam[keep] * period)


def paired_gap(multipliers, expected):
    """Return max |mu_i - exp(lambda_i T)| over the closest one-to-one pairing."""
    cost = np.abs(np.subtract.outer(multipliers, expected))
    rows, cols = linear_sum_assignment(cost)
    return float(np.max(cost[rows, cols]))


def test_a_suspended_es2_orbit_closes_and_its_multipliers_give_the_verdict():
    # The full suspended model: torus wheels, front fork and rear swing-arm suspensions.
    p = preset('seat-exs-es2-full', **{'handlebar.inertia_scale': 0.1})
    v = 8.0
    forcing = {'steer_torque': sine(0.2, FREQUENCY)}
    shooter = Shooter(p, v, inputs=forcing)
    assert shooter.m == 8 and shooter.names[2:4] == ('s', 'theta_SR')
    orbit = shooter.forced(T)
    assert orbit.residual <= 1e-10 and orbit.closure <= 1e-9
    r0 = np.array([orbit.initial_state[n] for n in shooter.names])
    coordinates = shooter.names[:4]
    # Re-integrated by simulate's stepping (the scipy engine), not the shooting's flow.
    end = run_for(p, v, forcing, r0, T, coordinates)
    assert np.max(np.abs(end - r0)) <= 1e-9
    assert orbit.amplitudes['lean'] > 0.005
    # The lateral multipliers tend to exp(lambda_i T) of the suspended linear model's
    # lateral modes (castor, a pair, capsize) at second order in the forcing amplitude.
    expected = lateral_exp_lambda_T(p, v, T)
    assert len(expected) == 4 and len(exp_lambda_T(p, v, T)) == 8
    gaps = []
    for a in (0.05, 0.1):
        shooter.set_inputs({'steer_torque': sine(a, FREQUENCY)})
        gaps.append(paired_gap(shooter.forced(T).nontrivial(), expected))
    gaps.append(paired_gap(orbit.nontrivial(), expected))
    assert gaps[0] > 1e3 * 1e-9, gaps
    assert gaps[1] / gaps[0] == pytest.approx(4.0, rel=0.05), gaps
    assert gaps[2] / gaps[1] == pytest.approx(4.0, rel=0.05), gaps
    # The verdict: one real multiplier far outside the unit circle (the linear model's
    # exp(lambda T) ~ 7.86 too), the rest inside; a direct simulation's perturbation
    # grows by it per period.
    assert not orbit.is_stable
    outside = [m for m in orbit.nontrivial() if abs(m) >= 1]
    assert len(outside) == 1 and abs(outside[0].imag) < 1e-9
    assert max(abs(expected)) > 1
    mu, left = leading(orbit)
    kick = np.zeros(8)
    kick[shooter.names.index('omega_phi')] = 1e-7
    end = run_for(p, v, forcing, r0 + kick, 3 * T, coordinates) - r0
    ratio = abs(left @ end) / abs(left @ kick)
    assert ratio == pytest.approx(abs(mu) ** 3, rel=0.01)


# -- tyres: the reduced states turn with the heading ------------------------------------

#: On tyres a 2 Hz forcing (T = 0.5 s) halves the time of every flow.
TYRE_FREQUENCY = 2.0
T_TYRE = 1.0 / TYRE_FREQUENCY
TYRE_STATES = ('phi_b', 'delta', 'omega_phi', 'omega_delta', 'w_yb', 'omega_psi', 'F_yR',
               'F_yF')


@pytest.fixture(scope='module')
def tyred(bicycle):
    """Return the benchmark bicycle on linear tyres with relaxation (docs/tyres.md)."""
    return bicycle.updated({'tyres.model': 'linear'})


@pytest.fixture(scope='module')
def tyre_straight(tyred):
    """Return the tyred shooter and the monodromy matrix of its straight motion over T."""
    shooter = Shooter(tyred, V)
    assert shooter.names == TYRE_STATES and shooter.engine == 'scipy'
    y_T, phi, _ = shooter.flow(shooter.state(np.zeros(shooter.m)), T_TYRE)
    assert np.max(np.abs(shooter.reduced(y_T))) < 1e-12
    return shooter, phi


def test_with_tyres_the_straight_motion_monodromy_is_the_linear_tyre_model(
        tyred, tyre_straight):
    # J(v) with linear tyres (model/linear_tyres.py, checked against the independent
    # tyre oracle to 1e-10) on the same states: w_yb = y_b' - v psi_b there, the
    # heading-frame velocity -sin(psi_b) x_b' + cos(psi_b) y_b' linearized.
    expected = linear_monodromy(tyred, V, TYRE_STATES, T_TYRE)
    phi = tyre_straight[1]
    # Each entry on the scale of its row and column (the forces are in N).
    scale = np.outer(np.max(np.abs(expected), axis=1), np.max(np.abs(expected), axis=0))
    assert np.max(np.abs(phi - expected) / np.sqrt(scale)) < 1e-7
    assert paired_gap(np.linalg.eigvals(phi), np.linalg.eigvals(expected)) < 1e-8


def test_with_tyres_the_reduced_field_linearizes_to_the_linear_tyre_model(
        tyred, tyre_straight):
    # The reduced field's w_yb' = y_b'' - psi_b' x_b' (at psi_b = 0) by central
    # differences: J(v)'s block on the same states, -v in the w_yb row's omega_psi.
    A = tyre_straight[0].reduced_jacobian()
    model = LinearizedModel(tyred)
    rows = [model.states.index(n) for n in TYRE_STATES]
    J = model.jacobian(V)[np.ix_(rows, rows)]
    scale = np.outer(np.max(np.abs(J), axis=1), np.max(np.abs(J), axis=0))
    assert np.max(np.abs(A - J) / np.sqrt(scale)) < 1e-8


def test_with_tyres_the_reduced_states_do_not_turn_with_the_heading(tyred, tyre_straight):
    # The same motion started at psi_b = 0.3 rad (Simulator turns the whole start): its
    # reduced states and their rates are those of the unturned start, where w_yb = y_b'.
    shooter = tyre_straight[0]
    r = np.array([0.02, -0.01, 0.1, -0.2, 0.05, 0.03, 20.0, -30.0])
    start = {('v_yb' if n == 'w_yb' else n): x for n, x in zip(TYRE_STATES, r)}
    turned = Simulator(tyred, V, initial=start | {'psi_b': 0.3}, speed_hold='ideal')
    assert list(turned.independent) == list(shooter.sim.independent)
    y = turned.y
    np.testing.assert_allclose(shooter.reduced(y), r, rtol=1e-12, atol=1e-13)
    g = shooter.reduced_field(r)
    np.testing.assert_allclose(shooter.reduced_rate(0.0, y), g, rtol=0,
                               atol=1e-8 * np.max(np.abs(g)))


@pytest.fixture(scope='module')
def tyre_slaloms(tyred, tyre_straight):
    """Return the tyred shooter and its orbits under 0.2 and 0.4 N m at 2 Hz."""
    shooter = Shooter(tyred, V)
    orbits = []
    for a in (0.2, 0.4):
        shooter.set_inputs({'steer_torque': sine(a, TYRE_FREQUENCY)})
        orbits.append(shooter.forced(T_TYRE, jacobian=tyre_straight[1]))
    return shooter, orbits


def test_with_tyres_a_slalom_closes_is_symmetric_and_survives_direct_simulation(
        tyred, tyre_slaloms):
    shooter, orbits = tyre_slaloms
    orbit = orbits[1]
    assert orbit.residual <= 1e-10 and orbit.closure <= 1e-9
    assert orbit.amplitudes['yaw'] > 0.003  # the heading swings (and comes back below)
    half = (len(orbit.time) - 1) // 2
    for name in TYRE_STATES:
        x = orbit.trajectory[name]
        scale = np.max(np.abs(x))
        np.testing.assert_allclose(x[half:], -x[:half + 1], atol=1e-8 * scale,
                                   err_msg=name)
    assert abs(orbit.drift['heading']) < 1e-9
    # Mirrored forcing: the mirrored start is an orbit (one Newton step from it finds
    # nothing to correct).
    mirror = Shooter(tyred, V, inputs={'steer_torque': sine(-0.4, TYRE_FREQUENCY)})
    r0 = np.array([orbit.initial_state[n] for n in TYRE_STATES])
    other = mirror.forced(T_TYRE, guess=-r0, jacobian=orbit.monodromy, multipliers=False)
    assert other.iterations == 1
    for name in TYRE_STATES:
        x = orbit.initial_state[name]
        assert other.initial_state[name] == pytest.approx(-x, abs=1e-10 * max(1.0, abs(x)))
    # simulate's stepping (not the shooting's flow) from the orbit's start closes it.
    end = run_tyred(tyred, V, {'steer_torque': sine(0.4, TYRE_FREQUENCY)}, r0, T_TYRE)
    assert np.max(np.abs(end - r0) / np.maximum(1.0, np.abs(r0))) <= 1e-9


def test_with_tyres_the_multipliers_tend_to_exp_lambda_T_like_the_amplitude_squared(
        tyre_straight, tyre_slaloms):
    expected = np.linalg.eigvals(tyre_straight[1])  # = exp(J T), the test above
    _, orbits = tyre_slaloms
    gaps = [paired_gap(o.nontrivial(), expected) for o in orbits]
    assert all(o.trivial[-len(IGNORABLE):] == list(IGNORABLE) for o in orbits)
    assert all(len(o.nontrivial()) == len(TYRE_STATES) for o in orbits)
    assert gaps[0] > 1e3 * 1e-9, gaps
    assert gaps[1] / gaps[0] == pytest.approx(4.0, rel=0.05), gaps
    assert orbits[1].is_stable == bool(np.all(np.abs(orbits[1].nontrivial()) < 1))


def test_with_tyres_neighbours_leave_an_unstable_orbit_at_its_multiplier_s_rate(
        tyred, tyre_slaloms):
    # The tyred bicycle at 5 m/s is unstable (capsize, as its linear model): a kick off
    # the 0.4 N m orbit grows along the largest multiplier's eigenvector by |mu| per
    # period of direct simulation (simulate's stepping), within 1 % over 4 periods.
    _, orbits = tyre_slaloms
    orbit = orbits[1]
    assert not orbit.is_stable
    mu, left = leading(orbit)
    assert abs(mu) > 1 and abs(mu.imag) < 1e-9
    r0 = np.array([orbit.initial_state[n] for n in TYRE_STATES])
    kick = np.zeros(len(TYRE_STATES))
    kick[TYRE_STATES.index('omega_phi')] = 1e-7
    end = run_tyred(tyred, V, {'steer_torque': sine(0.4, TYRE_FREQUENCY)}, r0 + kick,
                    4 * T_TYRE) - r0
    ratio = abs(left @ end) / abs(left @ kick)
    assert ratio == pytest.approx(abs(mu) ** 4, rel=0.01)


def run_tyred(parameters, speed, forcing, r0, duration):
    """
    Return the tyred reduced states (``TYRE_STATES``) of a direct simulation at t.

    It starts at psi_b = 0, where w_yb is y_b' (``v_yb``), and ends with w_yb across the
    heading it has then.
    """
    start = {('v_yb' if n == 'w_yb' else n): x for n, x in zip(TYRE_STATES, r0)}
    dq, u, sim = stepped(parameters, speed, start, forcing, duration)
    k = sim.eq.index
    psi = dq[k['psi_b']]  # the reference motion heads along x
    speeds = {s: c for c, s in SPEED_NAMES.items()} | {'omega_psi': 'psi_b'}
    forces = dict(zip(('F_yR', 'F_yF'), sim.tyre_states))
    return np.array([dq[k[n]] if n in k else
                     -math.sin(psi) * u[k['x_b']] + math.cos(psi) * u[k['y_b']]
                     if n == 'w_yb' else forces[n] if n in forces else u[k[speeds[n]]]
                     for n in TYRE_STATES])
