"""
What the package's nodes report about themselves, without ROS: status and diagnostics.

The stability node (:mod:`escooter_stability.ros.stability_node`) counts events
(:data:`COUNTERS`) with throttled warnings (:class:`Counters`, :class:`Throttle`),
judges its state as a (level, message) pair (:func:`stability_status`: a level is
``'OK'``, ``'WARN'`` or ``'ERROR'``, the names of ``diagnostic_msgs/DiagnosticStatus``),
lists its key/values (:func:`stability_values`) and logs :func:`start_text` at start
and :func:`update_text` after a parameter update; the simulator node
(:mod:`escooter_stability.ros.simulator_node`) has :func:`simulator_status` and
:func:`simulator_values`. Both build the message with
:func:`escooter_stability.ros.diagnostics.diagnostic_array`. This module imports no
rclpy, so it is tested without a ROS graph.
"""

import math
import time

__all__ = ['COUNTERS', 'Counters', 'Throttle', 'format_ranges', 'format_speed', 'new_counts',
           'simulator_status', 'simulator_values', 'stability_status', 'stability_values',
           'start_text', 'update_text']

#: The node's counters, each a key of its diagnostics.
COUNTERS = ('speed_messages', 'speeds_superseded', 'dropped_non_finite', 'dropped_unusable',
            'dropped_out_of_range', 'dropped_no_model', 'parameter_updates',
            'parameters_refused', 'sweeps',
            'internal_errors')


def new_counts():
    """Return every counter of :data:`COUNTERS` at zero."""
    return dict.fromkeys(COUNTERS, 0)


def format_ranges(ranges):
    """Return the stable ranges as text, e.g. ``4.5601-9.1799 m/s`` or ``none``."""
    if not ranges:
        return 'none'
    return ', '.join('%.4f-%.4f m/s' % (lo, hi) for lo, hi in ranges)


def format_speed(value):
    """Return a speed (m/s) as text with six decimals, ``none`` for None."""
    return 'none' if value is None else '%.6f' % value


def stability_status(model_error, has_model, subscription_error, subscribed, topic,
                     speed, speed_age, timeout, margin, result):
    """
    Return (level, message) of the node's diagnostics, the first problem first.

    :param has_model: whether there is a valid model (else ``model_error`` says why).
    :param subscribed: whether the speed subscription exists (else
        ``subscription_error`` says why).
    :param topic: the resolved speed topic.
    :param speed: the last speed answered (m/s), None before the first.
    :param speed_age: its age (s).
    :param timeout: ``speed.timeout`` (s); 0 disables the staleness check.
    :param margin: the stability margin at that speed (max real part, 1/s).
    :param result: the result at that speed (its ``dominant_mode``, the name of the least
        stable mode, is read only when it is not self-stable).
    """
    if not has_model:
        return 'ERROR', 'no valid model: %s' % model_error
    if not subscribed:
        return 'ERROR', 'no speed subscription: %s' % (subscription_error,)
    if speed is None:
        return 'ERROR', 'no speed received yet on %s' % (topic,)
    if timeout > 0.0 and speed_age > timeout:
        return 'ERROR', 'speed is stale (older than %g s)' % timeout
    if margin < 0.0:
        return 'OK', 'self-stable at the measured speed'
    return 'WARN', ('not self-stable at the measured speed (%s mode unstable)'
                    % result.dominant_mode)


def stability_values(speed, preset, analysis, result, turn_values, model_error, counts):
    """
    Return the diagnostics key/values [(key, text)], in the node's order.

    :param speed: the last speed answered, None before the first.
    :param analysis: the current :class:`~escooter_stability.ros.core.stability_config.Analysis`
        (None without a valid model).
    :param result: the last result answered (``margin``, ``is_stable``,
        ``dominant_mode``), None before the first.
    :param turn_values: the turn judge's key/values
        (:meth:`~escooter_stability.turning.monitor.TurnMonitor.diagnostics`).
    :param counts: {counter: count}; listed sorted by name.
    """
    values = [('speed', format_speed(speed)), ('preset', str(preset)),
              ('stable_speed_ranges',
               format_ranges(analysis.ranges) if analysis is not None else 'unknown')]
    if analysis is not None:
        values += [('weave_speed', format_speed(analysis.stability.weave_speed)),
                   ('capsize_speed', format_speed(analysis.stability.capsize_speed)),
                   ('states', str(analysis.model.size))]
    if analysis is not None and result is not None and speed is not None:
        values += [('stability_margin', '%.6g' % result.margin),
                   ('is_stable', str(bool(result.is_stable)).lower()),
                   ('dominant_unstable_mode',
                    result.dominant_mode if not result.is_stable else 'none')]
    values += list(turn_values)
    values.append(('model_error', model_error or ''))
    values += [(key, str(count)) for key, count in sorted(counts.items())]
    return values


