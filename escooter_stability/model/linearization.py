"""
Reference motion and reduced linearized equations (Sect. 3, App. B).

Runtime path: evaluates the generated numeric terms (``_generated.py``) and reduces
the linearized index-3 DAE by the coordinate partition of Eq. (50):

    x_ai = (x_b, phi_b, delta, s, theta_SR)   independent coordinates,
    x_ad = (y_b, psi_b, theta_R, theta_F)     coordinates with dependent velocities,
    x_d  = (z_b, theta_b, xi_R, xi_F, eta_R, eta_F)   dependent coordinates,

to the first-order system X' = J X + G u of Eqs. (53)-(54), X = (x_ai, x_ai', x_ad),
with the inputs u = (T_phi, T_delta), the lean and steer torques.  The
multipliers are eliminated by projecting on the admissible velocities T, with
D T = 0 (the same reduction as the partition approach of the paper's Ref. [43]).
In the rigid case s and theta_SR are not coordinates and J is 10 x 10.

J is exactly quadratic in the speed v (the reference configuration does not depend
on v), so a model keeps J(v) = J0 + v J1 + v^2 J2 and evaluates it in microseconds.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import operator
from typing import Dict, Tuple

import numpy as np

from . import _generated as gen
from . import _generated_upper_body as gen_upper
from .linear_tyres import HEADING_VELOCITY, tyre_terms
from ..parameters import ScooterParameters

__all__ = ['AD_COORDINATES', 'AI_COORDINATES', 'INPUTS', 'LinearizedModel', 'ModelError',
           'RIGID_STATES', 'ReferenceMotion', 'SPEED_NAMES', 'SUSPENDED_STATES',
           'generated_case', 'numeric_parameters', 'reduce_linearized', 'reference_motion']

#: x_ai of Eq. (50), then the coordinates of the added bodies (derivation.ADDED_BODIES:
#: the upper body's lean phi_U), present only in the variant that has them.
_BASE_AI = ('x_b', 'phi_b', 'delta', 's', 'theta_SR')
AI_COORDINATES = _BASE_AI + gen_upper.ADDED_COORDINATES
AD_COORDINATES = ('y_b', 'psi_b', 'theta_R', 'theta_F')
_D = ('z_b', 'theta_b', 'xi_R', 'xi_F', 'eta_R', 'eta_F')
SPEED_NAMES = {'x_b': 'v_xb', 'phi_b': 'omega_phi', 'delta': 'omega_delta', 's': 'v_s',
               'theta_SR': 'omega_theta_SR', **gen_upper.ADDED_SPEEDS}


def _states(ai):
    ai = tuple(ai)
    return ai + tuple(SPEED_NAMES[n] for n in ai) + AD_COORDINATES


#: State names X = (x_ai, x_ai', x_ad) of Eqs. (53)-(55), in order, with suspensions.
SUSPENDED_STATES = _states(_BASE_AI)
#: State names of the rigid model (no s, theta_SR and their rates).
RIGID_STATES = _states(n for n in _BASE_AI if n not in ('s', 'theta_SR'))
#: Input names u = (T_phi, T_delta), the columns of ``LinearizedModel.input_matrix()``.
INPUTS = gen.INPUTS


_IN_GENERATED_ORDER = operator.itemgetter(*gen.PARAMETERS)
_IN_UPPER_BODY_ORDER = operator.itemgetter(*gen_upper.PARAMETERS)


class ModelError(ValueError):
    """The parameters admit no steady forward motion (e.g. no equilibrium)."""


_AT_REST = ('J(v) at v = 0 is not defined with tyres.model linear and a relaxation_length '
            'of 0 (the slip angle is v_y / v); use v != 0 or relaxation_length > 0')


def numeric_parameters(p: ScooterParameters) -> Tuple[float, ...]:
    """
    Return the inputs of the generated code, in ``_generated.PARAMETERS`` order.

    With an upper body (``upper_body.mass`` > 0) in ``_generated_upper_body.PARAMETERS``
    order: the same, then U's (:func:`generated_module` selects the module).

    Given :class:`~escooter_stability.model.parameter_columns.ParameterColumns` instead of one
    set, each input is an array over those sets (or a float that all of them share).
    """
    g, rw, fw = p.geometry, p.rear_wheel, p.front_wheel
    masses = p.body_masses()
    ib, ih = p.rear_body.inertia, p.scaled_handlebar_inertia()
    values = {
        'm_B': masses['B'], 'm_H': masses['H'], 'm_SR': masses['SR'], 'm_SF': masses['SF'],
        'm_R': p.rear_wheel_mass, 'm_F': p.front_wheel_mass,
        'IB_xx': ib[0], 'IB_yy': ib[1], 'IB_zz': ib[2], 'IB_xz': ib[3],
        'IH_xx': ih[0], 'IH_yy': ih[1], 'IH_zz': ih[2], 'IH_xz': ih[3],
        'IR_ax': rw.inertia_axial, 'IR_sp': rw.inertia_spin,
        'IF_ax': fw.inertia_axial, 'IF_sp': fw.inertia_spin,
        'x_B': p.rear_body.com[0], 'z_B': p.rear_body.com[1],
        'd': p.rear_suspension_arm_length, 'e': p.front_suspension_com_offset,
        'x_I': g.x_I, 'b': g.b, 'p_H': g.handlebar_axis_offset, 'f_o': g.fork_offset,
        'nu': p.steer_axis_tilt,
        'rho_R': rw.major_radius, 'a_R': rw.tube_radius,
        'kappa_R': rw.profile_curvature_ratio,
        'rho_F': fw.major_radius, 'a_F': fw.tube_radius,
        'kappa_F': fw.profile_curvature_ratio,
        'k_r': p.rear_suspension_stiffness, 'k_f': p.front_suspension_stiffness,
        'd_r': p.rear_suspension_damping, 'd_f': p.front_suspension_damping,
        's_star': g.spring_natural_length, 'g': p.gravity,
        'k_a': p.arms_stiffness, 'c_a': p.arms_damping,
    }
    if not p.has_upper_body:
        return _IN_GENERATED_ORDER(values)
    u = p.upper_body
    iu, (x_U, z_U), (x_J, z_J) = u.inertia, u.com, u.joint
    values.update({
        'm_U': u.mass, 'IU_xx': iu[0], 'IU_yy': iu[1], 'IU_zz': iu[2],
        'IU_xz': iu[3], 'x_U': x_U, 'z_U': z_U, 'x_J': x_J, 'z_J': z_J,
        'k_U': p.upper_body_stiffness, 'c_U': p.upper_body_damping})
    return _IN_UPPER_BODY_ORDER(values)


@dataclass(frozen=True)
class ReferenceMotion:
    """
    Constants of the steady forward motion, Eqs. (33), (37)-(43).

    ``multipliers`` are the 10 Lagrange multipliers Lambda^0 (6 holonomic, then 4
    nonholonomic); only the first two, the contact normal forces, are nonzero (Eq. 41).
    ``residual`` is the norm of D^T Lambda^0 + F(x^0): zero on an equilibrium.
    """

    theta_0: float
    theta_SR0: float
    s_0: float
    z_0: float
    zeta_R: float
    zeta_F: float
    multipliers: Tuple[float, ...]
    residual: float


def generated_module(p: ScooterParameters):
    """Return the generated module of ``p``'s variant: the paper's, or with U."""
    return gen_upper if p.has_upper_body else gen


def generated_case(p: ScooterParameters):
    """Return (coordinates, constraint, dynamic, input terms) of ``p``'s generated case."""
    module = generated_module(p)
    if p.suspension_enabled:
        return module.SUSPENDED_COORDINATES, module.constraint_terms_suspended, \
            module.dynamic_terms_suspended, module.input_terms_suspended
    return (module.RIGID_COORDINATES, module.constraint_terms_rigid,
            module.dynamic_terms_rigid, module.input_terms_rigid)


