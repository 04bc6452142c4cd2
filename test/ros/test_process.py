"""The signal policy of :mod:`escooter_stability.ros.process`, without a ROS graph."""

import signal
import subprocess
import sys

from escooter_stability.ros.process import ShutdownSignals
import pytest


def test_first_signal_before_rclpy_raises_keyboard_interrupt():
    """Before rclpy.init there is nothing to shut down: Ctrl-C interrupts at once."""
    signals = ShutdownSignals()
    with pytest.raises(KeyboardInterrupt):
        signals(signal.SIGINT, None)
    assert signals.received == 1


def test_first_and_second_signal_after_rclpy_are_left_to_rclpy():
    """Once rclpy handles signals, the first and a second during shutdown do nothing."""
    signals = ShutdownSignals()
    signals.rclpy_handles_signals = True
    assert signals(signal.SIGINT, None) is None
    assert signals(signal.SIGTERM, None) is None
    assert signals.received == 2


def test_second_signal_during_shutdown_is_ignored_even_before_rclpy():
    """A second signal while the KeyboardInterrupt path cleans up does not interrupt it."""
    signals = ShutdownSignals()
    with pytest.raises(KeyboardInterrupt):
        signals(signal.SIGINT, None)
    assert signals(signal.SIGINT, None) is None


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_third_signal_exits_at_once_with_128_plus_signum(sig):
    """The third signal ends the process at once, exit code 128 + signal number."""
    code = (
        'import signal\n'
        'from escooter_stability.ros.process import ShutdownSignals\n'
        's = ShutdownSignals()\n'
        's.rclpy_handles_signals = True\n'
        'for _ in range(3):\n'
        '    s(%d, None)\n'
        'print("still running")\n' % int(sig))
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 128 + int(sig), result
    assert 'still running' not in result.stdout
