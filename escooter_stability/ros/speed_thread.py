"""
The stability node's speed thread: waits for speeds itself, answers, keeps the path warm.

rclpy's executor builds its wait set anew on every wake-up, from every entity of
the node (16: the speed subscription, 9 services, a timer, a guard condition, 4
event handlers): 0.14 ms with nothing to do, 0.56 ms after 10 ms idle, against
0.11 and 0.49 ms for a node with rclpy's 7 services only (``spin_once(0)`` on the
2-CPU machine of ``benchmarks/bench_node.py``). A speed paid that before its callback ran. The
speed subscription is therefore in :class:`ThreadCallbackGroup`, which no
executor runs, and :class:`SpeedThread` waits on it alone, on a wait set built
once (:class:`~escooter_stability.ros.rclpy_private.SubscriptionWaiter`), and
calls its callback. The services, timers and the rest of the node stay with the
executor; the node's lock orders the two threads.

The callback publishes ``~/eigenvalues`` and leaves the rest of the answer
(verdict, margin, Jacobian, diagnostics) owed; the thread publishes it
:data:`REST_DELAY` later (``settle``), so that the client gets the CPU for the
answer first, as the executor's next round gave it before, without waking the
executor for it (:mod:`escooter_stability.ros.core.answer_path`).

Between speeds the thread reruns the answer path every
:data:`~escooter_stability.ros.core.answer.KEEP_WARM_PERIOD` (``idle``), for
:data:`~escooter_stability.ros.core.answer.KEEP_WARM_FOR` after the last answer:
code and data of numpy and LAPACK leave the CPU caches in a few milliseconds, and
only a rerun in the same thread keeps them (see
:func:`~escooter_stability.ros.core.answer.warm`).

Why it is as it is:

* **Who starts it.** The node creates the thread and an rclpy guard condition
  whose callback starts it, so the thread runs from the first time an executor
  spins the node (``stability_node``'s :func:`~escooter_stability.ros.process.run_node`,
  or any executor a user adds the node to), and a node built but never spun answers
  nothing, as any rclpy node. The guard condition is destroyed in its callback, so
  the executor's wait set is what it was. Where it starts does not touch the answer
  path (the thread is the same once it runs). rclpy has no hook for "the node was
  added to an executor"; a ``start()`` that :func:`main` calls would leave every
  other user of the class to remember it; a one-shot timer would run on the node's
  clock, which with ``use_sim_time`` is ``/clock``'s.
* **The private wait set.** rclpy (Jazzy) has no public wait set: its executors and
  its own ``rclpy.wait_for_message`` build ``_rclpy.WaitSet`` (the pybind11 class)
  directly. The public ways to wait do more than wait on the subscription: an
  executor rebuilds its wait set from every entity of its nodes on each wake-up
  (what this thread avoids), and a second executor cannot hold the node beside
  the one that spins it (``Executor.add_node`` sets ``node.executor``, whose setter
  removes the node from its current executor); ``wait_for_message`` creates and
  destroys a subscription per message. So the wait set is built as
  ``wait_for_message`` builds it, in :mod:`~escooter_stability.ros.rclpy_private`
  with the package's other private rclpy uses, so that only that module has to
  follow a change of rclpy.
"""

import threading
import time

from escooter_stability.ros import rclpy_private
from rclpy.callback_groups import CallbackGroup
from rclpy.exceptions import InvalidHandle

__all__ = ['IDLE_WAIT', 'REST_DELAY', 'SpeedThread', 'ThreadCallbackGroup']

#: Longest wait without a speed (s): how often the thread looks for a shutdown.
IDLE_WAIT = 0.25
#: Time from ``~/eigenvalues`` to the rest of the answer (s), unless a speed comes first.
REST_DELAY = 0.0005


class ThreadCallbackGroup(CallbackGroup):
    """A callback group that no executor runs: a thread of the node waits on its entities."""

    def can_execute(self, entity):
        """Never: the executor leaves the entity out of its wait set."""
        return False

    def beginning_execution(self, entity):
        """Never (see :meth:`can_execute`)."""
        return False

    def ending_execution(self, entity):
        """Nothing to end."""


class SpeedThread:
    """
    Waits for the node's speed subscription and calls its callback, in a daemon thread.

    :param context: the node's rclpy context.
    :param subscription: returns the current speed subscription, or None.
    :param owed: returns since when (``time.monotonic()``) the rest of an answer is
        owed, or None.
    :param settle: publishes the rest of the answer.
    :param idle: called on each :attr:`period` without a speed while ``warm()`` is true.
    :param warm: returns whether warm-ups are wanted now.
    :param period: the wait for a speed (s) while warming up.
    :param failed: ``failed(exception)`` on an unexpected error; the thread goes on.
    """

    def __init__(self, context, subscription, owed, settle, idle, warm, period, failed):
        """Create the wait set; :meth:`start` starts the thread."""
        self._failed = failed
        self._subscription = subscription
        self._owed = owed
        self._settle = settle
        self._idle = idle
        self._warm = warm
        self.period = period
        self._context = context
        self._waiter = rclpy_private.SubscriptionWaiter(self._context)
        self._stop = False
        self._started = False
        self._thread = threading.Thread(target=self._run, name='speed', daemon=True)

    def start(self):
        """Start waiting for speeds (once; not after :meth:`stop`)."""
        if not self._stop and not self._started:
            self._started = True
            self._thread.start()

    def owing(self):
        """Note that the rest of an answer is owed (wakes the thread if called from another)."""
        if threading.current_thread() is not self._thread:
            self.wake()

    def wake(self):
        """End the current wait (the subscription is being replaced, or the node stops)."""
        self._waiter.wake()

    def stop(self, timeout=1.0):
        """Stop the thread; wait up to ``timeout`` s for it to end."""
        self._stop = True
        self.wake()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        if not self._thread.is_alive():
            self._waiter.destroy()

    @property
    def alive(self):
        """Whether the thread runs."""
        return self._thread.is_alive()

    def _run(self):
        while not self._stop and self._context.ok():
            try:
                self._once()
            except Exception as e:  # a bug, or the context going down under the wait
                if self._stop or not self._context.ok():
                    return
                self._failed(e)
                time.sleep(0.01)  # no busy loop on a persistent error

    def _once(self):
        subscription = self._subscription()
        since = self._owed()
        warm = False
        if since is not None:
            timeout = REST_DELAY - (time.monotonic() - since)
            if timeout <= 0.0:
                self._settle()
                return
        else:
            warm = self._warm()
            timeout = self.period if warm else IDLE_WAIT
        try:
            ready = self._waiter.wait(subscription, timeout)
            msg = rclpy_private.take_message(subscription) if ready else None
        except InvalidHandle:  # being replaced: take the new one
            time.sleep(0.001)
            return
        if msg is not None:
            subscription.callback(msg)
        elif warm and not ready and not self._stop:
            self._idle()
