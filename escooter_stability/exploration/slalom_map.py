"""
The slalom map: forced periodic orbits over speeds x frequencies (or amplitudes).

Each speed is one task (a row): along it the orbits are followed in the second axis,
each from the previous orbit (its r_0 as the guess, scaled with the amplitude, and its
monodromy matrix as the first chord matrix of the Newton iteration), so that most cells
cost a few plain flows and one variational flow.  A cell whose orbit is not found (a
fall, no convergence) is NaN with the reason, and the next cell starts again from the
straight motion.  Rows run over the schedulers of :mod:`.scheduling` (serial, a
LocalCluster on 127.0.0.1, or a Dask scheduler's address).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import io
import math
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from .scheduling import run_tasks
from ..parameters import preset
from ..simulation.periodic import PeriodicError, Shooter, sine

__all__ = ['AXES', 'SlalomMap', 'slalom_map', 'slalom_row']

#: The second axis: the forcing's frequency (Hz, amplitude fixed) or amplitude (N m).
AXES = ('frequency', 'amplitude')
#: Per cell: the orbit's amplitudes, the largest non-trivial |mu| and the verdict.
COLUMNS = ('lean', 'steer', 'yaw', 'lateral', 'max_modulus', 'is_stable', 'residual')


def slalom_row(preset_name: str, changes: Tuple[Tuple[str, object], ...], speed: float,
               values: Sequence[float], axis: str, fixed: float,
               torque: str = 'steer_torque', engine: Optional[str] = None) -> List[dict]:
    """
    Return one row of the map: a dict per value of the second axis.

    ``axis`` 'frequency': ``values`` are frequencies (Hz) at amplitude ``fixed`` (N m);
    'amplitude': amplitudes at frequency ``fixed``.  Keys: :data:`COLUMNS` (NaN when no
    orbit) and 'error' (None, or why there is no orbit).  ``engine``: the Shooter's
    (by default the compiled one when it has the vehicle).
    """
    params = preset(preset_name, **dict(changes))
    shooter = Shooter(params, speed, engine=engine)
    row, last = [], None
    for x in values:
        amplitude, frequency = (fixed, x) if axis == 'frequency' else (x, fixed)
        shooter.set_inputs({torque: sine(amplitude, frequency)})
        guess = jacobian = None
        if last is not None:
            scale = amplitude / last[0] if axis == 'amplitude' and last[0] else 1.0
            guess, jacobian = last[1] * scale, last[2]
        try:
            orbit = shooter.forced(1.0 / frequency, guess=guess, jacobian=jacobian)
        except PeriodicError as err:
            row.append(dict({c: math.nan for c in COLUMNS}, error=str(err)))
            last = None
            continue
        last = (amplitude, np.array(list(orbit.initial_state.values())), orbit.monodromy)
        row.append(dict(orbit.amplitudes, max_modulus=float(np.max(np.abs(
            orbit.nontrivial()))), is_stable=orbit.is_stable, residual=orbit.residual,
            error=None))
    return row


@dataclass
class SlalomMap:
    """The map: ``cells[i][j]`` is the cell of speeds[i] and values[j]."""

    preset: str
    speeds: List[float]
    values: List[float]
    axis: str
    fixed: float
    torque: str
    cells: List[List[dict]] = field(default_factory=list)
    dashboard: Optional[str] = None

    def array(self, column: str) -> np.ndarray:
        """Return the cells' ``column`` as an array over (speeds, values), NaN: no orbit."""
        return np.array([[float(c[column]) for c in row] for row in self.cells])

    def csv(self) -> str:
        """Return the map as CSV, one line per cell."""
        out = io.StringIO()
        unit = 'Hz' if self.axis == 'frequency' else 'N m'
        out.write(f'speed [m/s],{self.axis} [{unit}],lean [rad],steer [rad],yaw [rad],'
                  'lateral [m],max_modulus,is_stable,residual,error\n')
        for v, row in zip(self.speeds, self.cells):
            for x, c in zip(self.values, row):
                error = '' if c['error'] is None else '"' + c['error'].replace('"', "'") + '"'
                out.write(f'{v:.10g},{x:.10g},' + ','.join(
                    f'{c[k]:.10g}' if k != 'is_stable' or c['error'] is not None else
                    str(bool(c[k])) for k in COLUMNS) + f',{error}\n')
        return out.getvalue()


def slalom_map(preset_name: str, changes: Tuple[Tuple[str, object], ...],
               speeds: Sequence[float], values: Sequence[float], axis: str = 'frequency',
               fixed: float = 0.2, torque: str = 'steer_torque', scheduler: str = 'serial',
               workers: Optional[int] = None,
               progress: Optional[Callable[[int, int], None]] = None,
               announce: Callable[[str], None] = lambda text: None) -> SlalomMap:
    """Compute the map row by row over ``scheduler``; ``progress(rows done, rows)``."""
    if axis not in AXES:
        raise ValueError(f'axis must be one of {", ".join(AXES)}, not {axis!r}')
    result = SlalomMap(preset=preset_name, speeds=[float(v) for v in speeds],
                       values=[float(x) for x in values], axis=axis, fixed=float(fixed),
                       torque=torque, cells=[None] * len(speeds))
    done = [0]

    def finished(i, row):
        result.cells[i] = row
        done[0] += 1
        if progress:
            progress(done[0], len(speeds))
    tasks = ((i, (preset_name, tuple(changes), float(v), tuple(result.values), axis,
                  float(fixed), torque)) for i, v in enumerate(speeds))
    result.dashboard = run_tasks(slalom_row, tasks, finished, scheduler, workers,
                                 name='slalom-row', announce=announce)
    return result