def _equilibrium(p: ScooterParameters, values: Tuple[float, ...]):
    """Solve f_3 = f_4 = 0 (Eqs. 44-45) as the stationary potential energy."""
    equilibrium_terms = generated_module(p).equilibrium_terms
    th = np.zeros(2)
    for _ in range(50):
        _, grad, hess = equilibrium_terms(values, th)
        try:
            step = np.linalg.solve(hess, grad[:, 0])
        except np.linalg.LinAlgError:
            break
        th = th - step
        if not np.all(np.isfinite(th)) or np.max(np.abs(th)) > 1.0:
            break
        if np.max(np.abs(step)) < 1e-14:
            config, grad, hess = equilibrium_terms(values, th)
            if np.all(np.linalg.eigvalsh(hess) > 0) and config[1, 0] > 0:
                return th, config[:, 0]
            break
    raise ModelError(
        'no equilibrium of the suspensions: the springs cannot carry the load '
        f'(rear_suspension.stiffness = {p.rear_suspension_stiffness:g} N m/rad, '
        f'front_suspension.stiffness = {p.front_suspension_stiffness:g} N/m); '
        'use stiffer springs or suspension.enabled = false')


def reference_motion(p: ScooterParameters) -> ReferenceMotion:
    """Return the steady forward motion of the parameter set ``p``."""
    return _build(p)[0]


