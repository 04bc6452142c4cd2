"""
Steady turns (turning/steady.py) against the full nonlinear equations and J(v).

* Residuals: the solved turn, put into the simulator's equations (Eqs. 27-29 as
  ``NonlinearEquations`` evaluates them, not the turn's reduced form), is a steady
  circular motion: every coordinate's acceleration is that of uniform rotation at the
  yaw rate, the constraints hold, the rear contact moves at v on radius R (1e-10).
* Mirror symmetry: the right turn is the left turn mirrored (1e-10).
* Straight limit: the eigenvalues tend to those of J(v), the gap shrinking like 1/R^2,
  and lean, steer and torque tend to the linear static solution of J(v) and G.
"""

import math

from escooter_stability.analysis import eigenvalues
from escooter_stability.model import FALL_LEAN
from escooter_stability.turning import TurnError
import numpy as np
import pytest
from support.turn_cases import solver

TURNS = [('bicycle', 6.0, 10.0), ('bicycle', 3.0, -5.0), ('es2-hoop', 5.0, 8.0),
         ('es2-torus', 5.0, -8.0), ('es2-elliptic-suspended', 6.0, 12.0),
         ('es2-full', 4.0, -6.0)]


@pytest.mark.parametrize('name,speed,radius', TURNS)
def test_the_turn_is_a_steady_circular_motion_of_the_nonlinear_equations(
        name, speed, radius):
    s = solver(name)
    turn = s.turn(speed, radius=radius)
    eq = s.equations.eq
    k = eq.index
    q = np.array([turn.coordinates[n] for n in eq.coordinates])
    ind = [k[n] for n in ('x_b', 'phi_b', 'delta', 's', 'theta_SR') if n in k]
    u_i = np.zeros(len(ind))
    u_i[0] = turn.state[s.k]
    D = eq.constraint_matrix(q)
    T, dep, D_dep = eq.velocity_basis(D, ind)
    u = T @ u_i
    _, a, *_ = eq.evaluate(q, u, T, dep, D_dep, (0.0, turn.steer_torque, 0.0))
    yaw = u[k['psi_b']]
    steady = np.zeros(eq.n)
    steady[k['x_b']], steady[k['y_b']] = -yaw * u[k['y_b']], yaw * u[k['x_b']]
    assert np.max(np.abs(a - steady)) < 1e-10
    assert np.max(np.abs(eq.holonomic(q)[0])) < 1e-12
    assert np.max(np.abs(D @ u)) < 1e-12
    # Wheels roll with the contact fixed in the frame: xi' = -theta'.
    for wheel in ('R', 'F'):
        assert u[k[f'xi_{wheel}']] == pytest.approx(-u[k[f'theta_{wheel}']], abs=1e-12)
    assert eq.forward_speed(q, u) == pytest.approx(speed, abs=1e-10)
    assert yaw == pytest.approx(turn.yaw_rate, abs=1e-12)
    assert speed / yaw == pytest.approx(radius, rel=1e-10)
    assert turn.residual < 1e-10
    assert min(turn.normal_forces) > 0


def test_left_turns_lean_and_steer_left():
    turn = solver('bicycle').turn(5.0, radius=10.0)
    # phi_b > 0 leans right (R_x(phi) e_z has -y), delta > 0 steers left.
    assert turn.lean < 0 and turn.steer > 0 and turn.yaw_rate > 0


@pytest.mark.parametrize('name,speed,radius', TURNS[::2] + TURNS[3:4])
def test_right_turns_mirror_left_turns(name, speed, radius):
    s = solver(name)
    left, right = s.turn(speed, radius=radius), s.turn(speed, radius=-radius)
    odd = ('phi_b', 'delta', 'y_b', 'psi_b', 'eta_R', 'eta_F')
    for n, value in left.coordinates.items():
        sign = -1.0 if n in odd else 1.0
        assert right.coordinates[n] == pytest.approx(sign * value, abs=1e-10), n
    assert right.steer_torque == pytest.approx(-left.steer_torque, abs=1e-10)
    np.testing.assert_allclose(right.eigenvalues, left.eigenvalues, rtol=0, atol=1e-10)
    assert right.modes == left.modes


def _physical(s, speed):
    e = eigenvalues(s.model, speed)
    return e.eigenvalues[~e.trivial], [m for m, t in zip(e.modes, e.trivial) if not t]


