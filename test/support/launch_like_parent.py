"""
A stand-in for ``ros2 launch`` when a user presses Ctrl-C (used by test_node_shutdown).

Usage: ``python launch_like_parent.py SIGNAL DELAY_MS LOG -- COMMAND...``

It starts COMMAND as its child, in its own process group (the test makes
that group with ``start_new_session``), with the child's output in LOG. When
the group gets SIGINT, as from a terminal's Ctrl-C, the child gets it too;
this parent then waits DELAY_MS and forwards SIGNAL to the child, as launch
forwards SIGINT (and later SIGTERM) to its processes on shutdown. It prints
the child's exit code and exits 0.
"""

import signal
import subprocess
import sys
import time


def main(argv):
    """Run the child, forward one signal on SIGINT, print the child's exit code."""
    forward = getattr(signal, argv[1])
    delay = float(argv[2]) / 1000.0
    log_path = argv[3]
    command = argv[argv.index('--') + 1:]
    forwarded = []

    def on_sigint(signum, frame):
        if not forwarded:
            forwarded.append(True)
            time.sleep(delay)
            child.send_signal(forward)

    signal.signal(signal.SIGINT, on_sigint)
    with open(log_path, 'w') as log:
        child = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        code = child.wait()
    print('child exit code %d' % code, flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
