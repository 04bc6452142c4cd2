"""
Steady turns over a grid of speeds and radii: the (v, R) stability map.

For each speed the radii are visited by increasing curvature |1/R| on each side, every
turn warm-started from the previous one (Newton, :meth:`TurnSolver.newton`, with the
linear solution as the first guess and halved steps where Newton stalls), and judged by
the eigenvalues of the reduced equations with T_delta held.  Cells without a turn are
NaN with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable, List, Optional, Sequence

import numpy as np

from .steady import TurnError, TurnSolver

__all__ = ['TurnMap', 'turn_map']


@dataclass(frozen=True)
class TurnMap:
    """
    Steady turns on the grid speeds x radii (arrays of shape (len(speeds), len(radii))).

    ``lean``, ``steer`` (rad), ``steer_torque`` (N m), ``margin`` (1/s): NaN where no
    turn exists, with ``errors[i][j]`` the reason ('' elsewhere).
    """

    speeds: np.ndarray
    radii: np.ndarray
    lean: np.ndarray
    steer: np.ndarray
    steer_torque: np.ndarray
    margin: np.ndarray
    errors: List[List[str]]

    @property
    def is_stable(self) -> np.ndarray:
        """Flag per cell: a turn exists and is stable."""
        with np.errstate(invalid='ignore'):
            return self.margin < 0.0


def turn_map(parameters, speeds: Sequence[float], radii: Sequence[float],
             solver: Optional[TurnSolver] = None,
             progress: Optional[Callable[[int, int], None]] = None) -> TurnMap:
    """Return the :class:`TurnMap` of ``parameters`` on ``speeds`` x ``radii``."""
    solver = solver or TurnSolver(parameters)
    speeds = np.asarray(speeds, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if speeds.ndim != 1 or radii.ndim != 1 or not speeds.size or not radii.size:
        raise TurnError('speeds and radii must be non-empty lists')
    if not (np.all(np.isfinite(speeds)) and np.all(np.isfinite(radii))
            and np.all(radii != 0)):
        raise TurnError('speeds must be finite and radii finite and nonzero')
    shape = (speeds.size, radii.size)
    out = {name: np.full(shape, math.nan) for name in ('lean', 'steer', 'torque', 'margin')}
    errors = [[''] * radii.size for _ in speeds]
    for i, v in enumerate(speeds):
        for side in (1.0, -1.0):
            cols = sorted((j for j in range(radii.size) if radii[j] * side > 0),
                          key=lambda j: abs(1.0 / radii[j]))
            _side(solver, v, radii, cols, i, out, errors)
        if progress is not None:
            progress(i + 1, speeds.size)
    return TurnMap(speeds=speeds, radii=radii, lean=out['lean'], steer=out['steer'],
                   steer_torque=out['torque'], margin=out['margin'], errors=errors)


def _side(solver, v, radii, cols, i, out, errors):
    """Continue along one side (left or right turns) of one speed."""
    point, failed = solver.start(v), None
    for j in cols:
        if failed is not None:
            errors[i][j] = failed
            continue
        try:
            for point in solver.path(v, 1.0 / radii[j], steps=1, start=point):
                pass
            _, y, q = point
            A, Z = solver.linearize(y, v, q)
            margin = float(np.max(solver.split(A)[0].real))
            normal = solver.normal_forces(q, Z, y[-1], solver.motor_torque(y))
            if min(normal) <= 0.0:
                raise TurnError('no steady turn: a wheel lifts off')
        except TurnError as err:
            failed = errors[i][j] = str(err)
            continue
        out['lean'][i, j], out['steer'][i, j] = y[0], y[1]
        out['torque'][i, j], out['margin'][i, j] = y[-1], margin
