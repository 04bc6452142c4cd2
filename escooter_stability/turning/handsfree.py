"""
Hands-free steady turns (T_delta = 0): the branch that leaves straight running.

Straight running is a hands-free turn of curvature 0 at every speed.  Where the capsize
eigenvalue of J(v) crosses zero (the capsize speed v_c) the static lateral equations are
singular and a branch of hands-free circular motions leaves it (Basu-Mandal,
Chatterjee & Papadopoulos 2007 traced it for the Whipple bicycle).  It is followed here
by pseudo-arclength continuation of the turn conditions of :mod:`.equations` with
T_delta = 0 in x = (x_s, kappa, v), from the null vector at v_c, and every point is
judged by the eigenvalues of the turn with T_delta = 0 held.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable, Optional

import numpy as np

from .equations import complex_step_jacobian
from .steady import TurnError, TurnSolver
from ..analysis import stability
from ..model import FALL_LEAN
from ..model.tyres import require_nonholonomic
from ..simulation.equations import ConstraintError

__all__ = ['HandsFreeBranch', 'hands_free_branch']

_TOL = 1e-11


@dataclass(frozen=True)
class HandsFreeBranch:
    """
    Points of the hands-free branch, in continuation order (arrays of equal length).

    ``speed`` (m/s), ``curvature`` (1/m, > 0: the left-turning half; the right one is
    its mirror), ``lean``, ``steer`` (rad), ``margin`` (1/s, largest real part of the
    turn's physical eigenvalues) and ``is_stable``; ``capsize_speed`` is where it leaves
    straight running, ``stop`` why the continuation ended.
    """

    capsize_speed: float
    speed: np.ndarray
    curvature: np.ndarray
    lean: np.ndarray
    steer: np.ndarray
    margin: np.ndarray
    stop: str

    @property
    def is_stable(self) -> np.ndarray:
        """Flag per point: every physical eigenvalue has a negative real part."""
        return self.margin < 0.0

    @property
    def radius(self) -> np.ndarray:
        """Radius of the rear contact's path (m)."""
        with np.errstate(divide='ignore'):
            return 1.0 / self.curvature

    def stable_speed_ranges(self):
        """Return [(v_start, v_end)] of the stable stretches along the branch (m/s)."""
        out, start, previous = [], None, None
        for v, stable in zip(self.speed, self.is_stable):
            if stable and start is None:
                start = v
            elif not stable and start is not None:
                out.append((float(start), float(previous)))
                start = None
            previous = v
        if start is not None:
            out.append((float(start), float(previous)))
        return out


def _residual(solver, x):
    k = solver.k
    y = np.concatenate([x[:k], [0.0]])
    return solver.equations.steady_residual(y, x[k + 1], x[k])


def _tangent(J, previous=None):
    t = np.linalg.svd(J)[2][-1]
    if previous is not None and t @ previous < 0:
        t = -t
    return t


def hands_free_branch(parameters, v_max: float = 12.0, step: float = 0.02,
                      max_points: int = 400, max_lean: float = FALL_LEAN,
                      solver: Optional[TurnSolver] = None,
                      progress: Optional[Callable[[int, int], None]] = None
                      ) -> HandsFreeBranch:
    """
    Trace the hands-free branch from the capsize speed (pseudo-arclength continuation).

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle.
    v_max : float
        Stop when the speed leaves [0, v_max] (m/s); the capsize speed is sought there.
    step : float
        Arclength step in (x_s [rad, m], kappa [1/m], v [m/s]).
    max_points : int
        Largest number of points.
    max_lean : float
        Stop when |lean| passes this (rad); by default where the scooter counts as fallen.
    solver : TurnSolver, optional
        The solver of ``parameters``, if already built.
    progress : callable, optional
        ``progress(points, max_points)`` after each point.

    Raises
    ------
    TurnError
        When straight running has no capsize speed in [0, v_max], or for a ``v_max``,
        ``step``, ``max_points`` or ``max_lean`` out of range.

    """
    for name, value in (('v_max', v_max), ('step', step), ('max_lean', max_lean)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise TurnError(f'{name} must be a finite number > 0, got {value!r}')
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 1:
        raise TurnError(f'max_points must be an integer >= 1, got {max_points!r}')
    require_nonholonomic(solver.parameters if solver else parameters, 'hands-free',
                         'its branch continuation does not carry the slip unknowns yet')
    solver = solver or TurnSolver(parameters)
    k = solver.k
    v_c = stability(solver.model, 0.0, v_max, 0.05).capsize_speed
    if v_c is None:
        raise TurnError(f'no capsize speed in 0-{v_max:g} m/s: no hands-free branch '
                        'leaves straight running')
    x = np.concatenate([solver.equations.straight_shape, [0.0, v_c]])
    # At v_c the static equations are singular; the branch leaves along the null vector.
    Jy = complex_step_jacobian(lambda z: _residual(solver, np.concatenate([z, [v_c]])),
                               x[:-1])
    t = np.concatenate([np.linalg.svd(Jy)[2][-1], [0.0]])
    if t[k] < 0:
        t = -t
    points, stop = [], 'max_points'
    h = step
    while len(points) < max_points:
        guess = x + h * t
        try:
            new = _correct(solver, guess, t)
        except (TurnError, ConstraintError, np.linalg.LinAlgError):
            new = None
        if new is None:
            h /= 2
            if h < step / 64:
                stop = 'the continuation stalled'
                break
            continue
        J = complex_step_jacobian(lambda z: _residual(solver, z), new)
        t = _tangent(J, t)
        x = new
        h = min(step, 1.5 * h)
        speed, kappa = x[k + 1], x[k]
        if not 0.0 <= speed <= v_max:
            stop = f'the speed left 0-{v_max:g} m/s'
            break
        if abs(x[0]) > max_lean:
            stop = f'the lean passed {max_lean:g} rad'
            break
        try:
            A, _ = solver.linearize(np.concatenate([x[:k], [0.0]]), speed)
            margin = float(np.max(solver.split(A)[0].real))
        except (ConstraintError, np.linalg.LinAlgError):
            margin = math.nan
        points.append((speed, kappa, x[0], x[1], margin))
        if progress is not None:
            progress(len(points), max_points)
    arr = np.array(points).reshape(-1, 5)
    return HandsFreeBranch(capsize_speed=float(v_c), speed=arr[:, 0], curvature=arr[:, 1],
                           lean=arr[:, 2], steer=arr[:, 3], margin=arr[:, 4], stop=stop)


def _correct(solver, x, t):
    """Newton on G(x) = 0 and t . (x - x_pred) = 0; None if it does not converge."""
    pred = x.copy()
    for _ in range(12):
        if abs(x[0]) >= math.pi / 2 or abs(x[1]) >= math.pi / 2:
            return None
        r = np.concatenate([_residual(solver, x), [t @ (x - pred)]])
        if np.max(np.abs(r)) < _TOL:
            return x
        J = np.vstack([complex_step_jacobian(lambda z: _residual(solver, z), x), t])
        x = x - np.linalg.solve(J, r)
        if not np.all(np.isfinite(x)):
            return None
    return None
