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

* :class:`RequestParameterService`: the ``~/set_parameters`` service with
  the whole request in view (see there), so that ``ros2 param load`` ends
  with exactly the file's values.

If a future rclpy changes any of them, only this module needs to follow.
"""

from rclpy.parameter import Parameter
from rclpy.parameter_service import ParameterService

__all__ = ['RequestParameterService', 'parameter_overrides', 'take_message']


def parameter_overrides(node):
    """Return the node's {name: rclpy Parameter} start-up overrides (mutable)."""
    return node._parameter_overrides


def take_message(subscription):
    """Return the next queued message of ``subscription``, or ``None`` when there is none."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, False)
    return None if taken is None else taken[0]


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
