"""
ROS 2 node of escooter_stability and its ``stability_node`` entry point.

The node ``escooter_stability`` holds the linearized multibody model of the
e-scooter (:class:`~escooter_stability.model.LinearizedModel`) for its current
parameters, and turns the measured forward speed into eigenvalues, a
stability verdict and the self-stable speed ranges. It is a thin layer: the
science is in :mod:`escooter_stability.model` and
:mod:`escooter_stability.analysis`, the parameter descriptors in
:mod:`escooter_stability.ros_parameters`. The README's "ROS interface"
section documents every parameter, topic and service.

``preset`` picks the defaults at start and is read-only after that; switching
presets at run time is ``ros2 param load`` of ``config/presets/NAME.yaml``.
The ``~/set_parameters`` service sees each request whole
(:func:`escooter_stability.ros_parameters.set_request`), so a file loads
exactly whatever the order of its lines. Updates then go through rclpy's
three callbacks:

* pre-set (:meth:`StabilityNode._pre_set_parameters`): integers become
  doubles, empty lists of any element type ``double[]``;
* on-set (:meth:`StabilityNode._validate_parameters`): builds the candidate
  parameter set, model and stable ranges without touching the node; any
  error refuses the whole request with a reason;
* post-set (:meth:`StabilityNode._apply_parameters`): swaps the candidate in
  (one model build per request, atomic or not) and republishes the stable
  ranges, the results at the current speed and the diagnostics.

Threads: :func:`main` spins the node in a
:class:`~rclpy.executors.SingleThreadedExecutor` (rclpy's multi-threaded
executor costs milliseconds per callback; the single-threaded one keeps the
speed-to-eigenvalues path well under one). ``~/sweep`` is a coroutine that
hands the sweep to a worker thread and awaits it, so a long sweep never blocks
speed handling or the parameter services. The speed callback also reads the
messages already queued behind the one it was called for and answers only
the newest (coalescing), so at sensor rates the answer stays fresh instead of
working through a backlog. The current analysis is one immutable :class:`_Analysis`
object, swapped by reference; a lock keeps the swap and the publication of
results in order. Callback groups (parameters, speed, sweep) keep the node
correct under a multi-threaded executor too.

Shutdown contract of :func:`main`: SIGINT (Ctrl-C) and SIGTERM both end the
process cleanly with exit code 0, also when a second one arrives during the
shutdown, as it does under ``ros2 launch``; see
:mod:`escooter_stability.ros_process`.
"""

import array
import functools
import math
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from escooter_stability import __version__
from escooter_stability import analysis
from escooter_stability import array_messages as am
from escooter_stability import node_config as nc
from escooter_stability import rclpy_private
from escooter_stability import ros_parameters as rp
from escooter_stability.model import ModelError
from escooter_stability.parameters import ParameterError
from escooter_stability.ros_process import run_node
from escooter_stability.turning.monitor import TurnMonitor
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import InvalidTopicNameException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rclpy.task import Future
from rclpy.validate_full_topic_name import validate_full_topic_name
from std_msgs.msg import Bool
from std_msgs.msg import Float64
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

NODE_NAME = 'escooter_stability'
#: History depth of the speed subscription (100 ms of input at 1 kHz).
SPEED_QUEUE_DEPTH = 100
#: Most queued speed messages read in one callback (see ``_on_speed``).
SPEED_DRAIN = 1000
#: Period of the diagnostics (s); they are also published on every change.
DIAGNOSTICS_PERIOD = 1.0
#: Minimum time between two warnings about dropped speed messages (s).
WARN_THROTTLE = 5.0

#: QoS of the results that describe the current model: the latest one is kept
#: for late subscribers.
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)

_SPEED_TYPES = {
    'TwistStamped': (TwistStamped, lambda msg: msg.twist.linear.x),
    'Odometry': (Odometry, lambda msg: msg.twist.twist.linear.x),
    'Float64': (Float64, lambda msg: msg.data),
}


