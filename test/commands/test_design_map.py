"""The ``map`` subcommand (commands/design_map.py): axes, refusals, long runs."""

from escooter_stability.analysis import stability
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import pytest

from support.cli_runner import run, run_json

Y = ['--y', 'rider.mass=60,80', '--speeds', '0:10:0.5']


@pytest.mark.parametrize('axis, message', [
    ('suspension.enabled=0:1:2', 'suspension.enabled is a switch'),
    ('rider.model=1,2', 'rider.model is text'),
    ('rear_body.com=0:1:2', 'rear_body.com is an array: vary one component'),
    ('rear_body.com[5]=0:1:2', 'rear_body.com has 2 components, no [5]'),
])
def test_defect_10_map_on_axes_it_cannot_vary(capsys, axis, message):
    code, out, err = run(capsys, 'map', '--x', axis, *Y)
    assert code == 2 and out == ''
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_defect_8_map_varies_one_component_of_a_vector(capsys):
    doc = run_json(capsys, 'map', '--x', 'rear_body.com[1]=0.9,1.0', *Y, '--format', 'json')
    assert doc['x']['name'] == 'rear_body.com[1]' and all(map(all, doc['valid']))
    # A cell equals the analysis of the set with that component changed.
    base = preset('seat-exs-es2', **{'rider.mass': 80})
    com = list(base.get('rear_body.com'))
    com[1] = 1.0
    want = stability(LinearizedModel(base.updated({'rear_body.com': com})), 0, 10, 0.5)
    width = sum(b - a for a, b in want.stable_ranges)
    assert doc['total_width'][1][1] == pytest.approx(width, abs=1e-9)
    # Two components of one vector on the two axes.
    doc = run_json(capsys, 'map', '--x', 'rear_body.com[1]=0.9,1.0', '--y',
                   'rear_body.com[0]=0.3,0.4', '--speeds', '0:10:0.5', '--format', 'json')
    assert all(map(all, doc['valid']))


def test_defect_10_map_names_the_reason_of_invalid_cells(capsys):
    code, out, err = run(capsys, 'map', '--x', 'rear_body.mass=-1,80', *Y)
    assert code == 0, err
    assert '2 invalid' in out and 'invalid, e.g. at rear_body.mass = -1' in out, out
    assert 'rear_body.mass = -1' in out.splitlines()[-1] and 'refused' in out, out


def test_defect_12_map_refuses_a_huge_grid_with_an_estimate(capsys):
    code, out, err = run(capsys, 'map', '--x', 'rider.mass=50:100:1000', '--y',
                         'rider.height=1.5:1.9:1000')
    assert code == 2 and out == ''
    assert '1000000 cells would take about' in err and '--allow-long' in err, err
