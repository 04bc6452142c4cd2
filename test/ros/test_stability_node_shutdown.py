"""
Ctrl-C under ``ros2 launch``: a node gets SIGINT twice and still exits 0 (issue 11).

A terminal's Ctrl-C signals the whole foreground process group, so the node
gets SIGINT at once; launch, in the same group, then forwards SIGINT (or
later SIGTERM) to it a few milliseconds later. ``launch_like_parent.py``
plays launch's part. Each case runs 20 times, with the forwarded signal
0 to 10 ms behind the group's, a few parents at a time.
"""

import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest
from support.stability_client import stability_node_executable

PARENT = pathlib.Path(__file__).parents[1] / 'support' / 'launch_like_parent.py'
REPEATS = 20
AT_ONCE = 4
DELAYS_MS = (0.0, 1.0, 2.5, 5.0, 10.0)


def _start(forward, delay_ms, log_path):
    return subprocess.Popen(
        [sys.executable, str(PARENT), forward.name, str(delay_ms), str(log_path), '--',
         stability_node_executable()],
        stdout=subprocess.PIPE, text=True, start_new_session=True)


def _wait_started(log_path, parent, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if log_path.exists() and 'started' in log_path.read_text():
            return True
        if parent.poll() is not None:
            return False
        time.sleep(0.02)
    return False


def _run_batch(forward, runs, tmp_path):
    """Start the parents of ``runs`` (index, delay) at once; Ctrl-C each; return outcomes."""
    started = []
    try:
        for i, delay_ms in runs:
            log_path = tmp_path / ('node-%02d.log' % i)
            started.append((i, delay_ms, log_path, _start(forward, delay_ms, log_path)))
        outcomes = []
        for i, delay_ms, log_path, parent in started:
            assert _wait_started(log_path, parent), 'run %d: node did not start:\n%s' % (
                i, log_path.read_text() if log_path.exists() else '(no output)')
            time.sleep(0.05)  # let it enter its spin
            os.killpg(parent.pid, signal.SIGINT)
        for i, delay_ms, log_path, parent in started:
            out, _ = parent.communicate(timeout=60)
            outcomes.append((i, delay_ms, out.strip(), log_path.read_text()))
        return outcomes
    finally:
        for _, _, _, parent in started:
            if parent.poll() is None:
                os.killpg(parent.pid, signal.SIGKILL)
                parent.wait(timeout=10)


@pytest.mark.slow
@pytest.mark.parametrize('forward', [signal.SIGINT, signal.SIGTERM],
                         ids=['SIGINT-then-SIGINT', 'SIGINT-then-SIGTERM'])
def test_second_signal_during_shutdown_still_exits_0(forward, tmp_path):
    """20 launch-like Ctrl-Cs: every time exit code 0 and no traceback."""
    runs = [(i, DELAYS_MS[i % len(DELAYS_MS)]) for i in range(REPEATS)]
    failures = []
    for k in range(0, REPEATS, AT_ONCE):
        for i, delay_ms, out, log in _run_batch(forward, runs[k:k + AT_ONCE], tmp_path):
            if out != 'child exit code 0' or 'Traceback' in log:
                failures.append('run %d (second signal %.1f ms later): %s\n%s' % (
                    i, delay_ms, out, log))
    assert not failures, '%d of %d runs failed:\n%s' % (
        len(failures), REPEATS, '\n'.join(failures))


@pytest.mark.slow
def test_third_signal_ends_the_process_at_once(tmp_path):
    """A third signal is the user insisting: the process ends at once, not cleanly."""
    log_path = tmp_path / 'node.log'
    with open(log_path, 'w') as log:
        process = subprocess.Popen([stability_node_executable()], stdout=log,
                                   stderr=subprocess.STDOUT)
    try:
        assert _wait_started(log_path, process), log_path.read_text()
        time.sleep(0.05)
        for _ in range(3):
            process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) in (0, 128 + signal.SIGINT), log_path.read_text()
        assert 'Traceback' not in log_path.read_text()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
