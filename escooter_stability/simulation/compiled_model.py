"""
The equations of motion in numba: Eqs. (27)-(29) at a state, with the Newton solve.

The same generated equations as :mod:`.equations` (``_generated.py``), compiled with
numba, and the same coordinate partitioning as :mod:`.integrator`: the integrated state
is y = (x_f, u_i, z); at every evaluation the dependent coordinates x_d of Eq. (50) are
solved from C(x) = 0 by Newton's method (:func:`_solve_configuration`, warm-started at
the last evaluation, with the contact-angle prediction xi + theta = const), the
dependent speeds from D(x) x' = 0 (:func:`_basis`), and the independent accelerations
from T^T M T u_i' = T^T (Q - M w) (:func:`_evaluate`).  :func:`_rhs` is y' of the
vehicle and :func:`_variational_rhs` y' with the variational equations, the two systems
:mod:`.compiled_dop853` integrates; :mod:`.compiled_outputs` evaluates the outputs of a
state (energy, normal forces, contact points) from the same functions.

Inputs are piecewise linear in time (:class:`.InputTable`, right-continuous at a
repeated time, so a step is two points) or sinusoids (:class:`.Sinusoid`, a slalom's
forcing), packed by :func:`.compiled.tables`.  The hub motor is driven by its table, by
the PI speed controller of :class:`~.integrator.SpeedController`, or is the ideal motor
that holds theta_R'.  The model's arrays are packed by :func:`.compiled.model_tuple`.

Where the time goes, and why the code looks as it does: one right-hand side is the
generated dynamics (~3 us), two or three evaluations of the holonomic constraints in
Newton's method (~1 us each), and a few small dense solves.  Through numba, a LAPACK
call copies and allocates, so the solves are written out (:mod:`.compiled_linalg`) and
the n x n mass matrix is never formed (see :func:`_evaluate`).

Cached on disk while ``_generated.py`` and :mod:`.compiled_linalg` have the hash
:data:`SOURCES_SHA256` (:mod:`.compiled_cache`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import _generated as gen
from . import compiled_linalg as la
from .compiled_cache import sources_hash

__all__ = ['CACHED', 'SOURCES', 'SOURCES_SHA256', 'generated_functions']

#: The modules compiled into this module's functions.
SOURCES = (gen, la)
#: sha256 of :data:`SOURCES` (:func:`.sources_hash`) that this module's cache was built for.
SOURCES_SHA256 = '2dad1d5ec15d629e7e93ed08c25e62d32d08d31d1b2aae3561864dfdb97b26a5'
#: Whether numba caches this module's functions on disk (the hash agrees).
CACHED = sources_hash(SOURCES) == SOURCES_SHA256
_jit = numba.njit(cache=CACHED, nogil=True)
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
    """(lean, steer, motor): each a table plus a sinusoid (amplitude, omega, phase)."""
    tt, vv, off, harmonic = tables
    out = np.zeros(3)
    for k in range(3):
        out[k] = _input_value(tt[off[k]:off[k + 1]], vv[off[k]:off[k + 1]], t, left_at)
        if harmonic[k, 0] != 0.0:
            out[k] += harmonic[k, 0] * math.sin(harmonic[k, 1] * t + harmonic[k, 2])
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


@_jit
def _variational_rhs(model, part, tables, ctrl, qprev, cols, step, t, Y):
    """
    Return (Y', ok) of Y = (y, Phi) with Phi' = A Phi, A = df_P/dy_P by central differences.

    P = ``cols`` (rows of y); the differences of step ``step`` start their Newton
    solves of x_d at the centre's configuration, as :meth:`.Simulator.flow`'s do.
    """
    k = cols.shape[0]
    ny = Y.shape[0] - k * k
    y = Y[:ny].copy()
    out = np.zeros(Y.shape[0])
    f, ok = _rhs(model, part, tables, ctrl, t, y, qprev, math.nan)
    if not ok:
        return out, False
    out[:ny] = f
    A = np.empty((k, k))
    for j in range(k):
        yp = y.copy()
        ym = y.copy()
        yp[cols[j]] += step
        ym[cols[j]] -= step
        fp, okp = _rhs(model, part, tables, ctrl, t, yp, qprev.copy(), math.nan)
        fm, okm = _rhs(model, part, tables, ctrl, t, ym, qprev.copy(), math.nan)
        if not (okp and okm):
            return out, False
        for i in range(k):
            A[i, j] = (fp[cols[i]] - fm[cols[i]]) / (2.0 * step)
    for i in range(k):
        for c in range(k):
            s = 0.0
            for j in range(k):
                s += A[i, j] * Y[ny + j * k + c]
            out[ny + i * k + c] = s
    return out, True


@_jit
def _rhs_repeat(model, part, tables, ctrl, t, y, qprev, count):
    """Evaluate the right-hand side ``count`` times (for :func:`.compiled.rhs_cost`)."""
    total = 0.0
    for _ in range(count):
        total += _rhs(model, part, tables, ctrl, t, y, qprev.copy(), math.nan)[0][0]
    return total
