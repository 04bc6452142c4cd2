"""
The compiled simulator path against the scipy path, and its checks at every step.

References: the scipy path (the same equations through scipy's DOP853, an independent
implementation of the integrator and of the linear algebra), and for the integrator
core alone the closed form expm(A t) y0 of a linear system.
"""

import math
import types

from escooter_stability.parameters import preset
from escooter_stability.simulation import (compiled, compiled_dop853, compiled_model,
                                           compiled_simulator, FallError, InputTable,
                                           simulate_nonlinear, Simulator)
from escooter_stability.simulation.compiled_cache import sources_hash
from escooter_stability.simulation.inputs import Sinusoid
from numba.extending import is_jitted
import numpy as np
import pytest
from scipy.linalg import expm

from support.simulation_cases import ALPHA, es2, SUSPENDED, TORUS

CASES = {'bicycle': lambda: preset('meijaard2007-bicycle'),
         'es2-rigid-hoop-alpha-0.1': lambda: es2(ALPHA),
         'es2-torus-suspended-alpha-0.1': lambda: es2(ALPHA, TORUS, SUSPENDED)}
TIGHT = {'rtol': 1e-12, 'atol': 1e-12}


@pytest.fixture(scope='module', autouse=True)
def compiled_once():
    """Compile (or load from numba's cache) once for the module."""
    compiled.compile_all()


@pytest.mark.parametrize('module', compiled.CACHED_MODULES, ids=lambda m: m.__name__)
def test_each_cache_is_keyed_to_the_files_compiled_into_it(module):
    # Regenerating _generated.py or changing a module compiled into another must change
    # the other's SOURCES_SHA256 (and so its file, which invalidates numba's cache of it).
    assert module.CACHED
    assert module.SOURCES_SHA256 == sources_hash(module.SOURCES)
    # Every function of another file it calls (numba compiles it in) is of SOURCES.
    sources = {source.__name__ for source in module.SOURCES}
    for name, value in vars(module).items():
        if is_jitted(value):
            other = value.py_func.__module__
        elif isinstance(value, types.ModuleType) and value.__name__.startswith(
                'escooter_stability.'):
            other = value.__name__
        else:
            continue
        assert other == module.__name__ or other in sources, name


@pytest.mark.parametrize('case,hold', [(case, 'free') for case in sorted(CASES)] + [
    ('es2-rigid-hoop-alpha-0.1', 'ideal'), ('es2-torus-suspended-alpha-0.1', 'ideal')])
def test_compiled_trajectories_agree_with_scipy(case, hold):
    # Issue 23: the same trajectories to 1e-9 rad over 5 s.
    p = CASES[case]()
    speed = 5.0 if case != 'bicycle' else 4.0
    runs = {engine: simulate_nonlinear(p, speed, 5.0, dt=0.05, initial={'omega_phi': 0.3},
                                       engine=engine, speed_hold=hold, **TIGHT)
            for engine in ('scipy', 'compiled')}
    a, b = runs['scipy'], runs['compiled']
    assert a.fall is None and b.fall is None
    np.testing.assert_array_equal(a.time, b.time)
    for name in a.states:
        np.testing.assert_allclose(b.states[name], a.states[name], rtol=0, atol=1e-9,
                                   err_msg=name)
    np.testing.assert_allclose(b.energy, a.energy, rtol=1e-12)
    for wheel in ('rear', 'front'):
        np.testing.assert_allclose(b.normal_forces[wheel], a.normal_forces[wheel],
                                   rtol=1e-9)
    for key in ('rear_x', 'front_y'):
        np.testing.assert_allclose(b.contacts[key], a.contacts[key], rtol=0, atol=1e-9)
    assert max(b.residuals.values()) < 1e-9
    if hold == 'ideal':  # the held rear wheel rate, and the motor torque holding it
        np.testing.assert_allclose(b.velocities['theta_R'],
                                   speed / p.rear_wheel_radius, rtol=1e-12)
        np.testing.assert_allclose(b.inputs['motor_torque'], a.inputs['motor_torque'],
                                   rtol=0, atol=1e-9)
        assert np.max(np.abs(b.inputs['motor_torque'])) > 1e-4  # it does work


def _integrate_linear(A, y0, t_end, rtol, atol, max_step, fixed=False):
    """Integrate y' = A y with the compiled DOP853 core; return (y(t_end), steps)."""
    system = (np.ascontiguousarray(A),)
    t, y = 0.0, np.array(y0, dtype=float)
    f = A @ y
    h = (max_step if fixed else
         compiled_dop853._initial_step(system, t, y, f, t_end, max_step, rtol, atol))
    steps = []
    while t < t_end:
        status, t_new, y_new, f, h, F = compiled_dop853._dop853_step(
            system, t, y, f, h, t_end, max_step, rtol, atol, math.nan)
        assert status == compiled_dop853.OK
        steps.append((t, t_new, y.copy(), F.copy()))
        t, y = t_new, y_new
    return y, steps


