"""
Fall-risk maps as an exploration: one task per design variant, speed and direction.

The tasks of ``fall-risk`` run on the exploration's machinery (:func:`.run.explore`:
serial, a LocalCluster on 127.0.0.1 or a Dask scheduler; an atomic, resumable Parquet
dataset): :class:`FallRiskSpec` is what every task shares (the vehicle, the
disturbance, the horizon, the speed hold, the search), :class:`TaskDesign` numbers the
tasks (variant-major, then speed, then sign) and :func:`evaluate_fall_chunk` computes a
chunk of them with :mod:`..simulation.fall_risk`.  A task's numbers depend on the task
alone (its seed too), never on the chunk it is in or the worker that runs it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple

import numpy as np

from .chunks import model_version
from .sampling import Axis, Design, parameter_sets
from ..model.tyres import require_nonholonomic
from ..parameters import preset
from ..simulation import ConstraintError, NonlinearEquations
from ..simulation import fall_risk as fr

__all__ = ['FallRiskSpec', 'TaskDesign', 'evaluate_fall_chunk', 'fall_risk_version']


def fall_risk_version() -> str:
    """Return the package version and a hash of the code a fall-risk task runs."""
    return model_version(start='exploration/fall_risk.py')


@dataclass(frozen=True)
class FallRiskSpec:
    """What every task of a fall-risk run shares."""

    preset: str
    changes: Tuple[Tuple[str, Any], ...]
    axes: Tuple[Axis, ...]
    disturbance: str
    pulse: float
    horizon: float
    speed_hold: str
    fall_lean: float
    method: str
    step: float
    maximum: float
    tolerance: float
    samples: int
    sigma: float
    seed: int
    engine: str = 'compiled'

    def __post_init__(self):
        """Refuse a base set the simulator cannot run (linear tyres), before any task."""
        require_nonholonomic(self.base(), 'the fall-risk maps (the compiled simulator)')

    def base(self):
        """Return the parameter set the varied quantities change."""
        return preset(self.preset, **dict(self.changes))

    def as_dict(self) -> Dict[str, Any]:
        """Return the JSON form (stored with the results)."""
        out = {k: getattr(self, k) for k in (
            'preset', 'disturbance', 'pulse', 'horizon', 'speed_hold', 'fall_lean', 'method',
            'step', 'maximum', 'tolerance', 'samples', 'sigma', 'seed', 'engine')}
        out['set'] = dict(self.changes)
        return out


@dataclass(frozen=True)
class TaskDesign:
    """
    The tasks: every variant of ``variants`` (or the base alone) x speeds x signs.

    ``signs`` is (1, -1) for ``critical`` and (0,) for ``probability`` (random signs).
    """

    variants: Optional[Design]
    speeds: Tuple[float, ...]
    signs: Tuple[int, ...]

    @property
    def size(self) -> int:
        """Return the number of tasks."""
        n = self.variants.size if self.variants is not None else 1
        return n * len(self.speeds) * len(self.signs)

    def values(self, first: int, stop: int) -> np.ndarray:
        """Return rows (variant values..., speed, sign) of tasks first..stop-1."""
        per_variant = len(self.speeds) * len(self.signs)
        k = np.arange(first, stop)
        variant, rest = np.divmod(k, per_variant)
        speed, sign = np.divmod(rest, len(self.signs))
        columns = []
        if self.variants is not None:
            lo, hi = int(variant.min()), int(variant.max()) + 1
            columns.append(self.variants.values(lo, hi)[variant - lo])
        columns.append(np.array(self.speeds, dtype=float)[speed][:, None])
        columns.append(np.array(self.signs, dtype=float)[sign][:, None])
        return np.hstack(columns) if len(k) else np.zeros((0, len(columns) + 1))

    def as_dict(self) -> Dict[str, Any]:
        """Return the JSON form."""
        return {'variants': None if self.variants is None else self.variants.as_dict(),
                'speeds': list(self.speeds), 'signs': list(self.signs)}


def evaluate_fall_chunk(spec: FallRiskSpec, first: int, values: np.ndarray):
    """Return the DataFrame of tasks first, first + 1, ... with rows of ``values``."""
    import pandas as pd
    n, d = len(values), len(spec.axes)
    sets, reasons = parameter_sets(spec.base(), spec.axes, values[:, :d])
    cols: Dict[str, list] = {k: [] for k in (
        'critical', 'bracket_low', 'bracket_high', 'runs', 'fall_reason', 'probability',
        'interval_low', 'interval_high', 'falls')}
    valid = np.zeros(n, dtype=bool)
    equations = {}
    for i in range(n):
        speed, sign = float(values[i, d]), float(values[i, d + 1])
        row = {k: None for k in cols}
        if sets[i] is not None:
            key = tuple(values[i, :d].tolist())
            try:
                if key not in equations:
                    equations[key] = NonlinearEquations(sets[i])
                row.update(_task(spec, sets[i], equations[key], speed, sign, first + i))
                valid[i] = True
            except (ValueError, ConstraintError) as exc:
                reasons[i] = str(exc)
        for k in cols:
            cols[k].append(row[k])
    columns: Dict[str, Any] = {'sample': np.arange(first, first + n, dtype=np.int64)}
    for j, axis in enumerate(spec.axes):
        columns[axis.name] = values[:, j].astype(float)
    columns['speed'] = values[:, d].astype(float)
    columns['sign'] = values[:, d + 1].astype(np.int64)
    columns['valid'] = valid
    columns['reason'] = reasons
    for k in ('critical', 'bracket_low', 'bracket_high', 'probability', 'interval_low',
              'interval_high'):
        columns[k] = np.array([np.nan if x is None else x for x in cols[k]], dtype=float)
    for k in ('runs', 'falls'):
        columns[k] = np.array([-1 if x is None else x for x in cols[k]], dtype=np.int64)
    columns['fall_reason'] = [x or '' for x in cols['fall_reason']]
    return pd.DataFrame(columns)


def _task(spec, parameters, eq, speed, sign, number):
    """Return the result columns of one task."""
    def fell(a):
        try:
            return fr.falls(parameters, speed, spec.disturbance, a, spec.horizon,
                            spec.speed_hold, duration=spec.pulse, engine=spec.engine,
                            equations=eq, fall_lean=spec.fall_lean)
        except ConstraintError as exc:
            return f'lost contact at the start: {exc}'
    if spec.method == 'critical':
        c = fr.critical_amplitude(fell, sign, spec.step, spec.maximum, spec.tolerance)
        return {'critical': c.amplitude, 'bracket_low': c.bracket[0],
                'bracket_high': c.bracket[1], 'runs': c.runs, 'fall_reason': c.reason}
    # One seed per task (the run's seed and the task's number): chunking-independent.
    p = fr.fall_probability(fell, spec.samples, spec.sigma, [spec.seed, number])
    return {'probability': p['probability'], 'interval_low': p['interval'][0],
            'interval_high': p['interval'][1], 'falls': p['falls'], 'runs': spec.samples}
