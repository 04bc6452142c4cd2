"""
The stability node's answer to one measured speed, without ROS.

For speed ``v`` the answer is the straight-running eigenvalues
(:func:`escooter_stability.analysis.eigenvalues`), or those of the steady turn
the turn judge found (:mod:`escooter_stability.turning.monitor`), with the
Jacobian of straight running at ``v``; a speed whose eigenvalues are not
finite has no answer. The node (:mod:`escooter_stability.ros.stability_node`) publishes it
(:mod:`escooter_stability.ros.result_publishers`). This module imports no rclpy.
"""

from escooter_stability import analysis
import numpy as np

__all__ = ['ANSWER_ERRORS', 'Answer', 'answer', 'answer_speed']

#: What a speed without an answer raises.
ANSWER_ERRORS = (ArithmeticError, ValueError, np.linalg.LinAlgError)


class Answer:
    """The results at one speed: the result, its eigenvalues, margin and the Jacobian."""

    __slots__ = ('result', 'eigenvalues', 'margin', 'jacobian')

    def __init__(self, result, eigenvalues, jacobian):
        """Keep the parts; the margin (max real part, 1/s) is the result's, taken once."""
        self.result = result
        self.eigenvalues = eigenvalues
        self.margin = result.margin
        self.jacobian = jacobian


def answer(model, v, turn=None):
    """
    Return the :class:`Answer` of ``model`` at speed ``v`` (m/s).

    :param turn: the steady turn judged at ``v`` (a
        :class:`~escooter_stability.turning.table.TurnLookup`), None for straight running.
    :raises ArithmeticError: when the eigenvalues are not finite; ValueError or
        LinAlgError when the model has none at ``v``.
    """
    result = turn if turn is not None else analysis.eigenvalues(model, v)
    eig = np.asarray(result.eigenvalues, dtype=np.complex128)
    if not np.all(np.isfinite(eig)):
        raise ArithmeticError('eigenvalues are not finite')
    return Answer(result, eig, model.jacobian(v))


def answer_speed(turns, state, config, v, yaw=None):
    """
    Return (the steady turn or None, the :class:`Answer`) of a measured (v, yaw rate).

    The node's answer to one speed, and ``replay``'s to one message of a bag: the turn
    judge (:meth:`~escooter_stability.turning.monitor.TurnMonitor.judge`) picks the
    steady turn at (v, yaw / v) or straight running, then :func:`answer`.

    :param turns: the :class:`~escooter_stability.turning.monitor.TurnMonitor`.
    :param state: the :class:`~.stability_config.Analysis` (its ``model``).
    :param config: the :class:`~.stability_config.Config`.
    :raises: as :func:`answer` (:data:`ANSWER_ERRORS`).
    """
    turn = turns.judge(state, config, v, yaw)
    return turn, answer(state.model, v, turn)
