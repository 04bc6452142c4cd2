"""
The compiled simulator path: Eqs. (27)-(29), the Newton solve and DOP853 in numba.

The same generated equations as :mod:`.equations` (``_generated.py``), compiled with
numba, and the same coordinate partitioning as :mod:`.integrator`: the integrated state
is y = (x_f, u_i, z); at every evaluation the dependent coordinates x_d of Eq. (50) are
solved from C(x) = 0 by Newton's method (warm-started at the last evaluation, with the
contact-angle prediction xi + theta = const), the dependent speeds from D(x) x' = 0, and
the independent accelerations from T^T M T u_i' = T^T (Q - M w).

The integrator is the explicit Runge-Kutta pair DOP853 of Hairer, Norsett and Wanner
(order 8, error estimators of orders 5 and 3, dense output of order 7 from three extra
stages), step for step as scipy's ``DOP853`` takes it (its coefficients, its error norm,
its step-size control, its initial step), so that both paths agree to far below their
tolerance.  After every accepted step the step's end is checked: the lean |phi_b|
against the fall limit, the normal contact forces -Lambda_1, -Lambda_2 (Eq. 27) for a
lift-off and the conditioning of D's dependent block for a change of partition; a
lean or a lift-off is located inside the step on the dense output (bisection to 1e-10 s).

Inputs are piecewise linear in time (:class:`InputTable`, right-continuous at a repeated
time, so a step is two points): no step straddles a jump.  The hub motor is driven by
its table, or by the PI speed controller of :class:`~.integrator.SpeedController`.

Every compiled function lives in this module, in ``_generated.py`` or in
:mod:`.compiled_linalg`, and this module's are cached on disk (``cache=True``: next to
the sources, or numba's user-wide cache directory, or ``NUMBA_CACHE_DIR``).  numba's
cache notices a change of the file of a function but not of the functions it calls in
another file, so the cache of this module is used only while the files it compiles in
have the hash :data:`SOURCES_SHA256` (a test keeps the two in step: changing the
equations or the linear algebra means updating the hash, which invalidates the cache).

Where the time goes, and why the code looks as it does: one right-hand side is the
generated dynamics (~3 us), two or three evaluations of the holonomic constraints in
Newton's method (~1 us each), and a few small dense solves.  Through numba, a LAPACK
call copies and allocates, so the solves are written out (:mod:`.compiled_linalg`) and
the n x n mass matrix is never formed (see :func:`_evaluate`).  Stepping and sampling
run in :func:`_advance` and :func:`_samples` without returning to Python per step.
The first compilation takes one to two minutes on one core (see ``docs/simulation.md``);
:func:`compile_all` does it ahead (``make compile``, which runs
``python -m escooter_stability.simulation.compile``), :func:`is_cached` tells whether it
is needed and :func:`announce_compilation` says so.
"""

from __future__ import annotations

import hashlib
import math
import sys
import time

import numba
from numba import types
from numba.extending import overload
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dc

from . import _generated as gen
from . import compiled_linalg as la
from .inputs import InputTable

__all__ = ['COMPILE_SECONDS', 'InputTable', 'SOURCES_SHA256', 'announce_compilation',
           'compile_all', 'generated_functions', 'is_cached', 'is_compiled', 'sources_hash']

#: sha256 of the files this module compiles in (:func:`sources_hash`) that its on-disk
#: cache was built for.
SOURCES_SHA256 = '0a767e6146bbc1882e1f4fb77d50f0c881ffa4b3112e25fa1b2eb273db4076f1'


def sources_hash() -> str:
    """Return the sha256 of ``_generated.py`` and ``compiled_linalg.py``, in that order."""
    digest = hashlib.sha256()
    for module in (gen, la):
        with open(module.__file__, 'rb') as handle:
            digest.update(hashlib.sha256(handle.read()).digest())
    return digest.hexdigest()


_CACHE = sources_hash() == SOURCES_SHA256
_jit = numba.njit(cache=_CACHE, nogil=True)
# The generated functions are cached against their own file.
_gen_jit = numba.njit(cache=True, nogil=True)

