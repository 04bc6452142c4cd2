"""
ROS 2 node of escooter_stability and its ``stability_node`` entry point.

The node ``escooter_stability`` holds the linearized multibody model of the
e-scooter (:class:`~escooter_stability.model.LinearizedModel`) for its current
parameters, and turns the measured forward speed into eigenvalues, a stability
verdict and the self-stable speed ranges (docs/ros.md; the topics, services and
QoS are stated in :mod:`~escooter_stability.ros.contract`). It is the rclpy
wiring over :mod:`escooter_stability.ros.core`, tested without a ROS graph: the
checks and the candidate model (``stability_config``), the speed input rules
(``speed_input``), the answer and its order (``answer``, ``answer_path``), the
services' work (``services``) and the diagnostics (``status``).

A parameter request is validated whole (:meth:`StabilityNode._validate` builds the
candidate without touching the node, or refuses the request with a reason), then
applied (:meth:`StabilityNode._apply`: one model build per request, then the
ranges, the results at the current speed and the diagnostics republished); see
:mod:`~escooter_stability.ros.parameter_callbacks`. ``preset`` is read-only.

Threads: :func:`main` spins the node in a
:class:`~rclpy.executors.SingleThreadedExecutor` (rclpy's multi-threaded one costs
milliseconds per callback). The speed subscription is not the executor's: the
speed thread waits on it alone (:mod:`~escooter_stability.ros.speed_thread`),
started when an executor first spins the node, so that a node nobody spins
answers nothing, as any rclpy node. ``~/sweep`` awaits a worker thread
(:mod:`~escooter_stability.ros.worker_thread`), so a long sweep blocks neither. The
analysis is one immutable object swapped by reference under the node's lock.
"""

import functools
import sys
import threading
import time

