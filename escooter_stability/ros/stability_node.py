"""
ROS 2 node of escooter_stability and its ``stability_node`` entry point.

The node ``escooter_stability`` holds the linearized multibody model of the
e-scooter (:class:`~escooter_stability.model.LinearizedModel`) for its current
parameters, and turns the measured forward speed into eigenvalues, a
stability verdict and the self-stable speed ranges. It is a thin adapter
between ROS and what is tested without a ROS graph: the science is in
:mod:`escooter_stability.model` and :mod:`escooter_stability.analysis`; what
the node checks, answers and reports in :mod:`~escooter_stability.ros.core.stability_config`,
:mod:`~escooter_stability.ros.core.speed_input`, :mod:`~escooter_stability.ros.core.answer`,
:mod:`~escooter_stability.ros.core.services` and :mod:`~escooter_stability.ros.core.status`.
The ROS side it shares with the simulator node is in
:mod:`~escooter_stability.ros.parameter_callbacks` (parameters),
:mod:`~escooter_stability.ros.diagnostics` and :mod:`~escooter_stability.ros.process`;
its own in :mod:`~escooter_stability.ros.speed_subscription` and
:mod:`~escooter_stability.ros.result_publishers`. The README's "ROS interface"
section documents every parameter, topic and service.

``preset`` picks the defaults at start and is read-only after that; switching
presets at run time is ``ros2 param load`` of ``config/presets/NAME.yaml``.
A request is validated whole (:meth:`StabilityNode._validate`: the candidate
parameter set, model and stable ranges are built without touching the node;
any error refuses the whole request with a reason) and then applied
(:meth:`StabilityNode._apply`: the candidate is swapped in, one model build per
request, atomic or not, and the stable ranges, the results at the current
speed and the diagnostics are republished); see
:mod:`~escooter_stability.ros.parameter_callbacks`.

Threads: :func:`main` spins the node in a
:class:`~rclpy.executors.SingleThreadedExecutor` (rclpy's multi-threaded
executor costs milliseconds per callback; the single-threaded one keeps the
speed-to-eigenvalues path well under one). ``~/sweep`` is a coroutine that
hands the sweep to a worker thread and awaits it
(:mod:`~escooter_stability.ros.worker_thread`), so a long sweep never blocks
speed handling or the parameter services. The speed callback also reads the
messages already queued behind the one it was called for and answers only
the newest (coalescing), so at sensor rates the answer stays fresh instead of
working through a backlog (:mod:`escooter_stability.ros.core.speed_input`). The speed
subscription is not the executor's: a thread of its own waits on it alone and calls
the speed callback, and between speeds reruns the answer path every few
milliseconds, publishing nothing, so that a speed finds it in the CPU caches
(:mod:`~escooter_stability.ros.speed_thread`). The current
analysis is one immutable :class:`~escooter_stability.ros.result_publishers.MessageAnalysis`
object, swapped by reference; a lock keeps the swap and the publication of
results in order. Callback groups (parameters, speed, sweep) keep the node
correct under a multi-threaded executor too.

Shutdown contract of :func:`main`: SIGINT (Ctrl-C) and SIGTERM both end the
process cleanly with exit code 0, also when a second one arrives during the
shutdown, as it does under ``ros2 launch``; see
:mod:`escooter_stability.ros.process`.
"""

import functools
import math
import sys
import threading
import time

from escooter_stability import __version__
from escooter_stability.parameters import ParameterError
from escooter_stability.ros import contract
from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros import rclpy_private
from escooter_stability.ros import speed_subscription as ss
from escooter_stability.ros.callback_guards import guarded
from escooter_stability.ros.callback_guards import guarded_service
from escooter_stability.ros.core import answer as speed_answer
from escooter_stability.ros.core import services
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.core import status as ns
from escooter_stability.ros.core.speed_input import SpeedInput
from escooter_stability.ros.diagnostics import diagnostic_array
from escooter_stability.ros.parameter_callbacks import NodeParameters
from escooter_stability.ros.process import run_node
from escooter_stability.ros.process import StartupError
from escooter_stability.ros.result_publishers import MessageAnalysis
from escooter_stability.ros.result_publishers import quiet_publisher
from escooter_stability.ros.result_publishers import ResultPublishers
from escooter_stability.ros.speed_thread import KEEP_WARM_FOR
from escooter_stability.ros.speed_thread import SpeedThread
from escooter_stability.ros.speed_thread import ThreadCallbackGroup
from escooter_stability.ros.worker_thread import in_thread
from escooter_stability.turning.monitor import TurnMonitor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node