_hol_r = _gen_jit(gen.holonomic_rigid)
_hol_s = _gen_jit(gen.holonomic_suspended)
_non_r = _gen_jit(gen.nonholonomic_rigid)
_non_s = _gen_jit(gen.nonholonomic_suspended)
_dyn_r = _gen_jit(gen.dynamics_rigid)
_dyn_s = _gen_jit(gen.dynamics_suspended)
_out_r = _gen_jit(gen.outputs_rigid)
_out_s = _gen_jit(gen.outputs_suspended)
_tyr_r = _gen_jit(gen.tyres_rigid)
_tyr_s = _gen_jit(gen.tyres_suspended)


def generated_functions(rigid: bool) -> dict:
    """
    Return the generated functions of a case compiled by numba, by kind.

    {'holonomic', 'nonholonomic', 'dynamics', 'outputs', 'tyres'}: the functions of
    ``_generated.py`` with their signatures (arguments as float arrays), for the scipy
    engine's ``NonlinearEquations(jit=True)``.
    """
    if rigid:
        return {'holonomic': _hol_r, 'nonholonomic': _non_r, 'dynamics': _dyn_r,
                'outputs': _out_r, 'tyres': _tyr_r}
    return {'holonomic': _hol_s, 'nonholonomic': _non_s, 'dynamics': _dyn_s,
            'outputs': _out_s, 'tyres': _tyr_s}


_NEWTON_TOL = 1e-13
_NEWTON_ITERATIONS = 12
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


# -- inputs ------------------------------------------------------------------------
@_jit
def _input_value(tt, vv, t, left_at):
    """Piecewise-linear, right-continuous (left-continuous at t == left_at)."""
    n = tt.shape[0]
    if n == 0:
        return 0.0
    if t < tt[0] or (t == tt[0] and t == left_at):
        return vv[0]
    if t > tt[n - 1] or (t == tt[n - 1] and t != left_at):
        return vv[n - 1]
    lo, hi = 0, n - 1  # last i with tt[i] <= t (< t at left_at)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tt[mid] < t or (tt[mid] == t and t != left_at):
            lo = mid
        else:
            hi = mid
    if tt[hi] == tt[lo]:
        return vv[hi] if t != left_at else vv[lo]
    w = (t - tt[lo]) / (tt[hi] - tt[lo])
    return vv[lo] + w * (vv[hi] - vv[lo])


@_jit
def _inputs(tables, t, left_at):
    tt, vv, off = tables
    out = np.zeros(3)
    for k in range(3):
        out[k] = _input_value(tt[off[k]:off[k + 1]], vv[off[k]:off[k + 1]], t, left_at)
    return out


# -- the equations -------------------------------------------------------------------
@_jit
def _holonomic(model, q):
    if model[0]:
        return _hol_r(q, model[1], model[2])
    return _hol_s(q, model[1], model[2])


@_jit
def _nonholonomic(model, q):
    if model[0]:
        return _non_r(q, model[1], model[2])
    return _non_s(q, model[1], model[2])


@_jit
def _dynamics(model, q, u):
    if model[0]:
        return _dyn_r(q, u, model[1], model[2])
    return _dyn_s(q, u, model[1], model[2])


@_jit
def _outputs(model, q):
    if model[0]:
        return _out_r(q, model[1], model[2])
    return _out_s(q, model[1], model[2])


