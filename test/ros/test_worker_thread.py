"""
Blocking work awaited off the executor (:mod:`escooter_stability.ros.worker_thread`).

An rclpy executor in a context of its own; no node, no ROS graph.
"""

import threading

from escooter_stability.ros.worker_thread import in_thread
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions


@pytest.fixture
def executor():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    ex = SingleThreadedExecutor(context=context)
    yield ex
    ex.shutdown()
    rclpy.try_shutdown(context=context)


def test_a_coroutine_awaits_the_result_of_another_thread(executor):
    release = threading.Event()
    threads = []

    def work():
        threads.append(threading.current_thread())
        assert release.wait(5.0)
        return 6 * 7

    async def service():
        return await in_thread(executor, work, 'sweep')

    task = executor.create_task(service())
    executor.spin_once(timeout_sec=0.1)
    assert not task.done()  # the executor is free while the work waits
    release.set()
    executor.spin_until_future_complete(task, timeout_sec=5.0)
    assert task.result() == 42
    assert threads[0] is not threading.current_thread() and threads[0].name == 'sweep'
    assert threads[0].daemon


def test_an_exception_of_the_work_reaches_the_awaiting_coroutine(executor):
    def work():
        raise ValueError('no such speed')

    async def service():
        try:
            await in_thread(executor, work)
        except ValueError as e:
            return 'caught: %s' % e

    task = executor.create_task(service())
    executor.spin_until_future_complete(task, timeout_sec=5.0)
    assert task.result() == 'caught: no such speed'


def test_without_an_executor_the_future_still_completes():
    future = in_thread(None, lambda: 'done')
    for _ in range(500):
        if future.done():
            break
        threading.Event().wait(0.01)
    assert future.result() == 'done'