__all__ = ['NODE_NAME', 'StabilityNode', 'StartupError', 'format_ranges', 'main']

NODE_NAME = 'escooter_stability'
#: Period of the diagnostics (s); they are also published on every change.
DIAGNOSTICS_PERIOD = 1.0
#: Minimum time between two warnings about dropped speed messages (s).
WARN_THROTTLE = 5.0

format_ranges = ns.format_ranges


class StabilityNode(Node):
    """The ``escooter_stability`` node: live model parameters in, stability out."""

    def __init__(self, **kwargs):
        """Declare the parameters, build the model and create the ROS interface."""
        # The parameter services are created below, with the whole request in view.
        kwargs.setdefault('start_parameter_services', True)
        services = kwargs.pop('start_parameter_services')
        super().__init__(NODE_NAME, start_parameter_services=False, **kwargs)
        self._lock = threading.RLock()
        self._parameter_group = self.default_callback_group
        self._speed_group = MutuallyExclusiveCallbackGroup()
        self._speed_thread_group = ThreadCallbackGroup()
        self._sweep_group = MutuallyExclusiveCallbackGroup()
        self._sweep_lock = threading.Lock()
        self._margin = math.nan
        self._speed = None
        self._speed_stamp = None
        self._result = None
        self._counts = ns.new_counts()
        self._last_status = None
        self._throttle = ns.Throttle(WARN_THROTTLE)
        self._turns = TurnMonitor()
        self._input = SpeedInput(self._counts, self._drop)

        self._declared = NodeParameters(
            self, nc.MODEL_SPECS + nc.ANALYSIS_SPECS + nc.TURNING_SPECS, nc.node_specs())
        self._values = self._declared.values
        candidate = self._build_candidate({}, force=True)
        self._config = candidate.config
        self._analysis = candidate.analysis
        self._model_error = candidate.model_error
        refused = self._declared.start_refusals
        for name, reason in refused:
            if name not in nc.MODEL_NAMES:
                raise StartupError(reason)
        if refused:  # a scooter that is not valid: up in ERROR, as for one without a model
            self._analysis = None
            self._model_error = '%s; the node runs with the preset value until a model ' \
                'parameter is set' % '; '.join(reason for _, reason in refused)
        self._input.speed_max = self._config.speed_max
        if self._model_error:
            self.get_logger().error('no valid model at start: %s' % self._model_error)

        self._out = ResultPublishers(self)
        # The answer whose verdict, margin, Jacobian and diagnostics are still to be
        # published (see _answer), and since when (the speed thread publishes them).
        self._rest = None
        self._rest_since = None
        self._pub_diagnostics = quiet_publisher(self, contract.DIAGNOSTICS_TYPE,
                                                contract.DIAGNOSTICS_TOPIC,
                                                contract.DIAGNOSTICS_DEPTH)
        self._yaw = None

        self._subscription = None
        self._subscription_error = None
        self._resolved = None
        self._speed_thread = SpeedThread(
            self.context, lambda: self._subscription, lambda: self._rest_since, self._on_rest,
            self._on_keep_warm, self._keep_warm, speed_answer.KEEP_WARM_PERIOD,
            functools.partial(self._internal_error, 'speed_thread'))
        self._subscribe(self._config)
        self._rate_timer = None
        self._rate_limit(self._config)
        self.create_service(contract.SERVICES['sweep'], '~/sweep', self._on_sweep,
                            callback_group=self._sweep_group)
        self.create_service(contract.SERVICES['reset_parameters'], '~/reset_parameters',
                            self._on_reset, callback_group=self._parameter_group)
        self.create_timer(DIAGNOSTICS_PERIOD, self._on_diagnostics_timer,
                          callback_group=self._speed_group)

        # Parameters are declared above; only now the callbacks come in.
        self._declared.start(self._validate, self._apply, self._refuse,
                             self._internal_error, services)
        self._start_values = {name: value for name, value in self._values.items()
                              if not self._declared.specs[name].read_only}

        with self._lock:
            if self._analysis is not None:
                self._out.publish_ranges(self._analysis)
            self._turns.rebuild(self._analysis, self._config, self._on_turn_table)
            self._publish_diagnostics(force=True)
        self._speed_thread.start()
        self.get_logger().info(
            'escooter_stability %s started: preset %s, %s; stable speed ranges %s; '
            'speed from %s (%s)' % (
                __version__, self._values[nc.PRESET],
                'suspensions' if self._values['suspension.enabled'] else 'rigid',
                format_ranges(self._analysis.ranges) if self._analysis else 'unknown',
                self._speed_topic(), self._config.message_type))

    # -- parameters: on-set (validate) and post-set (apply), see node_parameters ------
    def _validate(self, changes):
        """Build the candidate model of ``changes`` without side effects, or refuse."""
        try:
            return self._build_candidate(changes), None
        except nc.BUILD_ERRORS as e:
            return None, self._refuse(str(e))
        except Exception as e:  # a bug must refuse the update, not crash the service
            self.get_logger().error('validation failed: %r' % (e,))
            return None, self._refuse('internal error while validating: %s' % (e,))

    def _refuse(self, reason):
        result = rp.refusal(reason)
        self._counts['parameters_refused'] += 1
        self._warn_throttled('refused', 'parameter update refused: %s' % result.reason)
        return result

    def _build_candidate(self, changes, force=False):
        """Return the candidate (:func:`~.core.stability_config.candidate`)."""
        try:
            return nc.candidate(
                self._values, changes, None if force else self._analysis,
                None if force else self._model_error, functools.partial(ss.check_topic, self),
                start=force, analysis_type=MessageAnalysis)
        except ParameterError as e:
            if force:
                raise StartupError(str(e)) from None
            raise

    def _internal_error(self, where, error):
        self._counts['internal_errors'] += 1
        self._warn_throttled('internal:' + where, 'unexpected error in %s: %r' % (where, error))

    def _apply(self, candidate, names):
        """Apply an accepted request: swap the candidate in and republish."""
        old_config = self._config
        with self._lock:
            self._values = candidate.values
            self._config = candidate.config
            self._input.speed_max = candidate.config.speed_max
            model_changed = candidate.analysis is not self._analysis
            self._analysis = candidate.analysis
            self._model_error = candidate.model_error
            self._counts['parameter_updates'] += 1
            if model_changed or candidate.config.turn_key() != old_config.turn_key():
                self._turns.rebuild(self._analysis, self._config, self._on_turn_table)
            if model_changed and self._analysis is not None:
                self._out.publish_ranges(self._analysis)
                if self._speed is not None:
                    self._publish_results(self._analysis, self._speed, self._yaw)
            self._publish_diagnostics(force=True)
        if candidate.config.speed_key() != old_config.speed_key():
            self._subscribe(candidate.config)
        if candidate.config.max_rate != old_config.max_rate:
            self._rate_limit(candidate.config)
        if model_changed and self._analysis is not None:
            self.get_logger().info('parameters updated (%s); stable speed ranges: %s' % (
                ', '.join(sorted(names))
                if len(names) <= 4 else '%d parameters' % len(names),
                format_ranges(self._analysis.ranges)))

    @guarded_service
    def _on_reset(self, request, response):
        """Set every writable parameter back to the value the node started with."""
        result = self.set_parameters_atomically(
            [rp.ros_parameter(name, value) for name, value in self._start_values.items()])
        response.success = result.successful
        response.message = (services.reset_message(self._values[nc.PRESET], self._analysis)
                            if result.successful else result.reason)
        return response

    # -- speed input -------------------------------------------------------------------
    def _subscribe(self, config):
        """(Re)create the speed subscription for the configured topic, type and QoS."""
        self._speed_thread.wake()  # let go of the old subscription
        self._subscription, self._subscription_error = ss.subscribe(
            self, self._subscription, config, self._on_speed, self._speed_thread_group,
            quiet=True)
        if self._subscription is None:
            self.get_logger().error('cannot subscribe to %s (%s): %s' % (
                config.topic, config.message_type, self._subscription_error))

    def _speed_topic(self):
        """Return the resolved ``speed.topic`` (cached per name)."""
        topic = self._config.topic
        if self._resolved is None or self._resolved[0] != topic:
            self._resolved = (topic, self.resolve_topic_name(topic))
        return self._resolved[1]

    def _take(self):
        subscription = self._subscription
        return None if subscription is None else rclpy_private.take_message(subscription)

    @guarded
    def _on_speed(self, extract, msg):
        """
        Answer the newest speed: this message's or that of the last one queued behind it.

        Speeds that arrived while the node was busy are all read, in order, and
        counted (drops included), but only the newest usable one is answered
        (:meth:`~escooter_stability.ros.core.speed_input.SpeedInput.newest`). So at any
        input rate the answer is at most one computation old, and since the
        queue is read in order no answer is for a speed older than one already
        answered. Called in the speed thread (:mod:`~escooter_stability.ros.speed_thread`).
        """
        with self._lock:
            newest = self._input.newest(extract, msg, self._take)
            if newest is None:
                return
            speed = self._input.offer(newest, time.monotonic(), self._config.max_rate)
            if speed is not None:  # else held: answered by the rate timer, unless superseded
                self._answer(*speed)

    @guarded
    def _on_rate_timer(self):
        """Answer the speed held back by ``publish.max_rate``, once the rate allows."""
        with self._lock:
            held = self._input.due(time.monotonic(), self._config.max_rate)
            if held is not None:
                self._answer(*held)

    def _rate_limit(self, config):
        """(Re)create the timer that answers held speeds, for ``publish.max_rate``."""
        if self._rate_timer is not None:
            self.destroy_timer(self._rate_timer)
            self._rate_timer = None
        if config.max_rate <= 0.0:
            with self._lock:
                held = self._input.release()
                if held is not None:
                    self._answer(*held)
        else:
            # A tenth of the minimum gap: a held speed waits at most 10 % longer.
            self._rate_timer = self.create_timer(0.1 / config.max_rate, self._on_rate_timer,
                                                 callback_group=self._speed_group)

    def _answer(self, v, yaw=None):
        """
        Turn speed ``v`` (and yaw rate) into eigenvalues, verdict, margin, Jacobian.

        ``~/eigenvalues`` (and ``~/turn`` in a turn) is published here; the verdict,
        margin, Jacobian and the diagnostics by the speed thread a moment later
        (:meth:`_on_rest`, :data:`~escooter_stability.ros.speed_thread.REST_DELAY`),
        so that the client gets the CPU for the answer instead of sharing it with the
        node's serialising and sending those. They are still published before anything
        else of the node (:meth:`_flush_rest`).
        """
        with self._lock:
            state = self._analysis
            if state is None:
                self._drop('dropped_no_model', 'speed dropped: no valid model (%s)'
                           % self._model_error)
                return
            try:
                self._publish_results(state, v, yaw, defer=True)
            except speed_answer.ANSWER_ERRORS as e:
                self._drop('dropped_unusable', 'speed %r dropped: %s' % (v, e))
                return
            self._speed = v
            self._speed_stamp = time.monotonic()
            self._input.answered(self._speed_stamp)

    def _publish_results(self, state, v, yaw=None, defer=False):
        """
        Publish the results at speed ``v`` for the analysis ``state`` (lock held).

        With a yaw rate (Odometry) and ``turning.enabled`` the eigenvalues, verdict and
        margin are those of the steady turn at (v, yaw / v) where the turn table has it
        (``~/turn`` then carries its lean, steer and steer torque), else straight
        running's. The answer is computed whole before anything of it is published or
        kept, so a speed without one changes nothing. ``~/eigenvalues`` goes first, then
        ``~/turn``; with ``defer`` the verdict, margin, Jacobian and the diagnostics are
        left to :meth:`_on_rest`.
        """
        self._flush_rest()
        turn, answer = speed_answer.answer_speed(self._turns, state, self._config, v, yaw)
        self._out.publish_eigenvalues(state, answer)
        if turn is not None:
            self._out.publish_turn(turn)
        self._yaw = yaw
        self._result = answer.result
        self._margin = answer.margin
        if defer:
            self._rest = (state, answer)
            self._rest_since = time.monotonic()
            self._speed_thread.owing()
        else:
            self._out.publish_rest(state, answer)

    def _flush_rest(self, diagnostics=True):
        """
        Publish what the last answer still owes, if anything (lock held).

        Called before anything else is published, so that per answer the order is
        ``~/eigenvalues``, ``~/turn``, ``~/is_stable``, ``~/stability_margin``,
        ``~/jacobian``, then the diagnostics (if changed), all before the next answer's.
        """
        rest, self._rest = self._rest, None
        self._rest_since = None
        if rest is not None:
            self._out.publish_rest(*rest)
            if diagnostics:
                self._publish_diagnostics()

    @guarded
    def _on_rest(self):
        """Publish the rest of the last answer (called by the speed thread)."""
        with self._lock:
            self._flush_rest()

    def _drop(self, counter, text):
        self._counts[counter] += 1
        self._warn_throttled(counter, '%s (%d so far)' % (text, self._counts[counter]))

    def _warn_throttled(self, key, text):
        if self._throttle.due(key, time.monotonic()):
            self.get_logger().warning(text)

    def _keep_warm(self):
        """Whether the answer path is to be kept warm: a speed came less than a second ago."""
        return time.monotonic() - self._input.answered_at < KEEP_WARM_FOR

    @guarded
    def _on_keep_warm(self):
        """Rerun the answer path on the last speed, publishing nothing (the speed thread)."""
        state, v = self._analysis, self._speed
        if state is not None and v is not None:
            try:
                speed_answer.warm(state.model, v)
            except speed_answer.ANSWER_ERRORS:
                pass

    def destroy_node(self):
        """Stop the speed thread, then destroy the node."""
        self._speed_thread.stop()
        return super().destroy_node()

    # -- sweep -------------------------------------------------------------------------
    async def _on_sweep(self, request, response):
        """
        Sweep the current model over the configured speeds and publish it.

        The sweep runs in a worker thread; this coroutine waits for it without
        holding the executor, so speeds and parameter requests are served
        meanwhile. Sweeps run one at a time, in the order they were asked for.
        """
        try:
            state, config = self._analysis, self._config
            refusal = services.sweep_refusal(state, self._model_error, config)
            if refusal is not None:
                response.success = False
                response.message = refusal
                return response
            response.success, response.message = await in_thread(
                self.executor, functools.partial(self._sweep_worker, state, config), 'sweep')
        except Exception as e:
            self._internal_error('_on_sweep', e)
            response.success = False
            response.message = 'internal error: %s' % (e,)
        return response

    def _sweep_worker(self, state, config):
        """Compute and publish one sweep (in the worker thread); return (success, message)."""
        with self._sweep_lock:  # an exception reaches _on_sweep through the future
            return self._sweep(state, config)

    def _sweep(self, state, config):
        """Return (success, one-line summary) of a sweep, after publishing it."""
        started = time.perf_counter()
        try:
            result = services.sweep(state.model, config)
        except services.SWEEP_ERRORS as e:
            return False, services.sweep_failure(e)
        self._out.publish_sweep(result.sweep)
        self._counts['sweeps'] += 1
        return True, services.sweep_summary(result, time.perf_counter() - started)

    # -- diagnostics -------------------------------------------------------------------
    def _status(self):
        """Return (level, message) of the diagnostics now."""
        return ns.stability_status(
            self._model_error, self._analysis is not None, self._subscription_error,
            self._subscription is not None, self._speed_topic(), self._speed,
            None if self._speed_stamp is None else time.monotonic() - self._speed_stamp,
            self._config.timeout, self._margin, self._result)

    def _publish_diagnostics(self, force=False):
        """Publish the diagnostics if forced or if the level or message changed."""
        self._flush_rest(diagnostics=False)
        status = self._status()
        if not force and status == self._last_status:
            return
        self._last_status = status
        level, message = status
        values = ns.stability_values(
            self._speed, self._values[nc.PRESET], self._analysis, self._result,
            self._turns.diagnostics(self._speed, self._yaw), self._model_error, self._counts)
        self._pub_diagnostics.publish(diagnostic_array(
            self.get_clock().now().to_msg(), level, contract.status_name(self.get_name()),
            message, 'e-scooter model (%s)' % self._values[nc.PRESET], values))

    @guarded
    def _on_turn_table(self):
        """
        Re-answer the last speed with its yaw rate on the finished turn table (its thread).

        The speed that started the build was answered as straight running; now it
        is answered as the turn it is. Then the diagnostics announce the table.
        """
        with self._lock:
            state = self._analysis
            if (state is not None and self._speed is not None and self._yaw is not None
                    and self._turns.table is not None):
                try:
                    self._publish_results(state, self._speed, self._yaw)
                except speed_answer.ANSWER_ERRORS as e:
                    self._internal_error('_on_turn_table', e)
            self._publish_diagnostics(force=True)

    @guarded
    def _on_diagnostics_timer(self):
        with self._lock:
            self._publish_diagnostics(force=True)


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM; return the exit code.

    0 after SIGINT or SIGTERM, also when a second one arrives during the
    shutdown (see :mod:`escooter_stability.ros.process`); 2 when the
    parameters given at start cannot be used at all (a wrong type or an
    unknown preset; physically invalid values only put the node in its "no
    valid model" state).

    :param args: command line arguments for rclpy (``--ros-args ...``);
        ``None`` means ``sys.argv``.
    """
    # Short GIL time slices: a sweep in its own thread then delays the speed
    # callbacks by well under a millisecond.
    sys.setswitchinterval(0.0005)
    return run_node(StabilityNode, args=args, startup_errors=(StartupError,),
                    name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
