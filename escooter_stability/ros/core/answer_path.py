"""
The stability node's answer path, without ROS: an answer published in order, the last one kept.

One speed's answer (:func:`~escooter_stability.ros.core.answer.answer_speed`) goes
out as the node-client contract orders it (docs/ros.md, Topics): ``~/eigenvalues``
first, then ``~/turn`` in a turn, then the verdict, margin and Jacobian
(``~/is_stable``, ``~/stability_margin``, ``~/jacobian``), then the diagnostics if
they changed, all before anything of the next answer. :class:`AnswerPath` keeps
that order and what the node reports about the speed it answered last (speed, yaw
rate, when, result, margin).

With ``defer`` the verdict, margin and Jacobian are owed (:attr:`AnswerPath.owed_since`)
and published by :meth:`AnswerPath.flush`: the node's speed thread calls it a moment
later (:data:`~escooter_stability.ros.speed_thread.REST_DELAY`), so that the
client gets the CPU for ``~/eigenvalues`` instead of sharing it with the node
serialising the rest; anything the node publishes flushes first.

Between speeds the path is rerun on the last speed, publishing nothing
(:meth:`AnswerPath.warm`), for :data:`~escooter_stability.ros.core.answer.KEEP_WARM_FOR`
after the last answer, so that it stays in the CPU caches
(:func:`~escooter_stability.ros.core.answer.warm`).

The node (:mod:`escooter_stability.ros.stability_node`) hands in its result
publishers (:class:`~escooter_stability.ros.result_publishers.ResultPublishers`)
and calls every method with its lock held; the speed thread reads
:attr:`AnswerPath.owed_since` without it. This module imports no rclpy, so it is
tested without a ROS graph.
"""

import math
import time

from escooter_stability.ros.core.answer import ANSWER_ERRORS
from escooter_stability.ros.core.answer import answer_speed
from escooter_stability.ros.core.answer import KEEP_WARM_FOR
from escooter_stability.ros.core.answer import warm

__all__ = ['AnswerPath']


class AnswerPath:
    """
    Publishes the node's answers in the contract's order and keeps the last one.

    :param out: the result publishers: ``publish_eigenvalues(state, answer)``,
        ``publish_turn(turn)`` and ``publish_rest(state, answer)`` (verdict, margin,
        Jacobian).
    :param turns: the turn judge (a :class:`~escooter_stability.turning.monitor.TurnMonitor`).
    :param owing: ``owing()`` when the rest of an answer becomes owed (the node wakes
        the thread that publishes it).
    :param announce: ``announce()`` after the rest of an answer is published (the node
        publishes its diagnostics if they changed).
    :param drop: ``drop(counter, text)`` counts a speed without an answer and warns.
    :param clock: the time in seconds (``time.monotonic``).
    :ivar speed: the last speed answered (m/s), None before the first.
    :ivar yaw: its yaw rate (rad/s), None but for Odometry.
    :ivar stamp: when it was answered (``clock()``), None before the first.
    :ivar result: the result of the last answer published (``margin``, ``is_stable``,
        ``dominant_mode``), None before the first.
    :ivar margin: its margin (max real part, 1/s), NaN before the first.
    :ivar owed_since: since when (``clock()``) the rest of an answer is owed, or None.
    """

    def __init__(self, out, turns, owing, announce, drop, clock=time.monotonic):
        """Nothing answered yet, nothing owed."""
        self._out = out
        self._turns = turns
        self._owing = owing
        self._announce = announce
        self._drop = drop
        self._clock = clock
        self.speed = None
        self.yaw = None
        self.stamp = None
        self.result = None
        self.margin = math.nan
        self.owed_since = None
        self._rest = None

    def answer(self, state, config, v, yaw=None, model_error=None):
        """
        Answer a measured speed ``v`` (m/s) and yaw rate; return whether it was answered.

        ``~/eigenvalues`` (and ``~/turn``) now, the rest owed (see :meth:`publish`). A
        speed without an answer is dropped and counted (``dropped_no_model`` when
        ``state`` is None, ``dropped_unusable`` when the model has none at ``v``) and
        changes nothing else.

        :param state: the current :class:`~.stability_config.Analysis`, None without a
            valid model (``model_error`` says why).
        :param config: the :class:`~.stability_config.Config`.
        """
        if state is None:
            self._drop('dropped_no_model', 'speed dropped: no valid model (%s)' % model_error)
            return False
        try:
            self.publish(state, config, v, yaw, defer=True)
        except ANSWER_ERRORS as e:
            self._drop('dropped_unusable', 'speed %r dropped: %s' % (v, e))
            return False
        self.speed = v
        self.stamp = self._clock()
        return True

    def publish(self, state, config, v, yaw=None, defer=False):
        """
        Publish the results at speed ``v`` for the analysis ``state``.

        With a yaw rate (Odometry) and ``turning.enabled`` the eigenvalues, verdict and
        margin are those of the steady turn at (v, yaw / v) where the turn table has it
        (``~/turn`` then carries its lean, steer and steer torque), else straight
        running's. What an earlier answer still owes goes first. The answer is computed
        whole before anything of it is published or kept, so a speed without one
        changes nothing but that. ``~/eigenvalues`` goes first, then ``~/turn``; with
        ``defer`` the verdict, margin and Jacobian are owed (:meth:`flush`), else
        published at once. Does not change :attr:`speed` or :attr:`stamp` (the node
        republishes its last speed this way after a model change).

        :raises: :data:`~escooter_stability.ros.core.answer.ANSWER_ERRORS` when the
            model has no answer at ``v``.
        """
        self.flush()
        turn, answer = answer_speed(self._turns, state, config, v, yaw)
        self._out.publish_eigenvalues(state, answer)
        if turn is not None:
            self._out.publish_turn(turn)
        self.yaw = yaw
        self.result = answer.result
        self.margin = answer.margin
        if defer:
            self._rest = (state, answer)
            self.owed_since = self._clock()
            self._owing()
        else:
            self._out.publish_rest(state, answer)

    def republish(self, state, config):
        """
        Publish the results at the last speed and yaw rate on ``state`` whole, if any.

        After a model change, and when the turn table a yaw rate waited for is ready.

        :raises: as :meth:`publish`.
        """
        if self.speed is not None:
            self.publish(state, config, self.speed, self.yaw)

    def flush(self, announce=True):
        """
        Publish what the last answer still owes, if anything; return whether it owed.

        Then ``announce()``, unless ``announce`` is false (the diagnostics flush before
        they are built, and announce themselves).
        """
        rest, self._rest = self._rest, None
        self.owed_since = None
        if rest is None:
            return False
        self._out.publish_rest(*rest)
        if announce:
            self._announce()
        return True

    def age(self):
        """Return the time since the last answer (s), None before the first."""
        return None if self.stamp is None else self._clock() - self.stamp

    def wants_warm(self):
        """Whether to keep the path warm: the last answer is less than KEEP_WARM_FOR old."""
        return self.stamp is not None and self._clock() - self.stamp < KEEP_WARM_FOR

    def warm(self, state):
        """
        Rerun the straight-running answer at the last speed on ``state``; publish nothing.

        Nothing happens without a model or before the first speed, and a speed the
        model has no answer at is left alone (it was answered before the model changed).
        """
        v = self.speed
        if state is None or v is None:
            return
        try:
            warm(state.model, v)
        except ANSWER_ERRORS:
            pass
