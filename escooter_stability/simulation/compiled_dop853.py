"""
The explicit Runge-Kutta pair DOP853 in numba, and the loops that step the vehicle.

DOP853 of Hairer, Norsett and Wanner (order 8, error estimators of orders 5 and 3,
dense output of order 7 from three extra stages), step for step as scipy's ``DOP853``
takes it (its coefficients, its error norm, its step-size control, its initial step),
so that the compiled and the scipy paths agree to far below their tolerance:
:func:`_initial_step`, :func:`_dop853_step` and its dense output :func:`_dense`.  A
step evaluates a system through :func:`_stage`: the vehicle (:func:`.compiled_model._rhs`),
the vehicle with its variational equations (:func:`.compiled_model._variational_rhs`)
or the linear test system y' = A y.

After every accepted step of the vehicle the step's end is checked
(:func:`_step_and_check`): the lean |phi_b| against the fall limit, the normal contact
forces -Lambda_1, -Lambda_2 (Eq. 27, :func:`.compiled_outputs._forces`) for a lift-off
and the conditioning of D's dependent block for a change of partition; a lean or a
lift-off is located inside the step on the dense output (bisection to 1e-10 s).  No
step straddles a jump of an input.  :func:`_advance` steps and samples without
returning to Python per step, until something needs it; :func:`_flow` integrates one
stretch with the variational equations, for the shooting of periodic orbits.

Cached on disk while :mod:`.compiled_model` and :mod:`.compiled_outputs` have the hash
:data:`SOURCES_SHA256` (:mod:`.compiled_cache`).
"""

from __future__ import annotations

import math

import numba
from numba import types
from numba.extending import overload
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dc

from . import compiled_model, compiled_outputs
from .compiled_cache import sources_hash
from .compiled_model import _rhs, _variational_rhs
from .compiled_outputs import _forces

__all__ = ['CACHED', 'FAILED_CONTACT', 'FELL', 'LIFTED', 'OK', 'REPARTITION',
           'SAMPLES_DONE', 'SOURCES', 'SOURCES_SHA256', 'STEPS_DONE', 'STOPPED',
           'TOO_SMALL']

#: The modules compiled into this module's functions.
SOURCES = (compiled_model, compiled_outputs)
#: sha256 of :data:`SOURCES` (:func:`.sources_hash`) that this module's cache was built for.
SOURCES_SHA256 = '6606dbc0430735d7b3a4dfb4693ad1fdd7158b6e4aa249fbb7262a88103046dc'
#: Whether numba caches this module's functions on disk (the hash agrees).
CACHED = sources_hash(SOURCES) == SOURCES_SHA256
_jit = numba.njit(cache=CACHED, nogil=True)

#: DOP853 of scipy (Hairer's coefficients), with its step-size control constants.
_A = np.ascontiguousarray(_dc.A)
_B = np.ascontiguousarray(_dc.B)
_C = np.ascontiguousarray(_dc.C)
_E3 = np.ascontiguousarray(_dc.E3)
_E5 = np.ascontiguousarray(_dc.E5)
_D = np.ascontiguousarray(_dc.D)
_NS = _dc.N_STAGES
_NSE = _dc.N_STAGES_EXTENDED
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERROR_EXPONENT = -1.0 / 8.0
#: Step status codes.
OK, FAILED_CONTACT, TOO_SMALL = 0, 1, 2


def _stage(system, t, y, left_at):
    """
    Return (y', ok) of the ``system`` the integrator steps (typed dispatch in numba).

    ``system`` is (model, partition, tables, ctrl, qprev) for the vehicle
    (:func:`_rhs`), (model, partition, tables, ctrl, qprev, cols, step) for the vehicle
    with its variational equations (:func:`_variational_rhs`), or (A,) for the linear
    test system y' = A y of the integrator's closed-form check.
    """
    raise NotImplementedError('compiled code only')


