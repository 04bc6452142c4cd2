"""
The ideal motor (``speed_hold='ideal'``): the rear wheel's rate held at v / r_R.

References: the constraint itself (theta_R' constant to round-off), the energy balance
of Eqs. (27)-(29) (dE/dt = tau theta_R' + T_delta delta' - c_s s'^2 - c_SR theta_SR'^2,
the power of the inputs minus the dampers' losses: a check of the motor torque that
does not use how it was computed), the symmetry of the straight motion (a lateral
perturbation needs no first-order torque, so the torque scales with its square) and
the linear model (to first order the held speed changes nothing laterally; the mirror
symmetry makes the departure third order).
"""

from escooter_stability.analysis import simulate_linear
from escooter_stability.model import LinearizedModel
from escooter_stability.simulation import simulate_nonlinear, Simulator, SpeedController
import numpy as np
import pytest
from scipy.integrate import simpson
from support.simulation_cases import ALPHA, es2, SUSPENDED


def test_rear_wheel_rate_is_held_exactly_while_a_kick_decays():
    p = es2(ALPHA)
    v = 6.0  # above the weave speed 4.56 m/s: the kick decays
    r = simulate_nonlinear(p, v, 4.0, dt=0.01, initial={'omega_phi': 0.3},
                           speed_hold='ideal')
    assert r.fall is None
    rate = np.gradient(r.coordinates['theta_R'], r.time, edge_order=2)
    np.testing.assert_allclose(rate, v / p.rear_wheel_radius, rtol=1e-9)
    assert abs(r.states['phi_b'][-1]) < 0.2 * np.max(np.abs(r.states['phi_b']))
    # The forward speed of the contact departs from v only at second order.
    assert np.max(np.abs(r.forward_speed - v)) < 0.3 ** 2
    assert abs(r.forward_speed[-1] - v) < 1e-3
    free = simulate_nonlinear(p, v, 4.0, dt=0.01, initial={'omega_phi': 0.3})
    assert abs(free.forward_speed[-1] - v) > 10 * abs(r.forward_speed[-1] - v)


def test_motor_work_equals_energy_change_plus_damper_losses():
    p = es2(ALPHA, SUSPENDED)
    v = 6.0
    steer = (lambda t: 0.4 * np.sin(2 * np.pi * 0.8 * t))
    r = simulate_nonlinear(p, v, 2.0, dt=0.002,
                           initial={'omega_phi': 0.3, 'v_s': 0.05},
                           inputs={'steer_torque': steer}, speed_hold='ideal')
    assert r.fall is None
    t, s = r.time, r.states
    motor = r.inputs['motor_torque'] * v / p.rear_wheel_radius
    assert np.max(np.abs(motor)) > 1.0  # the motor does real work
    power = (motor + r.inputs['steer_torque'] * s['omega_delta']
             - p.front_suspension_damping * s['v_s'] ** 2
             - p.rear_suspension_damping * s['omega_theta_SR'] ** 2)
    work = np.concatenate([[0.0], [simpson(power[:k + 1], x=t[:k + 1])
                                   for k in range(2, len(t), 2)]])
    change = r.energy[::2] - r.energy[0]
    scale = np.max(np.abs(change))
    assert scale > 1.0
    np.testing.assert_allclose(work, change, atol=1e-6 * scale)


def test_lateral_kick_needs_a_torque_of_second_order_and_follows_the_linear_model():
    p = es2(ALPHA)
    kick = 0.02
    v = 6.0
    times = np.linspace(0.0, 1.5, 31)
    runs = [simulate_nonlinear(p, v, 1.5, times=times, initial={'omega_phi': k},
                               speed_hold='ideal') for k in (kick, 2 * kick)]
    tau1, tau2 = (np.max(np.abs(r.inputs['motor_torque'])) for r in runs)
    assert tau1 > 0
    assert tau2 / tau1 == pytest.approx(4.0, rel=0.05)  # linear model: no torque
    linear = simulate_linear(LinearizedModel(p), v, times, initial={'omega_phi': kick})
    # The lateral equations are odd in the lateral states (mirror symmetry), so the
    # nonlinear lean departs from the linear one at third order in the kick.
    gap = np.max(np.abs(runs[0].states['phi_b'] - linear.state('phi_b')))
    assert 0 < gap < kick ** 2, gap
    gap2 = np.max(np.abs(runs[1].states['phi_b'] - linear.state('phi_b') * 2))
    assert gap2 / gap == pytest.approx(8.0, rel=0.1)


def test_bad_combinations_are_refused():
    p = es2(ALPHA)
    with pytest.raises(ValueError, match='ideal motor'):
        Simulator(p, 5.0, initial={'v_xb': 0.1}, speed_hold='ideal')
    with pytest.raises(ValueError, match='ideal motor'):
        Simulator(p, 5.0, inputs={'motor_torque': 1.0}, speed_hold='ideal')
    with pytest.raises(ValueError, match='speed_hold must be one of'):
        Simulator(p, 5.0, speed_hold='cruise')
    with pytest.raises(ValueError, match='SpeedController'):
        Simulator(p, 5.0, controller=SpeedController(5.0), speed_hold='ideal')
    sim = Simulator(p, 5.0, speed_hold='ideal')
    with pytest.raises(ValueError, match='ideal motor'):
        sim.perturb(v_xb=0.1)
    with pytest.raises(ValueError, match='ideal motor'):
        sim.impulse('motor_torque', 1.0)


def test_an_impulse_keeps_the_held_rate():
    p = es2(ALPHA)
    r = simulate_nonlinear(p, 6.0, 0.5, dt=0.05, speed_hold='ideal',
                           impulses=[('steer_torque', 0.2, 0.1)])
    rate = np.diff(r.coordinates['theta_R']) / 0.05
    np.testing.assert_allclose(rate, 6.0 / p.rear_wheel_radius, rtol=1e-9)
    assert np.max(np.abs(r.states['omega_delta'])) > 0.1