def _build(p: ScooterParameters):
    values = numeric_parameters(p)
    coords, constraint_terms, dynamic_terms, input_terms = generated_case(p)
    x_B, z_B = p.rear_body.com
    if p.suspension_enabled:
        (theta_0, theta_SR0), (z_0, s_0) = _equilibrium(p, values)
    else:  # Eq. (46)
        theta_0, theta_SR0, z_0, s_0 = 0.0, 0.0, z_B, p.geometry.spring_natural_length
    ref = (theta_0, theta_SR0, s_0, 0.0)
    F0, Cx, B = constraint_terms(values, ref)
    D = np.vstack([Cx, B])
    lam, *_ = np.linalg.lstsq(D.T, -F0[:, 0], rcond=None)
    residual = float(np.linalg.norm(D.T @ lam + F0[:, 0]))
    # Force resolution: the weight, and what the springs make of a rounding error in s_0.
    tolerance = 1e-8 * p.total_mass * max(p.gravity, 1.0)
    if p.suspension_enabled:
        tolerance += 1e-12 * (p.front_suspension_stiffness * s_0 + p.rear_suspension_stiffness)
    if residual > tolerance:
        raise ModelError(f'the reference motion is not an equilibrium (residual '
                         f'{residual:.3g} N); the geometry is inconsistent')
    reference = ReferenceMotion(
        theta_0=float(theta_0), theta_SR0=float(theta_SR0), s_0=float(s_0), z_0=float(z_0),
        zeta_R=math.pi / 2 - theta_0 - theta_SR0,
        zeta_F=p.steer_axis_tilt + math.pi / 2 - theta_0,
        multipliers=tuple(float(x) for x in lam), residual=residual)
    return reference, values, coords, Cx, B, dynamic_terms, input_terms(values, ref)


def _tr(A):
    return np.swapaxes(A, -1, -2)


