"""
Rider-population study: the self-stable speed range against rider mass and stature.

Beyond the paper, which has one rigid rider (Table 1, or Eq. 73): every cell is the
ES2 with a yeadon rider (:mod:`escooter_stability.rider`), the bundled measurements
scaled to the cell's ``rider.mass`` and ``rider.height`` (geometrically similar
people), in the default standing posture (hands at the grips; the elbows take up the
stature), on the deck, combined with it into B.  The base is the paper's self-stable
design, alpha = 0.1 (Fig. 10): with alpha = 1 the ES2 is unstable for every rider, as
for Table 1's.  The map is a :class:`~escooter_stability.analysis.DesignMap` over
``rider.mass`` (x) and ``rider.height`` (y), judged exactly as :func:`design_map` does.
"""

from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from .design import design_map, DesignMap
from ..parameters import preset

__all__ = ['BASE_CHANGES', 'HEIGHTS', 'MASSES', 'NAME', 'rider_population']

#: Name of the study on the command line (``escooter-stability study rider-population``).
NAME = 'rider-population'
#: Changes to the base preset: a yeadon rider on the alpha = 0.1 ES2.
BASE_CHANGES = {'rider.model': 'yeadon', 'handlebar.inertia_scale': 0.1}
#: Default grid: 50-110 kg and 1.50-1.95 m, 20 values each.
MASSES = tuple(np.linspace(50.0, 110.0, 20).tolist())
HEIGHTS = tuple(np.linspace(1.50, 1.95, 20).tolist())


def rider_population(masses: Sequence[float] = MASSES, heights: Sequence[float] = HEIGHTS,
                     v_min: float = 0.0, v_max: float = 10.0, step: float = 0.01,
                     base_preset: str = 'seat-exs-es2',
                     base_changes: Optional[Mapping[str, Any]] = None,
                     progress: Optional[Callable[[int, int], None]] = None) -> DesignMap:
    """
    Map the self-stable speed interval over rider masses (kg) x statures (m).

    ``base_changes`` apply on top of :data:`BASE_CHANGES` (they win), e.g. a measurement
    file (``rider.measurements``), another posture or ``handlebar.inertia_scale``.
    """
    changes = dict(BASE_CHANGES)
    changes.update(base_changes or {})
    base = preset(base_preset, **changes)
    return design_map(base, 'rider.mass', list(masses), 'rider.height', list(heights),
                      v_min, v_max, step, progress=progress)