from escooter_stability import __version__
from escooter_stability.parameters import ParameterError
from escooter_stability.ros import contract
from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros import speed_subscription as ss
from escooter_stability.ros.callback_guards import guarded
from escooter_stability.ros.callback_guards import guarded_service
from escooter_stability.ros.core import answer as speed_answer
from escooter_stability.ros.core import services
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.core import status as ns
from escooter_stability.ros.core.answer_path import AnswerPath
from escooter_stability.ros.core.speed_input import SpeedInput
from escooter_stability.ros.diagnostics import diagnostic_array
from escooter_stability.ros.parameter_callbacks import NodeParameters
from escooter_stability.ros.process import run_node
from escooter_stability.ros.process import StartupError
from escooter_stability.ros.result_publishers import MessageAnalysis
from escooter_stability.ros.result_publishers import quiet_publisher
from escooter_stability.ros.result_publishers import ResultPublishers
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
        self._sweep_group = MutuallyExclusiveCallbackGroup()
        self._sweep_lock = threading.Lock()
        self._counters = ns.Counters(self.get_logger().warning, WARN_THROTTLE)
        self._counts = self._counters.counts
        self._last_status = None
        self._turns = TurnMonitor()
        self._input = SpeedInput(self._counts, self._counters.count)
        self._topic_check = functools.partial(ss.check_topic, self)

        self._declared = NodeParameters(
            self, nc.MODEL_SPECS + nc.ANALYSIS_SPECS + nc.TURNING_SPECS, nc.node_specs())
        try:
            start = nc.start_candidate(self._declared.values, self._declared.start_refusals,
                                       self._topic_check, MessageAnalysis)
        except ParameterError as e:
            raise StartupError(str(e)) from None
        self._values = start.values
        self._config = start.config
        self._analysis = start.analysis
        self._model_error = start.model_error
        self._input.speed_max = self._config.speed_max
        if self._model_error:
            self.get_logger().error('no valid model at start: %s' % self._model_error)

        self._out = ResultPublishers(self)
        self._pub_diagnostics = quiet_publisher(self, contract.DIAGNOSTICS_TYPE,
                                                contract.DIAGNOSTICS_TOPIC,
                                                contract.DIAGNOSTICS_DEPTH)
        self._answers = AnswerPath(self._out, self._turns, lambda: self._speed_thread.owing(),
                                   self._publish_diagnostics, self._counters.count)
        self._speed_sub = ss.SpeedSubscription(self, self._on_speed, ThreadCallbackGroup(),
                                               lambda: self._speed_thread.wake())
        self._speed_thread = SpeedThread(  # started by _on_start
            self.context, lambda: self._speed_sub.subscription, lambda: self._answers.owed_since,
            self._on_rest, self._on_keep_warm, self._answers.wants_warm,
            speed_answer.KEEP_WARM_PERIOD, functools.partial(self._internal_error, 'speed_thread'))
        self._speed_sub.replace(self._config)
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
        self._start_guard = self.create_guard_condition(self._on_start,
                                                        callback_group=self._parameter_group)
        self._start_guard.trigger()
        self.get_logger().info(ns.start_text(
            __version__, self._values[nc.PRESET], self._values['suspension.enabled'],
            self._analysis.ranges if self._analysis else None,
            self._speed_sub.topic(self._config), self._config.message_type))

    @guarded
    def _on_start(self):
        """Start the speed thread (the first time an executor spins the node)."""
        self.destroy_guard_condition(self._start_guard)
        self._speed_thread.start()

    # -- parameters: on-set (validate) and post-set (apply), see parameter_callbacks ----
    def _validate(self, changes):
        """Build the candidate model of ``changes`` without side effects, or refuse."""
        try:
            return nc.candidate(self._values, changes, self._analysis, self._model_error,
                                self._topic_check, analysis_type=MessageAnalysis), None
        except nc.BUILD_ERRORS as e:
            return None, self._refuse(str(e))
        except Exception as e:  # a bug must refuse the update, not crash the service
            self.get_logger().error('validation failed: %r' % (e,))
            return None, self._refuse('internal error while validating: %s' % (e,))

    def _refuse(self, reason):
        result = rp.refusal(reason)
        self._counters.refused(result.reason)
        return result

    def _internal_error(self, where, error):
        self._counters.internal_error(where, error)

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
                self._answers.republish(self._analysis, self._config)
            self._publish_diagnostics(force=True)
        if candidate.config.speed_key() != old_config.speed_key():
            self._speed_sub.replace(candidate.config)
        if candidate.config.max_rate != old_config.max_rate:
            self._rate_limit(candidate.config)
        if model_changed and self._analysis is not None:
            self.get_logger().info(ns.update_text(names, self._analysis.ranges))

    @guarded_service
    def _on_reset(self, request, response):
        """Set every writable parameter back to the value the node started with."""
        result = self.set_parameters_atomically(
            [rp.ros_parameter(name, value) for name, value in self._start_values.items()])
        response.success = result.successful
        response.message = (services.reset_message(self._values[nc.PRESET], self._analysis)
                            if result.successful else result.reason)
        return response

    # -- speed input (the speed thread; see speed_thread) --------------------------------
    @guarded
    def _on_speed(self, extract, msg):
        """
        Answer the newest speed: this message's or that of the last one queued behind it.

        The queue is read in order and counted, only the newest usable speed answered
        (:meth:`~escooter_stability.ros.core.speed_input.SpeedInput.newest`).
        """
        with self._lock:
            newest = self._input.newest(extract, msg, self._speed_sub.take)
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
        """Answer speed ``v`` (and yaw rate): ``~/eigenvalues`` now, the rest owed."""
        with self._lock:
            if self._answers.answer(self._analysis, self._config, v, yaw, self._model_error):
                self._input.answered(self._answers.stamp)

    @guarded
    def _on_rest(self):
        """Publish the rest of the last answer (called by the speed thread)."""
        with self._lock:
            self._answers.flush()

    @guarded
    def _on_keep_warm(self):
        """Rerun the answer path on the last speed, publishing nothing (the speed thread)."""
        self._answers.warm(self._analysis)

    def destroy_node(self):
        """Stop the speed thread, then destroy the node."""
        self._speed_thread.stop()
        return super().destroy_node()

    # -- sweep -------------------------------------------------------------------------
    async def _on_sweep(self, request, response):
        """Sweep the current model in a worker thread (one at a time, in order); publish it."""
        try:
            state, config = self._analysis, self._config
            refusal = services.sweep_refusal(state, self._model_error, config)
            if refusal is not None:
                response.success = False
                response.message = refusal
                return response
            response.success, response.message = await in_thread(
                self.executor, functools.partial(self._sweep, state, config), 'sweep')
        except Exception as e:
            self._internal_error('_on_sweep', e)
            response.success = False
            response.message = 'internal error: %s' % (e,)
        return response

    def _sweep(self, state, config):
        """Compute and publish one sweep (in the worker thread); return (success, message)."""
        with self._sweep_lock:  # an exception reaches _on_sweep through the future
            success, message = services.sweep_answer(state.model, config,
                                                     self._out.publish_sweep)
            if success:
                self._counts['sweeps'] += 1
            return success, message

    # -- diagnostics -------------------------------------------------------------------
    def _status(self):
        """Return (level, message) of the diagnostics now."""
        return ns.stability_status(
            self._model_error, self._analysis is not None, self._speed_sub.error,
            self._speed_sub.subscription is not None, self._speed_sub.topic(self._config),
            self._answers.speed, self._answers.age(), self._config.timeout,
            self._answers.margin, self._answers.result)

    def _publish_diagnostics(self, force=False):
        """Publish the diagnostics if forced or if the level or message changed."""
        self._answers.flush(announce=False)
        status = self._status()
        if not force and status == self._last_status:
            return
        self._last_status = status
        level, message = status
        speed = self._answers.speed
        values = ns.stability_values(
            speed, self._values[nc.PRESET], self._analysis, self._answers.result,
            self._turns.diagnostics(speed, self._answers.yaw), self._model_error, self._counts)
        self._pub_diagnostics.publish(diagnostic_array(
            self.get_clock().now().to_msg(), level, contract.status_name(self.get_name()),
            message, 'e-scooter model (%s)' % self._values[nc.PRESET], values))

    @guarded
    def _on_turn_table(self):
        """Re-answer the last speed, answered as straight running, as the turn it is."""
        with self._lock:
            if (self._analysis is not None and self._answers.yaw is not None
                    and self._turns.table is not None):
                try:
                    self._answers.republish(self._analysis, self._config)
                except speed_answer.ANSWER_ERRORS as e:
                    self._internal_error('_on_turn_table', e)
            self._publish_diagnostics(force=True)

    @guarded
    def _on_diagnostics_timer(self):
        with self._lock:
            self._publish_diagnostics(force=True)


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM; return the exit code (:func:`~.process.run_node`).

    0 after SIGINT or SIGTERM (also a second one during the shutdown); 2 when the
    parameters given at start cannot be used at all (a wrong type, an unknown
    preset); physically invalid values only put the node in its "no valid model" state.

    :param args: rclpy's command line arguments; ``None`` means ``sys.argv``.
    """
    # Short GIL time slices: a sweep in its own thread then delays the speed
    # callbacks by well under a millisecond.
    sys.setswitchinterval(0.0005)
    return run_node(StabilityNode, args=args, startup_errors=(StartupError,),
                    name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
