"""
Tyre forces in the nonlinear equations (issue 21): the lateral constraints replaced.

With ``tyres.model`` linear or magic-formula the lateral non-slip rows v_Py, v_Qy of
Eq. (14) (``derivation.REPLACED_CONSTRAINTS``) leave the velocity constraints; what
stays per wheel is the rolling row t . v_P = 0 and the contact constraints C(x) = 0.
Per wheel, from the generated ``tyres_<case>`` (axis a = R_wheel e_y, the Jacobians of
the wheel's angular velocity omega and of the contact point r_P) and B:

* heading t = a x n / |a x n| and lateral direction l = n x t, n = e_z the ground
  normal: with h = |(a_x, a_y)|, t = (a_y, -a_x) / h and l = (a_x, a_y) / h;
* slip velocity v_y = l . B_P x' of the material contact point, rolling speed
  v_x = t . (d r_P / dx) x' of the geometric one, slip angle alpha = atan(v_y / |v_x|);
* camber gamma = asin(-a_z);
* the rolling row t . B_P x' = 0, whose rate adds t . d(B_P x')/dx x' + psi_w' v_y to
  the constraint bias (t' = psi_w' l, psi_w' = (a_x a_y' - a_y a_x') / h^2 the heading
  rate, a' = omega x a);
* generalized force (l . B_P)^T F_y + (n . d omega / dx')^T M_z with M_z = -t_p F_y.

The normal load F_z is that of the reference motion (Eq. 41's contact multiplier, with
the suspension equilibrium), as in the linear analysis (``model.linear_tyres``), so that
a small motion of the simulator linearizes to the same J(v).  A tyre with relaxation
length sigma > 0 has its force as a state, F_y' = (|v_x| / sigma) (F_ss - F_y); without,
F_y = F_ss.
"""

from __future__ import annotations

import copy
from typing import NamedTuple, Tuple

import numpy as np

from ..model._generated import REPLACED_CONSTRAINTS
from ..model.tyres import slip_angle, tyre_laws

__all__ = ['FREED_SPEEDS', 'TyreContact', 'TyreKinematics', 'WHEELS']

#: The wheels with a tyre, in the order of the generated ``tyres_<case>`` rows.
WHEELS = ('rear', 'front')
#: The coordinates whose rates the tyres make independent, with the speeds' names
#: (``derivation.ReplacedConstraint.freed``): {'y_b': 'v_yb', 'psi_b': 'omega_psi'}.
FREED_SPEEDS = dict(pair for _, _, pairs in REPLACED_CONSTRAINTS.values() for pair in pairs)


class TyreKinematics(NamedTuple):
    """
    The tyre quantities of one state: per wheel (rear, front) arrays of 2.

    ``heading`` (2 x 2) the unit t of each wheel in the ground plane; ``lateral_rows``
    (2 x n) l . B_P; ``spin_rows`` (2 x n) n . d omega / dx'; ``slip_velocity`` v_y,
    ``rolling_speed`` v_x, ``slip_angle`` alpha, ``camber`` gamma, ``heading_rate``
    psi_w'.
    """

    heading: np.ndarray
    lateral_rows: np.ndarray
    spin_rows: np.ndarray
    slip_velocity: np.ndarray
    rolling_speed: np.ndarray
    slip_angle: np.ndarray
    camber: np.ndarray
    heading_rate: np.ndarray


