"""``escooter-stability simulate``: options, JSON/CSV output, plots and bad input."""

import csv
import io
import json

from escooter_stability.cli import main
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.linalg import expm

COORDINATES = ('x_b', 'y_b', 'z_b', 'psi_b', 'phi_b', 'theta_b', 'delta', 's',
               'theta_SR', 'theta_R', 'theta_F', 'xi_R', 'xi_F', 'eta_R', 'eta_F')
ALPHA = ['--set', 'handlebar.inertia_scale=0.1']


def run(capsys, *argv):
    """Run the CLI; return (exit code, stdout, stderr)."""
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_has_states_all_coordinates_speed_energy_and_the_linear_overlay(capsys):
    code, out, _ = run(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--dt',
                       '0.05', '--initial', 'omega_phi=0.2', '--compare-linear',
                       '--format', 'json', *ALPHA)
    assert code == 0
    data = json.loads(out)
    assert data['model'] == 'nonlinear' and data['speed'] == 6.0 and data['fall'] is None
    assert len(data['time']) == 11
    assert set(data['coordinates']) == set(COORDINATES)
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    assert list(data['states']) == list(model.states)
    assert data['states']['omega_phi'][0] == pytest.approx(0.2)
    assert data['forward_speed'][0] == pytest.approx(6.0)
    assert len(data['energy']) == 11 and set(data['inputs']) == {
        'lean_torque', 'steer_torque', 'motor_torque'}
    # The overlay is exp(J t) X0 of the linearization.
    x0 = np.zeros(model.size)
    x0[model.states.index('omega_phi')] = 0.2
    expected = expm(model.jacobian(6.0) * 0.5) @ x0
    got = [data['linear']['states'][n][-1] for n in model.states]
    np.testing.assert_allclose(got, expected, atol=1e-12)
    # Small enough a kick for the two to be close, not equal.
    lean = np.array(data['states']['phi_b']) - np.array(data['linear']['states']['phi_b'])
    assert 0 < np.max(np.abs(lean)) < 1e-3


def test_csv_and_linear_model(capsys):
    code, out, _ = run(capsys, 'simulate', '--speed', '5', '--duration', '0.1', '--format',
                       'csv', '--input', 'steer_torque=pulse:1:0:0.05')
    assert code == 0
    rows = list(csv.reader(io.StringIO(out)))
    header = rows[0]
    for name in ('time', 'phi_b', 'omega_phi', 'forward_speed', 'energy', 'rear_x',
                 'front_y', 'steer_torque', 'coordinates.z_b', 'coordinates.eta_F'):
        assert name in header, name
    steer = [float(r[header.index('steer_torque')]) for r in rows[1:]]
    assert steer[0] == 1.0 and steer[-1] == 0.0
    code, out, _ = run(capsys, 'simulate', '--model', 'linear', '--speed', '5',
                       '--duration', '0.1', '--format', 'json', '--initial', 'phi_b=0.01')
    assert code == 0 and json.loads(out)['model'] == 'linear'


def test_speed_command_and_plot(capsys, tmp_path):
    png = tmp_path / 'sim.png'
    code, out, _ = run(capsys, 'simulate', '--speed', '5', '--duration', '1', '--dt',
                       '0.1', '--speed-command', '5.5', '--plot', str(png), '--format',
                       'json', *ALPHA)
    assert code == 0
    data = json.loads(out)
    assert data['inputs']['motor_torque'][0] > 0
    assert data['forward_speed'][-1] > 5.05
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_a_fall_is_reported_not_raised(capsys):
    code, out, _ = run(capsys, 'simulate', '--speed', '3', '--duration', '5',
                       '--initial', 'omega_phi=0.5', '--fall-lean', '0.8')
    assert code == 0
    assert 'fell' in out.splitlines()[-1]


@pytest.mark.parametrize('argv,message', [
    (['--initial', 'lean=1'], 'unknown state'),
    (['--initial', 'omega_phi'], 'STATE=VALUE'),
    (['--input', 'steer_torque=ramp:1'], 'step:A'),
    (['--input', 'brake=step:1'], 'unknown inputs'),
    (['--duration', '-1'], 'duration'),
    (['--speed-command', '5', '--gains', '1'], 'KP,KI'),
])
def test_bad_input_exits_2_with_a_reason(capsys, argv, message):
    code, _, err = run(capsys, 'simulate', '--speed', '5', *argv)
    assert code == 2
    assert message in err