#: A lightly damped oscillator and a decaying mode: y(t) = expm(A t) y0.
LINEAR_A = np.array([[0.0, 1.0, 0.0], [-40.0, -0.8, 0.0], [0.0, 0.0, -2.0]])
LINEAR_Y0 = np.array([1.0, 0.0, 0.5])


def test_the_integrator_core_has_order_8_on_a_linear_system():
    # Fixed steps h (tolerances too loose to reject any, max_step = h): the global error
    # of an order-8 method at t = 2 falls like h^8; the dense output (order 7) too.
    exact = expm(LINEAR_A * 2.0) @ LINEAR_Y0
    errors, dense_errors = [], []
    hs = [2.0 / 16, 2.0 / 32, 2.0 / 64]
    for h in hs:
        y, steps = _integrate_linear(LINEAR_A, LINEAR_Y0, 2.0, 1e9, 1e9, h, fixed=True)
        assert len(steps) == round(2.0 / h)
        errors.append(np.max(np.abs(y - exact)))
        t0, t1, y_old, F = steps[len(steps) // 2]
        mid = 0.5 * (t0 + t1)
        dense_errors.append(np.max(np.abs(compiled_dop853._dense(t0, t1, y_old, F, mid)
                                          - expm(LINEAR_A * mid) @ LINEAR_Y0)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 7.5) & (orders < 8.8)), orders
    dense_orders = np.log2(np.array(dense_errors[:-1]) / np.array(dense_errors[1:]))
    assert np.all(dense_orders > 6.5), dense_orders


def test_the_integrator_error_is_proportional_to_the_tolerance():
    # Error-controlled steps: the global error follows the tolerance (tol^1: DOP853's
    # steps scale like tol^(1/8) for its order 8), and the number of steps like tol^-1/8.
    exact = expm(LINEAR_A * 2.0) @ LINEAR_Y0
    tols = np.array([1e-6, 1e-8, 1e-10, 1e-12])
    runs = [_integrate_linear(LINEAR_A, LINEAR_Y0, 2.0, tol, tol, 10.0) for tol in tols]
    errors = np.array([np.max(np.abs(y - exact)) for y, _ in runs])
    slope = np.polyfit(np.log10(tols), np.log10(errors), 1)[0]
    assert 0.9 < slope < 1.1, (slope, errors)
    assert np.all(errors < 10 * tols), errors
    steps = np.array([len(s) for _, s in runs])
    step_slope = np.polyfit(np.log10(tols), np.log10(steps), 1)[0]
    assert -0.15 < step_slope < -0.09, (step_slope, steps)


def test_inputs_and_impulses_agree_with_scipy():
    p = es2(ALPHA)
    kw = dict(inputs={'steer_torque': InputTable([0.0, 0.5, 1.0], [0.0, 0.4, -0.2])},
              impulses=[('lean_torque', 0.3, 0.3)], speed_command=5.5, **TIGHT)
    a = simulate_nonlinear(p, 5.0, 1.5, dt=0.05, engine='scipy', **kw)
    b = simulate_nonlinear(p, 5.0, 1.5, dt=0.05, engine='compiled', **kw)
    for name in a.states:
        np.testing.assert_allclose(b.states[name], a.states[name], rtol=0, atol=1e-8,
                                   err_msg=name)
    np.testing.assert_allclose(b.inputs['motor_torque'], a.inputs['motor_torque'],
                               rtol=0, atol=1e-7)


def test_sinusoidal_inputs_agree_with_scipy():
    # A slalom's forcing (Sinusoid) on both engines, with the ideal motor.
    p = es2(ALPHA, SUSPENDED)
    kw = dict(inputs={'steer_torque': Sinusoid(0.4, 0.8, 0.3),
                      'lean_torque': Sinusoid(-0.2, 1.3)}, speed_hold='ideal', **TIGHT)
    a = simulate_nonlinear(p, 6.0, 1.5, dt=0.05, engine='scipy', **kw)
    b = simulate_nonlinear(p, 6.0, 1.5, dt=0.05, engine='compiled', **kw)
    assert a.fall is None and b.fall is None
    for name in a.states:
        np.testing.assert_allclose(b.states[name], a.states[name], rtol=0, atol=1e-9,
                                   err_msg=name)
    for name in ('steer_torque', 'lean_torque'):  # A sin(2 pi f t + phase) in both
        np.testing.assert_allclose(b.inputs[name], a.inputs[name], rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.inputs['steer_torque'],
                               0.4 * np.sin(2 * np.pi * 0.8 * a.time + 0.3), atol=1e-15)
    np.testing.assert_allclose(b.inputs['motor_torque'], a.inputs['motor_torque'],
                               rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match='finite'):
        Sinusoid(1.0, math.inf)


def test_the_flow_with_its_variational_equations_agrees_with_scipy():
    # Simulator.flow and its compiled twin on the stiffest case (suspended, torus
    # wheels): the same steps, so y(T) and the samples to round-off; Phi, from the
    # central differences of each engine's field, to its accuracy on the suspended
    # models (~1e-7, periodic.py), checked against differences of the flow itself.
    p = es2(ALPHA, TORUS, SUSPENDED)
    kw = {'inputs': {'steer_torque': Sinusoid(0.3, 1.0)}, 'speed_hold': 'ideal',
          'rtol': 1e-11, 'atol': 1e-11}  # the Shooter's tolerances
    sims = [Simulator(p, 6.0, initial={'omega_phi': 0.2}, **kw),
            compiled_simulator.CompiledSimulator(p, 6.0, initial={'omega_phi': 0.2}, **kw)]
    # The reduced states of a periodic orbit (all that the field depends on but the
    # held theta_R'): over a subset, Phi' = A_PP Phi would not be dy_P(T)/dy_P(0).
    names = ('phi_b', 'delta', 's', 'theta_SR')
    rows = [sims[0].state_index(n) for n in names] + [
        sims[0].state_index(n, rate=True) for n in names]
    times = np.linspace(0.0, 0.3, 7)
    y0 = sims[0].y
    (ya, phia, sa), (yb, phib, sb) = (sim.flow(y0, 0.3, rows, times=times) for sim in sims)
    np.testing.assert_allclose(yb, ya, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sb, sa, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(sb[-1], yb)
    assert np.max(np.abs(phia - np.eye(len(rows)))) > 0.1  # it moved
    scale = np.max(np.abs(phib))
    np.testing.assert_allclose(phib, phia, rtol=0, atol=1e-7 * scale)
    h = 1e-5
    for j in range(len(rows)):
        up, down = y0.copy(), y0.copy()
        up[rows[j]] += h
        down[rows[j]] -= h
        column = (sims[1].flow(up, 0.3)[0] - sims[1].flow(down, 0.3)[0])[rows] / (2 * h)
        np.testing.assert_allclose(phib[:, j], column, rtol=0, atol=1e-7 * scale,
                                   err_msg=names[j % 4])
    for sim in sims:  # a lean limit that the kick passes within the second
        sim.fall_lean = 1e-3
        with pytest.raises(FallError, match=r'fell at t = 0\.\d+ s: \|phi_b\| reached'):
            sim.flow(y0, 1.0)


def test_input_tables_are_right_continuous_in_both_paths():
    table = InputTable([0.2, 0.2, 1.0], [0.0, 2.0, 4.0])
    for t, expected in ((0.0, 0.0), (0.2, 2.0), (0.6, 3.0), (1.0, 4.0), (3.0, 4.0)):
        assert table(t) == pytest.approx(expected)
        assert compiled_model._input_value(table.times, table.values, t, math.nan) == \
            pytest.approx(expected)
    # Left-continuous at the end of a step that stops at the jump.
    assert compiled_model._input_value(table.times, table.values, 0.2, 0.2) == 0.0
    np.testing.assert_array_equal(table.jumps, [0.2])


def test_a_lift_off_between_samples_is_found_at_its_time():
    # A hub-motor torque ramped far beyond a wheelie's: the front wheel lifts.
    p = preset('seat-exs-es2')
    kw = {'inputs': {'motor_torque': InputTable([0.0, 1.0], [0.0, 1000.0])}}
    coarse = simulate_nonlinear(p, 5.0, 1.0, times=[0.0, 1.0], engine='compiled', **kw)
    assert coarse.fall and 'front wheel lifted off' in coarse.fall
    t_lift = float(coarse.fall.split('t = ')[1].split(' s')[0])
    assert 0.0 < t_lift < 1.0
    # The sampled check of the scipy path, sampled finely, finds it at the next sample.
    fine = simulate_nonlinear(p, 5.0, 1.0, dt=1e-3, engine='scipy', **kw)
    assert fine.fall and 'front wheel lifted off' in fine.fall
    assert 0.0 <= fine.time[-1] - t_lift <= 1e-3 + 1e-4
