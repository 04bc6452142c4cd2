"""
ROS 2 simulator node ``escooter_sim`` and its ``simulator_node`` entry point.

Runs the nonlinear model (:mod:`escooter_stability.simulation`) in real time and
publishes what a scooter's sensors would: ``odom`` (nav_msgs/Odometry: the rear
contact point in the ground plane, the heading, twist.linear.x the forward speed and
twist.angular.z the yaw rate) and ``joint_states`` (lean, steer, pitch, both wheel
angles and the suspension coordinates) at ``publish_rate``.  A PI controller on the
hub motor holds the speed commanded on ``cmd_vel`` (geometry_msgs/Twist, linear.x);
``~/perturb`` kicks the lean rate by ``perturbation.lean_rate``; ``~/reset`` returns
to straight running at ``initial_speed``.  /diagnostics says how far the simulation
lags real time, and whether the scooter fell.  With ``record.path`` the node writes
what it publishes on ``odom`` and ``joint_states``, and the ``cmd_vel`` it receives, to
a rosbag2 MCAP bag (:mod:`escooter_stability.ros.core.bags`), stamped with its clock;
the readings are those of :func:`~escooter_stability.ros.core.recording.readings`.

The ``preset`` and the model parameters are declared exactly as by the stability node,
from the same specs and through the same layer (:mod:`~.core.stability_config`,
:mod:`escooter_stability.ros.parameter_callbacks`), then the simulator's own
(:mod:`escooter_stability.ros.core.simulator_config`); the diagnostics are built as the
stability node's (:mod:`escooter_stability.ros.core.status`,
:mod:`escooter_stability.ros.diagnostics`).  A change is validated at once (refused
with a reason if the simulation cannot be built); the controller gains apply at once,
the vehicle at the next ``~/reset``.
The process ends like the stability node's (:mod:`escooter_stability.ros.process`).
"""

import math
import sys
import time

from escooter_stability.model import ModelError
from escooter_stability.parameters import ParameterError
from escooter_stability.ros import contract
from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros.core import recording
from escooter_stability.ros.core import simulator_config as sc
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.core import status as ns
from escooter_stability.ros.diagnostics import diagnostic_array
from escooter_stability.ros.parameter_callbacks import NodeParameters
from escooter_stability.ros.process import run_node
from escooter_stability.ros.process import StartupError
from escooter_stability.simulation import ConstraintError
from escooter_stability.simulation import FallError
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.node import Node
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

NODE_NAME = 'escooter_sim'
#: Joints of ``joint_states``: (name, coordinate).
JOINTS = recording.JOINTS
_LAG_WARN = 0.05   # s behind real time that counts as not keeping up
_LAG_RESYNC = 1.0  # s behind real time after which the clock is re-based
_BUILD_ERRORS = (ParameterError, ModelError, ValueError, ConstraintError, ArithmeticError,
                 np.linalg.LinAlgError)


