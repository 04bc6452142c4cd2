"""``slalom`` and ``limit-cycle``: the JSON contract and the one-line errors."""

import math

import pytest

from support.cli_runner import run, run_json


def test_slalom_json(capsys):
    doc = run_json(capsys, 'slalom', '--preset', 'meijaard2007-bicycle', '--speed', '5',
                   '--steer-torque', 'sine:0.2:1', '--format', 'json')
    assert doc['period'] == 1.0 and doc['speed'] == 5.0 and doc['is_stable'] is True
    assert set(doc['amplitudes']) == {'lean', 'steer', 'yaw', 'lateral'}
    assert doc['residual'] <= 1e-10 and doc['closure'] <= 1e-9
    assert len(doc['multipliers']) == len(doc['trivial']) == len(doc['exponents']) == 9
    assert doc['trivial'][4:] == ['x_b', 'y_b', 'psi_b', 'theta_R', 'theta_F']
    for (re, im), (er, ei), modulus in zip(doc['multipliers'], doc['exponents'],
                                           doc['moduli']):
        assert math.hypot(re, im) == pytest.approx(modulus)
        assert er == pytest.approx(math.log(modulus) / doc['period'], abs=1e-12)
    assert set(doc['initial_state']) == {'phi_b', 'delta', 'omega_phi', 'omega_delta'}


@pytest.mark.parametrize('argv,message', [
    (['slalom', '--speed', '5'], 'needs --steer-torque'),
    (['slalom', '--speed', '5', '--steer-torque', 'sine:1'], 'sine:AMPLITUDE:FREQUENCY'),
    (['slalom', '--speed', '5', '--steer-torque', 'sine:1:0'], 'frequency > 0'),
    (['slalom', '--speed', '5', '--steer-torque', 'sine:1:1', '--lean-torque',
      'sine:1:2'], 'same frequency'),
    (['slalom', '--speed', '-5', '--steer-torque', 'sine:1:1'], '--speed must be > 0'),
    (['limit-cycle', '--amplitudes', '0.02,0.01'], 'increasing'),
    (['limit-cycle', '--from', 'capsize'], 'no Hopf point'),
])
def test_bad_input_exits_2_with_a_reason(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and message in err and out == '' and len(err.splitlines()) == 1
