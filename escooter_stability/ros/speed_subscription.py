"""
The stability node's speed subscription: message types, QoS, topic check, (re)creation.

``speed.message_type`` picks one of :data:`SPEED_TYPES` (the field read is
stated in :data:`~escooter_stability.ros.core.stability_config.SPEED_MESSAGE_TYPES`),
``speed.reliability`` the QoS (:func:`speed_qos`); ``speed.topic`` must
expand to a valid topic name (:func:`check_topic`). :class:`SpeedSubscription`
holds the node's current one and replaces it when those parameters change
(:func:`subscribe`). What is done with each message is in
:mod:`escooter_stability.ros.core.speed_input`.
"""

import functools
import time

from escooter_stability.ros import rclpy_private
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

__all__ = ['SPEED_QUEUE_DEPTH', 'SPEED_TYPES', 'SpeedSubscription', 'check_topic', 'speed_qos',
           'subscribe']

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


class SpeedSubscription:
    """
    The node's speed subscription, replaced when ``speed.topic``, its type or QoS change.

    :param node: the rclpy node.
    :param callback: ``callback(extract, msg)`` (see :func:`subscribe`).
    :param callback_group: the group of the subscription.
    :param release: ``release()`` before a replacement: the thread waiting on the old
        subscription lets go of it.
    :ivar subscription: the subscription, None when it could not be created.
    :ivar error: why not (one line), else None.
    """

    def __init__(self, node, callback, callback_group, release):
        """No subscription yet (:meth:`replace` creates it)."""
        self._node = node
        self._callback = callback
        self._group = callback_group
        self._release = release
        self.subscription = None
        self.error = None
        self._resolved = None

    def replace(self, config):
        """(Re)create the subscription for ``config``; log an error when it cannot be."""
        self._release()
        self.subscription, self.error = subscribe(
            self._node, self.subscription, config, self._callback, self._group, quiet=True)
        if self.subscription is None:
            self._node.get_logger().error('cannot subscribe to %s (%s): %s' % (
                config.topic, config.message_type, self.error))

    def take(self):
        """Return the next queued message, None when there is none (or no subscription)."""
        subscription = self.subscription
        return None if subscription is None else rclpy_private.take_message(subscription)

    def topic(self, config):
        """Return the resolved ``speed.topic`` of ``config`` (cached per name)."""
        if self._resolved is None or self._resolved[0] != config.topic:
            self._resolved = (config.topic, self._node.resolve_topic_name(config.topic))
        return self._resolved[1]
