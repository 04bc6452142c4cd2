"""
Steady turns in the nonlinear simulation (issue 10's integrator, not the turn code).

Started at a solved turn with its steer torque held, the simulation stays on the turn
(lean and steer drift < 1e-9 over 2 s); after a small kick the lean deviation is a sum
of exponentials whose exponents, fitted by the matrix-pencil method (a fit that knows
nothing of the model), are the turn's eigenvalues to 1 %.
"""

from escooter_stability.simulation import simulate_nonlinear
import numpy as np
import pytest
from support.turn_cases import solver

DT = 0.01


def matrix_pencil(samples, dt, order):
    """Return the continuous-time exponents of a sum of ``order`` exponentials."""
    y = np.asarray(samples)
    n = len(y)
    rows = n // 2
    hankel = np.array([y[i:i + n - rows] for i in range(rows + 1)]).T
    v = np.linalg.svd(hankel, full_matrices=False)[2][:order].T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    return np.log(z.astype(complex)) / dt


def start(name, speed, radius):
    """Return (parameters, turn, w, initial perturbations) to start on the turn."""
    s = solver(name)
    turn = s.turn(speed, radius=radius)
    ref, index = s.equations.reference_coordinates, s.equations.eq.index
    initial = {n: turn.coordinates[n] - ref[index[n]] for n in s.equations.shape_names}
    return s.parameters, turn, float(turn.state[s.k]), initial


@pytest.mark.parametrize('name,speed,radius', [('bicycle', 5.0, -12.0),
                                               ('es2-full', 6.0, 15.0)])
def test_the_simulation_started_on_a_turn_stays_on_it(name, speed, radius):
    p, turn, w, initial = start(name, speed, radius)
    r = simulate_nonlinear(p, w, 2.0, dt=0.05, initial=initial,
                           inputs={'steer_torque': turn.steer_torque}, rtol=1e-12,
                           atol=1e-12)
    assert r.fall is None
    assert np.max(np.abs(r.coordinates['phi_b'] - turn.lean)) < 1e-9
    assert np.max(np.abs(r.coordinates['delta'] - turn.steer)) < 1e-9
    # It goes round the circle: the heading turns at the yaw rate.
    assert r.coordinates['psi_b'][-1] == pytest.approx(2.0 * turn.yaw_rate, rel=1e-8)


#: (vehicle, speed, radius, duration, window start, fitted modes)
KICKS = [('bicycle', 5.0, -12.0, 5.0, 2.0, ('weave',)),
         ('es2-hoop', 6.0, 15.0, 5.0, 2.0, ('weave', 'capsize')),
         ('es2-full', 6.0, 15.0, 3.0, 1.0, ('capsize',))]


@pytest.mark.parametrize('name,speed,radius,duration,begin,modes', KICKS)
def test_small_kicks_grow_or_decay_at_the_turn_eigenvalues(name, speed, radius, duration,
                                                           begin, modes):
    p, turn, w, initial = start(name, speed, radius)
    initial['omega_phi'] = 1e-5
    r = simulate_nonlinear(p, w, duration, dt=DT, initial=initial,
                           inputs={'steer_torque': turn.steer_torque})
    assert r.fall is None
    window = r.time >= begin - 1e-9
    # The kick also moves the motion along the family of turns: a constant offset.
    exponents = matrix_pencil(r.coordinates['phi_b'][window] - turn.lean, DT, order=4)
    for mode in modes:
        expected = max((e for e, m in zip(turn.eigenvalues, turn.modes) if m == mode),
                       key=lambda e: e.imag)
        fitted = min(exponents, key=lambda e: abs(e - expected))
        assert fitted.real == pytest.approx(expected.real, rel=0.01)
        assert fitted.imag == pytest.approx(expected.imag, rel=0.01, abs=1e-9)