@_jit
def _solve_configuration(model, q, previous):
    """Newton on C(x) = 0 from ``previous``'s x_d; return (q, C_x, max |C|, ok)."""
    dep, idx = model[4], model[9]
    q = q.copy()
    for j in dep:
        q[j] = previous[j]
    q[idx[4]] = previous[idx[4]] + previous[idx[5]] - q[idx[5]]
    q[idx[6]] = previous[idx[6]] + previous[idx[7]] - q[idx[7]]
    nd = dep.shape[0]
    J = np.empty((nd, nd))
    for _ in range(_NEWTON_ITERATIONS):
        C, Cx = _holonomic(model, q)
        residual = np.max(np.abs(C))
        if residual < _NEWTON_TOL:
            return q, Cx, residual, True
        for r in range(nd):
            for c in range(nd):
                J[r, c] = Cx[r, dep[c]]
        step, ok = la.solve(J, C[:, 0])
        if not ok:
            break
        for k in range(nd):
            q[dep[k]] -= step[k]
        if not np.all(np.isfinite(q)):
            break
    C, Cx = _holonomic(model, q)
    residual = np.max(np.abs(C))
    ok = np.all(np.isfinite(C)) and residual < 1e3 * _NEWTON_TOL
    return q, Cx, residual, ok


@_jit
def _constraint_matrix(model, q, Cx):
    B = _nonholonomic(model, q)
    n = q.shape[0]
    D = np.empty((10, n))
    D[:6] = Cx
    D[6:] = B
    return D


@_jit
def _basis(D, ind, dsp):
    """
    Return (T, LU, pivots, ok): x' = T u_i with D T = 0, and the LU factors of D_dep.

    D_dep = D[:, dependent speeds] (10 x 10) is factored once; its factors also give
    the dependent accelerations and the multipliers.
    """
    n, k, m = D.shape[1], ind.shape[0], dsp.shape[0]
    D_dep = np.empty((m, m))
    for r in range(10):
        for c in range(m):
            D_dep[r, c] = D[r, dsp[c]]
    LU, piv, ok = la.lu_factor(D_dep)
    T = np.zeros((n, k))
    for c in range(k):
        T[ind[c], c] = 1.0
    if not ok:
        return T, LU, piv, False
    column = np.empty(10)
    for c in range(k):
        for r in range(10):
            column[r] = D[r, ind[c]]
        x = la.lu_solve(LU, piv, column)
        for r in range(m):
            T[dsp[r], c] = -x[r]
    return T, LU, piv, True


@_jit
def _state(model, part, y, qprev):
    """
    Return (q, u, D, T, LU, pivots, max |C|, ok) of y = (x_f, u_i, z).

    Warm-started at the configuration ``qprev``; (LU, pivots) factor D_dep.
    """
    free = model[3]
    ind, dsp = part
    nf = free.shape[0]
    q = qprev.copy()
    for k in range(nf):
        q[free[k]] = y[k]
    q, Cx, residual, ok = _solve_configuration(model, q, qprev)
    D = _constraint_matrix(model, q, Cx)
    n = q.shape[0]
    if not ok:
        return (q, np.zeros(n), D, np.zeros((n, ind.shape[0])), np.eye(10),
                np.arange(10), residual, False)
    T, LU, piv, ok = _basis(D, ind, dsp)
    u = np.zeros(n)
    if ok:
        for c in range(ind.shape[0]):
            uc = y[nf + c]
            for r in range(n):
                u[r] += T[r, c] * uc
    return q, u, D, T, LU, piv, residual, ok


@_jit
def _forward_speed(model, q, u):
    jac = _outputs(model, q)[2]
    psi = q[model[9][8]]
    v = jac @ u
    return math.cos(psi) * v[0] + math.sin(psi) * v[1]


@_jit
def _motor(model, ctrl, q, u, z, table_value):
    """Return (motor torque, dz/dt): the table, or the PI controller (ctrl[0] == 1)."""
    if ctrl[0] != 1.0:
        return table_value, 0.0
    command, k_p, k_i, max_torque = ctrl[1], ctrl[2], ctrl[3], ctrl[4]
    error = command - _forward_speed(model, q, u)
    tau = k_p * error + k_i * z
    dz = error
    if abs(tau) >= max_torque and tau * error > 0:
        dz = 0.0
    return max(-max_torque, min(max_torque, tau)), dz


