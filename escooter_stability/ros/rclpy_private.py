"""
The private rclpy interfaces the package uses, in one place.

rclpy (Jazzy) has no public way to do any of these, and all are needed:

* :func:`parameter_overrides`: the values given at start (``-p``, params
  files) before a parameter is declared. A ``double[]`` given as ``[]`` arrives
  as an empty array of another type (the YAML reader types it as a bool
  array) and integers arrive for doubles; they must be coerced *before*
  ``declare_parameter`` type-checks them, or the node could not start from
  its own dump. ``Node._parameter_overrides`` is that dict.
* :func:`take_message`: take one more message from a subscription's queue
  inside its callback (``None`` when empty), so a burst of speeds is read in
  one executor round and only the newest is answered. This is what the
  executor itself calls (``Subscription.handle.take_message``).

* :class:`SubscriptionWaiter`: a wait set of one subscription and one guard
  condition, built once, so that a thread of the node waits for speeds itself
  instead of the executor rebuilding its wait set of every entity of the node
  (see :mod:`escooter_stability.ros.speed_thread`). This is what
  ``rclpy.wait_for_message`` does (``_rclpy.WaitSet``).

* :class:`RequestParameterService`: the ``~/set_parameters`` service with
  the whole request in view (see there), so that ``ros2 param load`` ends
  with exactly the file's values.

If a future rclpy changes any of them, only this module needs to follow.
"""

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.parameter import Parameter
from rclpy.parameter_service import ParameterService

__all__ = ['RequestParameterService', 'SubscriptionWaiter', 'parameter_overrides',
           'take_message']


def parameter_overrides(node):
    """Return the node's {name: rclpy Parameter} start-up overrides (mutable)."""
    return node._parameter_overrides


def take_message(subscription):
    """Return the next queued message of ``subscription``, or ``None`` when there is none."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, False)
    return None if taken is None else taken[0]


class SubscriptionWaiter:
    """
    Waits for one subscription's messages (or a wake-up), on a wait set built once.

    :ivar guard: the guard condition whose :meth:`wake` ends a :meth:`wait` early.
    """

    def __init__(self, context):
        """Create the wait set (one subscription, one guard condition) of ``context``."""
        self.guard = GuardCondition(None, None, context=context)
        with context.handle:
            self._wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, context.handle)

    def wake(self):
        """End the current or next :meth:`wait` now."""
        self.guard.trigger()

    def wait(self, subscription, timeout):
        """
        Wait up to ``timeout`` s; return whether ``subscription`` (or None) has a message.

        The subscription is held while waiting, so a destruction waits until the end.
        """
        wait_set = self._wait_set
        wait_set.clear_entities()
        with self.guard.handle:
            wait_set.add_guard_condition(self.guard.handle)
            if subscription is None:
                wait_set.wait(int(timeout * 1e9))
                return False
            with subscription.handle:
                wait_set.add_subscription(subscription.handle)
                wait_set.wait(int(timeout * 1e9))
                return subscription.handle.pointer in wait_set.get_ready_entities(
                    'subscription')

    def destroy(self):
        """Destroy the guard condition (the wait set goes with this object)."""
        self.guard.destroy()


class RequestParameterService(ParameterService):
    """
    rclpy's parameter services, with ``~/set_parameters`` handed the whole request.

    rclpy's own ``~/set_parameters`` sets each parameter of a request on its
    own (``set_parameters_atomically([p])`` per parameter), so the node never
    sees the request as a whole: ``ros2 param load`` of a file whose values are
    valid together could be refused half-way (a torus aspect ratio before its
    ellipse ratio). Here both set services call ``handler(parameters,
    atomic)``; the other four services are rclpy's. The callbacks overridden
    are private methods of the public :class:`ParameterService`.
    """

    def __init__(self, node, handler):
        """Create the six parameter services of ``node``; ``handler`` sets parameters."""
        self._handler = handler
        super().__init__(node)

    def _set_parameters_callback(self, request, response):
        parameters = [Parameter.from_parameter_msg(p) for p in request.parameters]
        response.results = self._handler(parameters, False)
        return response

    def _set_parameters_atomically_callback(self, request, response):
        parameters = [Parameter.from_parameter_msg(p) for p in request.parameters]
        response.result = self._handler(parameters, True)
        return response
