"""
Linear stability analysis of the e-scooter model (paper Sect. 4), ROS-free.

``eigenvalues(model, v)``, ``sweep(model, speeds)`` and ``stability(model, ...)`` work on
a :class:`~escooter_stability.model.LinearizedModel`; ``design_map`` and ``STUDIES``
build the models themselves from parameter sets.  See :mod:`.core` for the mode names.
"""

from .core import (AnalysisError, Boundary, CAPSIZE, CASTERING, EigenResult, eigenvalues,
                   FRONT_SUSPENSION, MODES, REAR_SUSPENSION, speed_grid, speed_grid_size,
                   stability, stability_margin, StabilityResult, Sweep, sweep, TRIVIAL, WEAVE)
from .core import MAX_SPEEDS
from .design import design_map, DesignMap
from .studies import Curve, Panel, run_study, STUDIES, Study

__all__ = [
    'AnalysisError', 'Boundary', 'CAPSIZE', 'CASTERING', 'Curve', 'DesignMap',
    'EigenResult', 'FRONT_SUSPENSION', 'MAX_SPEEDS', 'MODES', 'Panel', 'REAR_SUSPENSION',
    'STUDIES',
    'StabilityResult', 'Study', 'Sweep', 'TRIVIAL', 'WEAVE', 'design_map', 'eigenvalues',
    'run_study', 'speed_grid', 'speed_grid_size', 'stability', 'stability_margin', 'sweep',
]
