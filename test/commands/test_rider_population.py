"""escooter-stability study rider-population: outputs, grid option and errors."""

import csv
import json

from escooter_stability.analysis.rider_population import rider_population
import pytest

from support.cli_runner import run, run_json


def test_json_csv_and_plot_of_a_small_grid(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    paths = {k: str(tmp_path / f'rp.{k}') for k in ('csv', 'json', 'png')}
    doc = run_json(capsys, 'study', 'rider-population', '--grid', '2x2', '--speeds',
                   '0:12:0.1', '--csv', paths['csv'], '--json', paths['json'], '--plot',
                   paths['png'], '--format', 'json', '--quiet')
    direct = rider_population([50.0, 110.0], [1.5, 1.95], 0.0, 12.0, 0.1)
    assert doc['study'] == 'rider-population'
    assert doc['base_changes'] == {'rider.model': 'yeadon', 'handlebar.inertia_scale': 0.1}
    assert doc == {**direct.as_dict(), 'study': 'rider-population',
                   'base_preset': 'seat-exs-es2', 'base_changes': doc['base_changes']}
    with open(paths['json']) as f:
        assert json.load(f) == doc
    with open(paths['csv']) as f:
        rows = list(csv.DictReader(f))
    assert [(float(r['rider.mass']), float(r['rider.height'])) for r in rows] == [
        (50.0, 1.5), (110.0, 1.5), (50.0, 1.95), (110.0, 1.95)]
    assert float(rows[0]['lower [m/s]']) == direct.lower[0, 0]
    with open(paths['png'], 'rb') as f:
        assert f.read(8) == b'\x89PNG\r\n\x1a\n'


def test_text_and_set_apply_on_top(capsys):
    code, out, err = run(capsys, 'study', 'rider-population', '--grid', '2x1', '--speeds',
                         '0:10:0.5', '--set', 'handlebar.inertia_scale=1', '--quiet')
    assert code == 0, err
    assert '1 statures x 2 masses' in out and '0 of 2 masses self-stable' in out


@pytest.mark.parametrize('argv, reason', [
    (['--grid', '20'], '--grid expects MxH'),
    (['--grid', '0x3'], '--grid expects MxH'),
    (['--set', 'rider.feet_x=0.9'], 'off the deck'),
])
def test_bad_input_exits_2(capsys, argv, reason):
    code, out, err = run(capsys, 'study', 'rider-population', '--quiet', *argv)
    assert code == 2 and reason in err and len(err.splitlines()) == 1


def test_defect_12_a_huge_grid_is_refused_with_an_estimate(capsys):
    from support.cli_runner import run
    code, out, err = run(capsys, 'study', 'rider-population', '--grid', '2000x2000')
    assert code == 2 and out == ''
    assert '4000000 cells would take about' in err and ' h here' in err, err
    code, out, err = run(capsys, 'study', 'steer-axis-tilt', '--allow-long')
    assert code == 2 and 'rider-population, arms, upper-body and tyres studies only' in err