@pytest.mark.parametrize('name,speed', [('bicycle', 5.0), ('es2-full', 6.0)])
def test_eigenvalues_tend_to_those_of_J_like_one_over_R_squared(name, speed):
    s = solver(name)
    straight, names = _physical(s, speed)
    gaps = []
    for radius in (40.0, 80.0):
        turn = s.turn(speed, radius=radius)
        assert list(turn.modes) == names
        gaps.append(np.max(np.abs(turn.eigenvalues - straight)))
    assert gaps[0] / gaps[1] == pytest.approx(4.0, rel=0.05)
    far = s.turn(speed, radius=1e4)
    assert np.max(np.abs(far.eigenvalues - straight)) < 1e-6 * np.max(np.abs(straight))
    assert abs(far.trivial[0]) < 1e-10


def _linear_static(model, speed, curvature):
    """(phi, delta, T_delta) of X' = J X + G u = 0 in lean/steer and psi' = v kappa."""
    states = list(model.states)
    J, G = model.jacobian(speed), model.input_matrix()
    rows = [states.index(n) for n in ('omega_phi', 'omega_delta', 'psi_b')]
    cols = [states.index(n) for n in ('phi_b', 'delta')]
    A = np.column_stack([J[np.ix_(rows, cols)], G[rows, 1]])
    return np.linalg.solve(A, [0.0, 0.0, speed * curvature])


@pytest.mark.parametrize('name,speed', [('bicycle', 4.0), ('es2-torus', 6.0),
                                        ('es2-elliptic-suspended', 5.0)])
def test_small_curvature_turns_are_the_linear_static_solution(name, speed):
    s = solver(name)
    errors = []
    for kappa in (2e-3, 1e-3):
        turn = s.turn(speed, curvature=kappa)
        linear = _linear_static(s.model, speed, kappa)
        got = np.array([turn.lean, turn.steer, turn.steer_torque])
        errors.append(np.max(np.abs(got - linear) / np.abs(linear)))
    # Lean, steer and torque are odd in kappa: the relative gap is O(kappa^2).
    assert errors[1] < 1e-3
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)


def test_no_turn_gives_a_clear_error_and_bad_input_is_refused():
    s = solver('bicycle')
    with pytest.raises(TurnError, match='no physical turn'):
        s.turn(8.0, radius=1.0)
    for kwargs in ({'radius': 0.0}, {'radius': math.nan}, {'radius': 'x'}, {}):
        with pytest.raises(TurnError):
            s.turn(5.0, **kwargs)
    with pytest.raises(TurnError):
        s.turn(math.inf, radius=10.0)


def test_defect_22_no_turn_past_the_fall_lean():
    # 12 m/s on 5 m: v^2 / (g R) = 2.94, a lean near atan(2.94) = 71 degrees > 60; on
    # 12 m (1.22 g, about 51 degrees) the turn exists. The solver ends turns where the
    # simulator counts a fall, whoever asks (turn, turn-map, the node's turn table).
    s = solver('bicycle')
    assert abs(s.turn(12.0, radius=12.0).lean) < FALL_LEAN
    with pytest.raises(TurnError, match=r'no physical turn .*R = 5 m .*2\.94 g.*pass 60 deg'):
        s.turn(12.0, radius=5.0)
    points = []
    with pytest.raises(TurnError):  # the continuation stops at the limit too
        points.extend(s.path(12.0, 1 / 5.0))
    assert len(points) > 2 and all(abs(y[0]) < FALL_LEAN for _, y, _ in points)


# -- tyres that slip (issue 21) ------------------------------------------------------
TYRES = {'tyres.model': 'linear'}
TYRE_TURNS = [('bicycle', 6.0, 10.0, TYRES), ('es2-hoop', 6.0, -20.0, TYRES),
              ('es2-full', 5.0, 12.0, TYRES),
              ('es2-hoop', 6.0, 15.0, {'tyres.model': 'magic-formula'})]


