"""
Time integration of the constrained nonlinear equations (coordinate partitioning).

The integrated state is y = (x_f, u_i, z): the coordinates x_f not fixed by the
holonomic constraints (all but x_d of Eq. 50), the independent speeds u_i and the
integral z of the speed controller's error.  At every evaluation the dependent
coordinates x_d are solved from C(x) = 0 (Newton, warm-started) and the dependent speeds
from D(x) x' = 0 (a linear solve), so the constraints hold to the Newton tolerance
(1e-13) at every step instead of drifting.

The independent speeds are those of Eq. (50), (x_b', phi_b', delta'[, s', theta_SR']),
as long as they are a good choice: the dependent block of D turns singular when the
heading is across x (x_b' no longer measures the forward motion), so after every step
the condition number is watched and, when it has grown tenfold, the forward speed among
x_b', y_b' and theta_R' that conditions D best is taken and the integrator restarted.

With tyres (``tyres.model`` linear or magic-formula) the rates of y_b and psi_b are
independent speeds too, and the forces of the tyres with relaxation are states:
y = (x_f, u_i, F_y, z).

The method is scipy's DOP853 (explicit Runge-Kutta of order 8 with dense output), with
rtol = 1e-10 and atol = 1e-10 by default: the equations are not stiff at the dampers of
the presets, and the high order keeps the step large at tight tolerances.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable, Mapping, Optional

import numpy as np
from scipy.integrate import DOP853, LSODA, Radau, RK45, solve_ivp

from .equations import ConstraintError, NonlinearEquations
from .tyre_contact import FREED_SPEEDS
from ..model import FALL_LEAN
from ..model.linearization import (AD_COORDINATES, AI_COORDINATES, reference_motion,
                                   RIGID_STATES, SPEED_NAMES, SUSPENDED_STATES)
from ..parameters import ScooterParameters

__all__ = ['FallError', 'SPEED_HOLDS', 'SpeedController', 'Simulator', 'compiled_refusal',
           'state_names']

#: How the forward speed is held: by nothing (the motor torque is an input), by the PI
#: :class:`SpeedController`, or by an ideal motor that keeps the rear wheel's rate
#: theta_R' = v / r_R exactly, supplying whatever torque that takes.
SPEED_HOLDS = ('free', 'pi', 'ideal')

#: Largest step (s): a bound on how far the contact-angle prediction must reach.
MAX_STEP = 0.1
_METHODS = {'DOP853': DOP853, 'RK45': RK45, 'Radau': Radau, 'LSODA': LSODA}
#: Forward-speed candidates for the independent speeds, Eq. (50) first.
_FORWARD = ('x_b', 'y_b', 'theta_R')
#: x_ai of Eq. (50) and the added bodies' coordinates (the upper body's lean phi_U), and
#: the speed names of the linear model's states (``LinearizedModel.states``).
_AI = AI_COORDINATES
_AD = AD_COORDINATES
#: The speeds' names of the nonholonomic model and of the tyres' freed rates.
_SPEED_NAMES = {**SPEED_NAMES, **FREED_SPEEDS}


def compiled_refusal(parameters: ScooterParameters) -> Optional[str]:
    """
    Return why the compiled engine cannot integrate ``parameters``, or None if it can.

    The compiled engine has the paper's bodies rolling without slip: an upper body
    (``upper_body.mass`` > 0) and tyres (``tyres.model`` linear, magic-formula) run on
    the scipy engine, the same equations.  Stated here, free of numba, for the engine
    choice (``trajectory.default_engine``, ``CompiledSimulator.supports``) and the
    refusals.
    """
    if parameters.has_upper_body:
        return ('the upper body (upper_body.mass > 0) runs on the scipy engine only; the '
                "compiled engine has the paper's bodies")
    if parameters.tyres_model != 'nonholonomic':
        return (f'tyres.model {parameters.tyres_model} runs on the scipy engine only; the '
                'compiled engine rolls without slip')
    return None


def state_names(rigid: bool, coordinates=None, tyres=None):
    """
    Return the state names of the linear model (Eqs. 55-68) for the case.

    ``coordinates`` (those of :class:`NonlinearEquations`) selects the added bodies'
    coordinates that the case has; without them the paper's model.  With ``tyres`` (a
    :class:`~.tyre_contact.TyreContact`) y_b and psi_b join x_ai, with the speeds
    v_yb, omega_psi, and the relaxed tyres' forces (F_yR, F_yF) close the list.
    """
    if coordinates is None:
        return RIGID_STATES if rigid else SUSPENDED_STATES
    ai = [n for n in _AI if n in coordinates]
    if tyres is None:
        return tuple(ai) + tuple(SPEED_NAMES[n] for n in ai) + _AD
    ai += list(FREED_SPEEDS)
    return (tuple(ai) + tuple(_SPEED_NAMES[n] for n in ai)
            + tuple(n for n in _AD if n not in FREED_SPEEDS) + tyres.force_names)


class FallError(RuntimeError):
    """The vehicle fell: too much lean, or a wheel lost the ground."""


@dataclass
class SpeedController:
    """
    PI controller of the hub-motor torque on the forward speed of the rear contact.

    tau = k_p e + k_i int e dt with e = v_command - v, clipped to +-``max_torque``
    (the integral stops while clipped, against wind-up).  The defaults place both
    closed-loop poles of the longitudinal motion, m_eff R s^2 + k_p s + k_i = 0 with
    m_eff R ~ 10 kg m for the ES2 and its rider, near s = -1 /s.

    Attributes
    ----------
    command : float
        Commanded forward speed (m/s).
    k_p : float
        Proportional gain (N m per m/s).
    k_i : float
        Integral gain (N m per m).
    max_torque : float
        Torque limit of the motor (N m).

    """

    command: float
    k_p: float = 20.0
    k_i: float = 10.0
    max_torque: float = 40.0

    def torque(self, error: float, integral: float) -> float:
        """Return the (clipped) motor torque."""
        tau = self.k_p * error + self.k_i * integral
        return max(-self.max_torque, min(self.max_torque, tau))

    def integral_rate(self, error: float, integral: float) -> float:
        """Return d(integral)/dt, zero while the torque is clipped outward."""
        tau = self.k_p * error + self.k_i * integral
        if abs(tau) >= self.max_torque and tau * error > 0:
            return 0.0
        return error


class Simulator:
    """
    Integrates the nonlinear model from the reference motion plus perturbations.

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle (every preset: hoop or torus wheels, rigid or suspended).
    speed : float
        Forward speed v of the reference motion (Eq. 33) at which the run starts.
    initial : mapping, optional
        Perturbations {state name: value} added to the reference motion, with the
        names of the linear model's states (``omega_phi``, ``phi_b``, ``delta``, ...);
        the speeds are those of Eq. (50), and ``psi_b`` turns the whole start.
    inputs : mapping, optional
        {'lean_torque' | 'steer_torque' | 'motor_torque': float or callable of t}.
    controller : SpeedController, optional
        Drives the motor torque (then ``motor_torque`` may not be given).
    speed_hold : str, optional
        One of :data:`SPEED_HOLDS`: 'pi' (the default when ``controller`` is given),
        'free' (the default otherwise) or 'ideal': the rear wheel's rate theta_R' is
        held at its value of the reference motion, v / r_R, by the hub-motor torque
        (:meth:`NonlinearEquations.evaluate_held`, reported as ``motor_torque``); the
        independent speeds are then (theta_R', phi_b', delta'[, s', theta_SR']) and
        ``v_xb`` is no state to perturb.
    drive : str
        Wheel of the hub motor, 'rear' or 'front'.
    fall_lean : float
        |phi_b| (rad) at which the vehicle counts as fallen.
    method, rtol, atol
        scipy integrator and tolerances; the default method is DOP853, LSODA with tyres
        (their fast modes make the explicit method take ~10x the steps; LSODA, switching
        to BDF where the problem is stiff, measured 3x faster at the same tolerances).

    """

    def __init__(self, parameters: ScooterParameters, speed: float,
                 initial: Optional[Mapping[str, float]] = None,
                 inputs: Optional[Mapping[str, object]] = None,
                 controller: Optional[SpeedController] = None, drive: str = 'rear',
                 fall_lean: float = FALL_LEAN, method: Optional[str] = None,
                 rtol: float = 1e-10, atol: float = 1e-10,
                 equations: Optional[NonlinearEquations] = None,
                 speed_hold: Optional[str] = None):
        # With tyres the generated functions run compiled (numba): their fast modes
        # take many steps, and each step's Python overhead is what remains.
        self.eq = equations if equations is not None else NonlinearEquations(
            parameters, drive, jit=parameters.tyres_model != 'nonholonomic')
        if method is None:  # the tyres' fast modes make DOP853 crawl: LSODA switches
            method = 'DOP853' if self.eq.tyres is None else 'LSODA'
        if speed_hold is None:
            speed_hold = 'pi' if controller is not None else 'free'
        if speed_hold not in SPEED_HOLDS:
            raise ValueError(f'speed_hold must be one of {", ".join(SPEED_HOLDS)}, not '
                             f'{speed_hold!r}')
        if (speed_hold == 'pi') != (controller is not None):
            raise ValueError("speed_hold 'pi' goes with a SpeedController, and only it")
        self.speed_hold = speed_hold
        if method not in _METHODS:
            raise ValueError(f'unknown method {method!r}; known: {", ".join(_METHODS)}')
        if not fall_lean > 0:
            raise ValueError('fall_lean must be > 0')
        self.parameters = parameters
        self.method, self.rtol, self.atol = method, rtol, atol
        self.fall_lean = fall_lean
        self.controller = controller
        self.states = state_names(self.eq.rigid, self.eq.coordinates, self.eq.tyres)
        tyres = self.eq.tyres
        #: Forces of the relaxed tyres (N), the states after u_i (none without tyres).
        self._F = np.zeros(0 if tyres is None else len(tyres.relaxed))
        self.set_inputs(inputs)
        self.reference = reference_motion(parameters)
        self.reset(speed, initial)

    # -- set-up --------------------------------------------------------------------
    def set_inputs(self, inputs):
        """Set the input torques {name: float or callable of t}."""
        inputs = dict(inputs or {})
        unknown = set(inputs) - {'lean_torque', 'steer_torque', 'motor_torque'}
        if unknown:
            raise ValueError(f'unknown inputs {sorted(unknown)}; known: lean_torque, '
                             'steer_torque, motor_torque')
        if self.controller is not None and 'motor_torque' in inputs:
            raise ValueError('motor_torque is set by the speed controller')
        if self.speed_hold == 'ideal' and 'motor_torque' in inputs:
            raise ValueError('motor_torque is set by the ideal motor (speed_hold ideal)')
        self._inputs = [self._as_function(inputs.get(name, 0.0), name)
                        for name in ('lean_torque', 'steer_torque', 'motor_torque')]

    @staticmethod
    def _as_function(value, name) -> Callable[[float], float]:
        if callable(value):
            return value
        try:
            constant = float(value)
        except (TypeError, ValueError):
            raise ValueError(f'{name} must be a number or a function of time') from None
        return lambda t: constant

    def reference_state(self, speed: float):
        """Return (x, x') of the reference motion (Eq. 33) at t = 0 and speed v."""
        p, ref = self.parameters, self.reference
        values = {'z_b': ref.z_0, 'theta_b': ref.theta_0, 's': ref.s_0,
                  'theta_SR': ref.theta_SR0, 'xi_R': ref.zeta_R, 'xi_F': ref.zeta_F}
        rates = {'x_b': speed, 'theta_R': speed / p.rear_wheel_radius,
                 'theta_F': speed / p.front_wheel_radius,
                 'xi_R': -speed / p.rear_wheel_radius, 'xi_F': -speed / p.front_wheel_radius}
        names = self.eq.coordinates
        return (np.array([values.get(n, 0.0) for n in names]),
                np.array([rates.get(n, 0.0) for n in names]))

    def reset(self, speed: float, initial: Optional[Mapping[str, float]] = None):
        """Restart at t = 0 from the reference motion at ``speed`` plus ``initial``."""
        speed = float(speed)
        if not math.isfinite(speed):
            raise ValueError('speed must be finite')
        initial = dict(initial or {})
        unknown = set(initial) - set(self.states)
        if unknown:
            raise ValueError(f'unknown state names {sorted(unknown)}; known: '
                             f'{", ".join(self.states)}')
        if self.speed_hold == 'ideal' and 'v_xb' in initial:
            raise ValueError('v_xb is held by the ideal motor (speed_hold ideal); '
                             'perturb the other speeds')
        q, u = self.reference_state(speed)
        k = self.eq.index
        eq50 = self._eq50()
        u_i = u[eq50].copy()
        self._F = np.zeros_like(self._F)
        forces = () if self.eq.tyres is None else self.eq.tyres.force_names
        for name, value in initial.items():
            if not math.isfinite(float(value)):
                raise ValueError(f'{name} must be finite')
            if name in k:
                q[k[name]] += float(value)
            elif name in forces:
                self._F[forces.index(name)] += float(value)
            else:
                coordinate = next(c for c, s in _SPEED_NAMES.items() if s == name)
                u_i[eq50.index(k[coordinate])] += float(value)
        heading = q[k['psi_b']]
        q[k['psi_b']] = 0.0
        q, Cx = self.eq.solve_configuration(q)
        u = self.eq.velocities(q, u_i, eq50, self.eq.constraint_matrix(q, Cx))
        # psi_b turns the whole start (the equations do not depend on the heading),
        # so that the speeds mean the same for any initial heading.
        c, s = math.cos(heading), math.sin(heading)
        turn = np.array([[c, -s], [s, c]])
        xy = [k['x_b'], k['y_b']]
        q[xy], u[xy] = turn @ q[xy], turn @ u[xy]
        q[k['psi_b']] = heading
        self.speed0 = speed
        self.partitions = []
        self._bound = np.inf
        self._start(0.0, q, u, 0.0, choose=True)

    def _eq50(self):
        """
        Return the indices of the independent speeds of Eq. (50) of this simulator.

        (x_b', phi_b', delta'[, s', theta_SR'][, phi_U']), with theta_R' first under the
        ideal motor, and y_b', psi_b' last with tyres.
        """
        k = self.eq.index
        eq50 = [k[n] for n in _AI if n in k]
        if self.speed_hold == 'ideal':  # theta_R' = v / r_R instead of x_b' = v
            eq50[0] = k['theta_R']
        if self.eq.tyres is not None:
            eq50 += [k[n] for n in FREED_SPEEDS]
        return eq50

    def perturb(self, **changes):
        """Add {speed name: value} (e.g. omega_phi=0.5) to the current speeds."""
        k = self.eq.index
        eq50 = self._eq50()
        u_i = self._u[eq50].copy()
        for name, value in changes.items():
            coordinate = next((c for c, s in _SPEED_NAMES.items() if s == name), None)
            if coordinate is None or k.get(coordinate) not in eq50:
                if self.speed_hold == 'ideal' and name == 'v_xb':
                    raise ValueError('v_xb is held by the ideal motor (speed_hold ideal)')
                names = [_SPEED_NAMES[self.eq.coordinates[i]] for i in eq50]
                raise ValueError(f'can only kick the speeds {", ".join(names)}')
            u_i[eq50.index(k[coordinate])] += float(value)
        u = self.eq.velocities(self._q, u_i, eq50)
        self._start(self.t, self._q, u, self._z, choose=True)

    def stop_at(self, t: float):
        """Make the steps end exactly at time ``t`` (> now; ``inf`` lifts the stop)."""
        self._bound = float(t)
        self._start(self.t, self._q, self._u, self._z)

    @property
    def stopped(self) -> bool:
        """Tell whether the steps have reached the time set by :meth:`stop_at`."""
        return self._solver.status == 'finished'

    def impulse(self, name: str, amplitude: float):
        """
        Apply an impulsive input ``amplitude`` (N m s) of ``name`` now.

        The independent speeds jump by (T^T M T)^-1 T^T E a, the impulse of the
        generalized force E a projected on the admissible velocities; the dependent
        speeds follow from the constraints.
        """
        eq = self.eq
        column = {'lean_torque': 0, 'steer_torque': 1, 'motor_torque': 2}.get(name)
        if column is None:
            raise ValueError(f'unknown inputs [{name!r}]; known: lean_torque, '
                             'steer_torque, motor_torque')
        q, u = self._q, self._u
        D = eq.constraint_matrix(q)
        T, dep, D_dep = eq.velocity_basis(D, self.independent)
        M = eq.evaluate(q, u, T, dep, D_dep, None, self._tyre(q, u, self._F))[2]
        force = eq.input_matrix(q, u)[:, column]
        if self.speed_hold == 'ideal':
            if name == 'motor_torque':
                raise ValueError('motor_torque is set by the ideal motor '
                                 '(speed_hold ideal)')
            # The motor's impulse keeps theta_R' (the first independent speed).
            jump = eq.held_solve(T.T @ M @ T, T.T @ force, T[eq.motor_index])[0]
        else:
            jump = np.linalg.solve(T.T @ M @ T, T.T @ force)
        jump = jump * float(amplitude)
        self._start(self.t, q, T @ (u[self.independent] + jump), self._z)

    # -- the ODE -------------------------------------------------------------------
    def _choose(self, q):
        """Pick the forward independent speed conditioning D best (Eq. 50's first)."""
        D = self.eq.constraint_matrix(q)
        k = self.eq.index
        rest = [k[n] for n in _AI[1:] if n in k]
        # With tyres y_b' and psi_b' are independent; x_b' may stand in for y_b'
        # when the ideal motor holds theta_R' and the heading is across x.
        lateral = [] if self.eq.tyres is None else [[k[n] for n in FREED_SPEEDS]]
        if self.speed_hold == 'ideal':  # the held rate is an independent speed
            options = [[k['theta_R']] + rest + side for side in lateral or [[]]]
            options += [[k['theta_R']] + rest + [k['x_b'], k['psi_b']]] if lateral else []
        else:
            side = lateral[0] if lateral else []
            options = [[k[name]] + rest + side for name in _FORWARD if k[name] not in side]
        conds = []
        for ind in options:
            conds.append((np.linalg.cond(D[:, self.eq.dependent_speeds(ind)]), ind))
        best = min(conds, key=lambda c: c[0])
        if conds[0][0] < 10 * best[0]:  # Eq. (50) unless ten times worse
            best = conds[0]
        return np.array(best[1]), best[0]

    def _start(self, t, q, u, z, choose=False):
        """(Re)start the integrator at (t, q, u, z)."""
        if choose:
            self._repartition = False
            self.independent, self._cond = self._choose(q)
            names = tuple(self.eq.coordinates[i] for i in self.independent)
            if not self.partitions or self.partitions[-1][1] != names:
                self.partitions.append((t, names))
        self._qdep = q.copy()
        self.t, self._q, self._u, self._z = t, q, u, z
        y0 = np.concatenate([q[self.eq.free], u[self.independent], self._F, [z]])
        method = _METHODS[self.method]
        self._solver = method(self._rhs, t, y0, max(self._bound, t), rtol=self.rtol,
                              atol=self.atol, max_step=MAX_STEP)

    def _tyre(self, q, u, forces):
        """Return (kinematics, F_y) of the tyres for the evaluations, None without."""
        if self.eq.tyres is None:
            return None
        return self.eq.tyre_forces(q, u, forces)[:2]

    def _forces(self, y):
        """Return the relaxed tyres' forces of an integrated state y."""
        start = self._force_start()
        return y[start:start + len(self._F)]

    def _force_start(self) -> int:
        """Return where the relaxed tyres' forces start in y: after x_f and u_i."""
        return len(self.eq.free) + len(self.independent)

    def _motor(self, t, q, u, z, tyre=None):
        if self.speed_hold == 'ideal':
            *_, T, dep, D_dep = self._partition(q)
            tau = self.eq.evaluate_held(q, u, T, dep, D_dep,
                                        (self._inputs[0](t), self._inputs[1](t)), tyre)[5]
            return tau, 0.0
        if self.controller is None:
            return self._inputs[2](t), 0.0
        error = self.controller.command - self.eq.forward_speed(q, u)
        return self.controller.torque(error, z), self.controller.integral_rate(error, z)

    def _state(self, y):
        """Return (q, u, C_x, T, dep, D_dep) of the integrated state y."""
        eq = self.eq
        q = self._qdep.copy()
        q[eq.free] = y[:len(eq.free)]
        q, Cx = eq.solve_configuration(q, self._qdep)
        D = eq.constraint_matrix(q, Cx)
        T, dep, D_dep = eq.velocity_basis(D, self.independent)
        start = len(eq.free)
        u = T @ y[start:start + len(self.independent)]
        return q, u, D, T, dep, D_dep

    def _partition(self, q):
        """Return (D, T, dep, D_dep) of the current partition at q."""
        D = self.eq.constraint_matrix(q)
        T, dep, D_dep = self.eq.velocity_basis(D, self.independent)
        return D, T, dep, D_dep

    @property
    def y(self):
        """Return the integrated state (x_f, u_i, z) at the end of the last step."""
        return self._solver.y.copy()

    def derivative(self, t, y):
        """Return y' of the integrated state ``y`` = (x_f, u_i, z) at time ``t``."""
        return self._rhs(t, np.asarray(y, dtype=float))

    def configuration(self, y):
        """Return (x, x') (all coordinates and their rates) of an integrated state y."""
        q, u, *_ = self._state(np.asarray(y, dtype=float))
        return q, u

    def _rhs(self, t, y):
        q, u, _, T, dep, D_dep = self._state(y)
        self._qdep = q
        tyre, dF = None, self._F[:0]
        if self.eq.tyres is not None:
            kin, force, dF = self.eq.tyre_forces(q, u, self._forces(y))
            tyre = (kin, force)
        if self.speed_hold == 'ideal':
            du_i = self.eq.evaluate_held(q, u, T, dep, D_dep,
                                         (self._inputs[0](t), self._inputs[1](t)), tyre)[0]
            return np.concatenate([u[self.eq.free], du_i, dF, [0.0]])
        motor, dz = self._motor(t, q, u, y[-1], tyre)
        inputs = (self._inputs[0](t), self._inputs[1](t), motor)
        du_i = self.eq.accelerations(q, u, T, dep, D_dep, inputs, tyre)[0]
        return np.concatenate([u[self.eq.free], du_i, dF, [dz]])

    # -- stepping ------------------------------------------------------------------
    def step(self):
        """
        Take one integrator step; return the dense output over it.

        Raises ``FallError`` on a fall (the state stays at the last good step).  A change
        of the independent speeds that the step calls for is made at the start of the
        next step, so that the dense output returned reads in the partition it was
        integrated in (:meth:`outputs`, :meth:`configuration`).
        """
        if self._repartition:
            self._start(self.t, self._q, self._u, self._z, choose=True)
        solver = self._solver
        t_old = solver.t
        try:
            message = solver.step()
        except ConstraintError as err:
            raise FallError(f'lost contact after t = {t_old:.4f} s: {err}') from None
        if solver.status == 'failed':
            raise FallError(f'integration failed after t = {t_old:.4f} s: {message}')
        dense = solver.dense_output()
        q, u, D, *_ = self._state(solver.y)
        self.t, self._q, self._u, self._z = solver.t, q, u, solver.y[-1]
        self._F = self._forces(solver.y).copy()
        dep = self.eq.dependent_speeds(self.independent)
        self._repartition = bool(np.linalg.cond(D[:, dep]) > 10 * self._cond)
        return t_old, dense

    @property
    def warm_start(self) -> np.ndarray:
        """
        Return the configuration the next Newton solve of x_d starts from (a copy).

        Setting it (e.g. to a configuration of another run, as periodic.Shooter does)
        changes only where Newton's method starts, not the state.
        """
        return self._qdep.copy()

    @warm_start.setter
    def warm_start(self, q) -> None:
        self._qdep = np.array(q, dtype=float)

    @property
    def position(self):
        """Return (t, q, u, z) at the end of the last step."""
        return self.t, self._q, self._u, self._z

    @property
    def tyre_states(self) -> np.ndarray:
        """Return the relaxed tyres' forces F_y (N) at the end of the last step (a copy)."""
        return self._F.copy()

    def inputs_at(self, t, q, u, z, tyre_states=None):
        """Return (lean, steer, motor) torques at a state (with its tyre forces)."""
        tyre = None
        if self.speed_hold == 'ideal':  # only the ideal motor's torque needs the tyres
            tyre = self._tyre(q, u, self._F if tyre_states is None else tyre_states)
        return (self._inputs[0](t), self._inputs[1](t), self._motor(t, q, u, z, tyre)[0])

    def check_fall(self, q):
        """Return a message if q is a fall (|phi_b| past the limit), else None."""
        phi = q[self.eq.index['phi_b']]
        if abs(phi) > self.fall_lean:
            return (f'fell: |phi_b| = {abs(phi):.3f} rad passed the limit '
                    f'{self.fall_lean:.3f} rad')
        return None

    def outputs(self, t, y):
        """
        Return the outputs of a state y of the dense output, in one evaluation.

        A dict with q, u, z, the inputs, the energy, the forward speed, the normal
        contact forces (rear, front; N) and the constraint residuals; with tyres also
        ``tyres``: {lateral_force (N), slip_angle, camber (rad)}, each (rear, front).
        """
        eq = self.eq
        q, u, D, T, dep, D_dep = self._state(y)
        z = y[-1]
        forces = self._forces(y)
        tyre = self._tyre(q, u, forces)
        if self.speed_hold == 'ideal':
            _, a, M, Q, V, tau = eq.evaluate_held(q, u, T, dep, D_dep,
                                                  (self._inputs[0](t), self._inputs[1](t)),
                                                  tyre)
            inputs = (self._inputs[0](t), self._inputs[1](t), tau)
        else:
            inputs = self.inputs_at(t, q, u, z, forces)
            _, a, M, Q, V = eq.evaluate(q, u, T, dep, D_dep, inputs, tyre)
        lam = eq.multipliers(D, M, Q, a)
        out = {'q': q, 'u': u, 'z': z, 'inputs': inputs, 'energy': eq.energy(q, u, V),
               'forward_speed': eq.forward_speed(q, u), 'normal': (-lam[0], -lam[1]),
               'holonomic': float(np.max(np.abs(eq.holonomic(q)[0]))),
               'nonholonomic': float(np.max(np.abs(D[6:] @ u)))}
        if tyre is not None:
            kin, force = tyre
            out['tyres'] = {'lateral_force': tuple(force), 'slip_angle': tuple(kin.slip_angle),
                            'camber': tuple(kin.camber)}
        return out

    def state_index(self, coordinate: str, rate: bool = False) -> int:
        """
        Return the index in the integrated state y of a coordinate, or of its rate.

        Raises ``ValueError`` when y does not hold it (a dependent coordinate x_d of
        Eq. 50, or a rate that is a dependent speed of the current partition).

        Parameters
        ----------
        coordinate : str
            A coordinate of ``eq.coordinates`` (``phi_b``, ``theta_R``, ...).
        rate : bool
            The index of its rate x' among the independent speeds instead.

        """
        k = self.eq.index.get(coordinate)
        if k is None:
            raise ValueError(f'unknown coordinate {coordinate!r}; known: '
                             f'{", ".join(self.eq.coordinates)}')
        if rate:
            where, offset = np.flatnonzero(np.asarray(self.independent) == k), len(self.eq.free)
        else:
            where, offset = np.flatnonzero(np.asarray(self.eq.free) == k), 0
        if not where.size:
            raise ValueError(f'the integrated state does not hold {coordinate}'
                             + ("'s rate" if rate else '') + ' (a dependent one)')
        return offset + int(where[0])

    def force_index(self, name: str) -> int:
        """
        Return the index in the integrated state y of a relaxed tyre's force (``F_yR``).

        Raises ``ValueError`` when y does not hold it (no tyres, or a tyre without
        relaxation, whose force is no state).
        """
        names = () if self.eq.tyres is None else self.eq.tyres.force_names
        if name not in names:
            raise ValueError(f'the integrated state does not hold {name!r}; its tyre '
                             f'forces: {", ".join(names) or "none"}')
        return self._force_start() + names.index(name)

    def flow(self, y0, duration: float, columns=(), step: float = 1e-5,
             sensitivity_atol: float = 1e-9, times=()):
        """
        Integrate y from (t = 0, ``y0``) to ``duration``, with its sensitivity matrix.

        For the shooting of periodic orbits (:class:`~.periodic.Shooter`): one
        partition throughout (the ideal motor's is fixed), steps at most ``MAX_STEP``.
        Raises ``FallError`` on a lean past ``fall_lean`` (with its time) or a lost
        contact.  Only the warm start of x_d changes in the simulator.

        Parameters
        ----------
        y0 : array
            Integrated state at t = 0 (:attr:`y`'s layout).
        duration : float
            End time T (s).
        columns : sequence of int
            Rows P of y whose sensitivity Phi = dy_P(T)/dy_P(0) is integrated with y:
            Phi' = A(t) Phi, A = df_P/dy_P by central differences of step ``step``,
            their Newton solves of x_d started at the centre's configuration (empty:
            y alone).
        step : float
            Step h of the central differences (in y's units).
        sensitivity_atol : float
            Absolute tolerance of Phi's entries (``atol`` is y's).
        times : sequence of float
            Times in [0, T] at which y is sampled (from the steps' dense output).

        Returns
        -------
        y_T, Phi, samples : ndarray
            y(T), Phi (k x k, or None without ``columns``) and y at ``times``
            (len(times) x len(y)).

        """
        y0 = np.asarray(y0, dtype=float)
        cols = np.asarray(columns, dtype=int)
        ny, k = y0.size, cols.size
        lean = self.state_index('phi_b')

        def rhs(t, Y):
            y = Y[:ny]
            f = self.derivative(t, y)
            if not k:
                return f
            centre = self.warm_start
            A = np.empty((k, k))
            for j, c in enumerate(cols):
                yp, ym = y.copy(), y.copy()
                yp[c] += step
                ym[c] -= step
                fp = self.derivative(t, yp)
                self.warm_start = centre
                fm = self.derivative(t, ym)
                self.warm_start = centre
                A[:, j] = (fp[cols] - fm[cols]) / (2 * step)
            return np.concatenate([f, (A @ Y[ny:].reshape(k, k)).ravel()])

        def fall(t, Y):
            return self.fall_lean - abs(Y[lean])
        fall.terminal = True
        times = np.asarray(times, dtype=float)
        Y0 = np.concatenate([y0, np.eye(k).ravel()])
        atol = np.concatenate([np.full(ny, self.atol), np.full(k * k, sensitivity_atol)])
        try:
            sol = solve_ivp(rhs, (0.0, float(duration)), Y0, method=_METHODS[self.method],
                            rtol=self.rtol, atol=atol, max_step=MAX_STEP,
                            dense_output=bool(times.size), events=fall)
        except (ConstraintError, np.linalg.LinAlgError) as err:
            raise FallError(f'lost contact within {float(duration):.4g} s: {err}') from None
        if sol.status == 1:
            raise FallError(f'fell at t = {sol.t_events[0][0]:.4g} s: |phi_b| reached the '
                            f'limit {self.fall_lean:.4g} rad')
        if sol.status != 0:
            raise FallError(f'integration failed after t = {sol.t[-1]:.4g} s: {sol.message}')
        samples = sol.sol(times)[:ny].T if times.size else np.zeros((0, ny))
        return sol.y[:ny, -1], sol.y[ny:, -1].reshape(k, k) if k else None, samples


def sample_times(duration: float, dt: float) -> np.ndarray:
    """Return 0, dt, ..., duration (the last one included if on the grid)."""
    if not (duration > 0 and dt > 0 and math.isfinite(duration) and math.isfinite(dt)):
        raise ValueError('duration and dt must be finite and > 0')
    n = int(math.floor(duration / dt + 1e-9))
    return np.arange(n + 1) * dt