class SimulatorNode(Node):
    """Real-time simulator of the nonlinear e-scooter model."""

    def __init__(self, **kwargs):
        """Declare the parameters, build the simulation and start the timers."""
        # Parameter services of our own: ~/set_parameters judges a request as a whole.
        start_parameter_services = kwargs.pop('start_parameter_services', True)
        super().__init__(NODE_NAME, start_parameter_services=False, **kwargs)
        self._declared = NodeParameters(self, nc.MODEL_SPECS + sc.SIMULATOR_SPECS,
                                        sc.simulator_specs())
        self._values = self._declared.values
        for _, reason in self._declared.start_refusals:
            raise StartupError(reason)
        try:
            self._sim = sc.build_simulator(self._values)
        except _BUILD_ERRORS as e:
            raise StartupError('no usable model: %s' % e) from None
        self._fall = None
        self._command = self._values['initial_speed']
        self._rebase()
        self._counts = {'steps': 0, 'resyncs': 0, 'perturbations': 0, 'commands_refused': 0}
        self._throttle = ns.Throttle(5.0)
        self._lag = 0.0
        self._recorder = self._open_recording(self._values['record.path'])
        self._pub_odom = self.create_publisher(Odometry, 'odom', 10)
        self._pub_joints = self.create_publisher(JointState, 'joint_states', 10)
        self._pub_diagnostics = self.create_publisher(
            contract.DIAGNOSTICS_TYPE, contract.DIAGNOSTICS_TOPIC, contract.DIAGNOSTICS_DEPTH)
        self.create_subscription(Twist, 'cmd_vel', self._on_cmd_vel, 10)
        self.create_service(Trigger, '~/perturb', self._on_perturb)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self._declared.start(self._validate, self._store, on_error=self._internal_error,
                             services=start_parameter_services)
        self.create_timer(1.0 / self._values['publish_rate'], self._on_tick)
        self.create_timer(1.0, self._publish_diagnostics)
        self.get_logger().info(
            'escooter_sim started: preset %s, %s, %g m/s, publishing at %g Hz' % (
                self._values[nc.PRESET],
                'suspensions' if self._values['suspension.enabled'] else 'rigid',
                self._command, self._values['publish_rate']))

    # -- parameters (declared and connected by node_parameters) -------------------------
    def _validate(self, changes):
        """Build the simulation of the changed values, or refuse with the reason."""
        values = dict(self._values)
        values.update(changes)
        try:
            sc.build_simulator(values)
        except _BUILD_ERRORS as e:
            return None, rp.refusal(e)
        except Exception as e:  # a bug must refuse the update, not crash the node
            return None, rp.refusal('internal error while validating: %s' % (e,))
        return values, None

    def _store(self, values, names):
        """Keep the new values; gains and steer torque apply at once, the vehicle at ~/reset."""
        self._values = values
        controller = self._sim.controller
        controller.k_p = values['speed_controller.k_p']
        controller.k_i = values['speed_controller.k_i']
        controller.max_torque = values['speed_controller.max_torque']
        self._sim.set_inputs({'steer_torque': values['steer_torque']})

    # -- commands -----------------------------------------------------------------------
    def _open_recording(self, path):
        """Return the BagWriter of ``record.path`` (None when empty)."""
        if not path:
            return None
        from escooter_stability.ros.core.bags import BagError
        from escooter_stability.ros.core.bags import BagWriter
        try:
            return BagWriter(path, recording.RECORDED_TOPICS)
        except BagError as e:
            raise StartupError('record.path: %s' % e) from None

    def _record(self, topic, stamp, msg):
        if self._recorder is not None:
            self._recorder.write(topic, stamp.sec * 1_000_000_000 + stamp.nanosec,
                                 serialize_message(msg))

    def destroy_node(self):
        """Close the recording (summary, footer, metadata.yaml), then the node."""
        recorder, self._recorder = getattr(self, '_recorder', None), None
        if recorder is not None:
            recorder.close()
            self.get_logger().info('recorded %d messages to %s' % (
                recorder.count, recorder.path))
        return super().destroy_node()

    def _on_cmd_vel(self, msg):
        self._record('cmd_vel', self.get_clock().now().to_msg(), msg)
        try:
            v = sc.check_command(msg.linear.x)
        except ValueError as e:
            self._counts['commands_refused'] += 1
            if self._throttle.due('cmd_vel', time.monotonic()):
                self.get_logger().warning('%s (%d so far)' % (e, self._counts['commands_refused']))
            return
        self._command = v
        self._sim.controller.command = v

    def _on_perturb(self, request, response):
        if self._fall:
            response.success, response.message = False, 'fallen: call ~/reset first'
            return response
        kick = self._values['perturbation.lean_rate']
        try:
            self._sim.perturb(omega_phi=kick)
        except (ValueError, ConstraintError, np.linalg.LinAlgError) as e:
            response.success, response.message = False, str(e)
            return response
        self._counts['perturbations'] += 1
        response.success = True
        response.message = 'lean rate kicked by %g rad/s at t = %.3f s' % (kick, self._sim.t)
        return response

    def _on_reset(self, request, response):
        try:
            self._sim = sc.build_simulator(self._values)
        except _BUILD_ERRORS as e:
            response.success, response.message = False, str(e)
            return response
        self._fall = None
        self._command = self._values['initial_speed']
        self._rebase()
        response.success = True
        response.message = 'straight running at %g m/s' % self._command
        return response

    # -- the real-time loop -------------------------------------------------------------
    def _rebase(self):
        """Tie simulation time t to the wall clock from now."""
        self._wall0 = time.monotonic() - self._sim.t
        self._dense = None

    def _on_tick(self):
        if not self.context.ok():  # shutting down
            return
        try:
            self._advance()
        except Exception as e:  # the node must not die of a numerical surprise
            self._fall = self._fall or 'simulation stopped: %s' % (e,)
            self.get_logger().error(self._fall)

    def _advance(self):
        sim = self._sim
        target = time.monotonic() - self._wall0
        if self._fall is None:
            deadline = time.monotonic() + 0.8 / self._values['publish_rate']
            try:
                while sim.t < target and time.monotonic() < deadline:
                    t_old, self._dense = sim.step()
                    self._counts['steps'] += 1
                    message = sim.check_fall(sim.position[1])
                    if message:
                        self._fall = message
                        break
            except FallError as e:
                self._fall = str(e)
            if self._fall:
                self.get_logger().warning('%s (t = %.3f s); call ~/reset' % (
                    self._fall, sim.t))
        self._lag = max(0.0, target - sim.t) if self._fall is None else 0.0
        if self._lag > _LAG_RESYNC:
            self._counts['resyncs'] += 1
            self._rebase()
        t = min(target, sim.t)
        if self._dense is not None and self._fall is None and t >= self._dense.t_min:
            q, u = sim.configuration(self._dense(t))
        else:
            t, q, u = sim.t, sim.position[1], sim.position[2]
        self._publish(t, q, u)

    def _publish(self, t, q, u):
        eq = self._sim.eq
        k = eq.index
        fixed = {'s': self._sim.parameters.geometry.spring_natural_length, 'theta_SR': 0.0}
        reading = recording.readings(
            lambda c: q[k[c]] if c in k else fixed[c],
            lambda c: u[k[c]] if c in k else 0.0,
            eq.contacts(q)[0], eq.forward_speed(q, u))
        stamp = self.get_clock().now().to_msg()
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id = self._values['odom.frame_id']
        odom.child_frame_id = self._values['odom.child_frame_id']
        odom.pose.pose.position.x, odom.pose.pose.position.y = reading['x'], reading['y']
        psi = reading['heading']
        odom.pose.pose.orientation.z = math.sin(psi / 2)
        odom.pose.pose.orientation.w = math.cos(psi / 2)
        odom.twist.twist.linear.x = reading['speed']
        odom.twist.twist.angular.z = reading['yaw_rate']
        self._pub_odom.publish(odom)
        joints = JointState()
        joints.header.stamp = stamp
        for name, position, velocity in reading['joints']:
            joints.name.append(name)
            joints.position.append(position)
            joints.velocity.append(velocity)
        self._pub_joints.publish(joints)
        self._record('odom', stamp, odom)
        self._record('joint_states', stamp, joints)

    def _internal_error(self, where, error):
        self.get_logger().error('unexpected error in %s: %r' % (where, error))

    def _publish_diagnostics(self):
        level, message = ns.simulator_status(self._fall, self._lag, _LAG_WARN)
        sim = self._sim
        values = ns.simulator_values(sim.t, self._lag, self._command, self._fall,
                                     sim.partitions[-1][1], self._counts)
        name = contract.status_name(self.get_name(), contract.SIMULATION_STATUS)
        self._pub_diagnostics.publish(diagnostic_array(
            self.get_clock().now().to_msg(), level, name, message, 'escooter_sim', values))


def main(args=None):
    """Run the simulator until SIGINT or SIGTERM; return the exit code (0, or 2)."""
    return run_node(SimulatorNode, args=args, startup_errors=(StartupError,),
                    name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