@pytest.mark.parametrize('name,speed,radius,tyres', TYRE_TURNS)
def test_a_turn_on_tyres_is_a_steady_circular_motion_of_the_simulator(
        name, speed, radius, tyres):
    # The turn put into the simulator's equations (NonlinearEquations with the tyre
    # forces of simulation.tyre_contact, at the turn's loads and its motor torque):
    # uniform rotation at the yaw rate, the relaxed forces at rest, the normal forces
    # equal to the loads the tyres were held at, the rear contact at v on radius R.
    from escooter_stability.turning import TurnSolver
    from support.turn_cases import VEHICLES
    s = TurnSolver(VEHICLES[name]().updated(tyres))
    turn = s.turn(speed, radius=radius)
    eq = s.equations.eq
    eq.tyres = eq.tyres.with_loads(turn.normal_forces)
    k = eq.index
    q = np.array([turn.coordinates[n] for n in eq.coordinates])
    ind = list(s.equations.independent)
    D = eq.constraint_matrix(q)
    T, dep, D_dep = eq.velocity_basis(D, ind)
    u = T @ s.equations.speeds(turn.state)
    states = turn.state[2 * s.k + 3:]
    kin, force, rates = eq.tyre_forces(q, u, states)
    inputs = (0.0, turn.steer_torque, turn.motor_torque)
    _, a, M, Q, _ = eq.evaluate(q, u, T, dep, D_dep, inputs, (kin, force))
    yaw = u[k['psi_b']]
    steady = np.zeros(eq.n)
    steady[k['x_b']], steady[k['y_b']] = -yaw * u[k['y_b']], yaw * u[k['x_b']]
    assert np.max(np.abs(a - steady)) < 1e-10
    assert np.max(np.abs(rates), initial=0.0) < 1e-8  # N/s, forces of ~100 N
    assert np.max(np.abs(D @ u)) < 1e-12
    lam = eq.multipliers(D, M, Q, a)
    np.testing.assert_allclose((-lam[0], -lam[1]), turn.normal_forces, rtol=1e-10)
    # The rear contact's speed |v_P| and the radius of its path.
    jac = eq._outputs(q, eq.p, eq.sigma)[2]
    speed_P = float(np.hypot(*(jac @ u)))
    assert speed_P == pytest.approx(speed, rel=1e-10)
    assert speed_P / yaw == pytest.approx(radius, rel=1e-10)
    assert turn.residual < 1e-10
    np.testing.assert_allclose(turn.slip_angles, kin.slip_angle, rtol=1e-12)


def test_stiff_tyres_turn_like_rolling_wheels():
    # C_alpha x 10, x 100 (sigma = C_gamma = t_p = 0): the lean, steer and steer
    # torque of the turn converge to the rolling turn's, the gap shrinking like 1/C.
    # (Stiffer, Newton's residual meets the rounding of F_z C_alpha alpha.)
    from escooter_stability.turning import TurnSolver
    from support.turn_cases import VEHICLES
    base = VEHICLES['es2-hoop']()
    rolling = solver('es2-hoop').turn(6.0, radius=15.0)
    gaps, slips = [], []
    for scale in (10.0, 100.0):
        tyres = {'tyres.model': 'linear'}
        for w in ('rear', 'front'):
            tyres.update({f'{w}_tyre.cornering_coefficient': 15.0 * scale,
                          f'{w}_tyre.camber_coefficient': 0.0,
                          f'{w}_tyre.relaxation_length': 0.0,
                          f'{w}_tyre.pneumatic_trail': 0.0})
        turn = TurnSolver(base.updated(tyres)).turn(6.0, radius=15.0)
        gaps.append(max(abs(turn.lean - rolling.lean) / abs(rolling.lean),
                        abs(turn.steer - rolling.steer) / abs(rolling.steer),
                        abs(turn.steer_torque - rolling.steer_torque)
                        / abs(rolling.steer_torque)))
        slips.append(max(abs(a) for a in turn.slip_angles))
    assert gaps[1] < 1e-2
    assert slips[0] / slips[1] == pytest.approx(10.0, rel=0.05)  # alpha = F / (F_z C)
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=0.05)


@pytest.mark.parametrize('trail', [0.0, 0.005])
def test_the_motor_makes_up_for_the_tyres_work_in_a_turn(trail):
    # Energy balance of the steady turn (no other force does work: the shape is at
    # rest, gravity and springs do not move): tau theta_R' + F_y v_y + M_z omega_z = 0.
    # With t_p = 0 the tyres only dissipate (F_y v_y < 0) and the motor drives; with
    # t_p > 0, M_z about the ground normal also acts on the spin of the leaned wheel
    # (omega_z = psi' + spin sin(gamma)) and feeds it, and the motor brakes.
    from escooter_stability.turning import TurnSolver
    from support.turn_cases import VEHICLES
    trails = {f'{w}_tyre.pneumatic_trail': trail for w in ('rear', 'front')}
    s = TurnSolver(VEHICLES['es2-hoop']().updated({'tyres.model': 'linear', **trails}))
    turn = s.turn(6.0, radius=20.0)
    eq = s.equations.eq
    q = np.array([turn.coordinates[n] for n in eq.coordinates])
    T = s.equations.velocity_basis(q)[0]
    u = T @ s.equations.speeds(turn.state)
    kin, force, _ = eq.tyre_forces(q, u, turn.state[2 * s.k + 3:])
    motor = turn.motor_torque * u[eq.motor_index]
    slip_power = float(force @ kin.slip_velocity)
    assert motor + eq.tyres.power(kin, force, u) == pytest.approx(0.0, abs=1e-10 * abs(motor))
    assert slip_power < 0.0
    assert (turn.motor_torque > 0.0) == (trail == 0.0)
