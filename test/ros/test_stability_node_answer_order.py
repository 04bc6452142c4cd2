"""
The order in which the stability node publishes an answer (docs/ros.md, Topics).

``~/eigenvalues`` goes out in the speed callback; the verdict, margin and
Jacobian in the next executor callback, and always before anything of the next
answer. The node runs in this process without an executor: its callbacks are
called by hand and its publishers are recorded in the order they publish.
"""

from escooter_stability.ros import speed_subscription
from escooter_stability.ros.stability_node import StabilityNode
from geometry_msgs.msg import TwistStamped
import pytest
import rclpy
from rclpy.parameter import Parameter


@pytest.fixture
def node():
    """Return the node with its result publishers recording into ``node.order``."""
    context = rclpy.Context()
    rclpy.init(context=context)
    n = StabilityNode(context=context, start_parameter_services=False,
                      parameter_overrides=[Parameter('handlebar.inertia_scale', value=0.1)])
    n.order = []
    out = n._out
    for name in ('eigenvalues', 'is_stable', 'margin', 'jacobian'):
        publisher = getattr(out, '_' + name)

        def record(msg, name=name, publish=publisher.publish):
            n.order.append((name, msg.data if name != 'jacobian' else None))
            publish(msg)
        setattr(out, '_' + name, type('Recorder', (), {'publish': staticmethod(record)})())
    try:
        yield n
    finally:
        n.destroy_node()
        rclpy.try_shutdown(context=context)


def speed(n, v):
    msg = TwistStamped()
    msg.twist.linear.x = v
    n._on_speed(speed_subscription.SPEED_TYPES['TwistStamped'][1], msg)


def names(order):
    return [name for name, _ in order]


def test_eigenvalues_first_the_rest_next_and_before_the_next_answer(node):
    speed(node, 3.0)
    assert names(node.order) == ['eigenvalues']  # the rest waits for the executor
    first_margin = max(node.order[0][1][0::2][:4])
    speed(node, 7.0)  # the next answer: the rest of the first goes out before it
    assert names(node.order) == ['eigenvalues', 'is_stable', 'margin',
                                 'jacobian', 'eigenvalues']
    assert node.order[2][1] == pytest.approx(first_margin)
    node._on_rest()  # what the guard condition has the executor call
    assert names(node.order)[5:] == ['is_stable', 'margin', 'jacobian']
    assert node.order[6][1] == pytest.approx(max(node.order[4][1][0::2][:4]))
    node._on_rest()  # nothing left: nothing published twice
    assert len(node.order) == 8


def test_diagnostics_wait_for_the_rest_of_the_answer_they_describe(node):
    speed(node, 3.0)
    node.order.clear()
    node._on_diagnostics_timer()
    assert names(node.order) == ['is_stable', 'margin', 'jacobian']
