"""
Reduced equations of steady turning: the nonlinear model seen from the rotating frame.

The nonlinear equations, Eqs. (27)-(29), do not depend on x_b, y_b, the heading psi_b
or the wheel angles theta_R, theta_F (only on theta + xi of each wheel).  Rotating and
translating a state so that psi_b = x_b = y_b = theta_R = theta_F = 0 therefore leaves
the reduced state

    Z = (x_s, w, x_s'),    x_s = (phi_b, delta[, s, theta_SR][, phi_U]),

with w = x_b' cos(psi_b) + y_b' sin(psi_b) the forward velocity of G_B along the
heading.  The dependent coordinates (z_b, theta_b, xi, eta) follow from C(x) = 0 and the
speeds from D x' = 0 with the independent speeds of Eq. (50), (w, x_s') at psi_b = 0.
The reduced equations are

    x_s'' = the accelerations of Eqs. (27)-(29),   w' = x_b'' + psi_b' y_b'   (psi_b = 0),

and a steady turn (circular motion, Basu-Mandal et al. 2007) is an equilibrium of them:
constant shape, yaw rate psi_b' and wheel spins.  Energy conservation makes the w
equation vanish identically there, so a turn is fixed by x_s'' = 0 and the curvature
kappa = psi_b' / v_P of the rear contact's path, v_P its speed: k + 1 equations for
x_s and the steer torque T_delta.  Every function takes complex arguments: derivatives
come from the complex step.

**With tyres** (``tyres.model`` linear or magic-formula) the contact may slip: the rates
of y_b and psi_b are independent speeds, and the reduced state is

    Z = (x_s, w, x_s', v_l, r, F_y),

v_l = -x_b' sin(psi_b) + y_b' cos(psi_b) the lateral velocity of G_B across the
heading, r = psi_b' the yaw rate and F_y the forces of the relaxed tyres, with
v_l' = y_b'' - psi_b' x_b' at psi_b = 0 (y_b'' - r w) and r' = psi_b''.  The
tyres dissipate F_y v_y < 0 in a turn, so w' no longer vanishes by itself: the hub
motor supplies the torque tau that holds the speed.  A turn is then fixed by k + 5
conditions on y = (x_s, w, v_l, r, tau, T_delta): the curvature r / |v_P| = kappa, the
speed |v_P| = v of the rear contact, and x_s'' = w' = v_l' = r' = 0, with every F_y at
its steady value F_ss.  The tyres' normal loads are the turn's own (``set_loads``).
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from . import complex_code as cgen
from ..parameters import ScooterParameters
from ..simulation import _generated as rgen
from ..simulation import _generated_upper_body as rgen_upper
from ..simulation.equations import ConstraintError, DEPENDENT, NonlinearEquations

__all__ = ['TurnEquations', 'complex_step_jacobian']

_NEWTON_TOL = 1e-14
_NEWTON_ITERATIONS = 30
_STEP = 1e-30
#: ``_rates`` reads the relaxed tyres' forces from Z (None: every force at F_ss).
_FROM_Z = object()


def complex_step_jacobian(f, x, h: float = _STEP) -> np.ndarray:
    """Return df/dx at the real point x by the complex step (exact to rounding)."""
    x = np.asarray(x, dtype=float)
    return np.array([f(x + 1j * h * e).imag / h for e in np.eye(x.size)]).T


class TurnEquations:
    """
    The reduced equations of one parameter set (see the module docstring).

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle (any preset: hoop or torus wheels, rigid or suspended).

    """

    def __init__(self, parameters: ScooterParameters):
        self.eq = NonlinearEquations(parameters)
        self.parameters = parameters
        eq = self.eq
        tag = 'rigid' if eq.rigid else 'suspended'
        real, cplx = (rgen_upper, cgen.upper_body) if parameters.has_upper_body else (rgen, cgen)
        self._real = tuple(getattr(real, f'{k}_{tag}') for k in (
            'holonomic', 'nonholonomic', 'dynamics', 'outputs'))
        self._complex = tuple(getattr(cplx, f'{k}_{tag}') for k in (
            'holonomic', 'nonholonomic', 'dynamics', 'outputs'))
        self._complex_tyres = getattr(cplx, f'tyres_{tag}')
        k = eq.index
        self.shape_names = tuple(n for n in ('phi_b', 'delta', 's', 'theta_SR', 'phi_U')
                                 if n in k)
        self.shape = np.array([k[n] for n in self.shape_names])
        #: True with tyres: the state and the unknowns of the module docstring.
        self.slips = eq.tyres is not None
        lateral = [k['y_b'], k['psi_b']] if self.slips else []
        #: Independent speeds of Eq. (50): x_b', then the shape rates (and y_b', psi_b').
        self.independent = np.array([k['x_b']] + list(self.shape) + lateral)
        self.dependent = eq.dependent_speeds(self.independent)
        self.k = len(self.shape)
        self.n_forces = len(eq.tyres.relaxed) if self.slips else 0
        self.size = 2 * self.k + 1 + (2 + self.n_forces if self.slips else 0)
        if self.slips:
            self.set_loads(eq.tyres.normal_loads)
        self._x, self._y, self._psi = k['x_b'], k['y_b'], k['psi_b']
        self._dep_q = np.array([k[n] for n in DEPENDENT])
        ref = self._reference()
        self.reference_coordinates = ref
        #: Reduced state of straight running (any w).
        self.straight_shape = ref[self.shape].copy()

    def _reference(self) -> np.ndarray:
        from ..model.linearization import reference_motion
        r = reference_motion(self.parameters)
        values = {'z_b': r.z_0, 'theta_b': r.theta_0, 's': r.s_0, 'theta_SR': r.theta_SR0,
                  'xi_R': r.zeta_R, 'xi_F': r.zeta_F}
        return np.array([values.get(n, 0.0) for n in self.eq.coordinates])

    def _functions(self, x):
        return self._complex if np.iscomplexobj(x) else self._real

    def set_loads(self, normal_loads):
        """Hold the tyres at the normal loads F_z (rear, front; N): a turn's own."""
        self.eq.tyres = self.eq.tyres.with_loads(normal_loads)
        self._tyres_complex = self.eq.tyres.with_loads(normal_loads, self._complex_tyres)

    def _tyres(self, x):
        return self._tyres_complex if np.iscomplexobj(x) else self.eq.tyres

    def tyre_state(self, q, u, forces=None):
        """Return (kinematics, F_y, F_y' of the relaxed tyres) at (q, u), complex-safe."""
        tyres = self._tyres(q)
        B = self._functions(q)[1](q, self.eq.p, self.eq.sigma)
        kin = tyres.kinematics(q, u, B)
        return (kin,) + tuple(tyres.forces(kin, forces))

    # -- configuration -------------------------------------------------------------
    def configuration(self, shape, guess=None) -> np.ndarray:
        """
        Return q (psi_b = x_b = y_b = theta = 0) with the shape x_s, C(q) = 0 solved.

        Newton on the dependent coordinates from ``guess`` (default: straight running);
        with a complex shape the real solution is found first and two more steps carry
        the complex-step perturbation.  Raises ``ConstraintError`` without a contact.
        """
        shape = np.asarray(shape)
        q = np.array(self.reference_coordinates if guess is None else np.real(guess),
                     dtype=float)
        q[self.shape] = shape.real
        q = self._newton(q, self._real[0])
        if np.iscomplexobj(shape):
            q = q.astype(complex)
            q[self.shape] = shape
            for _ in range(2):
                C, Cx = self._complex[0](q, self.eq.p, self.eq.sigma)
                q[self._dep_q] -= np.linalg.solve(Cx[:, self._dep_q], C[:, 0])
        return q

    def _newton(self, q, holonomic):
        dep = self._dep_q
        for _ in range(_NEWTON_ITERATIONS):
            C, Cx = holonomic(q, self.eq.p, self.eq.sigma)
            try:
                step = np.linalg.solve(Cx[:, dep], C[:, 0])
            except np.linalg.LinAlgError:
                break
            q[dep] -= step
            if not np.all(np.isfinite(q)):
                break
            if np.max(np.abs(step)) < _NEWTON_TOL:
                return q
        C = holonomic(q, self.eq.p, self.eq.sigma)[0]
        if np.all(np.isfinite(C)) and np.max(np.abs(C)) < 1e-12:
            return q
        raise ConstraintError('no configuration keeps both wheels on the ground')

    def velocity_basis(self, q):
        """Return (T, D_dep) with x' = T (w, x_s'[, v_l, r]) and D T = 0, at psi_b = 0."""
        hol, non, _, _ = self._functions(q)
        Cx = hol(q, self.eq.p, self.eq.sigma)[1]
        B = non(q, self.eq.p, self.eq.sigma)
        if self.slips:
            B = self._tyres(q).rolling_rows(q, B)
        D = np.vstack([Cx, B])
        n = len(self.independent)
        T = np.zeros((self.eq.n, n), dtype=D.dtype)
        T[self.independent] = np.eye(n)
        D_dep = D[:, self.dependent]
        T[self.dependent] = -np.linalg.solve(D_dep, D[:, self.independent])
        return T, D_dep

    def kinematics(self, q, T=None) -> Tuple[complex, complex]:
        """Return (psi_b', v_P) per unit w with the shape at rest: yaw rate, rear speed."""
        if T is None:
            T = self.velocity_basis(q)[0]
        u = T[:, 0]
        jac = self._functions(q)[3](q, self.eq.p, self.eq.sigma)[2]
        return u[self._psi], jac[0] @ u

    def rear_contact_velocity(self, q, T, speeds):
        """Return the rear contact's ground velocity (2) at the independent speeds."""
        jac = self._functions(q)[3](q, self.eq.p, self.eq.sigma)[2]
        return jac @ (T @ speeds)

    # -- dynamics ------------------------------------------------------------------
    def rates(self, Z, steer_torque, guess=None, motor_torque=0.0) -> np.ndarray:
        """
        Return Z' of the reduced equations at Z, T_delta (and the motor torque) held.

        Z = (x_s, w, x_s'), with tyres (x_s, w, x_s', v_l, r, F_y) (module docstring).
        """
        Z = np.asarray(Z)
        q = self.configuration(Z[:self.k], guess)
        return self._rates(q, *self.velocity_basis(q), Z, steer_torque, motor_torque)

    def speeds(self, Z):
        """Return the independent speeds of a reduced state Z: w, x_s'[, v_l, r]."""
        return Z[self.k:self.k + self.k + 1 + (2 if self.slips else 0)]

    def _rates(self, q, T, D_dep, Z, steer_torque, motor_torque=0.0, forces=_FROM_Z):
        k = self.k
        u = T @ self.speeds(Z)
        _, _, dynamics, _ = self._functions(q)
        V, bias, gamma, E, Qe = dynamics(q, u, self.eq.p, self.eq.sigma)
        M = V.T @ self.eq.body_mass @ V
        Q = self.eq.generalized_forces(q, u, V, bias, E, None, Qe)
        Q = Q + E[:, 1] * steer_torque  # the steer torque pair on H and B, complex-safe
        gamma = gamma[:, 0]
        force_rates = []
        if self.slips:
            motor = np.zeros(self.eq.n)
            motor[self.eq.motor_index] = 1.0
            Q = Q + motor * motor_torque  # complex-safe, like the steer pair
            states = Z[2 * k + 3:] if forces is _FROM_Z else forces
            kin, force, force_rates = self.tyre_state(q, u, states)
            tyres = self._tyres(q)
            gamma = tyres.constraint_bias(kin, gamma)
            Q = Q + tyres.generalized_force(kin, force)
        w = np.zeros(self.eq.n, dtype=M.dtype)
        w[self.dependent] = -np.linalg.solve(D_dep, gamma)
        du = np.linalg.solve(T.T @ M @ T, T.T @ (Q - M @ w))
        a = T @ du + w
        dw = a[self._x] + u[self._psi] * u[self._y]
        out = [Z[k + 1:2 * k + 1], [dw], du[1:k + 1]]
        if self.slips:
            lateral = a[self._y] - u[self._psi] * u[self._x]
            out += [[lateral, a[self._psi]], force_rates]
        return np.concatenate(out)

    def steady_residual(self, y, speed, curvature, guess=None) -> np.ndarray:
        """
        Return the k + 1 steady-turn conditions at y = (x_s, T_delta).

        The curvature condition psi_b' / v_P - kappa (1/m), then x_s'' = 0, with w set
        so that the rear contact moves at ``speed``.
        """
        y = np.asarray(y)
        k = self.k
        q = self.configuration(y[:k], guess)
        T, D_dep = self.velocity_basis(q)
        if self.slips:
            return self._slip_residual(q, T, D_dep, y, speed, curvature)
        yaw, v_p = self.kinematics(q, T)
        Z = np.concatenate([y[:k], [speed / v_p], np.zeros(k)])
        dZ = self._rates(q, T, D_dep, Z, y[k])
        return np.concatenate([[yaw / v_p - curvature], dZ[k + 1:]])

    def _slip_residual(self, q, T, D_dep, y, speed, curvature):
        """Return the k + 5 conditions with tyres at y = (x_s, w, v_l, r, tau, T_delta)."""
        k = self.k
        w, v_l, r, tau, torque = y[k:]
        speeds = np.concatenate([[w], np.zeros(k), [v_l, r]])
        v_P = self.rear_contact_velocity(q, T, speeds)
        v_abs = np.sqrt(v_P[0] ** 2 + v_P[1] ** 2)
        Z = np.concatenate([y[:k], speeds, np.zeros(self.n_forces)])
        dZ = self._rates(q, T, D_dep, Z, torque, tau, forces=None)
        return np.concatenate([[r / v_abs - curvature, v_abs - speed],
                               dZ[k:2 * k + 3]])

    def state(self, y, speed, guess=None):
        """Return (q, u, Z) of the steady turn y = (x_s, T_delta) at ``speed``."""
        k = self.k
        q = self.configuration(np.asarray(y[:k], dtype=float), guess)
        T = self.velocity_basis(q)[0]
        if self.slips:
            w, v_l, r = y[k:k + 3]
            speeds = np.concatenate([[w], np.zeros(k), [v_l, r]])
            u = T @ speeds
            force = self.tyre_state(q, u, None)[1]
            relaxed = force[list(self.eq.tyres.relaxed)]
            return q, u, np.concatenate([y[:k], speeds, relaxed])
        yaw, v_p = self.kinematics(q, T)
        w = speed / v_p
        return q, T[:, 0] * w, np.concatenate([y[:k], [w], np.zeros(k)])
