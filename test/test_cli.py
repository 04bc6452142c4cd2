"""
The escooter-stability command line: JSON formats, exports, exit codes and messages.

Numbers are checked against the published benchmark (test/support/meijaard2007.py) and the
paper's ranges; formats against the documented ones.
"""

import csv
import json
import os
import subprocess
import sys

from escooter_stability.cli import main
import numpy as np
import pytest
from support import meijaard2007 as mj
from support.cli_runner import run, run_json  # (the linter files 'commands' as stdlib)
from support.fresh_interpreter import loaded_modules

V_W, V_C = mj.PUBLISHED['v_w'], mj.PUBLISHED['v_c']
STATES = ['x_b', 'phi_b', 'delta', 's', 'theta_SR', 'v_xb', 'omega_phi', 'omega_delta',
          'v_s', 'omega_theta_SR', 'y_b', 'psi_b', 'theta_R', 'theta_F']


def test_boundaries_json_of_the_benchmark_bicycle(capsys):
    doc = run_json(capsys, 'boundaries', '--preset', 'meijaard2007-bicycle',
                   '--speeds', '0:10:0.5', '--format', 'json')
    assert len(doc['stable_ranges']) == 1
    np.testing.assert_allclose(doc['stable_ranges'][0], [V_W, V_C], atol=1e-8)
    assert [sorted(b) for b in doc['boundaries']] == [['direction', 'mode', 'speed']] * 2
    assert [(b['mode'], b['direction']) for b in doc['boundaries']] == [
        ('weave', 'stabilizing'), ('capsize', 'destabilizing')]
    assert abs(doc['boundaries'][0]['speed'] - V_W) < 1e-8
    assert doc['units'] == {'speed': 'm/s'}


def test_boundaries_with_set_and_an_empty_result(capsys):
    doc = run_json(capsys, 'boundaries', '--set', 'handlebar.inertia_scale=0.1',
                   '--format', 'json')
    np.testing.assert_allclose(doc['stable_ranges'], [[4.56, 9.18]], atol=0.01)
    doc = run_json(capsys, 'boundaries', '--format', 'json')
    assert doc['stable_ranges'] == [] and doc['boundaries'] == []


def test_eigenvalues_json(capsys):
    doc = run_json(capsys, 'eigenvalues', '--preset', 'meijaard2007-bicycle', '--speed',
                   '5', '--format', 'json')
    assert doc['speed'] == 5.0
    assert len(doc['eigenvalues']) == len(doc['modes']) == len(doc['trivial']) == 10
    assert all(len(pair) == 2 for pair in doc['eigenvalues'])
    named = {}
    for (re, im), mode, trivial in zip(doc['eigenvalues'], doc['modes'], doc['trivial']):
        assert trivial == (mode == 'trivial')
        named.setdefault(mode, []).append(complex(re, im))
    assert len(named['trivial']) == 6 and all(z == 0 for z in named['trivial'])
    re, im = mj.PUBLISHED['weave'][5]
    np.testing.assert_allclose(sorted(z.imag for z in named['weave']), [-im, im], atol=1e-9)
    assert abs(named['capsize'][0] - mj.PUBLISHED['capsize'][5]) < 1e-9
    assert abs(named['castering'][0] - mj.PUBLISHED['castering'][5]) < 1e-9
    assert doc['is_stable'] is True


def test_jacobian_json_with_suspensions(capsys):
    doc = run_json(capsys, 'jacobian', '--preset', 'seat-exs-es2-full', '--speed', '3',
                   '--format', 'json')
    assert doc['speed'] == 3.0 and doc['states'] == STATES
    J = np.array(doc['matrix'])
    assert J.shape == (14, 14)
    # x_b' = v_xb, phi_b' = omega_phi: the kinematic rows of Eq. (55).
    assert J[0, STATES.index('v_xb')] == 1.0 and J[1, STATES.index('omega_phi')] == 1.0
    doc = run_json(capsys, 'jacobian', '--speed', '3', '--format', 'json')
    assert len(doc['states']) == 10 and np.array(doc['matrix']).shape == (10, 10)


