"""
Steady turns of the nonlinear model and their stability.

:func:`steady_turn` solves the turn equations of :mod:`.equations` (Newton with the
complex-step Jacobian) for the lean, steer, pitch, suspension deflections, contact
angles and the steer torque T_delta (T_phi = 0) at a rear-contact speed v and signed
radius R of the rear contact's path (R > 0 turns left: x forward, y left, z up).  It
starts from the linear static solution of J(v) and G and continues in the curvature
kappa = 1/R from straight running, halving the step where Newton stalls.  Along the
way the eigenvalues of the reduced equations, linearized with T_delta held, are
tracked from those of J(v), so the modes keep their straight-running names.

With tyres the unknowns are y = (x_s, w, v_l, r, tau, T_delta) (the lateral velocity
and the yaw rate of G_B, the hub motor's torque that makes up for the tyres'
dissipation; :mod:`.equations`), the tyres' loads are the turn's own normal forces
(solved by a fixed point around Newton), the turn reports its ``slip_angles``, and its
linearization holds T_delta and tau; the family's near-zero eigenvalue set apart as
``trivial`` is then the speed mode at the held motor torque.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Dict, Optional, Tuple

import numpy as np

from .equations import complex_step_jacobian, TurnEquations
from ..analysis import eigenvalues as straight_eigenvalues, MODES
from ..analysis.tracking import greedy_match
from ..model import FALL_LEAN, LinearizedModel
from ..simulation.equations import ConstraintError
from ..specs import finite_number

__all__ = ['SteadyTurn', 'TurnError', 'TurnSolver', 'TurnStability', 'linear_slip_turn',
           'linear_turn', 'steady_turn']

_TOL = 1e-12
_FLOOR_TOL = 1e-10
_ITERATIONS = 25
#: Fixed-point iterations of the tyres' loads, and their relative tolerance.
_LOAD_ITERATIONS = 30
_LOAD_TOL = 1e-13
_STEPS = 8
_MIN_FRACTION = 1.0 / 512
_RIGHT_ANGLE = math.pi / 2


class TurnError(ValueError):
    """No steady turn exists (a fall, lost contact, steer past 90 degrees) or bad input."""


class TurnStability:
    """The stability of a turn from its ``eigenvalues`` (all physical), for the results."""

    @property
    def margin(self) -> float:
        """Largest real part of the physical eigenvalues (1/s)."""
        return float(np.max(self.eigenvalues.real))

    @property
    def is_stable(self) -> bool:
        """Return True when every physical eigenvalue has a negative real part."""
        return self.margin < 0.0


@dataclass(frozen=True)
class SteadyTurn(TurnStability):
    """
    One steady turn: configuration, steer torque and stability.

    ``eigenvalues`` are the physical eigenvalues of the reduced equations linearized
    about the turn with T_delta held (complex pairs with the positive imaginary part
    first, in the order of ``MODES``), ``modes`` their names continued from straight
    running; ``trivial`` is the zero of the family of turns (w, the forward speed,
    can change at constant T_delta).  Angles in rad, torque in N m.
    """

    speed: float
    curvature: float
    lean: float
    steer: float
    pitch: float
    steer_torque: float
    yaw_rate: float
    coordinates: Dict[str, float]
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]
    trivial: np.ndarray
    residual: float
    normal_forces: Tuple[float, float]
    state: np.ndarray = field(repr=False)
    jacobian: np.ndarray = field(repr=False)
    #: With tyres: the slip angles alpha (rad), lateral forces F_y (N) of the rear and
    #: front tyre and the hub motor's torque (N m) that holds the speed; else None.
    slip_angles: Optional[Tuple[float, float]] = None
    lateral_forces: Optional[Tuple[float, float]] = None
    motor_torque: Optional[float] = None

    @property
    def radius(self) -> float:
        """Signed radius of the rear contact's path (m), inf when straight."""
        return math.inf if self.curvature == 0.0 else 1.0 / self.curvature


def linear_turn(model: LinearizedModel, speed: float, curvature: float):
    """
    Return (phi_b, delta, T_delta) of the linear model's steady turn.

    X' = J(v) X + G u with constant phi_b, delta and u = (0, T_delta): the rows of
    omega_phi and omega_delta vanish, and psi_b' = v kappa with psi_b' = v J1[psi, delta]
    delta (J is quadratic in v, the yaw rate linear in delta v).
    """
    s = {n: i for i, n in enumerate(model.states)}
    J, G = model.jacobian(speed), model.input_matrix()
    delta = curvature / model.J1[s['psi_b'], s['delta']]
    # With the upper body its lean phi_U is constant too (its rate's row vanishes).
    lean = ['phi_U'] if 'phi_U' in s else []
    rows = [s['omega_phi'], s['omega_delta']] + [s['omega_phi_U'] for _ in lean]
    A = np.column_stack([J[rows, s['phi_b']]] + [J[rows, s[n]] for n in lean] + [G[rows, 1]])
    solution = np.linalg.solve(A, -J[rows, s['delta']] * delta)
    return float(solution[0]), float(delta), float(solution[-1])