#: Layout of ``~/turn``: lean, steer (rad), steer torque (N m), curvature (1/m).
_TURN_QUANTITIES = ('lean', 'steer', 'steer_torque', 'curvature')


class StartupError(RuntimeError):
    """The node cannot start with the parameters it was given (wrong types)."""


_TURN_LAYOUT = am.vector_layout('quantity', _TURN_QUANTITIES)


def format_ranges(ranges):
    """Return the stable ranges as text, e.g. ``4.5601-9.1799 m/s`` or ``none``."""
    if not ranges:
        return 'none'
    return ', '.join('%.4f-%.4f m/s' % (lo, hi) for lo, hi in ranges)


def _format_speed(value):
    return 'none' if value is None else '%.6f' % value


class _Analysis(nc.Analysis):
    """An :class:`~escooter_stability.node_config.Analysis` with its message parts."""

    def __init__(self, parameters, model, stability, config):
        """Build the parts of the messages that do not depend on the speed."""
        super().__init__(parameters, model, stability, config)
        self.ranges_msg = am.ranges_message(self.ranges)
        self.jacobian_layout = am.jacobian_layout(model.states)
        self._layouts = {}

    def eigen_layout(self, modes):
        """Return the [n, 2] layout of ``~/eigenvalues`` for these mode names (cached)."""
        layout = self._layouts.get(modes)
        if layout is None:
            layout = am.eigen_layout(modes)
            if len(self._layouts) < 64:
                self._layouts[modes] = layout
        return layout


def _parameters_key(parameters):
    key = []
    for p in parameters:
        value = p.value
        if isinstance(value, (list, array.array)):
            value = tuple(value)
        key.append((p.name, p.type_, value))
    return tuple(key)


def _guarded(method):
    """Log and count an unexpected exception of a callback instead of ending the node."""
    @functools.wraps(method)
    def wrapper(self, *args):
        try:
            return method(self, *args)
        except Exception as e:
            self._internal_error(method.__name__, e)
    return wrapper


