"""The ``simulate`` subcommand: formats, inputs and errors; numbers as the analysis."""

import csv
import io

from escooter_stability.analysis import Impulse, simulate_linear, Step
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest

from support.cli_runner import run, run_json


def test_json_equals_simulate_linear(capsys):
    doc = run_json(capsys, 'simulate', '--model', 'linear', '--preset', 'meijaard2007-bicycle',
                   '--speed', '5', '--duration', '2', '--dt', '0.1', '--initial',
                   'omega_phi=0.5', '--input', 'steer_torque=step:1.0', '--input',
                   'lean_torque=impulse:0.2@0.35', '--format', 'json')
    assert doc['speed'] == 5.0 and doc['model'] == 'linear'
    assert len(doc['time']) == 21 and doc['time'][-1] == 2.0
    model = LinearizedModel(preset('meijaard2007-bicycle'))
    ref = simulate_linear(model, 5.0, np.array(doc['time']), initial={'omega_phi': 0.5},
                          inputs={'steer_torque': Step(1.0),
                                  'lean_torque': Impulse(0.2, 0.35)})
    assert list(doc['states']) == list(model.states)
    for name in model.states:
        np.testing.assert_array_equal(doc['states'][name], ref.state(name))
    assert doc['inputs']['steer_torque'] == [1.0] * 21
    assert set(doc['units']) >= {'time', 'states', 'inputs'}


def test_csv_and_samples_file(capsys, tmp_path):
    path = tmp_path / 'torque.txt'
    path.write_text('\n'.join(['0.5'] * 11) + '\n')
    code, out, err = run(capsys, 'simulate', '--model', 'linear', '--speed', '6',
                         '--duration', '1', '--dt', '0.1', '--input',
                         f'steer_torque=samples:{path}', '--format', 'csv')
    assert code == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0][0] == 'time [s]'
    assert rows[0][-2:] == ['lean_torque [N m]', 'steer_torque [N m]']
    assert len(rows) == 12 and float(rows[-1][-1]) == 0.5


@pytest.mark.parametrize('argv, message', [
    (['--initial', 'omega_psi=1'], 'unknown state'),
    (['--initial', 'phi_b'], 'NAME=VALUE'),
    (['--input', 'steer_torque=ramp:1'], 'step:A'),
    (['--input', 'drive_torque=step:1'], 'unknown input'),
    (['--input', 'steer_torque=samples:/nonexistent/file'], 'cannot read'),
    (['--dt', '0'], 'positive'),
    (['--dt', '1e-9', '--duration', '10'], 'too many'),
])
def test_bad_input_exits_2_with_a_reason(capsys, argv, message):
    code, out, err = run(capsys, 'simulate', '--speed', '5', *argv)
    assert code == 2 and message in err and out == ''


def test_plot(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    path = tmp_path / 'response.png'
    code, _, err = run(capsys, 'simulate', '--speed', '6', '--input',
                       'steer_torque=step:0.1', '--plot', str(path))
    assert code == 0, err
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


# -- issue 25 -------------------------------------------------------------------------
@pytest.mark.parametrize('argv, message', [
    (['--initial', 'phi_b=1.1'], 'would start fallen'),
    (['--initial', 'phi_b=nan'], 'must be finite'),
    (['--input', 'steer_torque=step:nan'], 'amplitude must be finite'),
    (['--input', 'steer_torque=step:1@inf'], 'start time must be finite'),
    (['--input', 'lean_torque=impulse:inf'], 'amplitude must be finite'),
])
@pytest.mark.parametrize('model', ['nonlinear', 'linear'])
def test_defect_11_simulate_leaks_internal_errors(capsys, argv, message, model):
    if model == 'linear' and 'fallen' in message:
        return  # the linear model has no fall
    code, out, err = run(capsys, 'simulate', '--model', model, '--speed', '6',
                         '--duration', '0.2', *argv)
    assert code == 2 and out == '', err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert 'f(a) and f(b)' not in err and 'residual' not in err


@pytest.mark.parametrize('option', [['--drive', 'front'], ['--fall-lean', '1'],
                                    ['--drive', 'rear']])
def test_defect_20_nonlinear_options_silently_accepted_by_the_linear_model(capsys, option):
    code, out, err = run(capsys, 'simulate', '--model', 'linear', '--speed', '6',
                         '--duration', '0.2', *option)
    assert code == 2 and out == ''
    assert f'{option[0]}: only with --model nonlinear' in err, err


def test_defect_20_the_nonlinear_defaults_still_apply(capsys):
    doc = run_json(capsys, 'simulate', '--speed', '6', '--duration', '0.1', '--initial',
                   'phi_b=1.0', '--format', 'json')
    assert doc['fall'] is None  # 1.0 rad < pi/3, the default --fall-lean
    code, out, err = run(capsys, 'simulate', '--speed', '6', '--duration', '0.1',
                         '--initial', 'phi_b=1.0', '--fall-lean', '0.9')
    assert code == 2 and 'would start fallen' in err


def test_defect_30_simulate_text_and_csv_carry_units(capsys):
    code, out, err = run(capsys, 'simulate', '--model', 'linear', '--speed', '6',
                         '--duration', '0.2', '--initial', 'omega_phi=0.5')
    assert code == 0, err
    lines = {line.split()[0]: line for line in out.splitlines()[1:]}
    assert lines['phi_b'].count(' rad,') == 1 and lines['phi_b'].endswith(' rad')
    assert lines['omega_phi'].endswith(' rad/s')
    code, out, err = run(capsys, 'simulate', '--speed', '6', '--duration', '0.1',
                         '--format', 'csv')
    header = next(csv.reader(io.StringIO(out)))
    assert all(h.endswith(']') and ' [' in h for h in header), header
    for column in ('x_b [m]', 'phi_b [rad]', 'v_xb [m/s]', 'omega_delta [rad/s]',
                   'energy [J]', 'normal_force.rear [N]', 'coordinates.s [m]',
                   'motor_torque [N m]', 'rear_y [m]'):
        assert column in header, column


def test_defect_12_simulate_shows_progress_on_a_long_run(capsys, monkeypatch):
    from escooter_stability.commands import common
    clock = iter(float(t) for t in range(0, 10 ** 6, 3))  # every call 3 s later
    monkeypatch.setattr(common.time, 'monotonic', lambda: next(clock))
    code, out, err = run(capsys, 'simulate', '--speed', '6', '--duration', '0.5')
    assert code == 0
    lines = [line for line in err.splitlines() if line.startswith('simulate: ')]
    assert lines and lines[-1].startswith('simulate: 0.50/0.50 s simulated'), err
    assert 'left)' in err  # an estimate of the time left
    code, out, err = run(capsys, 'simulate', '--speed', '6', '--duration', '0.5', '--quiet')
    assert err == ''
