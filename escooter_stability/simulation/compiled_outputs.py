"""
The outputs of a state in numba: normal forces (Eq. 27), energy, contacts, residuals.

From the evaluations of :mod:`.compiled_model` at a state y = (x_f, u_i, z): the
Lagrange multipliers Lambda of Eq. (27) from the dependent rows of D^T Lambda = Q - M x''
(:func:`_multipliers`), whose first two are the normal contact forces -Lambda_1,
-Lambda_2 that :mod:`.compiled_dop853` checks after every step (:func:`_forces`); and
everything :meth:`.CompiledSimulator.outputs` reports of a sample (:func:`_sample`):
the coordinates and their rates, the inputs with the motor torque, the kinetic plus
potential energy, the forward speed, the contact points and the residuals of the
holonomic and nonholonomic constraints.  :func:`_samples` evaluates many states in one
call, so that sampling a run does not return to Python per sample.

Cached on disk while :mod:`.compiled_linalg` and :mod:`.compiled_model` have the hash
:data:`SOURCES_SHA256` (:mod:`.compiled_cache`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import compiled_linalg as la
from . import compiled_model
from .compiled_cache import sources_hash
from .compiled_model import _block_times, _evaluate, _inputs, _outputs, _state

__all__ = ['CACHED', 'SOURCES', 'SOURCES_SHA256']

#: The modules compiled into this module's functions.
SOURCES = (la, compiled_model)
#: sha256 of :data:`SOURCES` (:func:`.sources_hash`) that this module's cache was built for.
SOURCES_SHA256 = 'edb3544f3e1d7238a8315eeb0094bf1fcb43d6de10435e7c5f43e1b2acad1cbc'
#: Whether numba caches this module's functions on disk (the hash agrees).
CACHED = sources_hash(SOURCES) == SOURCES_SHA256
_jit = numba.njit(cache=CACHED, nogil=True)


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