def test_coefficients_json_gives_meijaard_matrices_of_the_bicycle(capsys):
    doc = run_json(capsys, 'coefficients', '--preset', 'meijaard2007-bicycle',
                   '--format', 'json')
    for name in ('M', 'C1', 'K0', 'K2'):
        np.testing.assert_allclose(doc['lean_steer'][name], mj.PUBLISHED[name], atol=1e-12)
    # Rigid: no suspension coefficients (rho_1-4, rho_15-22, gamma_8-9, gamma_11-12).
    assert 'rho_5' in doc['coefficients'] and 'rho_15' not in doc['coefficients']
    assert doc['reference']['theta_0'] == 0.0
    doc = run_json(capsys, 'coefficients', '--preset', 'seat-exs-es2-full', '--format',
                   'json')
    assert len(doc['coefficients']) == 34  # rho_1..rho_22, gamma_1..gamma_12


def test_sweep_exports_with_units(capsys, tmp_path):
    csv_path, json_path = tmp_path / 's.csv', tmp_path / 's.json'
    code, out, err = run(capsys, 'sweep', '--preset', 'meijaard2007-bicycle', '--speeds',
                         '0:10:0.01', '--csv', str(csv_path), '--json', str(json_path))
    assert code == 0, err
    assert '4.29' in out and '6.02' in out
    rows = list(csv.reader(open(csv_path)))
    assert rows[0][0] == 'speed [m/s]' and rows[0][-1] == 'margin [1/s]'
    assert 'weave_1 Re [1/s]' in rows[0] and 'capsize Im [1/s]' in rows[0]
    assert len(rows) == 1 + 1001
    row5 = dict(zip(rows[0], rows[501]))
    assert float(row5['speed [m/s]']) == 5.0
    assert abs(float(row5['castering Re [1/s]']) - mj.PUBLISHED['castering'][5]) < 1e-9
    doc = json.load(open(json_path))
    assert doc['units']['speed'] == 'm/s' and len(doc['speeds']) == 1001
    assert np.array(doc['eigenvalues']).shape == (1001, 10, 2)


