"""
The e-scooter multibody model: parameters in, reduced linearized equations out.

``LinearizedModel(parameters)`` solves the steady forward motion and reduces the
linearized equations of the 15-coordinate model to X' = J(v) X.
"""

from .linearization import (LinearizedModel, ModelError, numeric_parameters,
                            reduce_linearized, reference_motion, ReferenceMotion)

__all__ = ['LinearizedModel', 'ModelError', 'ReferenceMotion', 'numeric_parameters',
           'reduce_linearized', 'reference_motion']
