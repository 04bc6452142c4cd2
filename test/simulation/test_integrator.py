"""
The constrained integrator against closed-form facts of the nonlinear equations.

References: conservation of the total mechanical energy without dampers and motor
(Eqs. 27-29 are conservative then), the steady forward motion of Eq. (33) with the
App. B equilibrium being a solution, the invariance of the equations under a turn of
the heading, the commanded speed of the PI controller, and the fall limit.
"""

import math

from escooter_stability.parameters import preset
from escooter_stability.simulation import (ENGINES, FallError, simulate_nonlinear,
                                           Simulator, SpeedController)
import numpy as np
import pytest
from support.simulation_cases import ALPHA, es2, SUSPENDED, TORUS, UNDAMPED

RESIDUAL = 1e-9

ENERGY_CASES = {
    'hoop-rigid': (es2(ALPHA), 6.0, {'omega_phi': 0.5}),
    'torus-rigid': (es2(ALPHA, TORUS), 5.0, {'omega_phi': 0.5}),
    'hoop-suspended': (es2(ALPHA, SUSPENDED, UNDAMPED), 6.0,
                       {'omega_phi': 0.5, 'v_s': 0.05, 'omega_theta_SR': 0.2}),
    'torus-suspended': (es2(ALPHA, TORUS, SUSPENDED, UNDAMPED), 5.0,
                        {'omega_phi': 0.5, 'v_s': 0.05, 'omega_theta_SR': 0.2}),
}


def assert_constraints_hold(response):
    """Every sample satisfies the holonomic and nonholonomic constraints."""
    assert response.residuals['holonomic'] < RESIDUAL, response.residuals
    assert response.residuals['nonholonomic'] < RESIDUAL, response.residuals


@pytest.mark.parametrize('engine', ['scipy', 'compiled'])
@pytest.mark.parametrize('case', ENERGY_CASES)
def test_energy_is_conserved_without_dampers_and_motor(case, engine):
    p, speed, kick = ENERGY_CASES[case]
    r = simulate_nonlinear(p, speed, 5.0, dt=0.05, initial=kick, engine=engine)
    assert r.fall is None and r.time[-1] == pytest.approx(5.0)
    assert np.max(np.abs(r.states['phi_b'])) > 0.05  # a real lateral motion
    drift = np.max(np.abs(r.energy - r.energy[0])) / abs(r.energy[0])
    assert drift < 1e-7, drift
    assert_constraints_hold(r)


def test_dampers_dissipate():
    r = simulate_nonlinear(es2(ALPHA, SUSPENDED), 6.0, 2.0, dt=0.05,
                           initial={'omega_phi': 0.5, 'v_s': 0.05})
    assert np.all(np.diff(r.energy) < 1e-9)
    assert r.energy[-1] < r.energy[0] - 1e-3


@pytest.mark.parametrize('engine', ['scipy', 'compiled'])
@pytest.mark.parametrize('speed', [2.0, 5.0, 8.0])
def test_straight_running_stays_put(speed, engine):
    r = simulate_nonlinear(preset('seat-exs-es2-full'), speed, 5.0, dt=0.1, engine=engine)
    assert r.fall is None
    for name, values in r.states.items():
        assert np.max(np.abs(values)) < 1e-9, (name, np.max(np.abs(values)))
    assert np.max(np.abs(r.forward_speed - speed)) < 1e-9
    assert_constraints_hold(r)


def test_a_turn_of_the_heading_changes_nothing_and_the_partition_follows():
    """A steer-torque turn past 90 degrees, started at psi = 0 and psi = 1.4."""
    p = es2(ALPHA)
    runs = [simulate_nonlinear(p, 6.0, 5.0, dt=0.05, inputs={'steer_torque': -0.2},
                               initial={'psi_b': psi, 'omega_phi': 0.3})
            for psi in (0.0, 1.4)]
    for r in runs:
        assert r.fall is None
        assert_constraints_hold(r)
    straight, turned = runs
    assert np.ptp(turned.states['psi_b']) > 2.0  # across the y axis, both runs
    # Both leave Eq. (50)'s x_b', at different times (different headings).
    assert len(turned.partitions) > 1 and len(straight.partitions) > 1
    assert abs(turned.partitions[1][0] - straight.partitions[1][0]) > 0.5
    for name in ('phi_b', 'delta', 'omega_phi', 'omega_delta'):
        assert np.max(np.abs(turned.states[name] - straight.states[name])) < 1e-8, name
    np.testing.assert_allclose(turned.states['psi_b'] - 1.4, straight.states['psi_b'],
                               atol=1e-8)