@_jit
def _block_times(body_mass, X):
    """Return body_mass @ X, body_mass block diagonal in 3 x 3 blocks, X (rows x k)."""
    out = np.zeros_like(X)
    for b in range(0, X.shape[0], 3):
        for r in range(b, b + 3):
            for j in range(b, b + 3):
                m = body_mass[r, j]
                if m != 0.0:
                    for c in range(X.shape[1]):
                        out[r, c] += m * X[j, c]
    return out


@_jit
def _evaluate(model, ctrl, q, u, z, T, LU, piv, dsp, inputs):
    """
    Return (u_i', x'', Q, Q - M x'', V x', motor torque, dz/dt, ok) at a state.

    Eqs. (27)-(29) projected on the admissible velocities, as
    :meth:`.NonlinearEquations.evaluate` (and ``evaluate_held`` for the ideal motor,
    ctrl[0] == 2) computes them, but through V T (rows x k) instead of the n x n mass
    matrix: T^T M T = (V T)^T M_b (V T) and T^T M w = (V T)^T M_b (V w), with M_b the
    bodies' block-diagonal mass and inertia matrix.
    """
    body_mass, grav, rot_rows, rot_tensors, idx = (
        model[5], model[6], model[7], model[8], model[9])
    motor = idx[2]
    V, bias, gamma, E, Qe = _dynamics(model, q, u)
    rows, n = V.shape
    k = T.shape[1]
    w = np.zeros(n)
    wd = la.lu_solve(LU, piv, np.ascontiguousarray(gamma[:, 0]))
    for r in range(dsp.shape[0]):
        w[dsp[r]] = -wd[r]
    VX = np.zeros((rows, k + 2))  # V T, V x', V w
    for r in range(rows):
        for j in range(n):
            v = V[r, j]
            if v != 0.0:
                for c in range(k):
                    VX[r, c] += v * T[j, c]
                VX[r, k] += v * u[j]
                VX[r, k + 1] += v * w[j]
    MX = _block_times(body_mass, VX)
    force = grav + _block_times(body_mass, bias)[:, 0]
    for i in range(rot_rows.shape[0]):
        row = rot_rows[i]
        w0, w1, w2 = VX[row, k], VX[row + 1, k], VX[row + 2, k]
        R = rot_tensors[i]
        h0 = R[0, 0] * w0 + R[0, 1] * w1 + R[0, 2] * w2
        h1 = R[1, 0] * w0 + R[1, 1] * w1 + R[1, 2] * w2
        h2 = R[2, 0] * w0 + R[2, 1] * w1 + R[2, 2] * w2
        force[row] += w1 * h2 - w2 * h1
        force[row + 1] += w2 * h0 - w0 * h2
        force[row + 2] += w0 * h1 - w1 * h0
    # Q without the motor: gravity, gyroscopic, force elements, lean and steer torques.
    Q = Qe[:, 0] + E[:, 0] * inputs[0] + E[:, 1] * inputs[1]
    for j in range(n):
        s = 0.0
        for r in range(rows):
            s += V[r, j] * force[r]
        Q[j] -= s
    A = np.empty((k, k))
    b = np.empty(k)
    for i in range(k):
        s = 0.0
        for j in range(n):
            s += T[j, i] * Q[j]
        for r in range(rows):
            s -= MX[r, i] * VX[r, k + 1]
        b[i] = s
        for c in range(k):
            s = 0.0
            for r in range(rows):
                s += VX[r, i] * MX[r, c]
            A[i, c] = s
    du = np.zeros(k)
    if ctrl[0] == 2.0:
        # The ideal motor: u_i'[0] = 0 and the torque tau solve [A_{:,1:}, -c] = b.
        S = np.empty((k, k))
        for i in range(k):
            for c in range(1, k):
                S[i, c - 1] = A[i, c]
            S[i, k - 1] = -T[motor, i]
        sol, ok = la.solve(S, b)
        du[1:] = sol[:k - 1]
        tau, dz = sol[k - 1], 0.0
    else:
        tau, dz = _motor(model, ctrl, q, u, z, inputs[2])
        for i in range(k):
            b[i] += T[motor, i] * tau
        du, ok = la.solve(A, b)
    Q[motor] += tau
    a = w.copy()
    for j in range(n):
        for c in range(k):
            a[j] += T[j, c] * du[c]
    # Q - M x'' = Q - V^T M_b (V x'').
    Va = np.zeros((rows, 1))
    for r in range(rows):
        s = 0.0
        for j in range(n):
            s += V[r, j] * a[j]
        Va[r, 0] = s
    MVa = _block_times(body_mass, Va)
    residual = Q.copy()
    for j in range(n):
        s = 0.0
        for r in range(rows):
            s += V[r, j] * MVa[r, 0]
        residual[j] -= s
    return du, a, Q, residual, VX[:, k].copy(), tau, dz, ok


