"""
Time integration of the nonlinear e-scooter model (ROS-free).

``simulate_nonlinear(parameters, speed, duration, dt, initial={'omega_phi': 0.5})``
integrates Eqs. (27)-(29) from the reference motion of Eq. (33) (with the App. B
suspension equilibrium) plus perturbations named like the linear model's states; a
:class:`Simulator` steps the same equations for real-time use.
"""

from .equations import ConstraintError, INPUTS, NonlinearEquations
from .integrator import FallError, Simulator, SPEED_HOLDS, SpeedController, state_names
from .trajectory import NonlinearResponse, simulate_nonlinear

__all__ = ['ConstraintError', 'FallError', 'INPUTS', 'NonlinearEquations',
           'NonlinearResponse', 'Simulator', 'SPEED_HOLDS', 'SpeedController',
           'simulate_nonlinear', 'state_names']