class Partition:
    """
    Coordinate partition of Eq. (50) on the reference motion.

    Built from the constraint Jacobians, which do not depend on the speed: the
    holonomic map x~ = P x~_a, J32 of Eq. (52) and the admissible velocities T
    (D T = 0) that eliminate the multipliers.  Every array may carry leading batch
    axes (a stack of parameter sets) and be complex (complex-step derivatives).
    """

    def __init__(self, coords, Cx, B, ai_coordinates=AI_COORDINATES,
                 ad_coordinates=AD_COORDINATES):
        # Other partitions: the tyres' (model.linear_tyres) frees the rates of y_b, psi_b.
        index = {name: i for i, name in enumerate(coords)}
        ai = [n for n in ai_coordinates if n in index]
        self.n_ai, self.n_ad = len(ai), len(ad_coordinates)
        a_idx = [index[n] for n in ai + list(ad_coordinates)]
        d_idx = [index[n] for n in _D]
        batch = np.broadcast_shapes(Cx.shape[:-2], B.shape[:-2])
        P = np.zeros(batch + (len(coords), len(a_idx)), dtype=np.result_type(Cx, B))
        P[..., a_idx, np.arange(len(a_idx))] = 1.0
        P[..., d_idx, :] = -np.linalg.solve(Cx[..., d_idx], Cx[..., a_idx])
        BP = B @ P
        self.B_ad_inv = np.linalg.inv(BP[..., self.n_ai:])
        self.J32 = -self.B_ad_inv @ BP[..., :self.n_ai]
        self.P = P
        eye = np.broadcast_to(np.eye(self.n_ai), self.J32.shape[:-2] + (self.n_ai,) * 2)
        self.T = P @ np.concatenate([eye, self.J32], axis=-2)

    def reduce(self, M, C, K, N):
        """
        Return (J, Mr, Cr, Kr) for M x'' + C x' + K x + D^T Lambda~ = 0, B x' + N x = 0.

        K includes d(C_x^T Lambda^0)/dx.  Mr x_ai'' + Cr x_ai' + Kr x_ai + (x_ad terms)
        = 0 is the projected second-order form on the independent coordinates.
        """
        return self.reduce_speeds(M, [(C, K, N)])[0]

    def reduce_speeds(self, M, terms):
        """
        Return [(J, Mr, Cr, Kr), ...] of :meth:`reduce` for each (C, K, N) of ``terms``.

        The terms of several speeds share the mass matrix M (on the reference motion it
        does not depend on the speed), so its projection Mr and the factorization that
        solves for x_ai'' are done once.
        """
        n_ai, P, T, J32 = self.n_ai, self.P, self.T, self.J32
        TM = _tr(T) @ M
        Mi, Md = TM @ P[..., :n_ai], TM @ P[..., n_ai:]
        Mr = Mi + Md @ J32
        parts = []
        for C, K, N in terms:
            NP = N @ P
            # x_ad' = J31 x_ai + J32 x_ai' + J33 x_ad (Eq. 52).
            J31, J33 = -self.B_ad_inv @ NP[..., :n_ai], -self.B_ad_inv @ NP[..., n_ai:]
            TC, TK = _tr(T) @ C, _tr(T) @ K
            Ci, Cd = TC @ P[..., :n_ai], TC @ P[..., n_ai:]
            Ki, Kd = TK @ P[..., :n_ai], TK @ P[..., n_ai:]
            # x_ad'' follows from differentiating Eq. (52).
            Cr = Md @ (J31 + J33 @ J32) + Ci + Cd @ J32
            Kr = Md @ J33 @ J31 + Cd @ J31 + Ki
            Kad = Md @ J33 @ J33 + Cd @ J33 + Kd
            parts.append((J31, J33, Cr, Kr, Kad))
        n = 2 * n_ai + self.n_ad  # also the columns of [Kr, Cr, Kad]
        rows = -np.linalg.solve(Mr, np.concatenate(
            [np.concatenate([Kr, Cr, Kad], -1) for _, _, Cr, Kr, Kad in parts], -1))
        out = []
        for k, (J31, J33, Cr, Kr, Kad) in enumerate(parts):
            J = np.zeros(Mr.shape[:-2] + (n, n), dtype=rows.dtype)
            J[..., :n_ai, n_ai:2 * n_ai] = np.eye(n_ai)
            J[..., n_ai:2 * n_ai, :] = rows[..., k * n:(k + 1) * n]
            J[..., 2 * n_ai:, :] = np.concatenate([J31, J32, J33], axis=-1)
            out.append((J, Mr, Cr, Kr))
        return out

    def input_matrix(self, Mr, E):
        """
        Return G of X' = J X + G u for the input forces E u on the right-hand side.

        The same projection as :meth:`reduce`: T^T E u enters the equations of x_ai,
        Mr x_ai'' + ... = T^T E u; the kinematic rows of x_ad have no input.
        """
        n_ai = self.n_ai
        G = np.zeros((2 * n_ai + self.n_ad, E.shape[1]))
        G[n_ai:2 * n_ai] = np.linalg.solve(Mr, self.T.T @ E)
        return G


def reduce_linearized(coords, M, C, K, Cx, B, N):
    """
    Reduce the linearized DAE to X' = J X by the partition of Eq. (50).

    Inputs are the linearized terms on the reference motion, in the coordinate order
    ``coords``: M x'' + C x' + K x + D^T Lambda~ = 0 (K including d(C_x^T Lambda^0)/dx),
    Cx x = 0 and B x' + N x = 0.  Returns (J, Mr, Cr, Kr), see :meth:`Partition.reduce`.
    """
    return Partition(coords, Cx, B).reduce(M, C, K, N)


#: Why finite parameters give no model: J(v) or its inputs left double precision.
_OVERFLOW = ('the parameters overflow double precision (J(v) is not finite): are their '
             'magnitudes physical?')


