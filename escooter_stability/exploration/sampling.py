"""
The design of an exploration: which parameters vary, over what, sampled how.

A varied quantity is a scalar parameter (``geometry.steer_axis_tilt``) or one component
of an array parameter (``rear_body.inertia[3]``), each with a range [low, high].
Designs are a full grid (``n`` values per axis, linearly spaced) or a scrambled Sobol
sequence or Latin hypercube of ``samples`` points (scipy.stats.qmc), seeded, so a run is
reproducible and any chunk can be regenerated on its own.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple
import warnings

import numpy as np

from ..analysis import AnalysisError
from ..analysis.design import varied_axis
from ..parameters import ParameterError, ScooterParameters

__all__ = ['Axis', 'Design', 'DesignError', 'METHODS', 'parse_vary']

METHODS = ('grid', 'sobol', 'lhs')
_NAME = re.compile(r'^([A-Za-z_][\w.]*)(?:\[(\d+)\])?$')
_MAX_SAMPLES = 10 ** 9


class DesignError(AnalysisError):
    """A ``--vary`` specification or design that cannot be sampled."""


@dataclass(frozen=True)
class Axis:
    """One varied quantity: ``name`` (dotted, with ``[k]`` for a component) in [low, high]."""

    name: str
    parameter: str
    component: Optional[int]
    low: float
    high: float
    count: Optional[int]

    def as_dict(self) -> Dict[str, Any]:
        """Return the JSON form."""
        return {'name': self.name, 'low': self.low, 'high': self.high, 'count': self.count}


def parse_vary(text: str, base: ScooterParameters) -> Axis:
    """Parse ``name=low:high[:n]``; check the name against ``base``."""
    name, sep, spec = text.partition('=')
    name = name.strip()
    if not sep or not _NAME.match(name):
        raise DesignError(f'--vary expects name=low:high[:n], got {text!r}')
    try:
        parameter, component = varied_axis(base, name)  # ParameterError: unknown name
    except ParameterError:
        raise
    except AnalysisError as exc:
        raise DesignError(str(exc)) from None
    parts = spec.split(':')
    if len(parts) not in (2, 3):
        raise DesignError(f'--vary expects name=low:high[:n], got {text!r}')
    try:
        low, high = float(parts[0]), float(parts[1])
        count = int(parts[2]) if len(parts) == 3 else None
    except ValueError:
        raise DesignError(f'--vary expects numbers low:high and an integer n, got '
                          f'{spec!r}') from None
    if not (math.isfinite(low) and math.isfinite(high)) or not high > low:
        raise DesignError(f'--vary {name}: need finite low < high, got {spec!r}')
    if count is not None and count < 1:
        raise DesignError(f'--vary {name}: n must be at least 1, got {count}')
    return Axis(name=name, parameter=parameter, component=component, low=low, high=high,
                count=count)


@dataclass(frozen=True)
class Design:
    """A seeded design over ``axes``: ``size`` samples, generated chunk by chunk."""

    axes: Tuple[Axis, ...]
    method: str
    samples: int
    seed: int

    def __post_init__(self):
        if not self.axes:
            raise DesignError('nothing to explore: give at least one --vary')
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise DesignError(f'a quantity is varied twice: {names}')
        if self.method not in METHODS:
            raise DesignError(f'unknown method {self.method!r}; known: {", ".join(METHODS)}')
        if self.method == 'grid':
            if any(a.count is None for a in self.axes):
                raise DesignError('--method grid needs n in every --vary name=low:high:n')
        elif not 1 <= self.samples <= _MAX_SAMPLES:
            raise DesignError(f'--samples must be between 1 and {_MAX_SAMPLES}, got '
                              f'{self.samples}')
        if self.size > _MAX_SAMPLES:
            raise DesignError(f'{self.size} samples is more than {_MAX_SAMPLES}')

    @property
    def size(self) -> int:
        """Return the number of samples."""
        if self.method == 'grid':
            return math.prod(a.count for a in self.axes)
        return self.samples

    def unit(self, start: int, stop: int) -> np.ndarray:
        """Return samples start..stop-1 in the unit cube, (stop - start, d)."""
        from scipy.stats import qmc
        d = len(self.axes)
        if self.method == 'grid':
            counts = [a.count for a in self.axes]
            idx = np.unravel_index(np.arange(start, stop), counts)
            return np.stack([np.where(np.array(c) > 1, i / max(c - 1, 1), 0.5)
                             for i, c in zip(idx, counts)], axis=1)
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', UserWarning)  # Sobol balance for n != 2^m
            if self.method == 'sobol':
                engine = qmc.Sobol(d, scramble=True, rng=self.seed)
                if start:
                    engine.fast_forward(start)
                return engine.random(stop - start)
            # A Latin hypercube is a property of the whole design: make it, slice it.
            return qmc.LatinHypercube(d, rng=self.seed).random(self.samples)[start:stop]

    def values(self, start: int, stop: int) -> np.ndarray:
        """Return samples start..stop-1 in parameter units, (stop - start, d)."""
        low = np.array([a.low for a in self.axes])
        high = np.array([a.high for a in self.axes])
        unit = self.unit(start, stop)
        if self.method == 'grid':
            single = np.array([a.count == 1 for a in self.axes])
            out = low + unit * (high - low)
            return np.where(single, low, out)
        return low + unit * (high - low)

    def as_dict(self) -> Dict[str, Any]:
        """Return the JSON form (stored with the results)."""
        return {'axes': [a.as_dict() for a in self.axes], 'method': self.method,
                'samples': self.size, 'seed': self.seed}


def parameter_sets(base: ScooterParameters, axes: Sequence[Axis], values: np.ndarray
                   ) -> Tuple[List[Optional[ScooterParameters]], List[str]]:
    """Return (sets, reasons): ``base`` with each row of ``values``; None + reason if invalid."""
    sets: List[Optional[ScooterParameters]] = []
    reasons: List[str] = []
    for row in values.tolist():
        changes: Dict[str, Any] = {}
        for axis, x in zip(axes, row):
            if axis.component is None:
                changes[axis.parameter] = x
            else:
                current = list(changes.get(axis.parameter, base.get(axis.parameter)))
                current[axis.component] = x
                changes[axis.parameter] = current
        try:
            sets.append(base.updated(changes))
            reasons.append('')
        except ParameterError as exc:
            sets.append(None)
            reasons.append(str(exc))
    return sets, reasons
