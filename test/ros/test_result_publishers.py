"""
The result topics (:mod:`escooter_stability.ros.result_publishers`) against docs/ros.md.

A stand-in node records the publishers and what they publish; the messages
are decoded by hand (``data[2i] + j data[2i+1]``, row-major Jacobian) as the
"Reading the array topics" of docs/ros.md says, not with the package's helpers.
"""

from types import SimpleNamespace

from escooter_stability.parameters import preset
from escooter_stability.ros.core.answer import answer
from escooter_stability.ros.core.stability_config import ANALYSIS_SPECS
from escooter_stability.ros.core.stability_config import build_analysis
from escooter_stability.ros.core.stability_config import Config
from escooter_stability.ros.result_publishers import LATCHED_QOS
from escooter_stability.ros.result_publishers import MessageAnalysis
from escooter_stability.ros.result_publishers import ResultPublishers
from escooter_stability.ros.result_publishers import TURN_QUANTITIES
import numpy as np
import pytest
import rclpy
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Bool
from std_msgs.msg import Float64
from std_msgs.msg import Float64MultiArray
from support import meijaard2007 as mj

TOPICS = {'~/eigenvalues': Float64MultiArray, '~/is_stable': Bool,
          '~/stability_margin': Float64, '~/jacobian': Float64MultiArray,
          '~/turn': Float64MultiArray, '~/stable_speed_ranges': Float64MultiArray,
          '~/sweep/eigenvalues': Float64MultiArray, '~/sweep/speeds': Float64MultiArray}


class Publisher:
    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


class FakeNode:
    def __init__(self):
        self.publishers = {}
        self.event_callbacks = {}

    def create_publisher(self, msg_type, topic, qos, event_callbacks=None):
        assert topic not in self.publishers
        self.publishers[topic] = (msg_type, qos, Publisher())
        self.event_callbacks[topic] = event_callbacks
        return self.publishers[topic][2]


@pytest.fixture(scope='module')
def bicycle():
    values = {s.name: s.default for s in ANALYSIS_SPECS}
    values.update(preset('meijaard2007-bicycle').as_dict())
    config = Config(values)
    return MessageAnalysis(*build_analysis(values, config), config)


def sent(node, topic):
    return node.publishers[topic][2].sent


def test_every_result_topic_is_latched():
    node = FakeNode()
    ResultPublishers(node)
    assert {t: m for t, (m, _, _) in node.publishers.items()} == TOPICS
    for _, qos, _ in node.publishers.values():
        assert qos is LATCHED_QOS
    assert LATCHED_QOS.depth == 1 and LATCHED_QOS.history == HistoryPolicy.KEEP_LAST
    assert LATCHED_QOS.reliability == ReliabilityPolicy.RELIABLE
    assert LATCHED_QOS.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_result_publishers_give_the_executor_no_event_handlers():
    """The executor visits every event handler at each wake-up: the results add none."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('result_publishers_test', context=context,
                                 start_parameter_services=False)
        before = len(list(node.waitables))
        ResultPublishers(node)
        assert len(list(node.publishers)) >= len(TOPICS)
        assert len(list(node.waitables)) == before
        node.create_publisher(Bool, 'plain', 1)  # rclpy's default: two handlers
        assert len(list(node.waitables)) == before + 2
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_the_answer_at_5_m_s_reads_back_as_published(bicycle):
    node = FakeNode()
    out = ResultPublishers(node)
    a = answer(bicycle.model, 5.0)
    out.publish_answer(bicycle, a)
    msg, = sent(node, '~/eigenvalues')
    dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
    n = bicycle.model.size
    assert dims[1] == ('part:re,im', 2, 2) and dims[0][1:] == (n, 2 * n)
    assert dims[0][0] == 'mode:' + ','.join(a.result.modes)
    z = np.array([complex(msg.data[2 * i], msg.data[2 * i + 1]) for i in range(n)])
    physical = np.sort_complex(z[np.abs(z) > 1e-9])
    np.testing.assert_allclose(physical, mj.published_eigenvalues(5), atol=1e-8)
    margin = max(e.real for e in mj.published_eigenvalues(5))
    assert sent(node, '~/stability_margin')[0].data == pytest.approx(margin, abs=1e-8)
    assert sent(node, '~/is_stable')[0].data is True
    jmsg, = sent(node, '~/jacobian')
    J = np.array(jmsg.data).reshape(n, n)
    np.testing.assert_array_equal(J, bicycle.model.jacobian(5.0))
    assert jmsg.layout.dim[0].label == 'row:' + ','.join(bicycle.model.states)
    # the same message objects are reused for the next answer
    out.publish_answer(bicycle, answer(bicycle.model, 8.0))
    assert sent(node, '~/eigenvalues')[1] is msg
    assert sent(node, '~/is_stable')[1].data is False  # capsize unstable at 8 m/s


def test_ranges_turn_and_sweep(bicycle):
    node = FakeNode()
    out = ResultPublishers(node)
    out.publish_ranges(bicycle)
    msg, = sent(node, '~/stable_speed_ranges')
    np.testing.assert_allclose(list(msg.data), [mj.PUBLISHED['v_w'], mj.PUBLISHED['v_c']],
                               atol=1e-6)
    assert [(d.label, d.size) for d in msg.layout.dim] == [('range', 1), ('bound:low,high', 2)]
    out.publish_turn(SimpleNamespace(lean=0.1, steer=0.02, steer_torque=-0.5, curvature=0.01))
    tmsg, = sent(node, '~/turn')
    assert list(tmsg.data) == [0.1, 0.02, -0.5, 0.01]
    assert TURN_QUANTITIES == ('lean', 'steer', 'steer_torque', 'curvature')
    assert tmsg.layout.dim[0].label == 'quantity:lean,steer,steer_torque,curvature'
    speeds = np.array([4.0, 5.0])
    out.publish_sweep(SimpleNamespace(speeds=speeds, modes=('a', 'b'),
                                      eigenvalues=np.array([[1 + 2j, 3], [4, 5 - 6j]])))
    assert list(sent(node, '~/sweep/speeds')[0].data) == [4.0, 5.0]
    assert list(sent(node, '~/sweep/eigenvalues')[0].data) == [1, 2, 3, 0, 4, 0, 5, -6]


def test_eigen_layouts_are_cached_per_mode_names(bicycle):
    a = bicycle.eigen_layout(('weave', 'weave'))
    assert bicycle.eigen_layout(('weave', 'weave')) is a
    assert bicycle.eigen_layout(('capsize',)) is not a
