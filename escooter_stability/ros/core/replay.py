"""
A recorded ride judged offline, without ROS: each speed message as the node answers it.

:class:`RideJudge` holds what the node holds for one set of parameter values (the
checked :class:`~.stability_config.Config`, the model and its stable speed ranges from
:func:`~.stability_config.candidate`, a :class:`~.speed_input.SpeedInput` with the
node's counters, a :class:`~escooter_stability.turning.monitor.TurnMonitor`) and sends
every message through the node's own path: :meth:`~.speed_input.SpeedInput.read`
(the speed input rules: non-finite and unusable speeds are dropped and counted), then
:func:`~.answer.answer_speed` (the steady turn or straight running, the eigenvalues,
margin and verdict). So a ride judged offline gives, message by message, the verdicts
the live node gives to the same messages. Two things of the live node are not
replayed, on purpose: the coalescing of a backlog and ``publish.max_rate`` (both drop
answers when the node cannot or need not keep up; offline every message is answered),
and the background build of the turn table (offline it is built at the first turn,
:meth:`~escooter_stability.turning.monitor.TurnMonitor.build_now`: the answers are
those of the node once its table is ready).

:func:`summary` states the time outside the self-stable range: each verdict holds from
its message to the next one.
"""

import bisect
import math

from escooter_stability.parameters import ParameterError
from escooter_stability.ros.core import answer as speed_answer
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.core import status as ns
from escooter_stability.ros.core.speed_input import EXTRACT
from escooter_stability.ros.core.speed_input import SpeedInput
from escooter_stability.turning.monitor import TurnMonitor

__all__ = ['COLUMNS', 'RideJudge', 'summary']

#: The columns of the timeline, in order, with their units.
COLUMNS = (('time', 's'), ('speed', 'm/s'), ('yaw_rate', 'rad/s'), ('verdict', '-'),
           ('margin', '1/s'), ('dominant_mode', '-'), ('motion', '-'),
           ('nearest_boundary', 'm/s'), ('boundary_distance', 'm/s'))

#: Verdicts of a row: self-stable, not self-stable, no answer (dropped by the input
#: rules or without eigenvalues, as the node drops it).
STABLE, UNSTABLE, DROPPED = 'stable', 'unstable', 'dropped'


class RideJudge:
    """
    The node's answer to each message of a ride, for one set of parameter values.

    :param values: {name: value} of every node parameter (:func:`~.stability_config.node_specs`).
    :param type_name: the ``speed.message_type`` of the messages (its field reader is
        :data:`~.speed_input.EXTRACT`).
    :raises ParameterError: for values the node refuses; a model that cannot be built
        is a ``ParameterError`` too (the node would answer nothing).
    """

    def __init__(self, values, type_name):
        """Build the node's state for ``values``."""
        values = dict(values, **{'speed.message_type': type_name})
        candidate = nc.candidate(values, {}, start=True)
        if candidate.analysis is None:
            raise ParameterError('no valid model: %s' % candidate.model_error)
        self.config, self.analysis = candidate.config, candidate.analysis
        self.counts = ns.new_counts()
        self.dropped = {}
        self._input = SpeedInput(self.counts, self._drop)
        self._extract = EXTRACT[type_name]
        self.turns = TurnMonitor()
        self.turns.rebuild(self.analysis, self.config)
        self.boundaries = sorted({b for pair in self.analysis.ranges for b in pair})
        self._last_drop = None

    def _drop(self, counter, text):
        self.counts[counter] += 1
        self.dropped[counter] = self.dropped.get(counter, 0) + 1
        self._last_drop = text

    def _needs_turn(self, v, yaw):
        config = self.config
        return (yaw is not None and v != 0.0 and config.turn_key() is not None
                and abs(yaw / v) >= config.min_curvature)

    def judge(self, time, msg):
        """
        Return the timeline row (a tuple of :data:`COLUMNS`) of ``msg`` at ``time`` (s).

        A dropped message gives verdict ``dropped`` with NaN numbers (its speed when it
        has one).
        """
        speed = self._input.read(self._extract, msg)
        if speed is None:
            return (time, math.nan, math.nan, DROPPED, math.nan, '', '', math.nan, math.nan)
        v, yaw = speed
        if self._needs_turn(v, yaw):
            self.turns.build_now()
        try:
            turn, answer = speed_answer.answer_speed(self.turns, self.analysis,
                                                     self.config, v, yaw)
        except speed_answer.ANSWER_ERRORS as e:
            self._drop('dropped_unusable', 'speed %r dropped: %s' % (v, e))
            return (time, v, _nan(yaw), DROPPED, math.nan, '', '', math.nan, math.nan)
        self._input.answered(time)
        boundary = self.nearest_boundary(v)
        return (time, v, _nan(yaw), STABLE if answer.margin < 0.0 else UNSTABLE,
                float(answer.margin), answer.result.dominant_mode,
                'turn' if turn is not None else 'straight', boundary,
                v - boundary if math.isfinite(boundary) else math.nan)

    def nearest_boundary(self, v):
        """Return the boundary of the self-stable speed ranges nearest ``v`` (NaN: none)."""
        b = self.boundaries
        if not b:
            return math.nan
        i = bisect.bisect_left(b, v)
        near = [b[j] for j in (i - 1, i) if 0 <= j < len(b)]
        return min(near, key=lambda x: abs(x - v))


