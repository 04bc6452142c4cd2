"""
The reduced linearized equations with linear tyres (issue 21, ``tyres.model: linear``).

Each tyre replaces the lateral non-slip row of its wheel (``REPLACED_CONSTRAINTS`` of
the generated module: rows v_Py, v_Qy of Eq. 14) by a force law; the rolling rows and
the holonomic constraints stay.  The partition of Eq. (50) becomes

    x_ai = (x_b, phi_b, delta[, s, theta_SR][, phi_U], y_b, psi_b),
    x_ad = (theta_R, theta_F),

and the state X = (x_ai, x_ai', x_ad, F_yR, F_yF), with a force F_y only for a tyre
with a relaxation length sigma > 0.  Per tyre, linearized on the steady forward motion
(docs/tyres.md has the definitions):

* slip velocity v_y = B_y x' + N_y x, the dropped row of B and N (the material contact
  point's velocity across the heading line); slip angle alpha = v_y / v;
* camber gamma = (d gamma / dx) x, from the generated ``camber`` rows;
* steady force F_ss = F_z (-C_alpha alpha + C_gamma gamma), F_z the normal load of
  the reference motion (minus the contact multiplier Lambda^0 of Eq. 41, so it
  includes the suspension equilibrium);
* (sigma / v) F_y' + F_y = F_ss when sigma > 0, else F_y = F_ss;
* generalized force (B_y^T - t_p S^T) F_y: the force at the contact point and the
  self-aligning moment M_z = -t_p F_y, S the generated ``aligning`` row.

The projection on the admissible velocities T is that of :class:`Partition`: the
tyre forces enter Mr x_ai'' + ... = T^T (B_y^T - t_p S^T) F_y.  A tyre without
relaxation brings a 1/v: J(v) = J_{-1} / v + J0 + v J1 + v^2 J2 (J_{-1} = 0 when both
tyres relax).  The state uses the lateral velocity of G_B across the heading,
w_yb = y_b' - v psi_b, instead of y_b' (the tyre oracle's ``lateral_block`` does the
same): then y_b and psi_b are cyclic, their eigenvalues exactly zero, and the lateral
block (phi_b, delta[, phi_U], rates, w_yb, omega_psi, forces) has no structural zero.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Dict, NamedTuple, Tuple

import numpy as np

from .tyres import linear_tyres, LinearTyre

__all__ = ['COEFFICIENTS', 'HEADING_VELOCITY', 'TyreTerms', 'tyre_terms']

#: Name of the heading-frame lateral velocity state w_yb = y_b' - v psi_b.
HEADING_VELOCITY = 'w_yb'
_WHEEL_NAMES = {'R': 'rear', 'F': 'front'}
#: The coefficients of a :class:`~.tyres.LinearTyre` (its fields but the name).
COEFFICIENTS = tuple(f.name for f in fields(LinearTyre) if f.compare)


class TyreTerms(NamedTuple):
    """
    The reduced equations with tyres: X' = (J_{-1} / v + J0 + v J1 + v^2 J2) X + G u.

    ``states`` names X; ``J`` = (J_{-1}, J0, J1, J2); ``relaxed`` the wheels ('R',
    'F') whose force is a state; ``normal_loads`` F_z (N) of the rear and front tyre;
    ``mass_matrix``, ``damping``, ``stiffness`` the projected second-order form on the
    tyre partition's x_ai (without the tyre forces); ``force_rows`` per tyre (rear,
    front) the rows (R_{-1}, R0, R1) with F_y = (R_{-1} / v + R0 + v R1) X, a state's
    unit row for a relaxed tyre (the analysis names the tyre modes by them).
    """

    states: Tuple[str, ...]
    independent: Tuple[str, ...]
    J: Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    G: np.ndarray
    relaxed: Tuple[str, ...]
    normal_loads: Tuple[float, float]
    mass_matrix: np.ndarray
    damping: Tuple[np.ndarray, np.ndarray]
    stiffness: Tuple[np.ndarray, np.ndarray]
    force_rows: Tuple[Tuple[np.ndarray, np.ndarray, np.ndarray], ...]


def tyre_terms(p, module, values, coords, Cx, B, dynamic, E, reference, base_ai, ad,
               speed_names, partition_class, tyres=None) -> TyreTerms:
    """
    Return the :class:`TyreTerms` of the parameter set ``p``.

    ``module`` is its generated module (``REPLACED_CONSTRAINTS``, ``tyre_terms_*``),
    ``values`` its inputs (``numeric_parameters``);
    ``coords``, ``Cx``, ``B`` the case's coordinates and constraint Jacobians,
    ``dynamic(v)`` its (M, C, K, N) at speed v, ``E`` the input forces, ``reference``
    the :class:`ReferenceMotion`; ``base_ai`` the nonholonomic x_ai, ``ad`` its x_ad,
    ``partition_class`` the :class:`Partition` of ``model.linearization``; ``tyres``
    {'rear': ..., 'front': ...} the coefficients (default ``linear_tyres(p)``; the
    derivatives pass complex ones, and every input may be complex: the complex step).
    """
    laws = module.REPLACED_CONSTRAINTS
    rows = [row for _, row, _ in laws.values()]
    keep = [i for i in range(B.shape[0]) if i not in rows]
    freed = tuple(dict.fromkeys(c for _, _, pairs in laws.values() for c, _ in pairs))
    freed_speeds = {c: s for _, _, pairs in laws.values() for c, s in pairs}
    ai = tuple(n for n in base_ai if n in coords) + freed
    ad_t = tuple(n for n in ad if n not in freed)
    partition = partition_class(coords, Cx, B[keep], ai, ad_t)
    n_ai, n_ad = partition.n_ai, partition.n_ad
    tag = 'suspended' if p.suspension_enabled else 'rigid'
    camber, aligning = getattr(module, f'tyre_terms_{tag}')(
        values, (reference.theta_0, reference.theta_SR0, reference.s_0, 0.0))
    tyres = linear_tyres(p) if tyres is None else tyres
    wheels = [wheel for wheel, _, _ in laws.values()]
    coefficients = [tyres[_WHEEL_NAMES[w]] for w in wheels]
    loads = tuple(-reference.multipliers[k] for k in range(len(wheels)))
    relaxed = tuple(w for w, c in zip(wheels, coefficients)
                    if c.relaxation_length.real > 0.0)

    speeds = (0.0, 1.0, -1.0)
    terms = [dynamic(v) for v in speeds]
    reduced = partition.reduce_speeds(terms[0][0], [(C, K, N[keep]) for _, C, K, N in terms])
    n_x = 2 * n_ai + n_ad
    P_i, P_d, T = partition.P[:, :n_ai], partition.P[:, n_ai:], partition.T

    def slip_rows(J, N):
        """v_y = B_y x' + N_y x as rows over X, x' = T x_ai' + P_d x_ad'."""
        J31, J33 = J[2 * n_ai:, :n_ai], J[2 * n_ai:, 2 * n_ai:]
        x_rate = np.hstack([P_d @ J31, T, P_d @ J33])
        x_map = np.hstack([P_i, np.zeros_like(P_i), P_d])
        return B[rows] @ x_rate + N[rows] @ x_map, x_map

    (V0, x_map), (Vp, _), (Vm, _) = (slip_rows(J, t[3]) for (J, *_), t in zip(reduced, terms))
    V1 = (Vp - Vm) / 2
    gamma = camber @ x_map
    (J0b, Mr, C0, K0), (Jp, _, Cp, Kp), (Jm, _, Cm, Km) = reduced
    base = (J0b, (Jp - Jm) / 2, (Jp + Jm) / 2 - J0b)
    # Generalized force per unit F_y on the x_ai equations, solved for x_ai''.
    W = B[rows].T - aligning.T * np.array([c.pneumatic_trail for c in coefficients])
    A = np.linalg.solve(Mr, T.T @ W)

    n = n_x + len(relaxed)
    dtype = np.result_type(J0b, A, V0, V1, gamma, *loads, *(
        getattr(c, name) for c in coefficients for name in COEFFICIENTS))
    J = [np.zeros((n, n), dtype) for _ in range(4)]   # powers -1, 0, 1, 2 of v
    for k in range(3):
        J[k + 1][:n_x, :n_x] = base[k]
    acc = slice(n_ai, 2 * n_ai)
    j = n_x
    force_rows = []
    for k, (wheel, tyre, f_z) in enumerate(zip(wheels, coefficients, loads)):
        slip0, slip1 = -f_z * tyre.cornering_coefficient * V0[k], \
            -f_z * tyre.cornering_coefficient * V1[k]
        camber_row = f_z * tyre.camber_coefficient * gamma[k]
        if wheel in relaxed:
            sigma = tyre.relaxation_length
            J[1][j, :n_x] = slip0 / sigma
            J[2][j, :n_x] = (slip1 + camber_row) / sigma
            J[2][j, j] = -1.0 / sigma
            J[1][acc, j] = A[:, k]
            rows_k = [np.zeros(n, dtype), np.eye(n, dtype=dtype)[j], np.zeros(n, dtype)]
            j += 1
        else:
            J[0][acc, :n_x] += np.outer(A[:, k], slip0)
            J[1][acc, :n_x] += np.outer(A[:, k], slip1 + camber_row)
            rows_k = [np.zeros(n, dtype) for _ in range(3)]
            rows_k[0][:n_x], rows_k[1][:n_x] = slip0, slip1 + camber_row
        force_rows.append(rows_k)
    G = np.zeros((n, E.shape[1]), dtype)
    G[acc] = np.linalg.solve(Mr, T.T @ E)

    # Heading frame: w_yb = y_b' - v psi_b replaces y_b' (S J S^-1, S = I - v e_w e_psi^T).
    names = ai + tuple(freed_speeds.get(c) or speed_names[c] for c in ai) + ad_t \
        + tuple('F_y' + w for w in relaxed)
    w, psi = names.index(freed_speeds['y_b']), names.index('psi_b')
    omega_psi = names.index(freed_speeds['psi_b'])
    out = [A.copy() for A in J]
    for k in range(3):                      # + v J_k[:, w] in the psi column
        out[k + 1][:, psi] += J[k][:, w]
    out[2][w, omega_psi] -= 1.0             # - v (row psi of J0) in the w row
    for rows_k in force_rows:               # a row r becomes r S^-1: + v r[w] at psi
        rows_k[1][psi] += rows_k[0][w]
        rows_k[2][psi] += rows_k[1][w]
    scale = max(float(np.max(np.abs(A))) for A in J) or 1.0
    if float(np.max(np.abs(J[3][:, w]))) > 1e-12 * scale:
        raise ValueError("the heading-frame state needs J2 free of the y_b' column")
    states = tuple(HEADING_VELOCITY if i == w else name for i, name in enumerate(names))
    return TyreTerms(states=states, independent=ai, J=tuple(out), G=G, relaxed=relaxed,
                     normal_loads=loads, mass_matrix=Mr, damping=(C0, (Cp - Cm) / 2),
                     stiffness=(K0, (Kp + Km) / 2 - K0),
                     force_rows=tuple(tuple(r) for r in force_rows))


def normal_loads(terms: TyreTerms) -> Dict[str, float]:
    """Return {'rear': F_z, 'front': F_z} (N) of :class:`TyreTerms`."""
    return dict(zip(('rear', 'front'), terms.normal_loads))