def _guarded_service(method):
    """Answer a service call with success false when its callback fails unexpectedly."""
    @functools.wraps(method)
    def wrapper(self, request, response):
        try:
            return method(self, request, response)
        except Exception as e:
            self._internal_error(method.__name__, e)
            response.success = False
            response.message = 'internal error: %s' % (e,)
            return response
    return wrapper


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
        self._sweep_group = MutuallyExclusiveCallbackGroup()
        self._pending = None
        self._sweep_lock = threading.Lock()
        self._margin = math.nan
        self._speed = None
        self._speed_stamp = None
        self._result = None
        self._counts = {'speed_messages': 0, 'speeds_superseded': 0,
                        'dropped_non_finite': 0, 'dropped_unusable': 0, 'dropped_no_model': 0,
                        'parameter_updates': 0, 'parameters_refused': 0, 'sweeps': 0,
                        'internal_errors': 0}
        self._last_status = None
        self._warned = {}
        self._turns = TurnMonitor()

        self._values = self._declare_parameters()
        candidate = self._build_candidate({}, force=True)
        self._config = candidate.config
        self._analysis = candidate.analysis
        self._model_error = candidate.model_error
        if self._model_error:
            self.get_logger().error('no valid model at start: %s' % self._model_error)

        self._pub_eigenvalues = self.create_publisher(
            Float64MultiArray, '~/eigenvalues', LATCHED_QOS)
        self._pub_is_stable = self.create_publisher(Bool, '~/is_stable', LATCHED_QOS)
        self._pub_margin = self.create_publisher(Float64, '~/stability_margin', LATCHED_QOS)
        self._pub_jacobian = self.create_publisher(
            Float64MultiArray, '~/jacobian', LATCHED_QOS)
        self._pub_ranges = self.create_publisher(
            Float64MultiArray, '~/stable_speed_ranges', LATCHED_QOS)
        self._pub_sweep = self.create_publisher(
            Float64MultiArray, '~/sweep/eigenvalues', LATCHED_QOS)
        self._pub_sweep_speeds = self.create_publisher(
            Float64MultiArray, '~/sweep/speeds', LATCHED_QOS)
        self._pub_diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._pub_turn = self.create_publisher(Float64MultiArray, '~/turn', LATCHED_QOS)
        self._msg_eigenvalues = Float64MultiArray()
        self._msg_jacobian = Float64MultiArray()
        self._msg_is_stable = Bool()
        self._msg_margin = Float64()
        self._msg_turn = Float64MultiArray()
        self._yaw = None

        self._subscription = None
        self._subscription_error = None
        self._subscribe(self._config)
        self._held = None
        self._answered_at = -math.inf
        self._rate_timer = None
        self._rate_limit(self._config)
        self.create_service(Trigger, '~/sweep', self._on_sweep,
                            callback_group=self._sweep_group)
        self.create_service(Trigger, '~/reset_parameters', self._on_reset,
                            callback_group=self._parameter_group)
        self.create_timer(DIAGNOSTICS_PERIOD, self._on_diagnostics_timer,
                          callback_group=self._speed_group)

        # Parameters are declared above; only now the callbacks come in.
        self.add_pre_set_parameters_callback(self._pre_set_parameters)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._start_values = {name: value for name, value in self._values.items()
                              if not self._specs[name].read_only}
        if services:
            rclpy_private.RequestParameterService(self, self._set_request)

        with self._lock:
            if self._analysis is not None:
                self._pub_ranges.publish(self._analysis.ranges_msg)
            self._turns.rebuild(self._analysis, self._config, self._on_turn_table)
            self._publish_diagnostics(force=True)
        self.get_logger().info(
            'escooter_stability %s started: preset %s, %s; stable speed ranges %s; '
            'speed from %s (%s)' % (
                __version__, self._values[nc.PRESET],
                'suspensions' if self._values['suspension.enabled'] else 'rigid',
                format_ranges(self._analysis.ranges) if self._analysis else 'unknown',
                self.resolve_topic_name(self._config.topic), self._config.message_type))

    # -- parameters: declaration ------------------------------------------------------
    def _declare_parameters(self):
        """Declare every parameter (overrides from the command line and files apply)."""
        try:
            values, self._types = rp.declare_from_preset(
                self, nc.PRESET_SPEC, nc.MODEL_SPECS + nc.ANALYSIS_SPECS + nc.TURNING_SPECS)
        except rp.DeclarationError as e:
            raise StartupError(str(e)) from None
        self._specs = {spec.name: spec for spec in nc.node_specs()}
        return values

    # -- parameters: pre-set, on-set (validate), post-set (apply) ---------------------
    def _pre_set_parameters(self, parameters):
        """Coerce integers to doubles and empty lists of any type to ``double[]``."""
        try:
            return [rp.coerce_parameter(p, self._types[p.name]) if p.name in self._types
                    else p for p in parameters]
        except Exception as e:  # leave the request as it came; on-set judges it
            self._internal_error('_pre_set_parameters', e)
            return parameters

    def _set_request(self, parameters, atomic):
        """Serve ``~/set_parameters`` (atomic or not) with the whole request in view."""
        try:
            return rp.set_request(self, parameters, atomic, self._specs, self._refuse)
        except Exception as e:  # answer, never crash the service
            self._internal_error('_set_request', e)
            failed = SetParametersResult(successful=False, reason='internal error: %s' % e)
            return failed if atomic else [failed] * len(parameters)

    def _validate_parameters(self, parameters):
        """Validate a request without side effects: build the candidate model or refuse."""
        changes = {}
        for p in parameters:
            if p.name in self._types:
                changes[p.name] = rp.parameter_value(p)
        if not changes:
            return SetParametersResult(successful=True)
        try:
            candidate = self._build_candidate(changes)
        except (ParameterError, ModelError, ValueError, ArithmeticError,
                np.linalg.LinAlgError) as e:
            return self._refuse(str(e))
        except Exception as e:  # a bug must refuse the update, not crash the service
            self.get_logger().error('validation failed: %r' % (e,))
            return self._refuse('internal error while validating: %s' % (e,))
        self._pending = (_parameters_key(parameters), candidate)
        return SetParametersResult(successful=True)

    def _refuse(self, reason):
        reason = ' '.join(reason.split())
        self._counts['parameters_refused'] += 1
        self._warn_throttled('refused', 'parameter update refused: %s' % reason)
        return SetParametersResult(successful=False, reason=reason)

    def _build_candidate(self, changes, force=False):
        """Return the candidate (:func:`~escooter_stability.node_config.candidate`)."""
        try:
            return nc.candidate(
                self._values, changes, None if force else self._analysis,
                None if force else self._model_error, self._check_topic, start=force,
                analysis_type=_Analysis)
        except ParameterError as e:
            if force:
                raise StartupError(str(e)) from None
            raise

    def _check_topic(self, topic):
        """Raise ValueError when ``topic`` does not expand to a valid topic name."""
        try:
            validate_full_topic_name(expand_topic_name(
                topic, self.get_name(), self.get_namespace()))
        except (InvalidTopicNameException, TypeError) as e:
            raise ValueError(str(e)) from None

    def _internal_error(self, where, error):
        self._counts['internal_errors'] += 1
        self._warn_throttled('internal:' + where, 'unexpected error in %s: %r' % (where, error))

    @_guarded
    def _apply_parameters(self, parameters):
        """Apply an accepted request: swap the candidate in and republish."""
        names = {p.name for p in parameters} & set(self._types)
        if not names:
            return
        pending, self._pending = self._pending, None
        key, candidate = pending if pending is not None else (None, None)
        if candidate is None or key != _parameters_key(parameters):
            changes = {p.name: rp.parameter_value(p) for p in parameters
                       if p.name in self._types}
            try:
                candidate = self._build_candidate(changes)
            except Exception as e:  # accepted by the on-set callback, so not expected
                self.get_logger().error('could not apply accepted parameters: %r' % (e,))
                return
        old_config = self._config
        with self._lock:
            self._values = candidate.values
            self._config = candidate.config
            model_changed = candidate.analysis is not self._analysis
            self._analysis = candidate.analysis
            self._model_error = candidate.model_error
            self._counts['parameter_updates'] += 1
            if model_changed or candidate.config.turn_key() != old_config.turn_key():
                self._turns.rebuild(self._analysis, self._config, self._on_turn_table)
            if model_changed and self._analysis is not None:
                self._pub_ranges.publish(self._analysis.ranges_msg)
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

    @_guarded_service
    def _on_reset(self, request, response):
        """Set every writable parameter back to the value the node started with."""
        result = self.set_parameters_atomically(
            [rp.ros_parameter(name, value) for name, value in self._start_values.items()])
        response.success = result.successful
        response.message = ('parameters reset to their start values (preset %s); stable '
                            'speed ranges: %s' % (self._values[nc.PRESET], self._ranges_text())
                            if result.successful else result.reason)
        return response

    # -- speed input -------------------------------------------------------------------
    def _subscribe(self, config):
        """
        (Re)create the speed subscription for the configured topic, type and QoS.

        The old subscription goes first: DDS refuses a second reader of the same
        topic name with another type in one participant. Its destruction waits
        for the executor to release it, hence the short retry.
        """
        msg_type, extract = _SPEED_TYPES[config.message_type]
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=SPEED_QUEUE_DEPTH,
            reliability=(ReliabilityPolicy.RELIABLE if config.reliability == 'reliable'
                         else ReliabilityPolicy.BEST_EFFORT))
        if self._subscription is not None:
            self.destroy_subscription(self._subscription)
            self._subscription = None
        deadline = time.monotonic() + 2.0
        while True:
            try:
                self._subscription = self.create_subscription(
                    msg_type, config.topic, functools.partial(self._on_speed, extract),
                    qos, callback_group=self._speed_group)
                self._subscription_error = None
                return
            except Exception as e:  # rclpy's RCLError: the old reader is not gone yet
                if time.monotonic() > deadline:
                    self._subscription_error = ' '.join(str(e).split())
                    self.get_logger().error('cannot subscribe to %s (%s): %s' % (
                        config.topic, config.message_type, self._subscription_error))
                    return
                time.sleep(0.01)

    @_guarded
    def _on_speed(self, extract, msg):
        """
        Answer the newest speed: this message's or that of the last one queued behind it.

        Speeds that arrived while the node was busy are all read, in order, and
        counted (drops included), but only the newest usable one is answered;
        the others count as ``speeds_superseded``. So at any input rate the
        answer is at most one computation old, and since the queue is read in
        order no answer is for a speed older than one already answered.
        At most :data:`SPEED_DRAIN` queued messages are read per callback.
        """
        newest = self._read_speed(extract, msg)
        usable = 0 if newest is None else 1
        subscription = self._subscription
        if subscription is not None:
            for _ in range(SPEED_DRAIN):
                taken = rclpy_private.take_message(subscription)
                if taken is None:
                    break
                v = self._read_speed(extract, taken)
                if v is not None:
                    newest, usable = v, usable + 1
        if usable > 1:
            self._counts['speeds_superseded'] += usable - 1
        if newest is None:
            return
        if self._held is not None:
            self._counts['speeds_superseded'] += 1
            self._held = None
        min_gap = 1.0 / self._config.max_rate if self._config.max_rate > 0.0 else 0.0
        if time.monotonic() - self._answered_at < min_gap:
            self._held = newest  # answered by the rate timer, unless a newer one comes
            return
        self._answer(*newest)

    @_guarded
    def _on_rate_timer(self):
        """Answer the speed held back by ``publish.max_rate``, once the rate allows."""
        if self._held is not None and time.monotonic() - self._answered_at >= (
                1.0 / self._config.max_rate if self._config.max_rate > 0.0 else 0.0):
            held, self._held = self._held, None
            self._answer(*held)

    def _rate_limit(self, config):
        """(Re)create the timer that answers held speeds, for ``publish.max_rate``."""
        if self._rate_timer is not None:
            self.destroy_timer(self._rate_timer)
            self._rate_timer = None
        if self._held is not None and config.max_rate <= 0.0:
            held, self._held = self._held, None
            self._answer(*held)
        if config.max_rate > 0.0:
            # A tenth of the minimum gap: a held speed waits at most 10 % longer.
            self._rate_timer = self.create_timer(0.1 / config.max_rate, self._on_rate_timer,
                                                 callback_group=self._speed_group)

    def _read_speed(self, extract, msg):
        """
        Return (speed, yaw rate) of ``msg``, or None (counted as dropped).

        The yaw rate is None but for Odometry (``twist.twist.angular.z``).
        """
        self._counts['speed_messages'] += 1
        try:
            v = float(extract(msg))
            yaw = float(msg.twist.twist.angular.z) if isinstance(msg, Odometry) else None
        except (AttributeError, TypeError, ValueError):
            self._drop('dropped_unusable', 'speed message without a usable speed')
            return None
        if not math.isfinite(v):
            self._drop('dropped_non_finite', 'non-finite speed %r dropped' % v)
            return None
        return v, yaw

    def _answer(self, v, yaw=None):
        """Turn speed ``v`` (and yaw rate) into eigenvalues, verdict, margin, Jacobian."""
        with self._lock:
            state = self._analysis
            if state is None:
                self._drop('dropped_no_model', 'speed dropped: no valid model (%s)'
                           % self._model_error)
                return
            try:
                self._publish_results(state, v, yaw)
            except (ArithmeticError, ValueError, np.linalg.LinAlgError) as e:
                self._drop('dropped_unusable', 'speed %r dropped: %s' % (v, e))
                return
            self._speed = v
            self._speed_stamp = self._answered_at = time.monotonic()
            self._publish_diagnostics()

    def _publish_results(self, state, v, yaw=None):
        """
        Publish the results at speed ``v`` for the analysis ``state`` (lock held).

        With a yaw rate (Odometry) and ``turning.enabled`` the eigenvalues, verdict and
        margin are those of the steady turn at (v, yaw / v) where the turn table has it
        (``~/turn`` then carries its lean, steer and steer torque), else straight
        running's.
        """
        self._yaw = yaw
        turn = self._turns.judge(state, self._config, v, yaw)
        result = turn if turn is not None else analysis.eigenvalues(state.model, v)
        if turn is not None:
            tmsg = self._msg_turn
            tmsg.layout = _TURN_LAYOUT
            tmsg.data = [turn.lean, turn.steer, turn.steer_torque, turn.curvature]
            self._pub_turn.publish(tmsg)
        eig = np.asarray(result.eigenvalues, dtype=np.complex128)
        if not np.all(np.isfinite(eig)):
            raise ArithmeticError('eigenvalues are not finite')
        jacobian = state.model.jacobian(v)
        msg = self._msg_eigenvalues
        msg.layout = state.eigen_layout(tuple(result.modes))
        msg.data = am.as_doubles(eig.view(np.float64))
        self._pub_eigenvalues.publish(msg)
        margin = result.margin
        self._msg_is_stable.data = margin < 0.0
        self._pub_is_stable.publish(self._msg_is_stable)
        self._msg_margin.data = margin
        self._pub_margin.publish(self._msg_margin)
        jmsg = self._msg_jacobian
        jmsg.layout = state.jacobian_layout
        jmsg.data = am.as_doubles(jacobian)
        self._pub_jacobian.publish(jmsg)
        self._result = result
        self._margin = margin

    def _drop(self, counter, text):
        self._counts[counter] += 1
        self._warn_throttled(counter, '%s (%d so far)' % (text, self._counts[counter]))

    def _warn_throttled(self, key, text):
        now = time.monotonic()
        if now - self._warned.get(key, -math.inf) >= WARN_THROTTLE:
            self._warned[key] = now
            self.get_logger().warning(text)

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
            if state is None:
                response.success = False
                response.message = 'no valid model: %s' % self._model_error
                return response
            points = config.sweep_points()
            if points > config.max_points:
                response.success = False
                response.message = (
                    'refused: %d speeds (%g to %g m/s in steps of %g m/s) exceed the cap '
                    'sweep.max_points = %d; raise sweep.step or narrow the range'
                    % (points, config.v_min, config.v_max, config.step, config.max_points))
                return response
            executor = self.executor
            future = Future(executor=executor)
            threading.Thread(target=self._sweep_worker, args=(state, config, future, executor),
                             name='sweep', daemon=True).start()
            response.success, response.message = await future
        except Exception as e:
            self._internal_error('_on_sweep', e)
            response.success = False
            response.message = 'internal error: %s' % (e,)
        return response

    def _sweep_worker(self, state, config, future, executor):
        """Compute and publish one sweep; set ``future`` to (success, message)."""
        try:
            with self._sweep_lock:
                outcome = self._sweep(state, config)
        except Exception as e:
            self._internal_error('_sweep', e)
            outcome = (False, 'internal error: %s' % (e,))
        future.set_result(outcome)
        if executor is not None:
            executor.wake()

    def _sweep(self, state, config):
        """Return (success, one-line summary) of a sweep, after publishing it."""
        started = time.perf_counter()
        try:
            result = analysis.stability(state.model, config.v_min, config.v_max, config.step)
        except (ValueError, ArithmeticError) as e:
            return False, 'sweep failed: %s' % (e,)
        msg, speeds_msg = am.sweep_messages(result.sweep)
        speeds = np.asarray(result.sweep.speeds)
        count, n = len(speeds), len(result.sweep.modes)
        self._pub_sweep.publish(msg)
        self._pub_sweep_speeds.publish(speeds_msg)
        self._counts['sweeps'] += 1
        elapsed = time.perf_counter() - started
        ranges = [(float(lo), float(hi)) for lo, hi in result.stable_ranges]
        return True, (
            'stable speed ranges: %s; weave speed %s, capsize speed %s; %d speeds '
            '%g-%g m/s, %d modes, %.3f s' % (
                format_ranges(ranges), _format_speed(result.weave_speed),
                _format_speed(result.capsize_speed), count, speeds[0], speeds[-1], n,
                elapsed))

    # -- diagnostics -------------------------------------------------------------------
    def _ranges_text(self):
        state = self._analysis
        return format_ranges(state.ranges) if state is not None else 'unknown'

    def _status(self):
        """Return (level, message) of the diagnostics now."""
        if self._analysis is None:
            return DiagnosticStatus.ERROR, 'no valid model: %s' % self._model_error
        if self._subscription is None:
            return DiagnosticStatus.ERROR, 'no speed subscription: %s' % (
                self._subscription_error)
        if self._speed is None:
            return DiagnosticStatus.ERROR, 'no speed received yet on %s' % (
                self.resolve_topic_name(self._config.topic))
        timeout = self._config.timeout
        if timeout > 0.0 and time.monotonic() - self._speed_stamp > timeout:
            return DiagnosticStatus.ERROR, 'speed is stale (older than %g s)' % timeout
        if self._margin < 0.0:
            return DiagnosticStatus.OK, 'self-stable at the measured speed'
        return (DiagnosticStatus.WARN, 'not self-stable at the measured speed (%s mode '
                'unstable)' % self._result.dominant_mode)

    def _publish_diagnostics(self, force=False):
        """Publish the diagnostics if forced or if the level or message changed."""
        status = self._status()
        if not force and status == self._last_status:
            return
        self._last_status = status
        level, message = status
        state, result = self._analysis, self._result
        values = [('speed', _format_speed(self._speed)),
                  ('preset', str(self._values[nc.PRESET])),
                  ('stable_speed_ranges', self._ranges_text())]
        if state is not None:
            values += [('weave_speed', _format_speed(state.stability.weave_speed)),
                       ('capsize_speed', _format_speed(state.stability.capsize_speed)),
                       ('states', str(state.model.size))]
        if state is not None and result is not None and self._speed is not None:
            values += [('stability_margin', '%.6g' % result.margin),
                       ('is_stable', str(bool(result.is_stable)).lower()),
                       ('dominant_unstable_mode',
                        result.dominant_mode if not result.is_stable else 'none')]
        values += self._turns.diagnostics(self._speed, self._yaw)
        values.append(('model_error', self._model_error or ''))
        values += [(key, str(count)) for key, count in sorted(self._counts.items())]
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [DiagnosticStatus(
            level=level, name='%s: self-stability' % self.get_name(), message=message,
            hardware_id='e-scooter model (%s)' % self._values[nc.PRESET],
            values=[KeyValue(key=k, value=v) for k, v in values])]
        self._pub_diagnostics.publish(msg)

    @_guarded
    def _on_turn_table(self):
        """Announce a finished turn table in the diagnostics (called by its thread)."""
        with self._lock:
            self._publish_diagnostics(force=True)

    @_guarded
    def _on_diagnostics_timer(self):
        with self._lock:
            self._publish_diagnostics(force=True)


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM; return the exit code.

    0 after SIGINT or SIGTERM, also when a second one arrives during the
    shutdown (see :mod:`escooter_stability.ros_process`); 2 when the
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