@_jit
def _rhs(model, part, tables, ctrl, t, y, qprev, left_at):
    """Return (y', ok) and leave the solved configuration in ``qprev``."""
    q, u, D, T, LU, piv, _, ok = _state(model, part, y, qprev)
    out = np.zeros(y.shape[0])
    if not ok:
        return out, False
    qprev[:] = q
    ind, dsp = part
    inputs = _inputs(tables, t, left_at)
    du, _, _, _, _, _, dz, ok = _evaluate(model, ctrl, q, u, y[-1], T, LU, piv, dsp, inputs)
    free = model[3]
    nf = free.shape[0]
    for k in range(nf):
        out[k] = u[free[k]]
    out[nf:nf + du.shape[0]] = du
    out[-1] = dz
    return out, ok


def _stage(system, t, y, left_at):
    """
    Return (y', ok) of the ``system`` the integrator steps (typed dispatch in numba).

    ``system`` is (model, partition, tables, ctrl, qprev) for the vehicle
    (:func:`_rhs`), or (A,) for the linear test system y' = A y of the integrator's
    closed-form check.
    """
    raise NotImplementedError('compiled code only')


@overload(_stage, jit_options={'nogil': True})
def _stage_overload(system, t, y, left_at):
    if isinstance(system, types.UniTuple) and system.count == 1:
        def linear(system, t, y, left_at):
            return system[0] @ y, True
        return linear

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
def _forces(model, part, tables, ctrl, t, y, qprev, left_at):
    """Return (the normal forces -Lambda_1, -Lambda_2 (Eq. 27), q, u, D, ok)."""
    q, u, D, T, LU, piv, _, ok = _state(model, part, y, qprev)
    ind, dsp = part
    normal = np.full(2, math.nan)
    if not ok:
        return normal, q, u, D, False
    inputs = _inputs(tables, t, left_at)
    out = _evaluate(model, ctrl, q, u, y[-1], T, LU, piv, dsp, inputs)
    lam = _multipliers(LU, piv, dsp, out[3])
    normal[0], normal[1] = -lam[0], -lam[1]
    return normal, q, u, D, out[7]


@_jit
def _multipliers(LU, piv, dsp, residual):
    """
    Return Lambda of D^T Lambda = Q - M x'' (Eq. 27) from its dependent rows.

    The projected equations T^T (Q - M x'') = 0 make the system consistent, and its
    rows at the dependent speeds are D_dep^T Lambda = (Q - M x'')_dep.
    """
    r = np.empty(dsp.shape[0])
    for i in range(dsp.shape[0]):
        r[i] = residual[dsp[i]]
    return la.lu_solve_transposed(LU, piv, r)


