"""
The speed subscription: types, QoS, topic check, (re)creation.

:mod:`escooter_stability.ros.speed_subscription` against docs/ros.md's "ROS
interface" (``speed.*`` parameters) with a stand-in node; no ROS graph.
"""

from types import SimpleNamespace

from escooter_stability.ros import speed_subscription as ss
from escooter_stability.ros.core.stability_config import SPEED_MESSAGE_TYPES
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
import pytest
from rclpy.qos import HistoryPolicy
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Float64


def test_each_type_yields_the_field_its_spec_names_and_odometrys_yaw_rate():
    assert list(ss.SPEED_TYPES) == list(SPEED_MESSAGE_TYPES)
    twist = TwistStamped()
    twist.twist.linear.x, twist.twist.angular.z = 4.5, 0.3
    odom = Odometry()
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = 6.25, -0.5
    odom.pose.pose.position.x = 99.0
    samples = {'TwistStamped': (twist, (4.5, None)), 'Odometry': (odom, (6.25, -0.5)),
               'Float64': (Float64(data=3.0), (3.0, None))}
    for name, (msg_type, extract) in ss.SPEED_TYPES.items():
        msg, expected = samples[name]
        assert isinstance(msg, msg_type)
        assert extract(msg) == expected, name


@pytest.mark.parametrize('reliability, policy', [
    ('best_effort', ReliabilityPolicy.BEST_EFFORT), ('reliable', ReliabilityPolicy.RELIABLE)])
def test_qos_keeps_the_last_100_with_the_chosen_reliability(reliability, policy):
    qos = ss.speed_qos(reliability)
    assert qos.history == HistoryPolicy.KEEP_LAST and qos.depth == 100
    assert qos.reliability == policy


NODE = SimpleNamespace(get_name=lambda: 'escooter_stability', get_namespace=lambda: '/')


@pytest.mark.parametrize('topic', ['speed', '/vehicle/speed', '~/speed', 'a_1/b'])
def test_valid_topics_pass(topic):
    ss.check_topic(NODE, topic)


@pytest.mark.parametrize('topic', ['', 'two words', '1speed', 'speed/', '//speed', 42])
def test_invalid_topics_are_a_value_error(topic):
    with pytest.raises(ValueError):
        ss.check_topic(NODE, topic)


class FakeNode:
    """Records subscriptions; fails to create the first ``failures`` of them."""

    def __init__(self, failures=0):
        self.failures = failures
        self.created, self.destroyed = [], []

    def create_subscription(self, msg_type, topic, callback, qos, callback_group=None,
                            event_callbacks=None):
        if self.failures:
            self.failures -= 1
            raise RuntimeError('Failed to create\n  subscription:   reader exists')
        self.created.append((msg_type, topic, callback, qos, callback_group))
        self.event_callbacks = event_callbacks
        return 'subscription %d' % len(self.created)

    def destroy_subscription(self, subscription):
        self.destroyed.append(subscription)


CONFIG = SimpleNamespace(message_type='Odometry', topic='odom', reliability='reliable')


def test_subscribe_replaces_the_old_subscription_after_retries():
    node, seen = FakeNode(failures=3), []
    group = object()
    sub, error = ss.subscribe(node, 'old', CONFIG, lambda extract, msg: seen.append(
        extract(msg)), group)
    assert (sub, error) == ('subscription 1', None) and node.destroyed == ['old']
    msg_type, topic, callback, qos, callback_group = node.created[0]
    assert (msg_type, topic, callback_group) == (Odometry, 'odom', group)
    assert qos.reliability == ReliabilityPolicy.RELIABLE
    odom = Odometry()
    odom.twist.twist.linear.x = 2.0
    callback(odom)
    assert seen == [(2.0, 0.0)]


def test_a_quiet_subscription_has_no_default_event_handlers():
    node = FakeNode()
    ss.subscribe(node, None, CONFIG, lambda extract, msg: None, None)
    assert node.event_callbacks is None  # rclpy's defaults
    ss.subscribe(node, None, CONFIG, lambda extract, msg: None, None, quiet=True)
    assert node.event_callbacks.use_default_callbacks is False


def test_subscribe_gives_up_with_the_reason_on_one_line():
    node = FakeNode(failures=10 ** 9)
    sub, error = ss.subscribe(node, None, CONFIG, lambda extract, msg: None, None,
                              timeout=0.05)
    assert sub is None and node.destroyed == []
    assert error == 'Failed to create subscription: reader exists'
