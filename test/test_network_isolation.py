"""
No DDS packet leaves this machine: DDS discovery stays on the loopback interface.

The packets are captured with AF_PACKET raw sockets (root is needed; the
tests skip, saying so, where that is not permitted). Besides the focused
test below, ``conftest.py`` watches the non-loopback interfaces for the whole
test session, and ``test_no_dds_packet_left_during_the_session`` (run last)
checks that capture.
"""

import os
import signal
import subprocess
import sys
import time

from conftest import interfaces_up
from conftest import PacketGuard
from conftest import RosProbe
import pytest
from support.stability_client import stability_node_executable

NODE = '/escooter_stability'


def test_processes_started_by_tests_get_the_test_ros_environment():
    """A process started by a test inherits LOCALHOST and the test-only domain id."""
    assert os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'LOCALHOST', \
        'tests must run with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST'
    assert os.environ.get('ROS_DOMAIN_ID') not in (None, '', '0'), \
        'tests must use a ROS_DOMAIN_ID of their own, not the default 0'
    result = subprocess.run(
        [sys.executable, '-c',
         'import os; print(os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"], '
         'os.environ["ROS_DOMAIN_ID"])'],
        capture_output=True, text=True, check=True, timeout=60)
    assert result.stdout.split() == ['LOCALHOST', os.environ['ROS_DOMAIN_ID']]


def _environ_of(pid):
    with open('/proc/%d/environ' % pid, 'rb') as f:
        entries = f.read().split(b'\0')
    return dict(e.decode(errors='replace').split('=', 1) for e in entries if b'=' in e)


@pytest.mark.slow
def test_no_dds_packet_leaves_while_a_node_runs(tmp_path, start_process):
    """Run the node and a second participant; DDS is seen on lo and nowhere else."""
    outside_interfaces = interfaces_up()
    if not outside_interfaces:
        pytest.skip('no non-loopback interface is up: nothing could leave')
    domain_id = int(os.environ['ROS_DOMAIN_ID'])
    outside = PacketGuard(outside_interfaces, domain_id)
    if not outside.start():
        pytest.skip(outside.error)
    loopback = PacketGuard(interfaces_up(loopback=True), domain_id)
    assert loopback.start(), loopback.error
    probe = None
    log_path = tmp_path / 'stability_node.log'
    try:
        with open(log_path, 'w') as log:
            node = start_process(
                [stability_node_executable()], stdout=log, stderr=subprocess.STDOUT)
            probe = RosProbe('isolation_probe')
            assert probe.wait_for_node(NODE, process=node), log_path.read_text()
            environ = _environ_of(node.pid)
            assert environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'LOCALHOST'
            assert environ.get('ROS_DOMAIN_ID') == str(domain_id)
            # Fast DDS announces participants repeatedly; watch a few periods.
            time.sleep(4.0)
            node.send_signal(signal.SIGINT)
            assert node.wait(timeout=30) == 0, log_path.read_text()
    finally:
        if probe is not None:
            probe.close()
        outside.stop()
        loopback.stop()
    # Positive control: the capture works and DDS really talked, on lo.
    assert loopback.packets, 'no RTPS packet captured on %s: the capture is broken' % (
        loopback.interfaces)
    assert outside.packets == [], \
        'DDS packets left on %s: %s' % (outside.interfaces, outside.packets[:20])


@pytest.mark.run_last
def test_no_dds_packet_left_during_the_session(packet_guard):
    """Over the whole test session, no DDS packet left on a non-loopback interface."""
    if not packet_guard.interfaces:
        pytest.skip('no non-loopback interface is up: nothing could leave')
    if packet_guard.error:
        pytest.skip(packet_guard.error)
    watched = time.monotonic() - packet_guard.started_at
    assert packet_guard.packets == [], \
        'DDS packets left on %s during the session (%.0f s watched): %s' % (
            packet_guard.interfaces, watched, packet_guard.packets[:20])
