"""The ``sensitivity`` subcommand: its JSON as the analysis, the table and the chart."""

from escooter_stability.analysis import sensitivities
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import pytest

from support.cli_runner import run, run_json


def test_json_is_the_analysis(capsys):
    doc = run_json(capsys, 'sensitivity', '--preset', 'meijaard2007-bicycle', '--format',
                   'json')
    ref = sensitivities(LinearizedModel(preset('meijaard2007-bicycle'))).as_dict()
    assert doc == ref
    first = doc['boundaries'][0]
    assert set(first) == {'speed', 'mode', 'direction', 'kind', 'sensitivities'}
    assert set(first['sensitivities']['rear_body.inertia[3]']) == {'derivative',
                                                                   'elasticity'}
    assert set(doc['units']) >= {'speed', 'derivative', 'elasticity'}


def test_table_chart_and_bad_input(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    path = tmp_path / 'sensitivity.png'
    code, out, err = run(capsys, 'sensitivity', '--set', 'handlebar.inertia_scale=0.1',
                         '--plot', str(path), '--top', '3')
    assert code == 0, err
    assert 'widens:' in out and 'geometry.wheelbase' in out
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    code, _, err = run(capsys, 'sensitivity', '--set', 'rear_body.mass=-1')
    assert code == 2 and 'rear_body.mass' in err


def test_linear_tyres_are_ranked_with_the_rest(capsys):
    """tyres.model linear: the tyre coefficients are in the JSON and the table."""
    changes = ['--set', 'handlebar.inertia_scale=0.1', '--set', 'tyres.model=linear']
    doc = run_json(capsys, 'sensitivity', *changes, '--format', 'json')
    p = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1, 'tyres.model': 'linear'})
    assert doc == sensitivities(LinearizedModel(p)).as_dict()
    ranked = [r['parameter'] for r in doc['ranking']]
    for wheel in ('rear', 'front'):
        for name in ('cornering_coefficient', 'camber_coefficient', 'relaxation_length',
                     'pneumatic_trail'):
            assert f'{wheel}_tyre.{name}' in ranked
    code, out, err = run(capsys, 'sensitivity', *changes, '--top', '4')
    assert code == 0 and 'front_tyre.pneumatic_trail' in out, err
