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


def test_defect_24_modes_text_normalises_lean_steer_and_yaw_with_units(capsys):
    code, out, err = run(capsys, 'modes', '--speed', '6', '--set',
                         'handlebar.inertia_scale=0.1')
    assert code == 0, err
    blocks, current = {}, None
    for line in out.splitlines()[1:]:
        if not line.startswith(' '):
            current = line.split()[0]
            blocks[current] = []
        else:
            blocks[current].append(line.split())
    assert set(blocks) >= {'weave', 'capsize', 'castering'}
    for name, rows in blocks.items():
        assert [r[0] for r in rows] == ['phi_b', 'delta', 'psi_b'], rows
        assert all(r[1] == '[rad]' for r in rows)
        amplitudes = [float(r[2].rstrip(',')) for r in rows]
        assert max(amplitudes) == 1.0 and min(amplitudes) >= 0, (name, amplitudes)
    # The capsize mode of this vehicle is mostly yaw: yaw 1, lean about 0.72.
    assert [float(r[2].rstrip(',')) for r in blocks['capsize']][2] == 1.0
