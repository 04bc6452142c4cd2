"""
Run one rclpy node as a process: the executor, the signals and the exit code.

Shared by the package's console scripts so that every node ends the same way.

Ctrl-C under ``ros2 launch`` delivers SIGINT to a node twice, a few
milliseconds apart: once from the terminal, which signals the whole
foreground process group, and once from launch, which forwards SIGINT (and,
after a timeout, SIGTERM) to its children on shutdown. rclpy's own handler
(``SignalHandlerOptions.ALL``) turns the first signal into a context
shutdown, which ends the spin, and then calls the Python handler that was in
place before it. Python's default SIGINT handler raises
:class:`KeyboardInterrupt` there, so the second signal used to interrupt the
clean-up (``destroy_node``) and the process died of SIGINT (exit code -2).

:func:`run_node` installs :class:`ShutdownSignals` as that Python handler for
SIGINT and SIGTERM before ``rclpy.init``, so rclpy chains to it:

* the first signal is rclpy's to handle (before rclpy is initialised it
  raises :class:`KeyboardInterrupt`, as there is nothing to shut down yet);
* a second signal while shutting down is expected and ignored;
* a third ends the process at once, with exit code 128 + the signal number,
  for a user who really wants it gone;
* once the node is cleaned up, both are ignored: Python would otherwise
  restore their default action while the interpreter exits, and a late
  signal would kill the process there.
"""

import os
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

SHUTDOWN_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StartupError(RuntimeError):
    """A node cannot start with the parameters it was given (wrong types)."""


class ShutdownSignals:
    """
    The Python-level SIGINT/SIGTERM handler of a node process (see the module doc).

    :ivar received: how many shutdown signals have arrived so far.
    :ivar rclpy_handles_signals: True once rclpy's handler is installed in
        front of this one (it then does the shutting down).
    """

    def __init__(self):
        """Count no signal yet; rclpy is not initialised."""
        self.received = 0
        self.rclpy_handles_signals = False

    def install(self):
        """Make this object the handler of SIGINT and SIGTERM."""
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, self)

    def __call__(self, signum, frame):
        """Handle one SIGINT or SIGTERM (called by Python, after rclpy's handler)."""
        self.received += 1
        if self.received >= 3:
            os._exit(128 + signum)
        if self.received == 1 and not self.rclpy_handles_signals:
            raise KeyboardInterrupt


def run_node(make_node, args=None, startup_errors=(), name=None):
    """
    Create a node, spin it until SIGINT or SIGTERM, clean up; return the exit code.

    :param make_node: callable without arguments that returns the node; it
        is called after ``rclpy.init``.
    :param args: command line arguments for rclpy (``--ros-args ...``);
        ``None`` means ``sys.argv``.
    :param startup_errors: exception classes that mean "the node cannot
        start with this configuration": reported on stderr in one line, with
        exit code 2.
    :param name: the name used in that one line.
    :returns: 0 after a shutdown signal, 2 after a startup error.
    """
    signals = ShutdownSignals()
    signals.install()
    node = None
    executor = None
    code = 0
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.ALL)
        signals.rclpy_handles_signals = True
        # The executor first: once the node is up (and says so), a signal
        # finds everything it has to shut down already built.
        executor = SingleThreadedExecutor()
        node = make_node()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except tuple(startup_errors) as e:
        print('%s: cannot start: %s' % (name, e), file=sys.stderr)
        code = 2
    except Exception:
        # A signal that shuts the context down while the node is being built
        # makes rclpy calls fail; that is the requested shutdown, not an error.
        if rclpy.ok():
            raise
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        # Python restores the default action of every handled signal while
        # the interpreter exits, so a late second signal would still kill the
        # process there; nothing is left to stop, so ignore them.
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)
    return code