def test_study_and_map_write_pngs_and_json(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    png, js = tmp_path / 'study.png', tmp_path / 'study.json'
    code, out, err = run(capsys, 'study', 'handlebar-inertia', '--speeds', '0:10:0.05',
                         '--plot', str(png), '--json', str(js))
    assert code == 0, err
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    curves = {c['label']: c for c in json.load(open(js))['curves']}
    np.testing.assert_allclose(curves['alpha = 0.1']['stable_ranges'], [[4.56, 9.18]],
                               atol=0.01)
    assert curves['alpha = 1']['stable_ranges'] == []
    assert 'study handlebar-inertia: 3/3' in err  # progress on stderr
    png = tmp_path / 'map.png'
    code, out, err = run(capsys, 'map', '--x', 'handlebar.inertia_scale=0.1:1:4', '--y',
                         'geometry.steer_axis_tilt=0.3,0.314159,0.33', '--speeds',
                         '0:10:0.05', '--plot', str(png), '--format', 'json')
    assert code == 0, err
    doc = json.loads(out)
    assert np.array(doc['lower'], dtype=float).shape == (3, 4)
    assert doc['units']['lower'] == 'm/s'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'map: 12/12' in err


@pytest.mark.parametrize('argv, message', [
    (['boundaries', '--set', 'no.such=1'], "unknown parameter 'no.such'"),
    (['boundaries', '--set', 'rear_body.mass=-1'], 'rear_body.mass must be'),
    (['boundaries', '--set', 'rear_body.mass=heavy'], "invalid value 'heavy'"),
    (['boundaries', '--set', 'rear_body.mass'], 'expects name=value'),
    (['boundaries', '--set', 'rear_body.inertia=[1, 2]'],
     'rear_body.inertia = [1, 2] kg m^2 is refused (2 numbers)'),
    (['boundaries', '--speeds', '5:5'], 'empty speed range'),
    (['sweep', '--speeds', '0:10:-1'], 'step must be positive'),
    (['sweep', '--speeds', '0:x'], '--speeds expects numbers'),
    (['eigenvalues', '--speed', 'nan'], 'speed must be finite'),
    (['study', 'no-such-study'], "unknown study 'no-such-study'"),
    (['map', '--x', 'handlebar.inertia_scale=0.1:1:3', '--y', 'no.such=1,2'],
     "unknown parameter 'no.such'"),
    (['jacobian', '--speed', 'inf'], 'speed must be finite'),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err.startswith('escooter-stability: error: ') and message in err
    assert err.count('\n') == 1 and 'Traceback' not in err


@pytest.mark.parametrize('argv', [
    ['boundaries', '--preset', 'no-such-preset'], ['eigenvalues'], ['frobnicate'], [],
    ['eigenvalues', '--speed', 'fast'],
])
def test_usage_errors_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert 'Traceback' not in capsys.readouterr().err


def test_unwritable_output_exits_1(capsys, tmp_path):
    code, out, err = run(capsys, 'sweep', '--csv', str(tmp_path / 'no' / 'dir' / 'x.csv'))
    assert code == 1 and 'cannot write' in err and err.count('\n') == 1


def test_console_script_runs_as_a_process():
    exe = os.path.join(os.path.dirname(sys.executable), 'escooter-stability')
    cmd = [exe] if os.path.exists(exe) else [sys.executable, '-m', 'escooter_stability.cli']
    ok = subprocess.run(cmd + ['boundaries', '--set', 'handlebar.inertia_scale=0.1',
                               '--format', 'json'], capture_output=True, text=True,
                        timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)['stable_ranges'][0][0] == pytest.approx(4.56, abs=0.01)
    bad = subprocess.run(cmd + ['boundaries', '--set', 'handlebar.inertia_scale=-2'],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and 'Traceback' not in bad.stderr
    assert bad.stderr.strip().count('\n') == 0


def test_the_core_and_the_cli_do_not_import_matplotlib():
    code = ('import escooter_stability.analysis, escooter_stability.cli; '
            'from escooter_stability.cli import main; '
            "main(['boundaries', '--format', 'json'])")
    assert 'matplotlib' not in loaded_modules(code)


def test_study_csv_and_set_apply_to_every_scenario(capsys, tmp_path):
    path = tmp_path / 'study.csv'
    doc = run_json(capsys, 'study', 'rider-inertia', '--set', 'gravity=9.81',
                   '--speeds', '0:10:0.1', '--csv', str(path), '--format', 'json',
                   '--quiet')
    assert all(c['changes']['gravity'] == 9.81 for c in doc['curves'])
    rows = list(csv.reader(open(path)))
    assert rows[0][:3] == ['panel', 'scenario', 'speed [m/s]']
    assert len(rows) == 1 + 4 * 101


def test_jacobian_json_has_the_input_matrix(capsys):
    from escooter_stability.model import LinearizedModel
    from escooter_stability.parameters import preset
    doc = run_json(capsys, 'jacobian', '--preset', 'seat-exs-es2-full', '--speed', '3',
                   '--format', 'json')
    assert doc['inputs'] == ['lean_torque', 'steer_torque']
    G = np.array(doc['input_matrix'])
    assert G.shape == (14, 2)
    np.testing.assert_array_equal(G, LinearizedModel(preset('seat-exs-es2-full'))
                                  .input_matrix())


@pytest.mark.parametrize('argv, where', [
    (('hands-free',), 'hands-free'),
    (('fall-risk', '--speeds', '3:5:1', '--kick', 'omega_phi', '--quiet'), 'fall-risk'),
    (('coefficients',), 'nonholonomic'),
])
def test_linear_tyres_where_they_are_not_built_are_refused(capsys, argv, where):
    """Exit 2 and one line naming tyres.model (or the missing form), never a result."""
    code, out, err = run(capsys, *argv, '--set', 'tyres.model=linear')
    lines = [line for line in err.splitlines() if line.startswith('escooter-stability')]
    assert code == 2 and out == '' and len(lines) == 1 and where in lines[0], err


@pytest.mark.parametrize('change', ['rear_tyre.shape_factor=2', 'front_tyre.curvature_factor=1.5',
                                    'rear_tyre.peak_friction=0'])
def test_a_magic_formula_that_does_not_saturate_is_refused_by_name(capsys, change):
    """Exit 2 and one line naming the coefficient; no simulation runs."""
    code, out, err = run(capsys, 'simulate', '--speed', '5', '--duration', '0.1', '--set',
                         'tyres.model=magic-formula', '--set', change)
    lines = [line for line in err.splitlines() if line.startswith('escooter-stability')]
    assert code == 2 and out == '' and len(lines) == 1, err
    assert change.split('=')[0] in lines[0]


def test_the_linear_analysis_of_a_magic_formula_is_its_slope_and_says_so(capsys):
    """The eigenvalues of a magic-formula set are the linear tyre's; stderr notes it."""
    code, linear, err = run(capsys, 'eigenvalues', '--speed', '6', '--format', 'json',
                            '--set', 'tyres.model=linear')
    assert code == 0 and 'magic-formula' not in err
    code, magic, err = run(capsys, 'eigenvalues', '--speed', '6', '--format', 'json',
                           '--set', 'tyres.model=magic-formula')
    assert code == 0 and magic == linear
    assert "tyres.model magic-formula: the linear analysis uses the formula's slope" in err
