"""
The speed thread: the executor leaves its subscription alone, the thread answers it.

:mod:`escooter_stability.ros.speed_thread` in one process (one rclpy context of
its own): a subscription in :class:`ThreadCallbackGroup` is never called by an
executor but by :class:`SpeedThread`, which also publishes the rest of an answer
once it is owed for :data:`REST_DELAY`, warms up only while asked to, and lives on
after an error.
"""

import threading
import time

from escooter_stability.ros.speed_thread import REST_DELAY
from escooter_stability.ros.speed_thread import SpeedThread
from escooter_stability.ros.speed_thread import ThreadCallbackGroup
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    yield context
    rclpy.try_shutdown(context=context)


def wait_for(predicate, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, 'timed out'
        time.sleep(0.005)


def thread_of(context, subscription=lambda: None, owed=lambda: None, settle=lambda: None,
              idle=lambda: None, warm=lambda: False, failed=None):
    errors = []
    thread = SpeedThread(context, subscription, owed, settle, idle, warm, 0.002,
                         errors.append if failed is None else failed)
    return thread, errors


def test_the_executor_never_runs_the_subscription_and_the_speed_thread_does(context):
    node = rclpy.create_node('speed_thread_test', context=context)
    seen = []
    topic = 'speed_thread_test_%d' % threading.get_ident()
    subscription = node.create_subscription(Float64, topic, lambda m: seen.append(m.data),
                                            QoSProfile(depth=10),
                                            callback_group=ThreadCallbackGroup())
    publisher = node.create_publisher(Float64, topic, QoSProfile(depth=10))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    wait_for(lambda: publisher.get_subscription_count() == 1)
    publisher.publish(Float64(data=1.0))
    for _ in range(30):
        executor.spin_once(timeout_sec=0.01)
    assert seen == []
    thread, errors = thread_of(context, subscription=lambda: subscription)
    thread.start()
    wait_for(lambda: seen == [1.0])  # the message the executor left queued
    publisher.publish(Float64(data=2.0))
    wait_for(lambda: seen == [1.0, 2.0])
    thread.stop()
    assert not thread.alive and errors == []
    executor.shutdown()
    node.destroy_node()


def test_the_rest_is_published_once_owed_for_rest_delay_and_warm_ups_only_when_wanted(
        context):
    owed, settled, idles, warm = [None], [], [], [False]

    def settle():
        settled.append(time.monotonic() - owed[0])
        owed[0] = None

    thread, errors = thread_of(context, owed=lambda: owed[0], settle=settle,
                               idle=lambda: idles.append(1), warm=lambda: warm[0])
    thread.start()
    time.sleep(0.05)
    assert idles == [] and settled == []
    owed[0] = time.monotonic()
    thread.owing()
    wait_for(lambda: settled)
    assert settled[0] >= REST_DELAY and len(settled) == 1
    warm[0] = True
    wait_for(lambda: len(idles) >= 5)
    warm[0] = False
    time.sleep(0.01)
    calls = len(idles)
    time.sleep(0.05)
    assert len(idles) == calls
    thread.stop()
    assert not thread.alive and errors == []


def test_an_error_is_reported_and_the_thread_goes_on(context):
    failures, idles = [], []

    def idle():
        idles.append(1)
        if len(idles) == 1:
            raise RuntimeError('boom')

    thread, _ = thread_of(context, idle=idle, warm=lambda: True, failed=failures.append)
    thread.start()
    wait_for(lambda: len(idles) >= 3)
    thread.stop()
    assert [str(e) for e in failures] == ['boom']