@overload(_stage, jit_options={'nogil': True})
def _stage_overload(system, t, y, left_at):
    if isinstance(system, types.UniTuple) and system.count == 1:
        def linear(system, t, y, left_at):
            return system[0] @ y, True
        return linear
    if isinstance(system, types.BaseTuple) and len(system) == 7:
        def variational(system, t, y, left_at):
            model, part, tables, ctrl, qprev, cols, step = system
            return _variational_rhs(model, part, tables, ctrl, qprev, cols, step, t, y)
        return variational

    def vehicle(system, t, y, left_at):
        model, part, tables, ctrl, qprev = system
        return _rhs(model, part, tables, ctrl, t, y, qprev, left_at)
    return vehicle


@_jit
def _norm(x):
    return math.sqrt(np.sum(x * x) / x.shape[0])


@_jit
def _initial_step(system, t0, y0, f0, t_bound, max_step, rtol, atol):
    """Return the first step as scipy's select_initial_step does (Hairer et al., II.4)."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y0) * rtol
    d0 = _norm(y0 / scale)
    d1 = _norm(f0 / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1, ok = _stage(system, t0 + h0, y0 + h0 * f0, math.nan)
    if not ok:
        return min(h0, max_step)
    d2 = _norm((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100 * h0, h1, interval, max_step)


@_jit
def _dop853_step(system, t, y, f, h_abs, t_bound, max_step, rtol, atol, left_at):
    """
    One accepted DOP853 step as scipy takes it.

    Return (status, t_new, y_new, f_new, h_abs_next, F) with F (7 x n) the dense-output
    coefficients of the step (scipy's ``Dop853DenseOutput``).
    """
    ny = y.shape[0]
    K = np.empty((_NSE, ny))
    F = np.zeros((7, ny))
    min_step = 10.0 * max(abs(t), 1e-300) * 2.220446049250313e-16
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    while True:
        if h_abs < min_step:
            return TOO_SMALL, t, y, f, h_abs, F
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        K[0] = f
        ok = True
        for s in range(1, _NS):
            dy = np.zeros(ny)
            for j in range(s):
                if _A[s, j] != 0.0:
                    dy += _A[s, j] * K[j]
            K[s], ok = _stage(system, t + _C[s] * h, y + h * dy, math.nan)
            if not ok:
                break
        if not ok:
            return FAILED_CONTACT, t, y, f, h_abs, F
        acc = np.zeros(ny)
        for j in range(_NS):
            acc += _B[j] * K[j]
        y_new = y + h * acc
        f_new, ok = _stage(system, t_new, y_new, t_new if t_new == left_at else math.nan)
        if not ok:
            return FAILED_CONTACT, t, y, f, h_abs, F
        K[_NS] = f_new
        scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
        err5 = np.zeros(ny)
        err3 = np.zeros(ny)
        for j in range(_NS + 1):
            err5 += _E5[j] * K[j]
            err3 += _E3[j] * K[j]
        err5 /= scale
        err3 /= scale
        e5 = np.sum(err5 * err5)
        e3 = np.sum(err3 * err3)
        if e5 == 0.0 and e3 == 0.0:
            error_norm = 0.0
        else:
            error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * ny)
        if error_norm < 1:
            if error_norm == 0:
                factor = _MAX_FACTOR
            else:
                factor = min(_MAX_FACTOR, _SAFETY * error_norm ** _ERROR_EXPONENT)
            if rejected:
                factor = min(1.0, factor)
            h_abs *= factor
            break
        h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** _ERROR_EXPONENT)
        rejected = True
    # Dense output: three extra stages.
    for s in range(_NS + 1, _NSE):
        dy = np.zeros(ny)
        for j in range(s):
            if _A[s, j] != 0.0:
                dy += _A[s, j] * K[j]
        K[s], ok = _stage(system, t + _C[s] * h, y + h * dy, math.nan)
        if not ok:
            return FAILED_CONTACT, t, y, f, h_abs, F
    delta_y = y_new - y
    F[0] = delta_y
    F[1] = h * K[0] - delta_y
    F[2] = 2 * delta_y - h * (f_new + K[0])
    for r in range(4):
        acc = np.zeros(ny)
        for j in range(_NSE):
            acc += _D[r, j] * K[j]
        F[3 + r] = h * acc
    return OK, t_new, y_new, f_new, h_abs, F


@_jit
def _dense(t_old, t_new, y_old, F, t):
    """Evaluate the DOP853 dense output of a step at time t."""
    x = (t - t_old) / (t_new - t_old)
    out = np.zeros(y_old.shape[0])
    for i in range(7):
        out += F[6 - i]
        if i % 2 == 0:
            out *= x
        else:
            out *= 1 - x
    return out + y_old


@_jit
def _fall_time(t, t_new, y, y_new, F, i_phi, fall_lean):
    """
    Return when the lean y[i_phi] reached +-``fall_lean`` in the step from t to t_new.

    ``y_new`` is past the limit; bisection to 1e-10 s on the step's dense output F.
    """
    phi = y_new[i_phi]
    limit = fall_lean if phi > 0 else -fall_lean
    lo, hi = t, t_new
    while hi - lo > 1e-10:
        mid = 0.5 * (lo + hi)
        if (_dense(t, t_new, y, F, mid)[i_phi] - limit) * (phi - limit) > 0:
            hi = mid
        else:
            lo = mid
    return hi


@_jit
def _step_and_check(model, part, tables, ctrl, t, y, f, h_abs, t_bound, max_step, rtol,
                    atol, qprev, left_at, i_phi, fall_lean):
    """
    One step, then the checks at its end.

    Return (status, t_new, y_new, f_new, h_abs, F, cond, t_fall, t_lift, wheel, force,
    q, u): ``cond`` the condition number of D's dependent block at the step's end;
    ``t_fall`` the time the lean reached +-``fall_lean`` in the step (nan if not),
    ``t_lift`` the time a normal force reached zero (nan if not), ``wheel`` 0 rear,
    1 front, ``force`` the normal force at the step's end; (q, u) the coordinates and
    their rates at the step's end.
    """
    status, t_new, y_new, f_new, h_next, F = _dop853_step(
        (model, part, tables, ctrl, qprev), t, y, f, h_abs, t_bound, max_step, rtol, atol,
        left_at)
    nan = math.nan
    n = qprev.shape[0]
    if status != OK:
        return (status, t_new, y_new, f_new, h_next, F, nan, nan, nan, -1, nan,
                qprev.copy(), np.zeros(n))
    lt = t_new if t_new == left_at else nan
    normal, q, u, D, ok = _forces(model, part, tables, ctrl, t_new, y_new, qprev, lt)
    if not ok:
        return (FAILED_CONTACT, t, y, f, h_next, F, nan, nan, nan, -1, nan,
                qprev.copy(), np.zeros(n))
    qprev[:] = q
    ind, dsp = part
    D_dep = np.empty((10, dsp.shape[0]))
    for c in range(dsp.shape[0]):
        D_dep[:, c] = D[:, dsp[c]]
    cond = np.linalg.cond(D_dep)
    t_fall = nan
    if abs(y_new[i_phi]) > fall_lean:
        t_fall = _fall_time(t, t_new, y, y_new, F, i_phi, fall_lean)
    t_lift, wheel, force = nan, -1, nan
    if min(normal[0], normal[1]) <= 0.0:
        wheel = 0 if normal[0] <= normal[1] else 1
        force = normal[wheel]
        lo, hi = t, t_new
        qq = qprev.copy()
        while hi - lo > 1e-10:
            mid = 0.5 * (lo + hi)
            n_mid = _forces(model, part, tables, ctrl, mid, _dense(t, t_new, y, F, mid),
                            qq, nan)[0]
            if n_mid[wheel] <= 0.0:
                hi = mid
            else:
                lo = mid
        t_lift = hi
    return status, t_new, y_new, f_new, h_next, F, cond, t_fall, t_lift, wheel, force, q, u


#: Why :func:`_advance` returned.
(STEPS_DONE, STOPPED, SAMPLES_DONE, FELL, LIFTED, REPARTITION) = range(3, 9)


@_jit
def _advance(model, part, tables, ctrl, t, y, f, h_abs, bound, jumps, max_step, rtol,
             atol, qprev, i_phi, fall_lean, cond0, times, index, ys, strict, max_steps):
    """
    Step until something needs Python, filling ``ys[index:]`` at the sample ``times``.

    Stops at ``bound`` (STOPPED), after the last sample (SAMPLES_DONE), at a fall or a
    lift-off inside a step (FELL, LIFTED: the samples up to it filled), when the
    condition number of D_dep has grown tenfold from ``cond0`` (REPARTITION), after
    ``max_steps`` steps (STEPS_DONE), or on a failed step (FAILED_CONTACT, TOO_SMALL).
    No step straddles a time of ``jumps`` (the inputs' jumps).  With ``strict``, a
    sample at ``bound`` itself is left for after it (an impulse is applied there).
    Return (code, t, y, f, h_abs, index, t_event, wheel, force, q, u).
    """
    nan = math.nan
    n = qprev.shape[0]
    q, u = qprev.copy(), np.zeros(n)
    for _ in range(max_steps):
        if t >= bound:
            return STOPPED, t, y, f, h_abs, index, nan, -1, nan, q, u
        jump = math.inf
        for tj in jumps:
            if tj > t:
                jump = tj
                break
        t_bound = min(bound, jump)
        left_at = jump if jump <= bound else nan
        (status, t_new, y_new, f_new, h_next, F, cond, t_fall, t_lift, wheel, force,
         q_new, u_new) = _step_and_check(model, part, tables, ctrl, t, y, f, h_abs,
                                         t_bound, max_step, rtol, atol, qprev, left_at,
                                         i_phi, fall_lean)
        if status != OK:
            return status, t, y, f, h_abs, index, nan, -1, nan, q, u
        t_end, code = t_new, OK
        if not math.isnan(t_fall):
            t_end, code = t_fall, FELL
        if not math.isnan(t_lift) and t_lift < t_end:
            t_end, code = t_lift, LIFTED
        before = strict and t_new >= bound and code == OK
        while index < times.shape[0] and (times[index] < t_end - 1e-12 if before
                                          else times[index] <= t_end):
            ys[index] = _dense(t, t_new, y, F, times[index])
            index += 1
        if t_new == left_at:
            f_new = _rhs(model, part, tables, ctrl, t_new, y_new, qprev.copy(), nan)[0]
        t, y, f, h_abs, q, u = t_new, y_new, f_new, h_next, q_new, u_new
        if code != OK:
            return code, t, y, f, h_abs, index, t_end, wheel, force, q, u
        if cond > 10 * cond0:
            return REPARTITION, t, y, f, h_abs, index, nan, -1, nan, q, u
        if index >= times.shape[0]:
            return SAMPLES_DONE, t, y, f, h_abs, index, nan, -1, nan, q, u
    return STEPS_DONE, t, y, f, h_abs, index, nan, -1, nan, q, u


@_jit
def _flow(system, y0, duration, max_step, rtol, atol, i_phi, fall_lean, times):
    """
    Integrate ``system`` from (0, y0) to ``duration``, sampling y at ``times`` on the way.

    For the shooting of periodic orbits (no partition change: the ideal motor's is
    fixed; no input jumps: sinusoids).  Stops at a lean |y[i_phi]| >= ``fall_lean``
    (FELL, located on the dense output to 1e-10 s) or a failed step (FAILED_CONTACT,
    TOO_SMALL).  Return (code, t, y, samples, filled, t_fall).
    """
    nan = math.nan
    ys = np.zeros((times.shape[0], y0.shape[0]))
    index = 0
    t, y = 0.0, y0.copy()
    f, ok = _stage(system, t, y, nan)
    if not ok:
        return FAILED_CONTACT, t, y, ys, index, nan
    h = _initial_step(system, t, y, f, duration, max_step, rtol, atol)
    while t < duration:
        status, t_new, y_new, f_new, h, F = _dop853_step(
            system, t, y, f, h, duration, max_step, rtol, atol, nan)
        if status != OK:
            return status, t, y, ys, index, nan
        if not abs(y_new[i_phi]) < fall_lean:
            return FELL, t, y, ys, index, _fall_time(t, t_new, y, y_new, F, i_phi,
                                                     fall_lean)
        while index < times.shape[0] and times[index] <= t_new:
            if times[index] == t_new:
                ys[index] = y_new
            else:
                ys[index] = _dense(t, t_new, y, F, times[index])
            index += 1
        t, y, f = t_new, y_new, f_new
    return OK, t, y, ys, index, nan
