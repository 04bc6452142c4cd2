"""The ``stability_node`` console script brings the node up and stops cleanly."""

import signal
import subprocess

import pytest
from support.stability_client import stability_node_executable

NODE = '/escooter_stability'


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
