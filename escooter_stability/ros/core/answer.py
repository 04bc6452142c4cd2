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

__all__ = ['ANSWER_ERRORS', 'Answer', 'answer']

#: What a speed without an answer raises.
ANSWER_ERRORS = (ArithmeticError, ValueError, np.linalg.LinAlgError)


class Answer:
    """
    The results at one speed: the result, its eigenvalues, margin and the Jacobian.

    The margin (max real part, 1/s) and J(v) are computed on first use, once: the
    node publishes ``~/eigenvalues`` before it needs either.
    """

    __slots__ = ('result', 'eigenvalues', '_model', '_v', '_margin', '_jacobian')

    def __init__(self, result, eigenvalues, model, v):
        """Keep the parts; J(v) of ``model`` and the result's margin come when asked for."""
        self.result = result
        self.eigenvalues = eigenvalues
        self._model = model
        self._v = v
        self._margin = None
        self._jacobian = None

    @property
    def margin(self):
        """Return the result's margin: the largest real part of the physical eigenvalues, 1/s."""
        if self._margin is None:
            self._margin = self.result.margin
        return self._margin

    @property
    def jacobian(self):
        """Return J(v) of straight running at the answer's speed (also in a turn)."""
        if self._jacobian is None:
            self._jacobian = self._model.jacobian(self._v)
        return self._jacobian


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
    return Answer(result, eig, model, v)
