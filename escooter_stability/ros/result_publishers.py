"""
The stability node's result topics: their QoS, publishers and reusable messages.

The results that describe the current model (``~/eigenvalues``,
``~/is_stable``, ``~/stability_margin``, ``~/jacobian``, ``~/turn``,
``~/stable_speed_ranges``, ``~/sweep/eigenvalues``, ``~/sweep/speeds``) are
latched (:data:`LATCHED_QOS`). :class:`MessageAnalysis` adds to an analysis the
message parts that do not depend on the speed, so an answer at sensor rates
only fills in the data (:mod:`escooter_stability.ros.contract` has the layouts).
"""

from escooter_stability.ros import contract as am
from escooter_stability.ros.core import stability_config as nc
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Bool
from std_msgs.msg import Float64
from std_msgs.msg import Float64MultiArray

__all__ = ['LATCHED_QOS', 'MessageAnalysis', 'ResultPublishers', 'TURN_QUANTITIES']

#: QoS of the results that describe the current model: the latest one is kept
#: for late subscribers.
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Layout of ``~/turn``: lean, steer (rad), steer torque (N m), curvature (1/m).
TURN_QUANTITIES = ('lean', 'steer', 'steer_torque', 'curvature')
_TURN_LAYOUT = am.vector_layout('quantity', TURN_QUANTITIES)


class MessageAnalysis(nc.Analysis):
    """An :class:`~.core.stability_config.Analysis` with its message parts."""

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


class ResultPublishers:
    """The latched result publishers of ``node``, each with a message reused per answer."""

    def __init__(self, node):
        """Create the publishers (names relative to the node: ``~/...``)."""
        def latched(msg_type, topic):
            return node.create_publisher(msg_type, topic, LATCHED_QOS)
        self._eigenvalues = latched(Float64MultiArray, '~/eigenvalues')
        self._is_stable = latched(Bool, '~/is_stable')
        self._margin = latched(Float64, '~/stability_margin')
        self._jacobian = latched(Float64MultiArray, '~/jacobian')
        self._ranges = latched(Float64MultiArray, '~/stable_speed_ranges')
        self._sweep = latched(Float64MultiArray, '~/sweep/eigenvalues')
        self._sweep_speeds = latched(Float64MultiArray, '~/sweep/speeds')
        self._turn = latched(Float64MultiArray, '~/turn')
        self._msg_eigenvalues = Float64MultiArray()
        self._msg_jacobian = Float64MultiArray()
        self._msg_is_stable = Bool()
        self._msg_margin = Float64()
        self._msg_turn = Float64MultiArray()

    def publish_ranges(self, state):
        """Publish the stable speed ranges of ``state`` (a :class:`MessageAnalysis`)."""
        self._ranges.publish(state.ranges_msg)

    def publish_turn(self, turn):
        """Publish ``~/turn``: lean, steer, steer torque and curvature of ``turn``."""
        msg = self._msg_turn
        msg.layout = _TURN_LAYOUT
        msg.data = [turn.lean, turn.steer, turn.steer_torque, turn.curvature]
        self._turn.publish(msg)

    def publish_answer(self, state, answer):
        """Publish the eigenvalues, verdict, margin and Jacobian of a node_answer.Answer."""
        msg = self._msg_eigenvalues
        msg.layout = state.eigen_layout(tuple(answer.result.modes))
        msg.data = am.as_doubles(answer.eigenvalues.view('float64'))
        self._eigenvalues.publish(msg)
        self._msg_is_stable.data = answer.margin < 0.0
        self._is_stable.publish(self._msg_is_stable)
        self._msg_margin.data = answer.margin
        self._margin.publish(self._msg_margin)
        jmsg = self._msg_jacobian
        jmsg.layout = state.jacobian_layout
        jmsg.data = am.as_doubles(answer.jacobian)
        self._jacobian.publish(jmsg)

    def publish_sweep(self, sweep):
        """Publish ``~/sweep/eigenvalues`` and ``~/sweep/speeds`` of a speed sweep."""
        msg, speeds_msg = am.sweep_messages(sweep)
        self._sweep.publish(msg)
        self._sweep_speeds.publish(speeds_msg)
