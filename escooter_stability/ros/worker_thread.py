"""
Blocking work off the executor: a worker thread whose result an rclpy coroutine awaits.

A service callback written as a coroutine can ``await in_thread(executor, work)``:
the executor keeps serving the node's other callbacks while ``work`` runs, and
is woken when it is done. The stability node runs ``~/sweep`` so.
"""

import threading

from rclpy.task import Future

__all__ = ['in_thread']


def in_thread(executor, work, name='worker'):
    """
    Start ``work()`` in a daemon thread; return the rclpy Future of its result.

    :param executor: the executor that spins the awaiting coroutine (woken when
        the result is set), or None.
    :param work: a callable without arguments; an exception it raises becomes
        the Future's exception.
    """
    future = Future(executor=executor)

    def run():
        try:
            future.set_result(work())
        except Exception as e:
            future.set_exception(e)
        if executor is not None:
            executor.wake()
    threading.Thread(target=run, name=name, daemon=True).start()
    return future
