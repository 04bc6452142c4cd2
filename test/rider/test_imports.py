"""yeadon is imported only where a yeadon rider is built, never by the node or CLI at large."""

import subprocess
import sys

import pytest

CHECK = """
import sys
import escooter_stability.analysis, escooter_stability.cli, escooter_stability.model
import escooter_stability.parameters, escooter_stability.rider
import escooter_stability.ros.stability_node
from escooter_stability.cli import main
assert main(['boundaries', '--speeds', '0:10:1', '--format', 'json']) == 0
loaded = sorted(m for m in sys.modules if m.split('.')[0] == 'yeadon')
assert not loaded, loaded
{more}
"""


def run(more=''):
    return subprocess.run([sys.executable, '-c', CHECK.format(more=more)],
                          capture_output=True, text=True, timeout=120)


def test_runtime_does_not_import_yeadon():
    done = run()
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize('more', [
    # The check above can fail: building a yeadon rider does import it.
    'from escooter_stability.rider import human\n'
    'human.scaled_human("", 0.0, 0.0)\n'
    'assert "yeadon" not in sys.modules'])
def test_the_check_sees_a_yeadon_import(more):
    done = run(more)
    assert done.returncode != 0 and 'AssertionError' in done.stderr
