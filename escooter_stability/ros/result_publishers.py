"""
The stability node's result topics: their QoS, publishers and reusable messages.

The results that describe the current model (``~/eigenvalues``,
``~/is_stable``, ``~/stability_margin``, ``~/jacobian``, ``~/turn``,
``~/stable_speed_ranges``, ``~/sweep/eigenvalues``, ``~/sweep/speeds``) are
latched (:data:`~escooter_stability.ros.contract.LATCHED_QOS`). The topics, their
QoS and the layouts are stated in :mod:`escooter_stability.ros.contract`, the
one statement of the node-client contract. :class:`MessageAnalysis` adds to an
analysis the message parts that do not depend on the speed, so an answer at
sensor rates only fills in the data.
"""

from escooter_stability.ros import contract as am
from escooter_stability.ros.contract import LATCHED_QOS
from escooter_stability.ros.contract import RESULT_TOPICS
from escooter_stability.ros.contract import TURN_QUANTITIES
from escooter_stability.ros.core import stability_config as nc
from rclpy.event_handler import PublisherEventCallbacks
from std_msgs.msg import Bool
from std_msgs.msg import Float64
from std_msgs.msg import Float64MultiArray

__all__ = ['LATCHED_QOS', 'MessageAnalysis', 'ResultPublishers', 'TURN_QUANTITIES',
           'quiet_publisher']


def quiet_publisher(node, msg_type, topic, qos):
    """
    Create a publisher of ``node`` without rclpy's default QoS and type event handlers.

    rclpy gives every publisher two event handlers (they log an incompatible QoS
    or type of a subscriber), and its executor visits every handler of the node
    on every wake-up, before it calls the ready callback. Twenty of them doubled
    the executor's share of a speed's path to its answer. The node's result
    topics offer the strongest QoS (reliable, transient local), so no subscriber
    requests more; a subscriber of the wrong type is warned in its own process.
    """
    return node.create_publisher(msg_type, topic, qos, event_callbacks=PublisherEventCallbacks(
        use_default_callbacks=False))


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
        def latched(name):
            return quiet_publisher(node, RESULT_TOPICS[name], '~/' + name, LATCHED_QOS)
        self._eigenvalues = latched('eigenvalues')
        self._is_stable = latched('is_stable')
        self._margin = latched('stability_margin')
        self._jacobian = latched('jacobian')
        self._ranges = latched('stable_speed_ranges')
        self._sweep = latched('sweep/eigenvalues')
        self._sweep_speeds = latched('sweep/speeds')
        self._turn = latched('turn')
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
        self._turn.publish(am.turn_message(turn, self._msg_turn))

    def publish_eigenvalues(self, state, answer):
        """
        Publish ``~/eigenvalues`` of a :class:`~.core.answer.Answer`: the answer proper.

        The node publishes it first, before :meth:`publish_rest` of the same answer,
        so that it leaves the node as soon as it is known.
        """
        msg = self._msg_eigenvalues
        msg.layout = state.eigen_layout(tuple(answer.result.modes))
        msg.data = am.as_doubles(answer.eigenvalues.view('float64'))
        self._eigenvalues.publish(msg)

    def publish_rest(self, state, answer):
        """Publish the verdict, margin and Jacobian of an answer (after its eigenvalues)."""
        self._msg_is_stable.data = answer.margin < 0.0
        self._is_stable.publish(self._msg_is_stable)
        self._msg_margin.data = answer.margin
        self._margin.publish(self._msg_margin)
        jmsg = self._msg_jacobian
        jmsg.layout = state.jacobian_layout
        jmsg.data = am.as_doubles(answer.jacobian)
        self._jacobian.publish(jmsg)

    def publish_answer(self, state, answer):
        """Publish an answer whole: :meth:`publish_eigenvalues`, then :meth:`publish_rest`."""
        self.publish_eigenvalues(state, answer)
        self.publish_rest(state, answer)

    def publish_sweep(self, sweep):
        """Publish ``~/sweep/eigenvalues`` and ``~/sweep/speeds`` of a speed sweep."""
        msg, speeds_msg = am.sweep_messages(sweep)
        self._sweep.publish(msg)
        self._sweep_speeds.publish(speeds_msg)
