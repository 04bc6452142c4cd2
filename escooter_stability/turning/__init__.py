"""
Steady turning of the nonlinear e-scooter model (ROS-free): equilibria and stability.

``steady_turn(parameters, speed=6.0, radius=10.0)`` returns the lean, steer, pitch and
steer torque of the circular motion of the rear contact at that speed and radius
(R > 0 turns left), and the eigenvalues of the turn with the steer torque held;
:class:`TurnSolver` keeps the models of one parameter set for many turns.
"""

from .equations import complex_step_jacobian, TurnEquations
from .handsfree import hands_free_branch, HandsFreeBranch
from .steady import linear_turn, steady_turn, SteadyTurn, TurnError, TurnSolver

__all__ = ['HandsFreeBranch', 'SteadyTurn', 'TurnEquations', 'TurnError', 'TurnSolver',
           'complex_step_jacobian', 'hands_free_branch', 'linear_turn', 'steady_turn']
