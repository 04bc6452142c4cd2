"""The ``stability_node`` console script brings the node up and stops cleanly."""

import os
import shutil
import signal
import subprocess
import sys

import pytest

NODE = '/escooter_stability'


def stability_node_executable():
    """
    Return the path of the ``stability_node`` script under test.

    That is the one next to this Python (the virtualenv's, from
    ``make install``) or else, under ``colcon test`` on a ROS install, the one
    in the package's ``lib/escooter_stability``.
    """
    path = shutil.which('stability_node', path=os.path.dirname(sys.executable))
    if path is None:
        try:
            from ament_index_python.packages import get_package_prefix
            prefix = get_package_prefix('escooter_stability')
        except (ImportError, LookupError, ValueError):
            prefix = None
        if prefix is not None:
            path = shutil.which(
                'stability_node', path=os.path.join(prefix, 'lib', 'escooter_stability'))
    assert path, 'stability_node is not installed next to %s (run make install)' % (
        sys.executable)
    return path


@pytest.mark.slow
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_node_is_visible_and_exits_0_on_signal(sig, tmp_path, ros_probe, start_process):
    """The node shows up as /escooter_stability and exits with 0 on SIGINT and SIGTERM."""
    log_path = tmp_path / 'stability_node.log'
    with open(log_path, 'w') as log:
        process = start_process(
            [stability_node_executable()], stdout=log, stderr=subprocess.STDOUT)
        visible = ros_probe.wait_for_node(NODE, process=process)
        assert visible, 'node %s not seen; seen: %s; output:\n%s' % (
            NODE, sorted(ros_probe.node_names()), log_path.read_text())
        assert process.poll() is None, 'the node exited early'
        process.send_signal(sig)
        returncode = process.wait(timeout=30)
    output = log_path.read_text()
    assert returncode == 0, 'exit code %d after %s; output:\n%s' % (
        returncode, sig.name, output)
    assert 'started' in output, output
    assert 'Traceback' not in output, output
