"""
The stability node's speed input, without ROS: reading, counting, coalescing, rate limit.

Every speed message is counted (``speed_messages``); one without a usable or
finite speed (or yaw rate) is dropped and counted (``dropped_unusable``,
``dropped_non_finite``), and so is one whose speed is outside [0, ``speed.max``]
(``dropped_out_of_range``; -0 is answered as 0). So only speeds the analysis
answers reach the node's answer path, and a refused one changes nothing but
its counter.
Of the messages read in one callback (the one it was called for and those
queued behind it) only the newest usable speed is answered; the others count as
``speeds_superseded``. With ``publish.max_rate`` a speed that comes sooner than
``1 / max_rate`` after the last answer is held, and answered when the rate
allows unless a newer one supersedes it. :class:`SpeedInput` holds that state;
the node (:mod:`escooter_stability.ros.stability_node`) takes the messages from rclpy and
answers. It imports no rclpy, so it is tested without a ROS graph.
"""

import math

__all__ = ['EXTRACT', 'SPEED_DRAIN', 'SpeedInput']

#: Most queued speed messages read in one callback.
SPEED_DRAIN = 1000

#: What is read of each speed message type (``speed.message_type``): extract(msg) ->
#: (speed, yaw rate or None). The node applies it to rclpy messages, ``replay`` to the
#: ``rosbags`` messages of a bag (the same fields).
EXTRACT = {
    'TwistStamped': lambda msg: (msg.twist.linear.x, None),
    'Odometry': lambda msg: (msg.twist.twist.linear.x, msg.twist.twist.angular.z),
    'Float64': lambda msg: (msg.data, None),
}


class SpeedInput:
    """
    The speeds to answer, from the messages read (ROS-free).

    A speed is a pair (v, yaw rate); the yaw rate is None but for Odometry.

    :param counts: the node's counters ({name: count}, see
        :data:`escooter_stability.ros.core.status.COUNTERS`), updated in place.
    :param drop: ``drop(counter, text)`` counts a dropped message and warns.
    :param speed_max: ``speed.max`` (m/s); the node updates :attr:`speed_max` on a change.
    """

    def __init__(self, counts, drop, speed_max=math.inf):
        """Hold no speed; nothing answered yet."""
        self.counts = counts
        self._drop = drop
        self.speed_max = speed_max
        self.held = None
        self.answered_at = -math.inf

    def read(self, extract, msg):
        """
        Return (v, yaw rate) of ``msg``, or None (counted as dropped).

        :param extract: ``extract(msg)`` returns (speed, yaw rate or None) as the
            message holds them.
        """
        self.counts['speed_messages'] += 1
        try:
            v, yaw = extract(msg)
            v = float(v)
            yaw = None if yaw is None else float(yaw)
        except (AttributeError, TypeError, ValueError):
            self._drop('dropped_unusable', 'speed message without a usable speed')
            return None
        if not math.isfinite(v):
            self._drop('dropped_non_finite', 'non-finite speed %r dropped' % v)
            return None
        if yaw is not None and not math.isfinite(yaw):
            self._drop('dropped_non_finite', 'speed with a non-finite yaw rate %r dropped' % yaw)
            return None
        if not 0.0 <= v <= self.speed_max:
            self._drop('dropped_out_of_range', 'speed %.6g m/s dropped: outside [0, %g] m/s '
                       '(speed.max)' % (v, self.speed_max))
            return None
        return v + 0.0, yaw  # -0.0 is 0.0

    def newest(self, extract, msg, take, drain=SPEED_DRAIN):
        """
        Return the newest usable speed of ``msg`` and those ``take()`` still has, or None.

        Reads ``msg``, then calls ``take()`` (the next queued message, None when
        there is none) at most ``drain`` times; every usable speed but the newest
        counts as superseded.
        """
        newest = self.read(extract, msg)
        usable = 0 if newest is None else 1
        for _ in range(drain):
            taken = take()
            if taken is None:
                break
            speed = self.read(extract, taken)
            if speed is not None:
                newest, usable = speed, usable + 1
        if usable > 1:
            self.counts['speeds_superseded'] += usable - 1
        return newest

    def offer(self, speed, now, max_rate):
        """
        Return ``speed`` if it is to be answered now, else hold it and return None.

        A speed still held is superseded by this one. With ``max_rate`` > 0 (Hz)
        a speed less than ``1 / max_rate`` after the last answer is held.
        """
        if self.held is not None:
            self.counts['speeds_superseded'] += 1
            self.held = None
        if now - self.answered_at < _min_gap(max_rate):
            self.held = speed
            return None
        return speed

    def due(self, now, max_rate):
        """Return the held speed (no longer held) if the rate allows it at ``now``, else None."""
        if self.held is not None and now - self.answered_at >= _min_gap(max_rate):
            return self.release()
        return None

    def release(self):
        """Return the held speed (None if none), no longer held."""
        held, self.held = self.held, None
        return held

    def answered(self, now):
        """Note that a speed was answered at ``now`` (s)."""
        self.answered_at = now


def _min_gap(max_rate):
    return 1.0 / max_rate if max_rate > 0.0 else 0.0