@_jit
def _sample(model, part, tables, ctrl, t, y, qprev, left_at):
    """
    Return the outputs of a state.

    (q, u, inputs, energy, forward speed, normal forces, contacts, holonomic and
    nonholonomic residuals, ok).
    """
    q, u, D, T, LU, piv, hol, ok = _state(model, part, y, qprev)
    inputs = _inputs(tables, t, left_at)
    if not ok:
        return (q, u, inputs, math.nan, math.nan, np.full(2, math.nan), np.zeros(4),
                math.nan, math.nan, False)
    body_mass, masses, g, idx = model[5], model[10], model[11], model[9]
    ind, dsp = part
    du, a, Q, residual, velocity, tau, dz, ok = _evaluate(
        model, ctrl, q, u, y[-1], T, LU, piv, dsp, inputs)
    inputs[2] = tau
    lam = _multipliers(LU, piv, dsp, residual)
    momentum = _block_times(body_mass, velocity.reshape(-1, 1))
    kinetic = 0.0
    for r in range(velocity.shape[0]):
        kinetic += 0.5 * velocity[r] * momentum[r, 0]
    heights, points, jac, elements = _outputs(model, q)
    potential = g * (masses @ np.ascontiguousarray(heights[:, 0])) + elements[0, 0]
    psi = q[idx[8]]
    v = jac @ u
    forward = math.cos(psi) * v[0] + math.sin(psi) * v[1]
    normal = np.empty(2)
    normal[0] = -lam[0]
    normal[1] = -lam[1]
    contacts = np.empty(4)
    contacts[0] = points[0, 0]
    contacts[1] = points[1, 0]
    contacts[2] = points[3, 0]
    contacts[3] = points[4, 0]
    non = np.max(np.abs(D[6:] @ u))
    return q, u, inputs, kinetic + potential, forward, normal, contacts, hol, non, ok


@_jit
def _samples(model, part, tables, ctrl, times, ys, qprev):
    """Return the outputs of :func:`_sample` at many states, as arrays (one row each)."""
    m, n = times.shape[0], qprev.shape[0]
    Qs, Us = np.empty((m, n)), np.empty((m, n))
    inputs, normal, contacts = np.empty((m, 3)), np.empty((m, 2)), np.empty((m, 4))
    scalars = np.empty((m, 4))  # energy, forward speed, holonomic, nonholonomic residual
    good = np.ones(m, dtype=np.bool_)
    q0 = qprev.copy()
    for i in range(m):
        (q, u, inp, energy, forward, nf, cp, hol, non,
         ok) = _sample(model, part, tables, ctrl, times[i], ys[i], q0, math.nan)
        Qs[i], Us[i], inputs[i], normal[i], contacts[i] = q, u, inp, nf, cp
        scalars[i, 0], scalars[i, 1], scalars[i, 2], scalars[i, 3] = energy, forward, hol, non
        good[i] = ok
        if ok:
            q0 = q
    return Qs, Us, inputs, normal, contacts, scalars, good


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
    phi = y_new[i_phi]
    if abs(phi) > fall_lean:
        limit = fall_lean if phi > 0 else -fall_lean
        lo, hi = t, t_new
        while hi - lo > 1e-10:
            mid = 0.5 * (lo + hi)
            if (_dense(t, t_new, y, F, mid)[i_phi] - limit) * (phi - limit) > 0:
                hi = mid
            else:
                lo = mid
        t_fall = hi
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
def _rhs_repeat(model, part, tables, ctrl, t, y, qprev, count):
    """Evaluate the right-hand side ``count`` times (for :func:`rhs_cost`)."""
    total = 0.0
    for _ in range(count):
        total += _rhs(model, part, tables, ctrl, t, y, qprev.copy(), math.nan)[0][0]
    return total


# -- set-up from Python --------------------------------------------------------------
def model_tuple(eq) -> tuple:
    """Return the arrays of a :class:`.NonlinearEquations` that the compiled code reads."""
    k = eq.index
    rot_rows = np.array([row for row, _ in eq.rotations], dtype=np.int64)
    rot_tensors = np.ascontiguousarray(np.array([t for _, t in eq.rotations], dtype=float))
    motor = eq.motor_index
    idx = np.array([k.get('s', -1), k.get('theta_SR', -1), motor, k['phi_b'], k['xi_R'],
                    k['theta_R'], k['xi_F'], k['theta_F'], k['psi_b']], dtype=np.int64)
    return (bool(eq.rigid), np.ascontiguousarray(eq.p, dtype=float),
            np.array(eq.sigma, dtype=float), np.ascontiguousarray(eq.free, dtype=np.int64),
            np.ascontiguousarray(eq.dependent, dtype=np.int64),
            np.ascontiguousarray(eq.body_mass), np.ascontiguousarray(eq.gravity_force),
            rot_rows, rot_tensors, idx, np.ascontiguousarray(eq.masses, dtype=float),
            float(eq.gravity))


