"""
One chunk of an exploration: parameter sets in, a table of per-sample results out.

Runs where the scheduler puts it (this process or a Dask worker): it gets the fixed
part of the run (``RunSpec``), the chunk's sample numbers and values, and returns a
pandas DataFrame with one row per sample, invalid samples included with their reason.
"""

from __future__ import annotations

from dataclasses import dataclass
import hashlib
from pathlib import Path
from typing import Any, Dict, Tuple

import numpy as np

from .sampling import Axis, parameter_sets
from .. import __version__
from ..analysis.batched.stability import batched_stability
from ..parameters import preset

__all__ = ['COLUMNS', 'RunSpec', 'evaluate_chunk', 'model_version']

#: Result columns after the sample number and the varied quantities.
COLUMNS = ('valid', 'reason', 'n_ranges', 'range_low', 'range_high', 'widest_low',
           'widest_high', 'widest_width', 'total_width', 'self_stable', 'weave_speed',
           'capsize_speed')


def model_version() -> str:
    """Return the package version and a hash of the generated model code."""
    code = Path(__file__).resolve().parent.parent / 'model' / '_generated.py'
    digest = hashlib.sha256(code.read_bytes()).hexdigest()[:12]
    return f'{__version__}+model.{digest}'


@dataclass(frozen=True)
class RunSpec:
    """What every chunk of a run shares: the fixed parameters and the speed grid."""

    preset: str
    changes: Tuple[Tuple[str, Any], ...]
    axes: Tuple[Axis, ...]
    v_min: float
    v_max: float
    step: float
    modes: bool = True

    def base(self):
        """Return the parameter set the varied quantities change."""
        return preset(self.preset, **dict(self.changes))

    def as_dict(self) -> Dict[str, Any]:
        """Return the JSON form (stored with the results)."""
        return {'preset': self.preset, 'set': dict(self.changes),
                'speeds': {'v_min': self.v_min, 'v_max': self.v_max, 'step': self.step},
                'modes': self.modes}


def evaluate_chunk(spec: RunSpec, first: int, values: np.ndarray):
    """Return the DataFrame of samples first, first + 1, ... with ``values`` (n, d)."""
    import pandas as pd
    n = len(values)
    sets, reasons = parameter_sets(spec.base(), spec.axes, values)
    ok = [i for i, p in enumerate(sets) if p is not None]
    result = batched_stability([sets[i] for i in ok], spec.v_min, spec.v_max, spec.step,
                               modes=spec.modes)
    valid = np.zeros(n, dtype=bool)
    weave, capsize = np.full(n, np.nan), np.full(n, np.nan)
    ranges = [[] for _ in range(n)]
    for k, i in enumerate(ok):
        valid[i] = bool(result.valid[k])
        reasons[i] = result.reason[k]
        weave[i], capsize[i] = result.weave_speed[k], result.capsize_speed[k]
        ranges[i] = result.stable_ranges[k]
    widest = [max(r, key=lambda ab: ab[1] - ab[0]) if r else (np.nan, np.nan)
              for r in ranges]
    columns: Dict[str, Any] = {'sample': np.arange(first, first + n, dtype=np.int64)}
    for j, axis in enumerate(spec.axes):
        columns[axis.name] = values[:, j].astype(float)
    columns.update({
        'valid': valid,
        'reason': reasons,
        'n_ranges': np.array([len(r) for r in ranges], dtype=np.int32),
        'range_low': [[a for a, _ in r] for r in ranges],
        'range_high': [[b for _, b in r] for r in ranges],
        'widest_low': np.array([w[0] for w in widest], dtype=float),
        'widest_high': np.array([w[1] for w in widest], dtype=float),
        'widest_width': np.array([w[1] - w[0] if r else 0.0
                                  for w, r in zip(widest, ranges)], dtype=float),
        'total_width': np.array([sum(b - a for a, b in r) for r in ranges], dtype=float),
        'self_stable': np.array([bool(r) for r in ranges]),
        'weave_speed': weave,
        'capsize_speed': capsize,
    })
    return pd.DataFrame(columns)