def linear_slip_turn(model: LinearizedModel, speed: float, curvature: float):
    """
    Return (phi_b, delta, w_yb, T_delta) of the linear model with tyres in a steady turn.

    Constant phi_b, delta[, phi_U], w_yb and forces with omega_psi = v kappa: the rows of
    their rates vanish (y_b and psi_b are cyclic in the heading frame of
    ``model.linear_tyres``).
    """
    s = {n: i for i, n in enumerate(model.states)}
    J, G = model.jacobian(speed), model.input_matrix()
    lean = ['phi_U'] if 'phi_U' in s else []
    forces = [n for n in ('F_yR', 'F_yF') if n in s]
    unknowns = [s[n] for n in ['phi_b', 'delta'] + lean + ['w_yb'] + forces]
    rows = [s[n] for n in ['omega_phi', 'omega_delta'] + ['omega_phi_U' for _ in lean]
            + ['w_yb', 'omega_psi'] + forces]
    A = np.column_stack([J[rows][:, unknowns], G[rows, 1]])
    solution = np.linalg.solve(A, -J[rows, s['omega_psi']] * speed * curvature)
    return (float(solution[0]), float(solution[1]), float(solution[2 + len(lean)]),
            float(solution[-1]))


def _finite(name, x):
    return finite_number(name, x, TurnError)


