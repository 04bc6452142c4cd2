"""
ROS 2 node of escooter_stability and its ``stability_node`` entry point.

For now the node only starts, logs and spins; the stability analysis and the
ROS interface are added on top of :class:`StabilityNode` later.

Shutdown contract of :func:`main`: SIGINT (Ctrl-C) and SIGTERM both end the
process cleanly with exit code 0. ``rclpy.init`` installs rclpy's own SIGINT
and SIGTERM handlers; they shut the default context down, which makes
``rclpy.spin`` raise :class:`~rclpy.executors.ExternalShutdownException` (or a
:class:`KeyboardInterrupt` for SIGINT). Both are caught, the node is destroyed
and ``rclpy.try_shutdown`` is called. A SIGTERM that arrives before rclpy has
installed its handlers is turned into the same clean path by
:func:`_handle_sigterm`.
"""

import signal
import sys

from escooter_stability import __version__
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

NODE_NAME = 'escooter_stability'

# True once rclpy.init() has installed rclpy's signal handlers. It stays True
# after shutdown, so that a late SIGTERM during interpreter exit is ignored
# instead of turning into a traceback.
_rclpy_handles_signals = False


class StabilityNode(Node):
    """The ``escooter_stability`` node (minimal: it starts, logs and spins)."""

    def __init__(self):
        """Create the node under the name :data:`NODE_NAME`."""
        super().__init__(NODE_NAME)
        self.get_logger().info(
            'escooter_stability %s started; waiting for requests' % __version__)


def _handle_sigterm(signum, frame):
    """
    Turn SIGTERM into the clean shutdown path of :func:`main`.

    Before ``rclpy.init`` this raises :class:`KeyboardInterrupt`, which
    :func:`main` treats like Ctrl-C. Afterwards rclpy's own handler runs first
    (and then chains to this one): it has already shut the context down, so
    ``rclpy.spin`` returns through ``ExternalShutdownException`` and nothing is
    left to do here.
    """
    if not _rclpy_handles_signals:
        raise KeyboardInterrupt


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM; return the exit code (0).

    :param args: command line arguments for rclpy (``--ros-args ...``);
        ``None`` means ``sys.argv``.
    """
    global _rclpy_handles_signals
    signal.signal(signal.SIGTERM, _handle_sigterm)
    node = None
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.ALL)
        _rclpy_handles_signals = True
        node = StabilityNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
