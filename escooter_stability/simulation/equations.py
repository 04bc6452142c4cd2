"""
Numeric nonlinear equations of motion, Eqs. (27)-(29), of one parameter set.

The generated code (``_generated.py``) gives the constraints and the body velocity
Jacobians; here they are assembled into the mass matrix and the forces of

    M(x) x'' - Q(x, x', inputs) + D(x)^T Lambda = 0,   C(x) = 0,   B(x) x' = 0,

with D = [C_x; B].  With an upper body (``upper_body.mass`` > 0) the equations are
those of ``_generated_upper_body.py``: one more coordinate, U's lean phi_U, and one
more body.  The inputs are generalized forces: the lean torque T_phi conjugate
to phi_b, the steer torque T_delta conjugate to delta (an action-reaction pair between
the handlebar H and the rear body B, about the steer axis) and the hub-motor torque
conjugate to the driven wheel's angle (theta_R or theta_F, reacted by its carrier).

The dependent coordinates of Eq. (50), x_d = (z_b, theta_b, xi_R, xi_F, eta_R, eta_F),
are found by Newton's method on C(x) = 0; the velocities follow from a chosen set of
independent speeds by D x' = 0 (:meth:`NonlinearEquations.velocities`).

With tyres (``tyres.model`` linear or magic-formula) the lateral rows of B give way to
the tyre forces of :class:`~escooter_stability.simulation.tyre_contact.TyreContact`: D is
[C_x; t . B_P; t . B_Q], the rates of y_b and psi_b become independent speeds, and the
forces enter Q (pass ``tyre`` = :meth:`NonlinearEquations.tyre_forces` to the
evaluations).
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

from . import _generated as gen
from . import _generated_upper_body as gen_upper
from .tyre_contact import TyreContact
from ..model.linearization import numeric_parameters, reference_motion
from ..parameters import ScooterParameters

__all__ = ['ConstraintError', 'DEPENDENT', 'INPUTS', 'NonlinearEquations']

#: Dependent coordinates of Eq. (50), solved from the holonomic constraints.
DEPENDENT = ('z_b', 'theta_b', 'xi_R', 'xi_F', 'eta_R', 'eta_F')

#: Input names, in the order of the ``inputs`` arrays.
INPUTS = ('lean_torque', 'steer_torque', 'motor_torque')

_NEWTON_TOL = 1e-13
_NEWTON_ITERATIONS = 12


class ConstraintError(RuntimeError):
    """No configuration satisfies the contact constraints (the wheel lost the ground)."""


def _sigma(wheel_sigma: float) -> float:
    # A hoop has no cross-section; any sigma gives the same (circular) contact.
    return wheel_sigma or 1.0


class NonlinearEquations:
    """
    The constrained nonlinear equations of one parameter set.

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle; ``drive`` ('rear' or 'front') is the wheel of the hub motor.
    drive : str
        Wheel driven by the hub motor.
    jit : bool
        Evaluate the generated functions compiled by numba
        (``simulation.compiled_model.generated_functions``, cached on disk by ``make
        compile``): the same code, about 2x faster a right-hand side on the scipy
        engine; ignored with the upper body, which the compiled module does not have.

    """

    def __init__(self, parameters: ScooterParameters, drive: str = 'rear', jit: bool = False):
        if drive not in ('rear', 'front'):
            raise ValueError(f"drive must be 'rear' or 'front', not {drive!r}")
        self.parameters = parameters
        self.rigid = not parameters.suspension_enabled
        tag = 'rigid' if self.rigid else 'suspended'
        # The paper's generated model, or its variant with the upper body U.
        gen_case = gen_upper if parameters.has_upper_body else gen
        self._module = gen_case
        self.coordinates = getattr(gen_case, f'{tag.upper()}_COORDINATES')
        bodies = getattr(gen_case, f'{tag.upper()}_BODIES')
        self._holonomic = getattr(gen_case, f'holonomic_{tag}')
        self._nonholonomic = getattr(gen_case, f'nonholonomic_{tag}')
        self._dynamics = getattr(gen_case, f'dynamics_{tag}')
        self._outputs = getattr(gen_case, f'outputs_{tag}')
        self.p = numeric_parameters(parameters)
        self.sigma = (_sigma(parameters.rear_wheel_ellipse_aspect_ratio),
                      _sigma(parameters.front_wheel_ellipse_aspect_ratio))
        tyres = getattr(gen_case, f'tyres_{tag}')
        #: True when the generated functions run compiled by numba (``jit``).
        self.jit = bool(jit) and gen_case is gen
        if self.jit:
            from . import compiled_model  # numba only when asked for
            functions = compiled_model.generated_functions(self.rigid)
            self._holonomic, self._nonholonomic = (functions['holonomic'],
                                                   functions['nonholonomic'])
            self._dynamics, self._outputs = functions['dynamics'], functions['outputs']
            tyres = functions['tyres']
            self.p = np.ascontiguousarray(self.p, dtype=float)
            self.sigma = np.array(self.sigma, dtype=float)
        self.index = {name: i for i, name in enumerate(self.coordinates)}
        self.n = len(self.coordinates)
        self.dependent = np.array([self.index[n] for n in DEPENDENT])
        self.free = np.array([i for i in range(self.n) if i not in self.dependent])
        self._dependent_speeds = {}
        self._rolling = [(self.index['xi_R'], self.index['theta_R']),
                         (self.index['xi_F'], self.index['theta_F'])]
        self._build_body_matrices(bodies)
        self.drive = drive
        self._motor = self.index['theta_R' if drive == 'rear' else 'theta_F']
        #: The tyres (:class:`TyreContact`), or None for rolling without slip.
        self.tyres = None
        self._B_cache = (None, None)
        if parameters.tyres_model != 'nonholonomic':
            loads = [-m for m in reference_motion(parameters).multipliers[:2]]
            self.tyres = TyreContact(parameters, tyres, self.p, self.sigma, loads)

    def _build_body_matrices(self, bodies):
        """Block-diagonal mass/inertia matrix of the stacked rows V = [H_j; G_j]."""
        values = dict(zip(self._module.PARAMETERS, self.p))
        inertia = {
            'B': [values[f'IB_{k}'] for k in ('xx', 'yy', 'zz', 'xz')],
            'H': [values[f'IH_{k}'] for k in ('xx', 'yy', 'zz', 'xz')],
            'U': [values.get(f'IU_{k}') for k in ('xx', 'yy', 'zz', 'xz')],
            'R': [values['IR_ax'], values['IR_sp'], values['IR_ax'], 0.0],
            'F': [values['IF_ax'], values['IF_sp'], values['IF_ax'], 0.0],
        }
        blocks, gravity_rows, self._rotations, self.masses = [], [], [], []
        row = 0
        g = values['g']
        for name, inertial in bodies:
            m = values[f'm_{name}']
            self.masses.append(m)
            blocks.append(m * np.eye(3))
            gravity_rows.append(np.array([0.0, 0.0, g]))
            row += 3
            if inertial:
                xx, yy, zz, xz = inertia[name]
                tensor = np.array([[xx, 0, xz], [0, yy, 0], [xz, 0, zz]])
                blocks.append(tensor)
                gravity_rows.append(np.zeros(3))
                self._rotations.append((row, tensor))
                row += 3
        self.body_mass = np.zeros((row, row))
        start = 0
        for block in blocks:
            self.body_mass[start:start + 3, start:start + 3] = block
            start += 3
        self._gravity = self.body_mass @ np.concatenate(gravity_rows)
        self.masses = np.array(self.masses)
        self.gravity = g

    # -- public views of the set-up (compiled.model_tuple, periodic.Shooter) ----------
    @property
    def rotations(self):
        """Return the (row of V, inertia tensor) of each body with a rotational part."""
        return list(self._rotations)

    @property
    def motor_index(self) -> int:
        """Return the index of the driven wheel's angle (theta_R or theta_F)."""
        return self._motor

    @property
    def gravity_force(self) -> np.ndarray:
        """Return the bodies' stacked gravity forces M_b g (rows of V)."""
        return self._gravity.copy()

    # -- configuration -------------------------------------------------------------
    def holonomic(self, q: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return C(x) (6) and C_x(x) (6 x n)."""
        C, Cx = self._holonomic(q, self.p, self.sigma)
        return C[:, 0], Cx

    def constraint_matrix(self, q: np.ndarray, Cx: np.ndarray = None) -> np.ndarray:
        """
        Return D(x) = [C_x; B] (10 x n) of the velocity constraints D x' = 0.

        With tyres [C_x; t . B_P; t . B_Q] (8 x n): the rolling rows only.
        """
        if Cx is None:
            Cx = self.holonomic(q)[1]
        if self.tyres is not None:
            return np.vstack([Cx, self.tyres.rolling_rows(q, self._tyre_B(q))])
        return np.vstack([Cx, self._nonholonomic(q, self.p, self.sigma)])

    def _tyre_B(self, q):
        # B of Eq. (14) at q, shared by the rolling rows and the slip of one evaluation.
        key = q.tobytes()
        if self._B_cache[0] != key:
            self._B_cache = (key, self._nonholonomic(q, self.p, self.sigma))
        return self._B_cache[1]

    def tyre_forces(self, q, u, states=()):
        """
        Return (kinematics, F_y, F_y' of the relaxed tyres) at a state (tyres only).

        ``states`` are the forces of the relaxed tyres (``tyres.relaxed``); pass the
        first two as ``tyre`` to :meth:`evaluate` and :meth:`evaluate_held`.
        """
        kin = self.tyres.kinematics(q, u, self._tyre_B(q))
        force, rates = self.tyres.forces(kin, states)
        return kin, force, rates

    def _tyred(self, q, u, gamma, Q, tyre):
        """Return (bias, Q) with the tyres' constraint bias and forces."""
        if self.tyres is None:
            return gamma[:, 0], Q
        if tyre is None:
            raise ValueError('a model with tyres needs their forces: pass '
                             'tyre=NonlinearEquations.tyre_forces(q, u, states)[:2]')
        kin, force = tyre[:2]
        return (self.tyres.constraint_bias(kin, gamma[:, 0]),
                Q + self.tyres.generalized_force(kin, force))

    def solve_configuration(self, q: np.ndarray, previous: np.ndarray = None
                            ) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return (q, C_x) with the dependent coordinates of ``q`` solved from C(x) = 0.

        Newton's method from the dependent values given in ``q``, or predicted from the
        solved configuration ``previous``: there the contact angles xi move back as the
        wheels spin forward (xi + theta stays nearly constant), so that a large step
        does not land on another root (the top of the wheel).
        Raises ``ConstraintError`` if it does not converge.
        """
        q = np.array(q, dtype=float)
        dep = self.dependent
        if previous is not None:
            q[dep] = previous[dep]
            for xi, theta in self._rolling:
                q[xi] = previous[xi] + previous[theta] - q[theta]
        for _ in range(_NEWTON_ITERATIONS):
            C, Cx = self.holonomic(q)
            if np.max(np.abs(C)) < _NEWTON_TOL:
                return q, Cx
            try:
                q[dep] -= np.linalg.solve(Cx[:, dep], C)
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(q)):
                break
        C, Cx = self.holonomic(q)
        if np.max(np.abs(C)) < 1e3 * _NEWTON_TOL:
            return q, Cx
        raise ConstraintError('no configuration keeps both wheels on the ground '
                              f'(contact constraint residual {np.max(np.abs(C)):.3g})')

    # -- velocities ----------------------------------------------------------------
    def dependent_speeds(self, independent) -> np.ndarray:
        """Return the indices of the speeds not in ``independent``."""
        key = tuple(int(i) for i in independent)
        if key not in self._dependent_speeds:
            self._dependent_speeds[key] = np.setdiff1d(np.arange(self.n), key)
        return self._dependent_speeds[key]

    def velocity_basis(self, D: np.ndarray, independent: Sequence[int]):
        """
        Return T (n x k) with x' = T u_i, D T = 0, and the factor of D_dep.

        ``independent`` indexes the k independent speeds u_i; the others are dependent.
        """
        ind = np.asarray(independent)
        dep = self.dependent_speeds(ind)
        T = np.zeros((self.n, len(ind)))
        T[ind] = np.eye(len(ind))
        D_dep = D[:, dep]
        T[dep] = -np.linalg.solve(D_dep, D[:, ind])
        return T, dep, D_dep

    def velocities(self, q, u_independent, independent, D=None):
        """Return x' (n) from the independent speeds by D x' = 0."""
        if D is None:
            D = self.constraint_matrix(q)
        T = self.velocity_basis(D, independent)[0]
        return T @ np.asarray(u_independent, dtype=float)

    # -- dynamics ------------------------------------------------------------------
    def generalized_forces(self, q, u, V, bias, E, inputs, Qe) -> np.ndarray:
        """
        Return Q(x, x', inputs): gravity, gyroscopic, force-element and input forces.

        ``Qe`` is the generalized force of the derivation's FORCE_ELEMENTS (suspensions,
        the arms' steer impedance).  ``inputs`` = (T_phi, T_delta, motor torque); E(x)
        maps the first two (the lean torque and the steer pair), the motor torque acts on
        the driven wheel's angle, reacted by its carrier (S_R or H).
        """
        velocity = V @ u
        force = self._gravity + self.body_mass @ bias[:, 0]
        for row, tensor in self._rotations:
            w = velocity[row:row + 3]
            h = tensor @ w
            force[row:row + 3] += (w[1] * h[2] - w[2] * h[1], w[2] * h[0] - w[0] * h[2],
                                   w[0] * h[1] - w[1] * h[0])
        Q = -V.T @ force + Qe[:, 0]
        if inputs is not None:
            Q += E @ np.asarray(inputs[:2], dtype=float)
            Q[self._motor] += inputs[2]
        return Q

    def accelerations(self, q, u, T, dep, D_dep, inputs=None, tyre=None):
        """
        Return (u_i', x'') on the constraint manifold, Eqs. (27)-(29).

        x'' = T u_i' + w with D w = -d(D x')/dx x' (w_i = 0), and the multipliers
        eliminated by projecting on T: T^T M T u_i' = T^T (Q - M w).  ``tyre`` is
        (kinematics, F_y) of :meth:`tyre_forces` for a model with tyres.
        """
        return self.evaluate(q, u, T, dep, D_dep, inputs, tyre)[:2]

    def evaluate(self, q, u, T, dep, D_dep, inputs=None, tyre=None):
        """Return (u_i', x'', M, Q, V) at a state (see :meth:`accelerations`)."""
        V, bias, gamma, E, Qe = self._dynamics(q, u, self.p, self.sigma)
        M = V.T @ self.body_mass @ V
        Q = self.generalized_forces(q, u, V, bias, E, inputs, Qe)
        gamma, Q = self._tyred(q, u, gamma, Q, tyre)
        w = np.zeros(self.n)
        w[dep] = -np.linalg.solve(D_dep, gamma)
        du_i = np.linalg.solve(T.T @ M @ T, T.T @ (Q - M @ w))
        return du_i, T @ du_i + w, M, Q, V

    def evaluate_held(self, q, u, T, dep, D_dep, inputs=None, tyre=None):
        """
        Return (u_i', x'', M, Q, V, tau) with the first independent speed held constant.

        The ideal motor: the hub-motor torque tau is whatever keeps u_i[0] (the rear
        wheel's rate theta_R' when the partition starts with it) constant.  With
        A = T^T M T, b = T^T (Q_0 - M w) (the forces without the motor) and
        c = T^T e_m (the motor's generalized force, on the driven wheel's angle),
        A u_i' = b + c tau and u_i'[0] = 0 make the square system
        [A_{:,1:}, -c] (u_i'[1:], tau) = b.  Q includes tau.  The motor torque of
        ``inputs`` is ignored; ``tyre`` as in :meth:`accelerations`.
        """
        V, bias, gamma, E, Qe = self._dynamics(q, u, self.p, self.sigma)
        M = V.T @ self.body_mass @ V
        lean, steer = (0.0, 0.0) if inputs is None else inputs[:2]
        Q = self.generalized_forces(q, u, V, bias, E, (lean, steer, 0.0), Qe)
        gamma, Q = self._tyred(q, u, gamma, Q, tyre)
        w = np.zeros(self.n)
        w[dep] = -np.linalg.solve(D_dep, gamma)
        du_i, tau = self.held_solve(T.T @ M @ T, T.T @ (Q - M @ w), T[self._motor])
        Q[self._motor] += tau
        return du_i, T @ du_i + w, M, Q, V, tau

    @staticmethod
    def held_solve(A, b, c):
        """Return (x, tau) of A x = b + c tau with x[0] = 0 (see :meth:`evaluate_held`)."""
        sol = np.linalg.solve(np.column_stack([A[:, 1:], -c]), b)
        return np.concatenate([[0.0], sol[:-1]]), float(sol[-1])

    def input_matrix(self, q, u) -> np.ndarray:
        """Return the generalized forces (n x 3) of unit lean, steer and motor torques."""
        E = np.zeros((self.n, len(INPUTS)))
        E[:, :2] = self._dynamics(q, u, self.p, self.sigma)[3]
        E[self._motor, 2] = 1.0
        return E

    @staticmethod
    def multipliers(D, M, Q, a) -> np.ndarray:
        """Return Lambda (10) from D^T Lambda = Q - M x'' (Eq. 27)."""
        return np.linalg.lstsq(D.T, Q - M @ a, rcond=None)[0]

    # -- outputs -------------------------------------------------------------------
    def energy(self, q, u, V=None) -> float:
        """Return the total mechanical energy: kinetic, gravity and the force elements."""
        if V is None:
            V = self._dynamics(q, u, self.p, self.sigma)[0]
        velocity = V @ u
        kinetic = 0.5 * velocity @ self.body_mass @ velocity
        outputs = self._outputs(q, self.p, self.sigma)
        potential = self.gravity * self.masses @ outputs[0][:, 0] + outputs[3][0, 0]
        return float(kinetic + potential)

    def contacts(self, q) -> Tuple[np.ndarray, np.ndarray]:
        """Return the contact points r_P, r_Q (3 each)."""
        points = self._outputs(q, self.p, self.sigma)[1][:, 0]
        return points[:3], points[3:]

    def forward_speed(self, q, u) -> float:
        """Return the speed of the rear contact point along the rear wheel's heading."""
        jac = self._outputs(q, self.p, self.sigma)[2]
        psi = q[self.index['psi_b']]
        return float(np.array([np.cos(psi), np.sin(psi)]) @ (jac @ u))
