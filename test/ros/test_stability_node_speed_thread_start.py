"""
The stability node answers speeds once an executor spins it, not before.

The speed thread (:mod:`escooter_stability.ros.speed_thread`) is started by a guard
condition the executor runs on its first round; a node built but never spun reads no
speed. The node runs in this process with a speed publisher of its own (one rclpy
context).
"""

import time

from escooter_stability.ros.stability_node import StabilityNode
from geometry_msgs.msg import TwistStamped
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions


def wait_for(predicate, timeout=10.0, step=None):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, 'timed out'
        if step is None:
            time.sleep(0.01)
        else:
            step()


def test_a_node_nobody_spins_reads_no_speed_and_spun_answers_the_one_queued():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = StabilityNode(context=context, start_parameter_services=False,
                         parameter_overrides=[Parameter('speed.topic', value='start_speed'),
                                              Parameter('handlebar.inertia_scale', value=0.1)])
    other = rclpy.create_node('speed_source', context=context)
    executor = SingleThreadedExecutor(context=context)
    try:
        publisher = other.create_publisher(TwistStamped, 'start_speed', QoSProfile(depth=10))
        wait_for(lambda: publisher.get_subscription_count() == 1)
        guards = len(list(node.guards))
        msg = TwistStamped()
        msg.twist.linear.x = 5.0
        publisher.publish(msg)
        time.sleep(0.3)
        assert not node._speed_thread.alive
        assert node._counts['speed_messages'] == 0 and node._answers.speed is None
        executor.add_node(node)
        wait_for(lambda: node._answers.speed == 5.0,
                 step=lambda: executor.spin_once(timeout_sec=0.01))
        assert node._speed_thread.alive and node._counts['speed_messages'] == 1
        assert len(list(node.guards)) == guards - 1  # the start's guard condition is gone
        msg.twist.linear.x = 6.0
        publisher.publish(msg)  # now answered without the executor spinning
        wait_for(lambda: node._answers.speed == 6.0)
    finally:
        executor.shutdown()
        node.destroy_node()
        other.destroy_node()
        rclpy.try_shutdown(context=context)
    assert not node._speed_thread.alive
