"""The ``modes`` subcommand: its JSON against the published benchmark, its plot."""

import math

import pytest
from support import meijaard2007 as mj
from support.cli_runner import run, run_json


def test_modes_json_of_the_benchmark_bicycle(capsys):
    doc = run_json(capsys, 'modes', '--preset', 'meijaard2007-bicycle', '--speed', '5',
                   '--format', 'json')
    assert doc['speed'] == 5.0
    assert [m['name'] for m in doc['modes']] == ['weave', 'capsize', 'castering']
    weave = doc['modes'][0]
    re, im = mj.PUBLISHED['weave'][5]
    assert weave['eigenvalue'] == pytest.approx([re, im], abs=1e-10)
    assert weave['frequency_hz'] == pytest.approx(im / (2 * math.pi), rel=1e-10)
    assert doc['modes'][1]['eigenvalue'] == pytest.approx([mj.PUBLISHED['capsize'][5], 0],
                                                          abs=1e-10)
    assert len(weave['shape']) == 10 and all(len(z) == 2 for z in weave['shape'].values())
    assert set(doc['units']) >= {'speed', 'eigenvalue', 'frequency_hz', 'shape'}


def test_modes_text_plot_and_bad_speed(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    path = tmp_path / 'modes.png'
    code, out, _ = run(capsys, 'modes', '--preset', 'seat-exs-es2-full', '--speed', '6',
                       '--plot', str(path))
    assert code == 0 and 'front_suspension' in out
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    code, _, err = run(capsys, 'modes', '--speed', 'nan')
    assert code == 2 and 'finite' in err
