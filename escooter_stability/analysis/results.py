"""
Results of the stability analysis and the mode names (paper Sect. 4).

The dataclasses that :func:`~.sweeps.eigenvalues`, :func:`~.sweeps.sweep` and
:func:`~.boundaries.stability` return, the error the analysis raises on bad input and
the names of the physical modes (see :mod:`.tracking` for how they are given).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

__all__ = ['AnalysisError', 'Boundary', 'CAPSIZE', 'CASTERING', 'EigenResult',
           'FRONT_SUSPENSION', 'FRONT_TYRE', 'MODES', 'REAR_SUSPENSION', 'REAR_TYRE',
           'RIDER_LEAN', 'StabilityResult', 'Sweep', 'TRIVIAL', 'WEAVE', 'WOBBLE',
           'grid_values']

TRIVIAL = 'trivial'
WEAVE = 'weave'
CAPSIZE = 'capsize'
CASTERING = 'castering'
#: The upper body's lean on the rear body (issue 20; Moore 2012's rider lean), with U only.
RIDER_LEAN = 'rider_lean'
#: The tyre modes (issue 21, ``tyres.model: linear``): the front tyre's is the wobble
#: where the steer motion dominates it (docs/tyres.md).
WOBBLE = 'wobble'
FRONT_TYRE = 'front_tyre'
REAR_TYRE = 'rear_tyre'
REAR_SUSPENSION = 'rear_suspension'
FRONT_SUSPENSION = 'front_suspension'
#: Physical mode names, in the order eigenvalues and sweep columns are listed.
MODES = (WEAVE, CAPSIZE, CASTERING, RIDER_LEAN, WOBBLE, FRONT_TYRE, REAR_TYRE,
         REAR_SUSPENSION, FRONT_SUSPENSION)


class AnalysisError(ValueError):
    """Input the analysis cannot work with (bad speeds, empty range, no structure)."""


def grid_values(name: str, values) -> np.ndarray:
    """Return a study axis' ``values`` as a flat float array; refuse none or non-finite."""
    out = np.asarray(values, dtype=float).ravel()
    if out.size == 0:
        raise AnalysisError(f'{name} needs at least one value')
    if not np.all(np.isfinite(out)):
        raise AnalysisError(f'{name} values must be finite')
    return out


@dataclass(frozen=True)
class EigenResult:
    """
    All eigenvalues of J(v) at one speed, named.

    ``eigenvalues`` holds one complex value per state (n = 14 with suspensions, 10
    rigid): the physical ones first in the order of :data:`MODES` (a complex pair with
    the positive imaginary part first), then the trivial zeros.  ``modes`` names each
    one, ``trivial`` flags the zeros of the ignorable and kinematic states.
    """

    speed: float
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]
    trivial: np.ndarray

    @property
    def margin(self) -> float:
        """Largest real part of the physical (non-trivial) eigenvalues, 1/s."""
        return float(np.max(self.eigenvalues.real[~self.trivial]))

    @property
    def is_stable(self) -> bool:
        """Return True when every physical eigenvalue has a negative real part."""
        return self.margin < 0.0

    @property
    def oscillatory(self) -> np.ndarray:
        """Flag per eigenvalue: True for a member of a complex-conjugate pair."""
        return self.eigenvalues.imag != 0.0

    @property
    def dominant_mode(self) -> str:
        """Name of the physical eigenvalue with the largest real part."""
        real = np.where(self.trivial, -np.inf, self.eigenvalues.real)
        return self.modes[int(np.argmax(real))]


@dataclass(frozen=True)
class Sweep:
    """
    Eigenvalues over a speed range, tracked: column j is one continuous branch.

    ``eigenvalues`` is (N, n) complex, ``modes`` names each column (see the module
    docstring for the naming rule), ``trivial`` flags the trivial columns and
    ``margin`` (N,) is the largest real part of the physical eigenvalues at each speed.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]
    trivial: np.ndarray
    margin: np.ndarray

    @property
    def is_stable(self) -> np.ndarray:
        """Flag per speed: True where the margin is negative."""
        return self.margin < 0.0

    @property
    def oscillatory(self) -> np.ndarray:
        """(N, n) flags: True where a column is a member of a complex pair."""
        return self.eigenvalues.imag != 0.0

    def columns(self, mode: str) -> List[int]:
        """Return the indices of the columns named ``mode``."""
        return [j for j, name in enumerate(self.modes) if name == mode]


@dataclass(frozen=True)
class Boundary:
    """
    A speed where a mode's real part crosses zero.

    ``direction`` is 'stabilizing' when the real part goes from positive to negative as
    the speed increases, 'destabilizing' otherwise.
    """

    speed: float
    mode: str
    direction: str

    def as_dict(self) -> dict:
        """Return {'speed', 'mode', 'direction'} (the JSON form)."""
        return {'speed': self.speed, 'mode': self.mode, 'direction': self.direction}


@dataclass(frozen=True)
class StabilityResult:
    """
    Self-stable speed ranges, refined by root finding on the margin.

    ``stable_ranges`` lists (v_low, v_high) in m/s (empty when there is none; an end is
    v_min or v_max when the scooter is stable up to the edge of the range).
    ``boundaries`` are the speeds inside (v_min, v_max) where the margin crosses zero,
    each with the mode that crosses there.  ``crossings`` are all zero crossings of the
    physical modes' real parts found on the grid (also where another mode keeps the
    vehicle unstable).  ``weave_speed`` is the lowest speed where the weave mode
    stabilizes, ``capsize_speed`` the lowest where the capsize mode destabilizes (the
    bicycle's v_w and v_c; None when it does not happen in the range).
    """

    stable_ranges: List[Tuple[float, float]]
    boundaries: List[Boundary]
    crossings: List[Boundary]
    weave_speed: Optional[float]
    capsize_speed: Optional[float]
    sweep: Sweep
    v_min: float
    v_max: float

    def as_dict(self) -> dict:
        """Return the JSON form: stable_ranges, boundaries, weave/capsize speeds, range."""
        return {
            'stable_ranges': [[lo, hi] for lo, hi in self.stable_ranges],
            'boundaries': [b.as_dict() for b in self.boundaries],
            'weave_speed': self.weave_speed,
            'capsize_speed': self.capsize_speed,
            'v_min': self.v_min,
            'v_max': self.v_max,
        }
