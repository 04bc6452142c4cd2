"""
``escooter-stability monitor``: the table (no ROS) and the live view of a node process.

The node runs as its own process (``stability_node``), the monitor as another
(the ``escooter-stability`` console script); this process feeds the speed.
Reference values: the analysis API in this process, and closed forms for the
frequency and damping ratio of an eigenvalue.
"""

import math
import os
import signal
import subprocess
import sys

from escooter_stability import analysis
from escooter_stability.commands.monitor import modes_rows
from escooter_stability.commands.monitor import render
from escooter_stability.commands.monitor import Snapshot
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ScooterParameters
import pytest
from support.cli_runner import default_sigint
from support.stability_client import eigen_pairs
from support.stability_client import same_eigenvalues
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient

MONITOR = os.path.join(os.path.dirname(sys.executable), 'escooter-stability')


def test_modes_rows_frequency_and_damping_ratio():
    """Frequency |Im| / 2 pi, damping -Re / |lambda|; a row per pair; no trivial zeros."""
    w = 2 * math.pi
    rows = modes_rows([('weave', complex(-1, w)), ('weave', complex(-1, -w)),
                       ('capsize', complex(0.5, 0)), ('castering', complex(-3, 0)),
                       ('trivial', 0j)])
    assert [r[0] for r in rows] == ['weave', 'capsize', 'castering']
    name, z, hz, zeta = rows[0]
    assert z == complex(-1, w) and hz == pytest.approx(1.0, rel=1e-15)
    assert zeta == pytest.approx(1 / math.sqrt(1 + w * w), rel=1e-15)
    assert rows[1][2:] == (0.0, -1.0) and rows[2][2:] == (0.0, 1.0)
    assert modes_rows([('trivial', 0j)], include_trivial=True)[0][3] is None


def test_render_without_results_says_so():
    text = render(Snapshot(), '/escooter_stability')
    assert 'speed          none yet' in text and '(no eigenvalues yet' in text


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    """Start a node at alpha = 0.1 (self-stable 4.56-9.18 m/s), feed it 5 m/s."""
    log_path = tmp_path_factory.mktemp('monitor') / 'stability_node.log'
    with open(log_path, 'w') as log:
        process = subprocess.Popen(
            [stability_node_executable(), '--ros-args', '-p', 'handlebar.inertia_scale:=0.1'],
            stdout=log, stderr=subprocess.STDOUT)
    client = StabilityClient(name='monitor_test_client')
    try:
        try:
            client.wait_for_services()
        except AssertionError:
            raise AssertionError('node not reachable:\n' + log_path.read_text())
        model = LinearizedModel(ScooterParameters(handlebar_inertia_scale=0.1))
        reference = analysis.eigenvalues(model, 5.0)
        client.drive(5.0, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues))
        client.wait_for_diagnostics(lambda s: s.level == b'\x00')
        yield client, model, reference
    finally:
        client.close()
        process.kill()
        process.wait(timeout=10)


@pytest.mark.slow
def test_once_prints_the_table_of_a_running_node(node):
    _, model, reference = node
    result = subprocess.run([MONITOR, 'monitor', '--once', '--timeout', '20'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    out = result.stdout
    assert 'speed          5.000000 m/s' in out, out
    assert 'verdict        SELF-STABLE' in out, out
    assert 'margin         %.6g 1/s' % reference.margin in out, out
    (lo, hi), = analysis.stability(model, 0.0, 10.0, 0.01).stable_ranges
    assert 'stable ranges  %.4f-%.4f m/s' % (lo, hi) in out, out
    table = out.split('damping\n', 1)[1].splitlines()
    expected = [(name, z) for name, z in zip(reference.modes, reference.eigenvalues)
                if z.imag >= 0 and name != 'trivial']
    assert len(table) == len(expected), out
    for line, (name, z) in zip(table, expected):
        cells = line.split()
        assert cells[0] == name, line
        assert float(cells[-2]) == pytest.approx(abs(z.imag) / (2 * math.pi), abs=1e-4)
        assert float(cells[-1]) == pytest.approx(-z.real / abs(z), abs=1e-4)


@pytest.mark.slow
def test_live_view_redraws_in_place_and_ends_cleanly_on_ctrl_c(node):
    monitor = subprocess.Popen([MONITOR, 'monitor'], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    try:
        seen = ''
        while 'SELF-STABLE' not in seen:
            char = monitor.stdout.read(1)
            assert char, 'the monitor ended early: ' + monitor.stderr.read()
            seen += char
        assert seen.startswith('\x1b[H\x1b[2J')  # cursor home, clear: redraw in place
        monitor.send_signal(signal.SIGINT)
        out, err = monitor.communicate(timeout=20)
    finally:
        if monitor.poll() is None:
            monitor.kill()
    assert monitor.returncode == 0, err
    assert 'Traceback' not in err, err


@pytest.mark.slow
def test_once_without_a_node_fails_with_a_reason():
    result = subprocess.run([MONITOR, 'monitor', '--once', '--node', '/nobody_here',
                             '--timeout', '1'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert 'no complete results from /nobody_here within 1 s' in result.stderr, result.stderr


@pytest.mark.parametrize('argv', [('--node', 'bad name'), ('--node', '/9lives'),
                                  ('--timeout', '-1'), ('--timeout', 'nan'),
                                  ('--rate', '0'), ('--rate', 'inf'), ('--stale', '-2')])
def test_defect7_defect14_bad_monitor_arguments_gave_a_traceback_or_were_accepted(
        capsys, argv):
    """A bad --node gave InvalidTopicNameException's traceback; bad numbers ran."""
    from escooter_stability.cli import main
    try:
        code = main(['monitor', '--once', '--timeout', '0.1'] + list(argv))
    except SystemExit as e:  # argparse's exit
        code = e.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert 'Traceback' not in err and 'expand_topic_name.c' not in err
    assert argv[0] in err.strip().splitlines()[-1], err


def test_defect13_the_monitor_never_noticed_the_node_was_gone():
    """After --stale seconds without diagnostics the view says STALE; a turn shows ~/turn."""
    snapshot = Snapshot()
    snapshot.status = (0, 'self-stable at the measured speed',
                       {'speed': '6.000000', 'turning': 'steady turn'})
    snapshot.status_time = 100.0
    snapshot.turn = {'lean': -0.2, 'steer': 0.01, 'steer_torque': 0.5, 'curvature': 0.05}
    fresh = render(snapshot, '/escooter_stability', stale=3.0, now=102.0)
    assert 'STALE' not in fresh
    assert ('steady turn    lean -0.2 rad, steer 0.01 rad, steer torque 0.5 N m, '
            'curvature 0.05 1/m') in fresh
    old = render(snapshot, '/escooter_stability', stale=3.0, now=111.5)
    assert 'STALE          no diagnostics from /escooter_stability for 12 s' in old
    snapshot.status[2]['turning'] = 'straight running'
    assert 'steady turn' not in render(snapshot, '/n', stale=3.0, now=101.0)
