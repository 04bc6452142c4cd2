"""
End-to-end tests of how the node starts and stops with the parameters it is given.

Each test starts its own ``stability_node`` process (console script) with
command-line parameters and drives it from the pytest process over loopback
DDS (:mod:`stability_client`).
"""

import signal
import time

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.parameters import ScooterParameters
import pytest
from support.stability_client import diagnostic_values
from support.stability_client import eigen_pairs
from support.stability_client import multiarray
from support.stability_client import same_eigenvalues
from support.stability_client import StabilityClient
from support.stability_client import start_node

pytestmark = pytest.mark.slow

ERROR, OK, WARN = b'\x02', b'\x00', b'\x01'


@pytest.fixture
def client():
    """Yield a StabilityClient; it is closed at teardown."""
    c = StabilityClient()
    yield c
    c.close()


def stop(process, sig, log_path):
    """Send ``sig``; assert exit code 0 and no traceback."""
    assert process.poll() is None, log_path.read_text()
    process.send_signal(sig)
    code = process.wait(timeout=30)
    output = log_path.read_text()
    assert code == 0, 'exit code %d after %s:\n%s' % (code, sig.name, output)
    assert 'Traceback' not in output, output


def test_invalid_model_at_start_is_an_error_state_until_fixed(
        start_process, client, tmp_path):
    """A physically invalid start value: ERROR diagnostics, no results; a fix recovers."""
    log = tmp_path / 'node.log'
    bad = '[0.42, 0.63, 0.23, -0.9]'
    process = start_node(start_process, log, '-p', 'handlebar.inertia:=%s' % bad,
                         '-p', 'rear_body.mass:=80')
    client.wait_for_services()
    status = client.wait_for_diagnostics(lambda s: s.level == ERROR)
    assert 'no valid model' in status.message and 'handlebar.inertia' in status.message, (
        status.message)
    values = client.get_parameters(['handlebar.inertia', 'rear_body.mass'])
    assert values == {'handlebar.inertia': (0.42, 0.63, 0.23, -0.9), 'rear_body.mass': 80.0}
    assert client.count('stable_speed_ranges') == 0
    deadline = time.monotonic() + 15.0
    while True:  # best effort: publish until the node has seen one
        client.publish_speed(5.0)
        try:
            client.wait_for_diagnostics(
                lambda s: s.level == ERROR
                and int(diagnostic_values(s)['dropped_no_model']) > 0, timeout=1.5)
            break
        except AssertionError:
            if time.monotonic() > deadline:
                raise
    assert client.count('eigenvalues') == 0
    response = client.call('sweep')
    assert not response.success and 'no valid model' in response.message, response
    # Another change that leaves the model invalid is refused with the reason.
    result = client.set_parameter('handlebar.inertia_scale', 0.5)
    assert not result.successful and 'handlebar.inertia' in result.reason, result.reason
    # Analysis settings can still change.
    assert client.set_parameter('sweep.v_max', 12.0).successful
    # The fix: the model comes up, ranges and results follow.
    result = client.set_parameter('handlebar.inertia', [0.42, 0.63, 0.23, -0.3])
    assert result.successful, result.reason
    model = LinearizedModel(ScooterParameters().updated({'rear_body.mass': 80.0}))
    expected = analysis.stability(model, 0.0, 12.0, 0.01).stable_ranges
    msg = client.wait_for_message('stable_speed_ranges')
    assert multiarray(msg)[0].shape == (len(expected), 2)
    reference = analysis.eigenvalues(model, 5.0)
    client.drive(5.0, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues))
    client.wait_for_diagnostics(lambda s: s.level == WARN)
    stop(process, signal.SIGINT, log)


def test_preset_at_start(start_process, client, tmp_path):
    """``-p preset:=meijaard2007-bicycle`` starts from the benchmark bicycle."""
    log = tmp_path / 'node.log'
    process = start_node(start_process, log, '-p', 'preset:=meijaard2007-bicycle')
    client.wait_for_services()
    msg = client.wait_for_message('stable_speed_ranges')
    (lo, hi), = multiarray(msg)[0]
    assert lo == pytest.approx(4.29238253634111, abs=1e-6)
    assert hi == pytest.approx(6.02426201538837, abs=1e-6)
    bicycle = preset('meijaard2007-bicycle')
    assert client.get_parameters(['rear_body.mass', 'front_wheel.inertia']) == {
        'rear_body.mass': bicycle.get('rear_body.mass'),
        'front_wheel.inertia': bicycle.get('front_wheel.inertia')}
    status = client.wait_for_diagnostics(lambda s: s.level == ERROR)
    assert 'no speed received' in status.message, status.message
    reference = analysis.eigenvalues(LinearizedModel(bicycle), 5.0)
    client.drive(5.0, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues))
    client.wait_for_diagnostics(lambda s: s.level == OK)
    stop(process, signal.SIGTERM, log)


@pytest.mark.parametrize('argument, reason', [
    ('rear_body.mass:=heavy', 'rear_body.mass'),
    ('preset:=unicycle', 'unknown preset'),
    ('sweep.step:=-1.0', 'sweep.step'),
])
def test_unusable_start_parameters_exit_2_with_a_reason(start_process, tmp_path, argument,
                                                        reason):
    """A wrong type, an unknown preset or bad analysis settings: exit code 2, one line."""
    log = tmp_path / 'node.log'
    process = start_node(start_process, log, '-p', argument)
    code = process.wait(timeout=30)
    output = log.read_text()
    assert code == 2, output
    assert 'cannot start' in output and reason in output, output
    assert 'Traceback' not in output, output
