"""``simulate --model nonlinear`` (the default): its additions to the linear output."""

import csv
import io

from escooter_stability.analysis import Impulse, simulate_linear, Step
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest

from support.cli_runner import run, run_json

COORDINATES = ('x_b', 'y_b', 'z_b', 'psi_b', 'phi_b', 'theta_b', 'delta', 's',
               'theta_SR', 'theta_R', 'theta_F', 'xi_R', 'xi_F', 'eta_R', 'eta_F')
ALPHA = ['--set', 'handlebar.inertia_scale=0.1']


def test_json_adds_coordinates_speed_energy_and_the_exact_linear_overlay(capsys):
    doc = run_json(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--dt', '0.05',
                   '--initial', 'omega_phi=0.2', '--input', 'steer_torque=step:0.5@0.1',
                   '--input', 'lean_torque=impulse:0.3@0.2', '--compare-linear',
                   '--format', 'json', *ALPHA)
    assert doc['model'] == 'nonlinear' and doc['speed'] == 6.0 and doc['fall'] is None
    assert len(doc['time']) == 11
    assert set(doc['coordinates']) == set(COORDINATES)
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    assert list(doc['states']) == list(model.states)
    assert doc['states']['omega_phi'][0] == pytest.approx(0.2)
    assert doc['forward_speed'][0] == pytest.approx(6.0)
    assert len(doc['energy']) == 11
    assert doc['inputs']['steer_torque'][:3] == [0.0, 0.0, 0.5]
    assert set(doc['contacts']) == {'rear_x', 'rear_y', 'front_x', 'front_y'}
    assert max(doc['residuals'].values()) < 1e-9
    ref = simulate_linear(model, 6.0, np.array(doc['time']), initial={'omega_phi': 0.2},
                          inputs={'steer_torque': Step(0.5, 0.1),
                                  'lean_torque': Impulse(0.3, 0.2)})
    for name in model.states:
        np.testing.assert_allclose(doc['linear']['states'][name], ref.state(name))
    # The impulse jumps the lean rate by as much in both models (to first order).
    k = doc['time'].index(0.2)
    jump = doc['states']['omega_phi'][k] - doc['states']['omega_phi'][k - 1]
    linear_jump = ref.state('omega_phi')[k] - ref.state('omega_phi')[k - 1]
    assert jump == pytest.approx(linear_jump, rel=0.05)


def test_csv_has_the_linear_columns_then_the_additions_and_the_inputs_last(capsys):
    code, out, err = run(capsys, 'simulate', '--speed', '5', '--duration', '0.1',
                         '--format', 'csv', '--input', 'motor_torque=step:1')
    assert code == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    header = rows[0]
    model = LinearizedModel(preset('seat-exs-es2'))
    header = [h.rsplit(' [', 1)[0] for h in header]  # the units: test_simulate_units
    assert header[:1 + model.size] == ['time'] + list(model.states)
    assert header[-3:] == ['lean_torque', 'steer_torque', 'motor_torque']
    for name in ('forward_speed', 'energy', 'rear_x', 'front_y', 'coordinates.z_b',
                 'coordinates.eta_F', 'normal_force.rear'):
        assert name in header, name
    assert float(rows[-1][header.index('motor_torque')]) == 1.0
    speed = [float(r[header.index('forward_speed')]) for r in rows[1:]]
    assert speed[-1] > speed[0]  # the motor accelerates


def test_speed_command_and_plot(capsys, tmp_path):
    png = tmp_path / 'sim.png'
    doc = run_json(capsys, 'simulate', '--speed', '5', '--duration', '1', '--dt', '0.1',
                   '--speed-command', '5.5', '--plot', str(png), '--format', 'json', *ALPHA)
    assert doc['inputs']['motor_torque'][0] > 0
    assert doc['forward_speed'][-1] > 5.05
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_speed_hold_ideal_holds_the_rear_wheel_rate_and_reports_its_torque(capsys):
    doc = run_json(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--dt', '0.05',
                   '--initial', 'omega_phi=0.3', '--speed-hold', 'ideal', '--format',
                   'json', *ALPHA)
    radius = preset('seat-exs-es2').rear_wheel_radius
    rate = np.diff(doc['coordinates']['theta_R']) / 0.05
    np.testing.assert_allclose(rate, 6.0 / radius, rtol=1e-9)
    assert 'v_xb' in doc['states'] and max(np.abs(doc['inputs']['motor_torque'])) > 0
    free = run_json(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--dt', '0.05',
                    '--initial', 'omega_phi=0.3', '--speed-hold', 'free', '--format',
                    'json', *ALPHA)
    assert free['inputs']['motor_torque'] == [0.0] * 11
    pi = run_json(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--dt', '0.05',
                  '--speed-hold', 'pi', '--input', 'steer_torque=step:0.3', '--format',
                  'json', *ALPHA)
    assert max(np.abs(pi['inputs']['motor_torque'])) > 0  # commands --speed


def test_a_fall_is_reported_not_raised(capsys):
    code, out, _ = run(capsys, 'simulate', '--speed', '3', '--duration', '5',
                       '--initial', 'omega_phi=0.5', '--fall-lean', '0.8')
    assert code == 0
    assert 'fell' in out.splitlines()[-1]


@pytest.mark.parametrize('argv,message', [
    (['--model', 'linear', '--speed-command', '5'], 'only with --model nonlinear'),
    (['--model', 'linear', '--compare-linear'], 'only with --model nonlinear'),
    (['--speed-command', '5', '--gains', '1'], 'KP,KI'),
    (['--gains', '1,2'], 'needs --speed-command'),
    (['--fall-lean', '2'], 'fall-lean'),
    (['--input', 'motor_torque=step:1', '--speed-command', '5'], 'speed controller'),
    (['--input', 'motor_torque=step:1', '--speed-hold', 'ideal'], 'ideal motor'),
    (['--speed-hold', 'ideal', '--speed-command', '5'], 'go with --speed-hold pi'),
    (['--speed-hold', 'ideal', '--initial', 'v_xb=0.1'], 'ideal motor'),
    (['--model', 'linear', '--speed-hold', 'ideal'], 'only with --model nonlinear'),
])
def test_bad_input_exits_2_with_a_reason(capsys, argv, message):
    code, out, err = run(capsys, 'simulate', '--speed', '5', *argv)
    assert code == 2 and message in err and out == ''