def _nan(x):
    return math.nan if x is None else x


def summary(rows, ranges, end=None):
    """
    Return the summary of a timeline: counts, duration, time not self-stable, its longest stretch.

    :param rows: the timeline rows (:data:`COLUMNS`), in time order.
    :param ranges: the self-stable speed ranges [(low, high)] (m/s).
    :param end: the end time of the ride (s); the last row's time by default. Each
        verdict holds from its row to the next; dropped rows keep the verdict before
        them (the node's answer stays published).
    :returns: {'messages', 'answered', 'dropped', 'stable', 'unstable', 'start', 'end',
        'duration', 'time_unstable', 'fraction_unstable', 'longest_unstable': {'start',
        'end', 'duration'} or None, 'stable_speed_ranges', 'speed_min', 'speed_max'}.
    """
    times = [r[0] for r in rows]
    start = times[0] if rows else 0.0
    end = (times[-1] if rows else 0.0) if end is None else end
    verdict, since, total, longest = None, None, 0.0, None
    stretch_start = None
    for k, row in enumerate(rows):
        if row[3] != DROPPED:
            if row[3] == UNSTABLE and verdict != UNSTABLE:
                stretch_start = row[0]
            elif row[3] == STABLE and verdict == UNSTABLE:
                longest = _longer(longest, stretch_start, row[0])
            verdict = row[3]
        nxt = times[k + 1] if k + 1 < len(rows) else end
        if verdict == UNSTABLE:
            total += max(0.0, nxt - row[0])
        since = nxt
    if verdict == UNSTABLE and stretch_start is not None:
        longest = _longer(longest, stretch_start, end if since is None else since)
    speeds = [r[1] for r in rows if r[3] != DROPPED]
    duration = end - start
    return {'messages': len(rows), 'answered': len(speeds),
            'dropped': sum(1 for r in rows if r[3] == DROPPED),
            'stable': sum(1 for r in rows if r[3] == STABLE),
            'unstable': sum(1 for r in rows if r[3] == UNSTABLE),
            'start': start, 'end': end, 'duration': duration, 'time_unstable': total,
            'fraction_unstable': total / duration if duration > 0 else 0.0,
            'longest_unstable': longest,
            'stable_speed_ranges': [list(r) for r in ranges],
            'speed_min': min(speeds) if speeds else None,
            'speed_max': max(speeds) if speeds else None}


def _longer(longest, start, end):
    if longest is None or end - start > longest['duration']:
        return {'start': start, 'end': end, 'duration': end - start}
    return longest