@pytest.mark.parametrize('engine', ['scipy', 'compiled'])
def test_the_samples_of_a_step_that_changes_the_partition_are_right(engine):
    # Started at psi_b = -1 and turning further, the run changes its independent
    # forward speed (x_b' -> theta_R') near psi_b = -1.7; the one started at psi_b = 0
    # does not.  The equations do not depend on the heading, so every output agrees:
    # a sample read in the wrong partition would give another energy and normal force.
    p = es2(ALPHA)
    kw = {'inputs': {'steer_torque': 0.3}, 'dt': 0.01, 'engine': engine}
    a = simulate_nonlinear(p, 6.0, 2.0, **kw)
    b = simulate_nonlinear(p, 6.0, 2.0, initial={'psi_b': -1.0}, **kw)
    assert len(a.partitions) == 1 and len(b.partitions) == 2
    np.testing.assert_allclose(b.energy, a.energy, rtol=1e-10)
    np.testing.assert_allclose(b.normal_forces['rear'], a.normal_forces['rear'], rtol=1e-9)
    np.testing.assert_allclose(b.forward_speed, a.forward_speed, rtol=0, atol=1e-9)


def test_speed_controller_holds_the_commanded_speed():
    command = 5.5
    r = simulate_nonlinear(es2(ALPHA), 5.0, 10.0, dt=0.1, speed_command=command,
                           initial={'omega_phi': 0.2})
    assert r.fall is None
    late = r.time >= 8.0
    assert np.max(np.abs(r.forward_speed[late] - command)) < 0.01 * command
    assert np.max(np.abs(r.inputs['motor_torque'])) > 1.0  # the motor did the work


def test_speed_controller_gains_are_documented_parameters():
    c = SpeedController(command=3.0, k_p=5.0, k_i=1.0, max_torque=2.0)
    assert c.torque(10.0, 0.0) == 2.0 and c.integral_rate(10.0, 0.0) == 0.0
    assert c.torque(0.1, 0.2) == pytest.approx(0.7)


def test_a_fall_ends_the_run_with_a_message_and_the_trajectory_so_far():
    r = simulate_nonlinear(preset('seat-exs-es2'), 3.0, 10.0, dt=0.01,
                           initial={'omega_phi': 0.5}, fall_lean=0.8)
    assert r.fall is not None and 'fell' in r.fall
    assert r.time[-1] < 10.0 and len(r.time) > 10
    assert np.all(np.abs(r.states['phi_b']) <= 0.8)
    assert np.abs(r.states['phi_b'][-1]) > 0.7
    for values in r.coordinates.values():
        assert np.all(np.isfinite(values))


def test_bad_input_is_refused_clearly():
    p = preset('seat-exs-es2')
    with pytest.raises(ValueError, match='unknown state names'):
        simulate_nonlinear(p, 5.0, 1.0, initial={'lean_rate': 1.0})
    with pytest.raises(ValueError, match='unknown inputs'):
        simulate_nonlinear(p, 5.0, 1.0, inputs={'brake': 1.0})
    with pytest.raises(ValueError, match='duration'):
        simulate_nonlinear(p, 5.0, -1.0)
    with pytest.raises(ValueError, match='motor_torque'):
        simulate_nonlinear(p, 5.0, 1.0, inputs={'motor_torque': 1.0}, speed_command=5.0)
    with pytest.raises(ValueError, match='drive'):
        simulate_nonlinear(p, 5.0, 1.0, drive='middle')


def test_stepping_and_kicks_for_real_time_use():
    sim = Simulator(es2(ALPHA), 6.0)
    while sim.t < 0.2:
        sim.step()
    sim.perturb(omega_phi=0.4)
    assert sim.position[2][sim.eq.index['phi_b']] == pytest.approx(0.4)
    with pytest.raises(ValueError, match='kick'):
        sim.perturb(omega_psi=1.0)
    assert math.isfinite(sim.t)


def test_a_fall_raises_and_keeps_the_last_good_step():
    sim = Simulator(es2(ALPHA), 1.0)  # far below the stable range
    sim.perturb(omega_phi=3.0)
    with pytest.raises(FallError, match='after t = '):
        while sim.t < 20.0:  # a fall takes well under a second
            before = sim.position
            sim.step()
    assert sim.t < 2.0
    assert all(np.array_equal(a, b) for a, b in zip(before, sim.position))
    # What the simulator node catches: a RuntimeError, not a crash.
    with pytest.raises(RuntimeError):
        sim.step()


@pytest.mark.parametrize('engine', ['scipy', 'compiled'])
def test_state_index_finds_the_coordinates_and_rates_in_the_integrated_state(engine):
    p = es2(ALPHA, SUSPENDED)
    sim = ENGINES[engine]()(p, 5.0, initial={'phi_b': 0.01, 'omega_delta': 0.2})
    y, (q, u) = sim.y, sim.configuration(sim.y)
    for name in ('x_b', 'psi_b', 'phi_b', 'delta', 's', 'theta_R'):
        assert y[sim.state_index(name)] == q[sim.eq.index[name]]
    for name in ('phi_b', 'delta', 's', 'theta_SR'):
        assert y[sim.state_index(name, rate=True)] == u[sim.eq.index[name]]
    assert y[sim.state_index('phi_b')] == pytest.approx(0.01)
    assert y[sim.state_index('delta', rate=True)] == pytest.approx(0.2)
    with pytest.raises(ValueError, match='dependent'):
        sim.state_index('z_b')  # solved from the contact constraints
    with pytest.raises(ValueError, match='dependent'):
        sim.state_index('y_b', rate=True)
    with pytest.raises(ValueError, match='unknown coordinate'):
        sim.state_index('phi')
