"""
A table of steady turns over (v, kappa) for live use, with its interpolation error.

Solving a turn and its eigenvalues costs tens of milliseconds; a monitor answering
100 messages a second cannot afford it per message.  :class:`TurnTable` solves the
turns once per parameter set on a grid of speeds and lateral accelerations a = v^2 kappa,
kappa >= 0 (the right
turns are the mirror images: lean, steer and torque change sign, the eigenvalues stay;
tested to 1e-10), continuing along kappa from straight running at every speed with the
modes tracked (:meth:`TurnSolver.path`), and answers a lookup by bilinear
interpolation in microseconds.  It states its error: at the centre of every checked
cell the turn is solved exactly and compared with the interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import time
from typing import Dict, Optional, Tuple

import numpy as np

from .steady import linear_turn, TurnError, TurnSolver, TurnStability
from ..analysis import eigenvalues as straight_eigenvalues
from ..analysis.tracking import greedy_match
from ..model.tyres import require_nonholonomic

__all__ = ['TurnLookup', 'TurnTable']


@dataclass(frozen=True)
class TurnLookup(TurnStability):
    """An interpolated steady turn: angles in rad, torque in N m, eigenvalues in 1/s."""

    speed: float
    curvature: float
    lean: float
    steer: float
    steer_torque: float
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]

    @property
    def dominant_mode(self) -> str:
        """Name of the eigenvalue with the largest real part."""
        return self.modes[int(np.argmax(self.eigenvalues.real))]


class TurnTable:
    """
    Steady turns of one parameter set on speeds x lateral accelerations, interpolated.

    Parameters
    ----------
    solver : TurnSolver
        The parameter set's solver.
    speeds : sequence of float
        Increasing grid speeds (m/s).
    max_acceleration : float
        Largest lateral acceleration a = v^2 |kappa| (m/s^2) of the table: the grid is
        uniform in a at each speed, where lean and steer move most evenly.
    acceleration_points : int
        Number of accelerations of the grid (at least 2).
    check_every : int
        Check the interpolation at the centre of every ``check_every``-th cell
        (in both directions); 0 skips the check.
    pause : callable, optional
        Called with the seconds each turn took, after it (a background build can
        sleep as long, to leave the processor to others).

    """

    def __init__(self, solver: TurnSolver, speeds, max_acceleration: float = 6.0,
                 acceleration_points: int = 13, check_every: int = 2, pause=None):
        require_nonholonomic(solver.parameters, 'the turn table',
                             "it interpolates the rolling model's turns only")
        self.speeds = np.asarray(speeds, dtype=float)
        self._pause = pause
        if (self.speeds.ndim != 1 or self.speeds.size < 2 or np.any(np.diff(self.speeds) <= 0)
                or self.speeds[0] <= 0):
            raise TurnError('the table needs at least two increasing speeds above 0')
        if not (max_acceleration > 0 and math.isfinite(max_acceleration)) or (
                acceleration_points < 2):
            raise TurnError('the table needs max_acceleration > 0 and two points or more')
        self.accelerations = np.linspace(0.0, max_acceleration, int(acceleration_points))
        ns, nk = self.speeds.size, self.accelerations.size
        n = 2 * solver.k
        # Stored: the parts that J(v) and G do not give at once, so that the
        # interpolation only carries a smooth correction (0 at kappa = 0):
        # (lean, steer, torque) - kappa * linear_turn(v, 1) and eig - eig of J(v).
        self.model = solver.model
        self.values = np.full((ns, nk, 3), math.nan)
        self.eig = np.full((ns, nk, n), math.nan, complex)
        self.modes = []
        for i, v in enumerate(self.speeds):
            self.modes.append(self._fill(solver, i, v))
        self.error = self._check(solver, check_every) if check_every else {}

    def _fill(self, solver, i, v):
        """Continue along kappa at speed v, tracking the eigenvalues from J(v)."""
        straight = straight_eigenvalues(solver.model, v)
        keep = ~straight.trivial
        previous = start = straight.eigenvalues[keep]
        names = tuple(m for m, t in zip(straight.modes, straight.trivial) if not t)
        unit = np.array(linear_turn(solver.model, v, 1.0))
        point = None
        for j, kappa in enumerate(self.accelerations / v ** 2):
            self._rest()
            try:
                if point is None:
                    path = solver.path(v, 0.0, steps=1)
                    point = next(path)
                else:
                    for point in solver.path(v, kappa, steps=1, start=point):
                        pass
                _, y, q = point
                A, Z = solver.linearize(y, v, q)
                values = solver.split(A)[0]
                if min(solver.normal_forces(q, Z, y[-1])) <= 0.0:
                    break
            except TurnError:
                break
            ordered = np.empty_like(previous)
            for a, b in greedy_match(list(values), list(previous)).items():
                ordered[b] = values[a]
            previous = ordered
            self.values[i, j] = np.array((y[0], y[1], y[-1])) - kappa * unit
            self.eig[i, j] = ordered - start
        return names

    def _rest(self):
        """Let ``pause`` sleep as long as the work since the last call took."""
        now = time.perf_counter()
        if self._pause is not None and hasattr(self, '_since'):
            self._pause(now - self._since)
            now = time.perf_counter()
        self._since = now

    def _check(self, solver, every) -> Dict[str, float]:
        """Max |interpolated - exact| at checked cell centres, per quantity."""
        worst = {'lean': 0.0, 'steer': 0.0, 'steer_torque': 0.0, 'margin': 0.0,
                 'eigenvalues': 0.0}
        for i in range(0, self.speeds.size - 1, every):
            for j in range(0, self.accelerations.size - 1, every):
                v = 0.5 * (self.speeds[i] + self.speeds[i + 1])
                kappa = 0.5 * (self.accelerations[j] + self.accelerations[j + 1]) / v ** 2
                got = self.lookup(v, kappa)
                if got is None:
                    continue
                self._rest()
                try:
                    exact = solver.turn(v, curvature=kappa, steps=max(j + 1, 1))
                except TurnError:
                    continue
                for name in ('lean', 'steer', 'steer_torque'):
                    worst[name] = max(worst[name], abs(getattr(got, name)
                                                       - getattr(exact, name)))
                worst['margin'] = max(worst['margin'], abs(got.margin - exact.margin))
                worst['eigenvalues'] = max(worst['eigenvalues'],
                                           _matched_gap(got.eigenvalues, exact.eigenvalues))
        return worst

    def lookup(self, speed: float, curvature: float) -> Optional[TurnLookup]:
        """
        Return the interpolated turn at (speed, curvature), or None outside the table.

        None also where a corner of the cell has no steady turn.  Negative curvatures
        (right turns) are the mirror images of the left ones.
        """
        if not (math.isfinite(speed) and math.isfinite(curvature)):
            return None
        sign = -1.0 if curvature < 0 else 1.0
        kappa = abs(curvature)
        s, k = self.speeds, self.accelerations
        lateral = speed * speed * kappa
        if not (s[0] <= speed <= s[-1] and lateral <= k[-1]):
            return None
        i = min(int(np.searchsorted(s, speed, side='right')) - 1, s.size - 2)
        j = min(int(np.searchsorted(k, lateral, side='right')) - 1, k.size - 2)
        a = (speed - s[i]) / (s[i + 1] - s[i])
        b = (lateral - k[j]) / (k[j + 1] - k[j])
        weights = ((1 - a) * (1 - b), (1 - a) * b, a * (1 - b), a * b)
        corners = ((i, j), (i, j + 1), (i + 1, j), (i + 1, j + 1))
        values = sum(w * self.values[c] for w, c in zip(weights, corners))
        values = values + kappa * np.array(linear_turn(self.model, speed, 1.0))
        if not np.all(np.isfinite(values)):
            return None
        straight = straight_eigenvalues(self.model, speed)
        modes = tuple(m for m, t in zip(straight.modes, straight.trivial) if not t)
        if self.modes[i] == self.modes[i + 1] == modes:
            eig = sum(w * self.eig[c] for w, c in zip(weights, corners))
        else:  # the names differ between the speeds: the nearer speed's correction
            row = i if a < 0.5 else i + 1
            if self.modes[row] != modes:
                return None
            eig = (1 - b) * self.eig[row, j] + b * self.eig[row, j + 1]
        eig = eig + straight.eigenvalues[~straight.trivial]
        if not np.all(np.isfinite(eig)):
            return None
        return TurnLookup(speed=float(speed), curvature=float(curvature),
                          lean=sign * float(values[0]), steer=sign * float(values[1]),
                          steer_torque=sign * float(values[2]), eigenvalues=eig,
                          modes=modes)


def _matched_gap(a, b) -> float:
    """Largest distance between the eigenvalues a and b matched by the assignment."""
    from scipy.optimize import linear_sum_assignment
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(np.max(cost[rows, cols]))
