"""
The two private rclpy interfaces the package uses, in one place.

rclpy (Jazzy) has no public way to do either of these, and both are needed:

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

If a future rclpy changes either, only this module needs to follow.
"""

__all__ = ['parameter_overrides', 'take_message']


def parameter_overrides(node):
    """Return the node's {name: rclpy Parameter} start-up overrides (mutable)."""
    return node._parameter_overrides


def take_message(subscription):
    """Return the next queued message of ``subscription``, or ``None`` when there is none."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, False)
    return None if taken is None else taken[0]