class LinearizedModel:
    """
    Reduced linearized equations of one parameter set, X' = J(v) X + G u (Eqs. 53-68).

    Build once per parameter set (well under a millisecond); ``jacobian(v)`` then costs
    a few microseconds.  ``states`` names the state vector in the order of Eqs. (55)-(68)
    (:data:`SUSPENDED_STATES` or :data:`RIGID_STATES`), ``inputs`` the inputs u
    (:data:`INPUTS`).
    """

    def __init__(self, parameters: ScooterParameters):
        self.parameters = parameters
        try:
            (self.reference, values, coords, Cx, B,
             dynamic_terms, E) = _build(parameters)
        except OverflowError:  # math's float operations on 1e300 m wheels and the like
            raise ModelError(_OVERFLOW) from None
        #: J_{-1} of a tyre without relaxation (``tyres.model: linear``), else None.
        self.J_inverse = None
        self.tyres = None
        if parameters.tyres_model != 'nonholonomic':  # a magic formula: its slope at 0
            self._init_tyres(values, coords, Cx, B, dynamic_terms, E)
            self._check_finite()
            return
        ai = [n for n in AI_COORDINATES if n in coords]
        self.coordinates = coords
        self.independent = tuple(ai)
        self.states = _states(ai)
        self.inputs = INPUTS
        lam = self.reference.multipliers[:6]
        theta = (self.reference.theta_0, self.reference.theta_SR0, self.reference.s_0)
        partition = Partition(coords, Cx, B)
        terms = [dynamic_terms(values, theta + (v,), lam) for v in (0.0, 1.0, -1.0)]
        (J0, M0, C0, K0), (Jp, _, Cp, Kp), (Jm, _, Cm, Km) = partition.reduce_speeds(
            terms[0][0], [t[1:] for t in terms])
        self.J0, self.J1, self.J2 = J0, (Jp - Jm) / 2, (Jp + Jm) / 2 - J0
        # Projected second-order form Mr x'' + Cr(v) x' + Kr(v) x = 0 on x_ai.
        self.mass_matrix = M0
        self._G = partition.input_matrix(M0, E)
        self._G.setflags(write=False)
        self.damping_matrices = (C0, (Cp - Cm) / 2)
        self.stiffness_matrices = (K0, (Kp + Km) / 2 - K0)
        i_lat = [ai.index('phi_b'), ai.index('delta')]
        # The lateral block: lean and steer, then the added bodies' coordinates (the
        # upper body's lean phi_U), then their rates.
        lateral = ('phi_b', 'delta') + tuple(n for n in ai if n in gen_upper.ADDED_COORDINATES)
        self.lateral_indices = tuple(self.states.index(n) for n in (
            lateral + tuple(SPEED_NAMES[n] for n in lateral)))
        self.suspension_indices = tuple(self.states.index(n) for n in (
            's', 'theta_SR', 'v_s', 'omega_theta_SR')) if 's' in ai else ()
        self.trivial_indices = tuple(i for i in range(len(self.states)) if i not in
                                     self.lateral_indices + self.suspension_indices)
        self._i_lat = i_lat
        self._check_finite()

    def _check_finite(self):
        """Refuse finite parameters whose J(v) or G left double precision (1e308 kg)."""
        parts = (self.J0, self.J1, self.J2, self._G) + (
            () if self.J_inverse is None else (self.J_inverse,))
        if not all(np.all(np.isfinite(a)) for a in parts):
            raise ModelError(_OVERFLOW)

    def _init_tyres(self, values, coords, Cx, B, dynamic_terms, E):
        """Build J(v) with linear tyres (:mod:`.linear_tyres`)."""
        lam = self.reference.multipliers[:6]
        theta = (self.reference.theta_0, self.reference.theta_SR0, self.reference.s_0)
        terms = tyre_terms(
            self.parameters, generated_module(self.parameters), values, coords, Cx, B,
            lambda v: dynamic_terms(values, theta + (v,), lam), E, self.reference,
            AI_COORDINATES, AD_COORDINATES, SPEED_NAMES, Partition)
        self.tyres = terms
        self.coordinates = coords
        self.independent = terms.independent
        self.states = terms.states
        self.inputs = INPUTS
        J_inverse, self.J0, self.J1, self.J2 = terms.J
        self.J_inverse = J_inverse if np.any(J_inverse) else None
        self.mass_matrix = terms.mass_matrix
        self._G = terms.G
        self._G.setflags(write=False)
        self.damping_matrices = terms.damping
        self.stiffness_matrices = terms.stiffness
        added = tuple(n for n in self.independent if n in gen_upper.ADDED_COORDINATES)
        lateral = ('phi_b', 'delta') + added
        lateral = (lateral + tuple(SPEED_NAMES[n] for n in lateral)
                   + (HEADING_VELOCITY, 'omega_psi')
                   + tuple(n for n in self.states if n.startswith('F_y')))
        self.lateral_indices = tuple(self.states.index(n) for n in lateral)
        self.suspension_indices = tuple(self.states.index(n) for n in (
            's', 'theta_SR', 'v_s', 'omega_theta_SR')) if 's' in self.independent else ()
        self.trivial_indices = tuple(i for i in range(len(self.states)) if i not in
                                     self.lateral_indices + self.suspension_indices)
        self._i_lat = [self.independent.index('phi_b'), self.independent.index('delta')]

    @property
    def size(self) -> int:
        """Return the number of states (14 with suspensions, 10 rigid)."""
        return len(self.states)

    def jacobian(self, v: float) -> np.ndarray:
        """
        Return J(v) of Eq. (54) at forward speed ``v`` (m/s).

        With linear tyres without relaxation J(v) has a term J_{-1} / v (the slip angle
        alpha = v_y / v), and v = 0 is refused.
        """
        if self.J_inverse is None:
            return self.J0 + v * self.J1 + (v * v) * self.J2
        if v == 0.0:
            raise ModelError(_AT_REST)
        return self.J_inverse / v + self.J0 + v * self.J1 + (v * v) * self.J2

    def input_matrix(self) -> np.ndarray:
        """
        Return G (n x 2) of X' = J(v) X + G u, u = (T_phi, T_delta) in N m.

        The columns are the lean torque and the steer torque (:data:`INPUTS`), the
        generalized forces conjugate to phi_b and delta; G does not depend on the speed.
        """
        return self._G.copy()

    def jacobians(self, speeds) -> np.ndarray:
        """Return J at every speed of ``speeds`` as an array (len(speeds), n, n)."""
        v = np.asarray(speeds, dtype=float)[:, None, None]
        if self.J_inverse is None:
            return self.J0 + v * self.J1 + (v * v) * self.J2
        if np.any(v == 0.0):
            raise ModelError(_AT_REST)
        return self.J_inverse / v + self.J0 + v * self.J1 + (v * v) * self.J2

    def lean_steer_matrices(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """
        Return Meijaard's M, C1, K0, K2 (Eq. 69) of the lean/steer equations.

        In Meijaard et al.'s sign convention (lean and steer to the right positive),
        for comparison with bicycle tooling; here the steer angle delta turns left.
        """
        if self.tyres is not None:
            raise ModelError("Meijaard's M, C1, K0, K2 are the nonholonomic model's; "
                             'tyres.model linear has no such form')
        sel = np.ix_(self._i_lat, self._i_lat)
        flip = np.diag([1.0, -1.0])
        M = self.mass_matrix[sel]
        C1 = self.damping_matrices[1][sel]
        K0 = self.stiffness_matrices[0][sel] / self.parameters.gravity
        K2 = self.stiffness_matrices[1][sel]
        return tuple(flip @ A @ flip for A in (M, C1, K0, K2))

    def coefficients(self) -> Dict[str, float]:
        """
        Return rho_1..rho_22 and gamma_1..gamma_12 of Eqs. (60)-(68).

        Coefficients of states the rigid model does not have are omitted; they are the
        nonholonomic model's (refused with ``tyres.model: linear``).
        """
        if self.tyres is not None:
            raise ModelError('rho_k and gamma_k (Eqs. 60-68) are the nonholonomic '
                             "model's; tyres.model linear has other states")
        s = {name: i for i, name in enumerate(self.states)}
        J0, J1, J2 = self.J0, self.J1, self.J2
        table = [
            ('v_xb', [('s', 0), ('theta_SR', 0), ('v_s', 0), ('omega_theta_SR', 0)]),
            ('omega_phi', [('phi_b', 0), ('delta', 0), ('delta', 2), ('omega_phi', 1),
                           ('omega_delta', 1)]),
            ('omega_delta', [('phi_b', 0), ('delta', 0), ('delta', 2), ('omega_phi', 1),
                             ('omega_delta', 1)]),
            ('v_s', [('s', 0), ('theta_SR', 0), ('v_s', 0), ('omega_theta_SR', 0)]),
            ('omega_theta_SR', [('s', 0), ('theta_SR', 0), ('v_s', 0),
                                ('omega_theta_SR', 0)]),
        ]
        gammas = [
            ('y_b', [('delta', 1), ('omega_phi', 0), ('omega_delta', 0), ('psi_b', 1)]),
            ('psi_b', [('delta', 1), ('omega_delta', 0)]),
            ('theta_R', [('v_xb', 0), ('v_s', 0), ('omega_theta_SR', 0)]),
            ('theta_F', [('v_xb', 0), ('v_s', 0), ('omega_theta_SR', 0)]),
        ]
        out = {}
        for prefix, rows in (('rho', table), ('gamma', gammas)):
            k = 0
            for row, cols in rows:
                for col, power in cols:
                    k += 1
                    if row in s and col in s:
                        out[f'{prefix}_{k}'] = float((J0, J1, J2)[power][s[row], s[col]])
        return out
