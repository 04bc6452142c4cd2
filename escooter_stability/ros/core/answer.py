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

__all__ = ['ANSWER_ERRORS', 'Answer', 'KEEP_WARM_FOR', 'KEEP_WARM_PERIOD', 'answer',
           'answer_speed', 'warm']

#: Time between two runs of :func:`warm` (s) while no speed is answered.
KEEP_WARM_PERIOD = 0.004
#: How long the warm-ups go on after the last answer (s): a stopped sensor needs none.
KEEP_WARM_FOR = 1.0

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


def warm(model, v):
    """
    Compute the straight-running answer of ``model`` at ``v`` whole, and drop it.

    Eigenvalues, margin and J(v), as for a speed. At sensor rates (10 ms between
    speeds at 100 Hz) the code and data of this path (numpy, LAPACK's eigenvalue
    solver, the model's matrices) leave the CPU caches between two speeds:
    :func:`~escooter_stability.analysis.eigenvalues` took 0.42 ms after 10 ms
    asleep against 0.04 ms in a loop, and ``numpy.linalg.eigvals`` of a 4 x 4
    0.29 ms against 0.014 ms, also after 10 ms of busy Python, on the 2-CPU
    machine of ``benchmarks/bench_node.py``. Rerun every 1 to 5 ms *in the same
    thread* it stays near the hot figure (0.022-0.029 ms for ``eigvals``); from
    another thread it did not (0.10-0.13 ms). So the node's speed thread, which
    answers the speeds, runs it every :data:`KEEP_WARM_PERIOD` while no speed
    comes, for :data:`KEEP_WARM_FOR` after the last
    (:mod:`escooter_stability.ros.speed_thread`,
    :meth:`~escooter_stability.ros.core.answer_path.AnswerPath.warm`). Changes nothing.

    :raises: as :func:`answer` (:data:`ANSWER_ERRORS`).
    """
    done = answer(model, v)
    return done.margin, done.jacobian