class TurnSolver:
    """
    Steady turns of one parameter set (models built once, turns solved on demand).

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle.
    tyre_loads : str
        With tyres: 'turn' (the default) holds them at the turn's own normal forces
        (the cornering coefficient follows the load), 'reference' at the loads of
        straight running, as the linear analysis and the simulator do.

    """

    def __init__(self, parameters, tyre_loads: str = 'turn'):
        if tyre_loads not in ('turn', 'reference'):
            raise TurnError(f"tyre_loads must be 'turn' or 'reference', not {tyre_loads!r}")
        self.tyre_loads = tyre_loads
        self.parameters = parameters
        self.model = LinearizedModel(parameters)
        self.equations = TurnEquations(parameters)
        eq = self.equations
        self.k = eq.k
        self.slips = eq.slips
        self._straight = np.concatenate([eq.straight_shape, [0.0]])
        if self.slips:
            self._reference_loads = eq.eq.tyres.normal_loads

    def start(self, speed):
        """
        Return the point (0, y, q) of straight running at ``speed`` that paths start from.

        With tyres it also puts their loads back to straight running's.
        """
        if self.slips:
            self.equations.set_loads(self._reference_loads)
        y = self.straight(speed)
        return 0.0, y, self.equations.configuration(y[:self.k])

    def motor_torque(self, y) -> float:
        """Return the hub motor's torque tau of the unknowns y (0 without tyres)."""
        return y[self.k + 3] if self.slips else 0.0

    def straight(self, speed):
        """Return the unknowns y of straight running at ``speed``."""
        if not self.slips:
            return self._straight.copy()
        eq = self.equations
        q = eq.configuration(eq.straight_shape)
        T = eq.velocity_basis(q)[0]
        w = speed / eq.kinematics(q, T)[1]
        return np.concatenate([eq.straight_shape, [w, 0.0, 0.0, 0.0, 0.0]])

    # -- equilibria ----------------------------------------------------------------
    def _check(self, y):
        """Raise TurnError if the shape y is no turn (fall, steer past 90 degrees)."""
        phi, delta = y[0], y[1]
        if not (abs(phi) < _RIGHT_ANGLE):
            raise TurnError(f'no steady turn: the lean {phi:.4g} rad is past 90 degrees '
                            '(a fall)')
        if not (abs(delta) < _RIGHT_ANGLE):
            raise TurnError(f'no steady turn: the steer {delta:.4g} rad is past 90 degrees')

    def _check_lean(self, y, speed, kappa, curvature):
        """Raise TurnError if y, at ``kappa`` on the way to ``curvature``, leans past FALL_LEAN."""
        if abs(y[0]) >= FALL_LEAN:
            accel = speed ** 2 * abs(curvature) / self.parameters.gravity
            raise TurnError(
                f'no physical turn at v = {speed:g} m/s, R = {1 / curvature:g} m (v^2/R = '
                f'{accel:.3g} g): its lean would pass {math.degrees(FALL_LEAN):.0f} deg, where '
                f'the scooter counts as fallen ({math.degrees(abs(y[0])):.1f} deg already at '
                f'R = {1 / kappa:.3g} m)')

    def newton(self, y, speed, curvature, q=None):
        """
        Solve the steady-turn conditions from y = (x_s, T_delta); return (y, q, residual).

        With tyres y is (x_s, w, v_l, r, tau, T_delta), and the tyres' normal loads are
        iterated to the turn's own normal forces (to 1e-13 relative).  Raises TurnError
        when Newton does not converge or leaves the admissible set (|lean| or |steer|
        past 90 degrees; :meth:`path` ends the turns at FALL_LEAN).
        """
        if not self.slips or self.tyre_loads == 'reference':
            return self._newton(y, speed, curvature, q)
        eq = self.equations
        for _ in range(_LOAD_ITERATIONS):
            y, q, residual = self._newton(y, speed, curvature, q)
            loads = eq.eq.tyres.normal_loads
            normal = self.normal_forces(q, eq.state(y, speed, q)[2], y[-1],
                                        self.motor_torque(y))
            if max(abs(a - b) for a, b in zip(normal, loads)) <= _LOAD_TOL * max(normal):
                return y, q, residual
            if min(normal) <= 0.0:
                raise TurnError('no steady turn: a wheel lifts off (normal forces '
                                f'{normal[0]:.5g}, {normal[1]:.5g} N)')
            eq.set_loads(normal)
        raise TurnError(f'no steady turn: the tyre loads did not settle at speed {speed:g} '
                        f'm/s, curvature {curvature:g} 1/m')

    def _newton(self, y, speed, curvature, q=None):
        """Newton on the steady-turn conditions at the tyres' loads held (see newton)."""
        eq = self.equations
        y = np.array(y, dtype=float)
        guess = q
        for _ in range(_ITERATIONS):
            self._check(y)
            try:
                r = eq.steady_residual(y, speed, curvature, guess)
                if np.max(np.abs(r)) < _TOL:
                    q = eq.configuration(y[:self.k], guess)
                    return y, q, float(np.max(np.abs(r)))
                jac = complex_step_jacobian(
                    lambda x: eq.steady_residual(x, speed, curvature, guess), y)
                step = np.linalg.solve(jac, r)
            except (ConstraintError, np.linalg.LinAlgError) as err:
                raise TurnError(f'no steady turn: lost contact ({err})') from None
            # Stiff tyres (F_z C_alpha alpha) put the rounding of the residual above
            # _TOL: a step at the rounding of y with the residual under 1e-10 is converged.
            if (np.max(np.abs(r)) < _FLOOR_TOL
                    and np.max(np.abs(step)) <= 1e-15 * max(1.0, np.max(np.abs(y)))):
                q = eq.configuration(y[:self.k], guess)
                return y, q, float(np.max(np.abs(r)))
            y = y - step
            if not np.all(np.isfinite(y)):
                break
            if np.all(np.abs(y[:2]) < _RIGHT_ANGLE):
                try:
                    guess = eq.configuration(y[:self.k], guess)
                except ConstraintError as err:
                    raise TurnError(f'no steady turn: lost contact ({err})') from None
        raise TurnError(f'no steady turn: Newton did not converge at speed {speed:g} m/s, '
                        f'curvature {curvature:g} 1/m')

    def path(self, speed, curvature, steps: int = _STEPS, start=None):
        """
        Continue to ``curvature``; yield (kappa, y, q) per step.

        From ``start`` = (kappa, y, q), a solved turn at this speed (not yielded), or
        from straight running (yielded first).  The step in kappa starts at 1/steps of
        the way and is halved where Newton fails (down to 1/512), with the linear
        solution as the first predictor and a secant predictor after.
        """
        speed = _finite('speed', speed)
        curvature = _finite('curvature', curvature)
        if start is None:
            start = self.start(speed)
            yield start
        kappa, y_prev, q = start
        kappa0, span = kappa, curvature - kappa
        slope, fraction, done = None, 1.0 / steps, 0.0
        while done < 1.0:
            f = min(1.0, done + fraction)
            target = curvature if f == 1.0 else kappa0 + f * span
            h = target - kappa
            if slope is None and self.slips:
                phi, delta, lateral, torque = linear_slip_turn(self.model, speed, h)
                guess = y_prev.copy()
                guess[:2] += (phi, delta)
                guess[self.k + 1:self.k + 3] += (lateral, speed * h)
                guess[-1] += torque
            elif slope is None:
                phi, delta, torque = linear_turn(self.model, speed, h)
                guess = y_prev.copy()
                guess[:2] += (phi, delta)
                guess[-1] += torque
            else:
                guess = y_prev + slope * h
            try:
                y, q, _ = self.newton(guess, speed, target, q)
            except TurnError:
                fraction /= 2
                if fraction < _MIN_FRACTION:
                    raise
                continue
            self._check_lean(y, speed, target, curvature)
            slope = (y - y_prev) / h
            y_prev, kappa, done = y, target, f
            yield kappa, y, q

    # -- stability -----------------------------------------------------------------
    def linearize(self, y, speed, q=None):
        """Return (A, Z) of the reduced equations about the turn y, T_delta held."""
        eq = self.equations
        q, _, Z = eq.state(y, speed, q)
        tau = self.motor_torque(y)
        A = complex_step_jacobian(lambda z: eq.rates(z, y[-1], q, tau), Z)
        return A, Z

    @staticmethod
    def split(A):
        """Return (physical eigenvalues, the family's zero) of the reduced Jacobian A."""
        values, vectors = np.linalg.eig(A)
        null = np.linalg.svd(A)[2][-1].conj()
        overlap = np.abs(null @ vectors) / np.linalg.norm(vectors, axis=0)
        i = int(np.argmax(overlap))
        return np.delete(values, i), values[i:i + 1]

    def turn(self, speed, radius=None, curvature=None, steps: int = _STEPS) -> SteadyTurn:
        """
        Return the steady turn at rear-contact ``speed`` (m/s) and ``radius`` (m).

        Give either the signed ``radius`` R (R > 0 turns left) or the ``curvature``
        1/R (0 is straight running).  Raises ``TurnError`` when no turn exists.
        """
        if (radius is None) == (curvature is None):
            raise TurnError('give either radius or curvature')
        if radius is not None:
            radius = _finite('radius', radius)
            if radius == 0.0:
                raise TurnError('radius must be nonzero (positive turns left)')
            curvature = 1.0 / radius
        speed = _finite('speed', speed)
        straight = straight_eigenvalues(self.model, speed)
        keep = ~straight.trivial
        names = [m for m, t in zip(straight.modes, straight.trivial) if not t]
        previous = straight.eigenvalues[keep]
        for kappa, y, q in self.path(speed, curvature, steps):
            A, Z = self.linearize(y, speed, q)
            values, trivial = self.split(A)
            match = greedy_match(list(values), list(previous))
            ordered = np.empty_like(previous)
            for i, j in match.items():
                ordered[j] = values[i]
            previous = ordered
        return self._result(speed, curvature, y, q, previous, names, trivial, A, Z)

    def _result(self, speed, curvature, y, q, values, names, trivial, A, Z):
        eq = self.equations
        index = eq.eq.index
        tau = self.motor_torque(y)
        normal = self.normal_forces(q, Z, y[-1], tau)
        if min(normal) <= 0.0:
            raise TurnError('no steady turn: a wheel lifts off (normal forces '
                            f'{normal[0]:.5g}, {normal[1]:.5g} N)')
        rank = {m: r for r, m in enumerate(MODES)}
        order = sorted(range(len(values)),
                       key=lambda j: (rank[names[j]], -values[j].imag))
        residual = float(np.max(np.abs(eq.steady_residual(y, speed, curvature, q))))
        T = eq.velocity_basis(q)[0]
        tyres = {}
        if self.slips:
            kin, force, _ = eq.tyre_state(q, T @ eq.speeds(Z), None)
            tyres = {'slip_angles': tuple(float(a) for a in kin.slip_angle),
                     'lateral_forces': tuple(float(f) for f in force),
                     'motor_torque': float(tau)}
        return SteadyTurn(
            speed=speed, curvature=curvature, lean=float(y[0]), steer=float(y[1]),
            pitch=float(q[index['theta_b']]), steer_torque=float(y[-1]),
            yaw_rate=float((T @ eq.speeds(Z))[index['psi_b']]), **tyres,
            coordinates={n: float(q[i]) for n, i in index.items()},
            eigenvalues=values[order], modes=tuple(names[j] for j in order),
            trivial=trivial, residual=residual, normal_forces=normal, state=Z,
            jacobian=A)

    def normal_forces(self, q, Z, torque, motor_torque=0.0) -> Tuple[float, float]:
        """Return the normal contact forces (rear, front; N) of the turn (Eq. 41)."""
        eq = self.equations
        nl = eq.eq
        D = nl.constraint_matrix(q)
        T, dep, D_dep = nl.velocity_basis(D, eq.independent)
        u = T @ eq.speeds(Z)
        tyre = None
        if self.slips:
            tyre = nl.tyre_forces(q, u, Z[2 * self.k + 3:])[:2]
        _, a, M, Q, _ = nl.evaluate(q, u, T, dep, D_dep, (0.0, torque, motor_torque), tyre)
        lam = nl.multipliers(D, M, Q, a)
        return float(-lam[0]), float(-lam[1])


def steady_turn(parameters, speed: float, radius: float,
                solver: Optional[TurnSolver] = None) -> SteadyTurn:
    """Return the steady turn of ``parameters`` at ``speed`` (m/s), ``radius`` (m)."""
    return (solver or TurnSolver(parameters)).turn(speed, radius=radius)