def partition(eq, independent) -> tuple:
    """Return (independent, dependent) speed indices as the compiled code reads them."""
    ind = np.ascontiguousarray(independent, dtype=np.int64)
    return ind, np.ascontiguousarray(eq.dependent_speeds(ind), dtype=np.int64)


def tables(inputs) -> tuple:
    """Pack three :class:`InputTable` (lean, steer, motor) for the compiled code."""
    times = np.concatenate([i.times for i in inputs])
    values = np.concatenate([i.values for i in inputs])
    offsets = np.cumsum([0] + [i.times.size for i in inputs]).astype(np.int64)
    return times, values, offsets


def rhs_cost(sim, count: int = 20000) -> float:
    """
    Return the seconds of one right-hand side of ``sim`` called from compiled code.

    What the integrator pays per stage: no Python call, no argument unboxing (a call
    from Python adds some 10-20 us of numba's dispatch for the model's arrays).
    """
    args = (sim._model, sim._part, sim._tables, sim._ctrl(), float(sim.t), sim.y,
            sim.warm_start)
    start = time.perf_counter()
    _rhs_repeat(*args, count)
    return (time.perf_counter() - start) / count


#: Seconds of a cold compilation, measured on the 2-core development machine (89-150 s
#: while other work shared it; docs/simulation.md).
COMPILE_SECONDS = 100
_announced = False


def is_compiled() -> bool:
    """Tell whether the compiled functions are in memory in this process."""
    return bool(_advance.signatures)


def is_cached() -> bool:
    """
    Tell whether numba's on-disk cache holds this module's code for these sources.

    Reads numba's cache index of :func:`_advance` (the last function :func:`compile_all`
    compiles): it is empty when the file changed since, or was never compiled.
    """
    if not _CACHE:
        return False
    try:
        return bool(_advance._cache._cache_file._load_index())
    except (AttributeError, OSError):  # numba's internals moved: assume cold
        return False


def announce_compilation(stream=None) -> bool:
    """
    Print once per process that a cold compilation starts, if it does; tell whether.

    So that a first-time user does not think the program hangs.
    """
    global _announced
    if _announced or is_compiled() or is_cached():
        return False
    _announced = True
    print(f'compiling the simulator, once, about {COMPILE_SECONDS} s (cached on disk '
          'for the next runs; `make compile` does it ahead)...',
          file=stream or sys.stderr, flush=True)
    return True


def compile_all(verbose: bool = False) -> float:
    """
    Compile (or load from the cache) every function of the compiled path; return seconds.

    Runs a short simulation of the rigid and the suspended ES2 (free, PI and ideal
    speed holds are the same compiled code).  With ``verbose``, a cold compilation is
    announced on standard error, with its time when done.
    """
    if is_compiled():
        return 0.0
    from .integrator import Simulator  # noqa: F401 (import cycle otherwise)
    from .compiled_simulator import CompiledSimulator
    from .trajectory import simulate_nonlinear
    from ..parameters import preset
    start = time.perf_counter()
    cold = announce_compilation() if verbose else False
    for changes in ({}, {'suspension.enabled': True}):
        p = preset('seat-exs-es2', **changes)
        sim = CompiledSimulator(p, 5.0)
        sim.step()
        sim.outputs(sim.t, sim.y)
        rhs_cost(sim, 1)
        simulate_nonlinear(p, 5.0, 0.05, dt=0.01, engine='compiled')
        tyres = p.updated({'tyres.model': 'linear'})  # the scipy engine's jitted terms
        simulate_nonlinear(tyres, 5.0, 0.02, dt=0.01, engine='scipy')
    elapsed = time.perf_counter() - start
    if cold:
        print(f'compiled in {elapsed:.0f} s', file=sys.stderr, flush=True)
    return elapsed
