"""escooter-stability study tyres: outputs, options and errors."""

import csv
import json

from escooter_stability.analysis.tyre_study import tyre_study
from escooter_stability.parameters import preset
import pytest

from support.cli_runner import run, run_json

SMALL = ['--cornering', '10,40', '--relaxation', '0,0.3', '--speeds', '0:10:0.05',
         '--quiet']
TRAIL = ['--set', 'rear_tyre.pneumatic_trail=0', '--set', 'front_tyre.pneumatic_trail=0']


def test_json_csv_and_plot_of_a_small_grid(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    paths = {k: str(tmp_path / f'tyres.{k}') for k in ('csv', 'json', 'png')}
    doc = run_json(capsys, 'study', 'tyres', *SMALL, *TRAIL, '--csv', paths['csv'],
                   '--json', paths['json'], '--plot', paths['png'], '--format', 'json')
    changes = {'rear_tyre.pneumatic_trail': 0, 'front_tyre.pneumatic_trail': 0}
    direct = tyre_study(preset('seat-exs-es2', **changes), [10.0, 40.0], [0.0, 0.3],
                        0.0, 10.0, 0.05)
    assert doc == {'study': 'tyres', 'preset': 'seat-exs-es2', 'changes': changes,
                   **direct.as_dict()}
    assert [s['label'] for s in doc['scenarios']] == [
        'alpha = 1, hoop', 'alpha = 1, torus', 'alpha = 0.1, hoop', 'alpha = 0.1, torus']
    with open(paths['json']) as f:
        assert json.load(f) == doc
    with open(paths['csv']) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 16
    assert [(float(r['cornering_coefficient [1/rad]']), float(r['relaxation_length [m]']))
            for r in rows[:4]] == [(10, 0), (40, 0), (10, 0.3), (40, 0.3)]
    hoop = rows[8:12]  # alpha = 0.1, hoop
    assert float(hoop[2]['wobble_speed [m/s]']) == direct.wobble_speed[2, 1, 0]
    assert float(hoop[2]['upper [m/s]']) == direct.upper[2, 1, 0]
    assert hoop[0]['wobble_speed [m/s]'] == '' and hoop[0]['valid'] == 'true'
    with open(paths['png'], 'rb') as f:
        assert f.read(8) == b'\x89PNG\r\n\x1a\n'


def test_text_names_the_scenarios_and_the_wobble(capsys):
    code, out, err = run(capsys, 'study', 'tyres', *SMALL, *TRAIL)
    assert code == 0, err
    assert 'alpha = 1, hoop: 0 of 4 cells self-stable; nonholonomic: none' in out
    assert 'alpha = 0.1, hoop: 4 of 4 cells self-stable; nonholonomic: 4.56' in out
    assert 'wobble in 1 of 4 cells, lowest 6.67' in out  # C_alpha = 10 /rad, sigma = 0.3 m


@pytest.mark.parametrize('argv, reason', [
    (['--relaxation=-0.1'], 'rear_tyre.relaxation_length'),
    (['--cornering', '0,10'], 'rear_tyre.cornering_coefficient'),
    (['--cornering', '[1,[2]]'], '--cornering expects numbers'),
    (['--stiffness', '1'], '--stiffness is an option of the arms and upper-body studies'),
    (['--cornering', '1:50:1000', '--relaxation', '0:0.3:1000'], 'give --allow-long'),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, reason):
    code, out, err = run(capsys, 'study', 'tyres', '--quiet', *argv)
    assert code == 2 and out == '' and reason in err and len(err.splitlines()) == 1, err


def test_tyre_options_are_refused_for_other_studies(capsys):
    code, out, err = run(capsys, 'study', 'arms', '--relaxation', '0.1')
    assert code == 2 and '--relaxation is an option of the tyres study only' in err


def test_a_base_without_steady_motion_gives_invalid_cells(capsys):
    """Springs that cannot carry the load: every cell invalid, with the reason, exit 0."""
    bad = ['--cornering', '15', '--relaxation', '0.1', '--quiet', '--set',
           'suspension.enabled=true', '--set', 'front_suspension.stiffness=10']
    doc = run_json(capsys, 'study', 'tyres', *bad, '--format', 'json')
    for scenario in doc['scenarios']:
        assert scenario['valid'] == [[False]] and scenario['nonholonomic_stable_ranges'] is None
        assert 'no equilibrium of the suspensions' in scenario['errors'][0]['reason']
    code, out, err = run(capsys, 'study', 'tyres', *bad)
    assert code == 0 and 'nonholonomic: invalid' in out and 'invalid in alpha = 1, hoop' in out
    assert 'no wobble' not in out
