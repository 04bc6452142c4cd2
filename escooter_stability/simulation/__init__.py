"""
Time integration of the nonlinear e-scooter model (ROS-free).

``simulate_nonlinear(parameters, speed, duration, dt, initial={'omega_phi': 0.5})``
integrates Eqs. (27)-(29) from the reference motion of Eq. (33) (with the App. B
suspension equilibrium) plus perturbations named like the linear model's states; a
:class:`Simulator` steps the same equations for real-time use (scipy), and
:class:`CompiledSimulator` does the same compiled with numba (``engine='compiled'``).
"""

from .equations import ConstraintError, INPUTS, NonlinearEquations
from .inputs import InputTable
from .integrator import FallError, Simulator, SPEED_HOLDS, SpeedController, state_names
from .trajectory import default_engine, ENGINES, NonlinearResponse, simulate_nonlinear


def __getattr__(name):
    # The compiled path imports numba (and loads its cache) only when asked for.
    if name == 'CompiledSimulator':
        from .compiled_simulator import CompiledSimulator
        return CompiledSimulator
    raise AttributeError(name)


__all__ = ['CompiledSimulator', 'ConstraintError', 'ENGINES', 'FallError', 'INPUTS',
           'InputTable', 'NonlinearEquations', 'NonlinearResponse', 'Simulator',
           'SPEED_HOLDS', 'SpeedController', 'default_engine', 'simulate_nonlinear',
           'state_names']
