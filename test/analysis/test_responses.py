"""
Linear time responses (analysis/responses.py) against independent references.

References: the modal solution of the lateral block (eigen-decomposition, closed-form
integrals of e^{lambda t} for free motion, steps, ramps and impulses) and the static
solution (g K0 + v^2 K2) q = f of Meijaard's equations (test/support/meijaard2007.py), which a
steer-torque step must settle to at a self-stable speed.
"""

from escooter_stability.analysis import AnalysisError, Impulse, simulate_linear, Step
from escooter_stability.parameters import preset
import numpy as np
import pytest
from support import meijaard2007 as mj
from support.analysis_models import model_of
from support.escooter_meijaard import to_meijaard

LATERAL = ('phi_b', 'delta', 'omega_phi', 'omega_delta')


def modal(model, v, t, x0, a=None, kind='step', at=0.0):
    """Lateral states and yaw by eigen-decomposition of the 4 x 4 lateral block."""
    i = [model.states.index(n) for n in LATERAL]
    J, G = model.jacobian(v), model.input_matrix()
    lam, V = np.linalg.eig(J[np.ix_(i, i)])
    Vi = np.linalg.inv(V)
    c = J[model.states.index('psi_b'), i]
    row = J[model.states.index('psi_b')]
    assert np.max(np.abs(np.delete(row, i))) < 1e-14 * np.max(np.abs(row))  # psi' = c x
    t = np.asarray(t)[:, None]
    el = np.exp(lam * t)
    # Free motion x = V e^{lt} V^-1 x0 and its integral for the yaw angle.
    z0 = Vi @ x0[i]
    x = (el * z0) @ V.T
    psi = ((el - 1) / lam * z0) @ V.T @ c + x0[model.states.index('psi_b')]
    if a is not None:
        b = Vi @ (G[i] @ a)
        if kind == 'step':  # int_0^t e^{l(t-s)} ds and its integral
            x = x + ((el - 1) / lam * b) @ V.T
            psi = psi + ((((el - 1) / lam) - t) / lam * b) @ V.T @ c
        elif kind == 'ramp':  # u = a s
            x = x + ((el - 1 - lam * t) / lam ** 2 * b) @ V.T
        elif kind == 'impulse':
            tau = np.maximum(t - at, 0.0)
            on = (t >= at)
            x = x + (on * np.exp(lam * tau) * b) @ V.T
            psi = psi + (on * (np.exp(lam * tau) - 1) / lam * b) @ V.T @ c
    return x.real, psi.real


def assert_close(ours, ref, rel=1e-10):
    scale = max(1.0, np.max(np.abs(ref)))
    assert np.max(np.abs(ours - ref)) <= rel * scale, np.max(np.abs(ours - ref))


@pytest.mark.parametrize('name, changes, v', [
    ('meijaard2007-bicycle', {}, 5.0), ('meijaard2007-bicycle', {}, 2.0),
    ('seat-exs-es2-full', {'handlebar.inertia_scale': 0.1}, 6.0)])
def test_free_motion_and_steer_step_equal_the_modal_solution(name, changes, v):
    model = model_of(name, **changes)
    times = np.linspace(0.0, 4.0, 401)
    initial = {'omega_phi': 0.5, 'delta': 0.05, 'psi_b': 0.1}
    x0 = np.zeros(model.size)
    for k, value in initial.items():
        x0[model.states.index(k)] = value
    a = np.array([0.0, 1.5])
    r = simulate_linear(model, v, times, initial=initial,
                        inputs={'steer_torque': Step(1.5)})
    x, psi = modal(model, v, times, x0, a)
    assert_close(np.stack([r.state(n) for n in LATERAL], axis=1), x)
    assert_close(r.state('psi_b'), psi)
    assert np.all(r.inputs[:, 1] == 1.5) and np.all(r.inputs[:, 0] == 0.0)


def test_impulse_and_ramp_equal_the_modal_solution(bicycle):
    times = np.linspace(0.0, 3.0, 61)
    r = simulate_linear(bicycle, 5.0, times, inputs={'lean_torque': Impulse(2.0, 0.725)})
    x, psi = modal(bicycle, 5.0, times, np.zeros(10), np.array([2.0, 0.0]), 'impulse',
                   0.725)
    assert_close(np.stack([r.state(n) for n in LATERAL], axis=1), x)
    assert_close(r.state('psi_b'), psi)
    ramp = 0.8 * times
    r = simulate_linear(bicycle, 5.0, times, inputs={'steer_torque': ramp})
    x, _ = modal(bicycle, 5.0, times, np.zeros(10), np.array([0.0, 0.8]), 'ramp')
    assert_close(np.stack([r.state(n) for n in LATERAL], axis=1), x)
    np.testing.assert_array_equal(r.inputs[:, 1], ramp)


def test_constant_samples_are_a_step_and_a_late_step_is_delayed(bicycle):
    times = np.linspace(0.0, 2.0, 41)
    step = simulate_linear(bicycle, 4.5, times, inputs={'steer_torque': Step(1.0)})
    samples = simulate_linear(bicycle, 4.5, times,
                              inputs={'steer_torque': np.ones(len(times))})
    assert_close(samples.states, step.states, rel=1e-12)
    late = simulate_linear(bicycle, 4.5, times + 0.33, inputs={
        'steer_torque': Step(1.0, start=0.33)})
    assert_close(late.states, step.states, rel=1e-10)


@pytest.mark.parametrize('name, changes, v', [
    ('meijaard2007-bicycle', {}, 5.0),
    ('seat-exs-es2', {'handlebar.inertia_scale': 0.1}, 7.0)])
def test_steer_torque_step_settles_to_the_static_solution(name, changes, v):
    p = preset(name, **changes)
    model = model_of(name, **changes)
    r = simulate_linear(model, v, [0.0, 150.0], inputs={'steer_torque': Step(1.0)})
    M, C1, K0, K2 = mj.benchmark_matrices(to_meijaard(p))
    # (g K0 + v^2 K2) q = f in Meijaard's convention: steer and T_delta to the right.
    q = np.linalg.solve(p.gravity * K0 + v ** 2 * K2, [0.0, -1.0])
    final = np.array([r.state('phi_b')[-1], -r.state('delta')[-1]])
    np.testing.assert_allclose(final, q, rtol=1e-10)
    assert abs(r.state('omega_phi')[-1]) < 1e-10 * abs(q[0])


def test_bad_input_is_refused(bicycle):
    with pytest.raises(AnalysisError, match='unknown state'):
        simulate_linear(bicycle, 5.0, [0, 1], initial={'omega_psi': 1.0})
    with pytest.raises(AnalysisError, match='unknown input'):
        simulate_linear(bicycle, 5.0, [0, 1], inputs={'drive_torque': Step(1.0)})
    with pytest.raises(AnalysisError, match='increasing'):
        simulate_linear(bicycle, 5.0, [0, 1, 1])
    with pytest.raises(AnalysisError, match='samples'):
        simulate_linear(bicycle, 5.0, [0, 1], inputs={'steer_torque': [1.0, 2.0, 3.0]})
    with pytest.raises(AnalysisError, match='before the first time'):
        simulate_linear(bicycle, 5.0, [1, 2], inputs={'steer_torque': Impulse(1.0, 0.5)})
    with pytest.raises(AnalysisError, match='finite'):
        simulate_linear(bicycle, 5.0, [0, 1], initial={'phi_b': float('nan')})
