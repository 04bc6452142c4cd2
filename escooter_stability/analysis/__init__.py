"""Linear stability analysis of the e-scooter model (paper Sect. 4), ROS-free.

``eigenvalues(model, v)``, ``sweep(model, speeds)`` and ``stability(model, ...)`` work on
a :class:`~escooter_stability.model.LinearizedModel`; ``design_map`` and ``STUDIES``
build the models themselves from parameter sets.  See :mod:`.core` for the mode names.
"""

from .core import (AnalysisError, Boundary, CAPSIZE, CASTERING, EigenResult,
                   FRONT_SUSPENSION, MODES, REAR_SUSPENSION, StabilityResult, Sweep,
                   TRIVIAL, WEAVE, eigenvalues, speed_grid, stability, stability_margin,
                   sweep)
from .design import DesignMap, design_map
from .studies import Curve, STUDIES, Study, run_study

__all__ = [
    'AnalysisError', 'Boundary', 'CAPSIZE', 'CASTERING', 'Curve', 'DesignMap',
    'EigenResult', 'FRONT_SUSPENSION', 'MODES', 'REAR_SUSPENSION', 'STUDIES',
    'StabilityResult', 'Study', 'Sweep', 'TRIVIAL', 'WEAVE', 'design_map', 'eigenvalues',
    'run_study', 'speed_grid', 'stability', 'stability_margin', 'sweep',
]
