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
    assert rows[0][0] == 'time [s]' and rows[0][-2:] == ['lean_torque [N m]',
                                                     'steer_torque [N m]']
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