def start_text(version, preset, suspension, ranges, topic, message_type):
    """
    Return the stability node's log line at start.

    :param suspension: whether the suspensions are enabled.
    :param ranges: the stable speed ranges, None without a valid model.
    :param topic: the resolved speed topic; ``message_type`` its type.
    """
    return 'escooter_stability %s started: preset %s, %s; stable speed ranges %s; ' \
        'speed from %s (%s)' % (version, preset, 'suspensions' if suspension else 'rigid',
                                format_ranges(ranges) if ranges is not None else 'unknown',
                                topic, message_type)


def update_text(names, ranges):
    """Return the log line after a parameter update of ``names`` changed the model."""
    changed = ', '.join(sorted(names)) if len(names) <= 4 else '%d parameters' % len(names)
    return 'parameters updated (%s); stable speed ranges: %s' % (changed, format_ranges(ranges))


def simulator_status(fall, lag, lag_warn):
    """
    Return (level, message) of the simulator's diagnostics.

    :param fall: why the scooter fell (the simulation then waits for ``~/reset``),
        None or empty while it runs.
    :param lag: how far the simulation is behind real time (s).
    :param lag_warn: the lag (s) beyond which it is not keeping up.
    """
    if fall:
        return 'ERROR', '%s; call ~/reset' % (fall,)
    if lag > lag_warn:
        return 'WARN', 'not keeping up with real time: %.3f s behind' % lag
    return 'OK', 'real time'


def simulator_values(t, lag, command, fall, independent_speeds, counts):
    """
    Return the simulator's diagnostics key/values [(key, text)].

    :param t: simulation time (s); ``lag`` (s) behind real time.
    :param command: the speed command (m/s).
    :param independent_speeds: names of the independent speeds of the simulation.
    :param counts: {counter: count}, listed in their order.
    """
    return [('sim_time', '%.3f' % t), ('lag', '%.4f' % lag), ('speed_command', '%g' % command),
            ('fallen', str(bool(fall)).lower()),
            ('independent_speeds', ' '.join(independent_speeds))] + [
        (k, str(v)) for k, v in counts.items()]


class Throttle:
    """At most one event per key per ``period`` seconds (for warnings at sensor rates)."""

    def __init__(self, period):
        """Let the first event of every key through."""
        self.period = period
        self._last = {}

    def due(self, key, now):
        """Return whether an event of ``key`` at time ``now`` (s) passes; if so, note it."""
        if now - self._last.get(key, -math.inf) >= self.period:
            self._last[key] = now
            return True
        return False


class Counters:
    """
    The stability node's counters (:data:`COUNTERS`) and its throttled warnings.

    :param warn: ``warn(text)`` logs a warning.
    :param period: at most one warning per key per ``period`` seconds (:class:`Throttle`).
    :param clock: the time in seconds (``time.monotonic``).
    :ivar counts: {counter: count}, every counter of :data:`COUNTERS` from zero.
    """

    def __init__(self, warn, period, clock=time.monotonic):
        """Count nothing yet."""
        self.counts = new_counts()
        self._warn = warn
        self._throttle = Throttle(period)
        self._clock = clock

    def count(self, counter, text):
        """Count one event of ``counter`` and warn ``text (N so far)``, throttled per counter."""
        self.counts[counter] += 1
        self.warn(counter, '%s (%d so far)' % (text, self.counts[counter]))

    def warn(self, key, text):
        """Warn ``text`` unless a warning of ``key`` was let through less than a period ago."""
        if self._throttle.due(key, self._clock()):
            self._warn(text)

    def internal_error(self, where, error):
        """Count an unexpected exception ``error`` of ``where`` and warn, throttled per place."""
        self.counts['internal_errors'] += 1
        self.warn('internal:' + where, 'unexpected error in %s: %r' % (where, error))

    def refused(self, reason):
        """Count a refused parameter update and warn its ``reason``, throttled."""
        self.counts['parameters_refused'] += 1
        self.warn('refused', 'parameter update refused: %s' % reason)