class TyreContact:
    """
    The tyres of one parameter set in the nonlinear equations (see the module docstring).

    Parameters
    ----------
    parameters : ScooterParameters
        A set with ``tyres.model`` linear or magic-formula.
    tyres : callable
        Its generated ``tyres_<case>(q, p, sig)``.
    values, sigma
        The generated code's parameters and cross-section ratios.
    normal_loads : (float, float)
        F_z (N) of the rear and front tyre on the reference motion.

    """

    def __init__(self, parameters, tyres, values, sigma, normal_loads):
        laws = tyre_laws(parameters)
        self.laws = tuple(laws[w] for w in WHEELS)
        self.model = parameters.tyres_model
        self._tyres, self._values, self._sigma = tyres, values, sigma
        self.normal_loads = tuple(float(f) for f in normal_loads)
        #: Indices (0 rear, 1 front) of the tyres whose force is a state (sigma > 0).
        self.relaxed = tuple(k for k, law in enumerate(self.laws)
                             if law.relaxation_length > 0.0)
        self.force_names = tuple('F_y' + 'RF'[k] for k in self.relaxed)
        self._trails = np.array([law.pneumatic_trail for law in self.laws])
        self._cache = (None, None)

    def _geometry(self, q):
        # The constraint rows and the forces of one evaluation share q: compute once.
        key = q.tobytes()
        if self._cache[0] == key:
            return self._cache[1]
        axes, omega, contacts = self._tyres(q, self._values, self._sigma)
        a = axes[:, 0].reshape(2, 3)
        h = np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2)  # complex-safe (the turns' complex step)
        heading = np.column_stack([a[:, 1], -a[:, 0]]) / h[:, None]
        lateral = a[:, :2] / h[:, None]
        self._cache = (key, (a, h, heading, lateral, omega, contacts))
        return self._cache[1]

    def with_loads(self, normal_loads, tyres=None) -> 'TyreContact':
        """
        Return a copy with the normal loads F_z (N) and, if given, the generated terms.

        The steady turns hold the tyres at the turn's own loads (the cornering
        coefficient follows the load) and evaluate them with complex-safe code.
        """
        other = copy.copy(self)
        other.normal_loads = tuple(normal_loads)
        if tyres is not None:
            other._tyres = tyres
        other._cache = (None, None)
        return other

    def rolling_rows(self, q, B) -> np.ndarray:
        """Return the rolling rows t . B_P (2 x n) that replace the four rows of B."""
        heading = self._geometry(q)[2]
        return np.vstack([heading[0] @ B[0:2], heading[1] @ B[2:4]])

    def kinematics(self, q, u, B) -> TyreKinematics:
        """Return the :class:`TyreKinematics` at the state (q, u), B the rows of Eq. (14)."""
        a, h, heading, lateral, omega, contacts = self._geometry(q)
        lateral_rows = np.vstack([lateral[0] @ B[0:2], lateral[1] @ B[2:4]])
        slip = lateral_rows @ u
        contact_velocity = contacts @ u
        rolling = np.array([heading[0] @ contact_velocity[0:2],
                            heading[1] @ contact_velocity[3:5]])
        w = (omega @ u).reshape(2, 3)
        # (a x a')_z of a' = w x a: the heading rate psi_w' times h^2.
        a_rate_x = w[:, 1] * a[:, 2] - w[:, 2] * a[:, 1]
        a_rate_y = w[:, 2] * a[:, 0] - w[:, 0] * a[:, 2]
        heading_rate = (a[:, 0] * a_rate_y - a[:, 1] * a_rate_x) / h ** 2
        if np.iscomplexobj(slip) or np.iscomplexobj(rolling):
            alpha = np.arctan(slip / rolling)  # the same for v_x > 0, and complex-safe
        else:
            alpha = slip_angle(slip, rolling)
        return TyreKinematics(
            heading=heading, lateral_rows=lateral_rows, spin_rows=omega[[2, 5]],
            slip_velocity=slip, rolling_speed=rolling, slip_angle=alpha,
            camber=np.arcsin(-a[:, 2]), heading_rate=heading_rate)

    def constraint_bias(self, kin: TyreKinematics, gamma) -> np.ndarray:
        """Return d(D x')/dx x' of [C_x; rolling rows] from the generated one of [C_x; B]."""
        rolling = np.array([kin.heading[0] @ gamma[6:8], kin.heading[1] @ gamma[8:10]])
        return np.concatenate([gamma[:6], rolling + kin.heading_rate * kin.slip_velocity])

    def steady_forces(self, kin: TyreKinematics) -> np.ndarray:
        """Return F_ss (N) of both tyres at their slip and camber."""
        return np.array([law.steady_force(alpha, gamma, f_z) for law, alpha, gamma, f_z in
                         zip(self.laws, kin.slip_angle, kin.camber, self.normal_loads)])

    def forces(self, kin: TyreKinematics, states) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return (F_y, F_y' of the relaxed tyres): the states' forces, F_ss for the others.

        ``states`` are the forces of :attr:`relaxed`, in order; None is the steady
        state (every F_y = F_ss).
        """
        steady = self.steady_forces(kin)
        if states is None:  # steady state: every force at F_ss, no rate
            return steady, np.zeros(len(self.relaxed), dtype=steady.dtype)
        force = steady.copy()
        complex_ = np.iscomplexobj(steady) or np.iscomplexobj(states)
        rates = np.empty(len(self.relaxed), dtype=complex if complex_ else float)
        for j, k in enumerate(self.relaxed):
            force[k] = states[j]
            rates[j] = self.laws[k].force_rate(states[j], steady[k], abs(kin.rolling_speed[k]))
        return force, rates

    def generalized_force(self, kin: TyreKinematics, force) -> np.ndarray:
        """Return (l . B_P)^T F_y + (n . d omega / dx')^T (-t_p F_y) of both tyres (n)."""
        return kin.lateral_rows.T @ force - kin.spin_rows.T @ (self._trails * force)

    def power(self, kin: TyreKinematics, force, u) -> float:
        """Return the tyres' power F_y v_y + M_z omega_z (W) at the rates u."""
        return float(force @ kin.slip_velocity - (self._trails * force) @ (kin.spin_rows @ u))
