"""
The stability node's speed subscription: message types, QoS, topic check, (re)creation.

``speed.message_type`` picks one of :data:`SPEED_TYPES` (the field read is
stated in :data:`~escooter_stability.ros.core.stability_config.SPEED_MESSAGE_TYPES`),
``speed.reliability`` the QoS (:func:`speed_qos`); ``speed.topic`` must
expand to a valid topic name (:func:`check_topic`). What is done with each
message is in :mod:`escooter_stability.ros.core.speed_input`.
"""

import functools
import time

from escooter_stability.ros.core.speed_input import EXTRACT
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import InvalidTopicNameException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rclpy.validate_full_topic_name import validate_full_topic_name
from std_msgs.msg import Float64

__all__ = ['SPEED_QUEUE_DEPTH', 'SPEED_TYPES', 'check_topic', 'speed_qos', 'subscribe']

#: History depth of the speed subscription (100 ms of input at 1 kHz).
SPEED_QUEUE_DEPTH = 100

#: Each speed message type: (type, extract(msg) -> (speed, yaw rate or None)), the
#: fields read as :data:`~escooter_stability.ros.core.speed_input.EXTRACT` states them.
SPEED_TYPES = {
    'TwistStamped': (TwistStamped, EXTRACT['TwistStamped']),
    'Odometry': (Odometry, EXTRACT['Odometry']),
    'Float64': (Float64, EXTRACT['Float64']),
}


def speed_qos(reliability):
    """Return the QoS of the speed subscription for ``speed.reliability``."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=SPEED_QUEUE_DEPTH,
        reliability=(ReliabilityPolicy.RELIABLE if reliability == 'reliable'
                     else ReliabilityPolicy.BEST_EFFORT))


def check_topic(node, topic):
    """Raise ValueError when ``topic`` does not expand to a valid topic name for ``node``."""
    try:
        validate_full_topic_name(expand_topic_name(
            topic, node.get_name(), node.get_namespace()))
    except (InvalidTopicNameException, TypeError) as e:
        raise ValueError(str(e)) from None


def subscribe(node, old, config, callback, callback_group, timeout=2.0, quiet=False):
    """
    Replace subscription ``old`` (or None) by one for the configured speed input.

    The old subscription goes first: DDS refuses a second reader of the same
    topic name with another type in one participant. Its destruction waits
    for the executor to release it, hence the short retry.

    :param callback: ``callback(extract, msg)``, with ``extract`` of :data:`SPEED_TYPES`.
    :param quiet: without rclpy's default event handlers (they log a publisher of an
        incompatible QoS or type; the publisher's own handlers log it too). The
        stability node's speed thread waits for the messages itself, and an event
        handler of the same subscription in the executor's wait set made rmw_fastrtps
        wake that thread late or not at all (it missed one speed in eight at 100 Hz:
        they came in pairs, one superseded).
    :returns: (the subscription, None) or, after ``timeout`` seconds of
        failures, (None, the reason on one line).
    """
    msg_type, extract = SPEED_TYPES[config.message_type]
    qos = speed_qos(config.reliability)
    options = {'event_callbacks': SubscriptionEventCallbacks(
        use_default_callbacks=False)} if quiet else {}
    if old is not None:
        node.destroy_subscription(old)
    deadline = time.monotonic() + timeout
    while True:
        try:
            subscription = node.create_subscription(
                msg_type, config.topic, functools.partial(callback, extract), qos,
                callback_group=callback_group, **options)
        except Exception as e:  # rclpy's RCLError: the old reader is not gone yet
            if time.monotonic() > deadline:
                return None, ' '.join(str(e).split())
            time.sleep(0.01)
            continue
        return subscription, None
