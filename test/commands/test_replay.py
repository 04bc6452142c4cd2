"""
``escooter-stability replay``: verdicts, summary, outputs and errors of a bag judged offline.

The bags are hand-made sequences written with ``rosbags`` directly
(``test/support/speed_bags.py``). The reference verdicts and margins are the
eigenvalues of the lateral block of the Jacobian computed here with numpy (the largest
real part; the e-scooter of the modified design, ``handlebar.inertia_scale`` = 0.1, is
self-stable between its weave and capsize speeds, found here by root finding); the
summary's times are those of the sequences, added by hand.
"""

import csv
import io
import json
import math

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.optimize import brentq
from support.cli_runner import run
from support.speed_bags import write_speed_bag

VEHICLE = ['--set', 'handlebar.inertia_scale=0.1']
MODEL = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
LATERAL = list(MODEL.lateral_indices)


def lateral_margin(v):
    """Return max Re of the lateral eigenvalues at ``v`` (numpy, not the package)."""
    return float(np.max(np.linalg.eigvals(MODEL.jacobian(v)[np.ix_(LATERAL, LATERAL)]).real))


WEAVE = brentq(lateral_margin, 3.0, 6.0)
CAPSIZE = brentq(lateral_margin, 7.0, 12.0)


def replay_json(capsys, bag, *args):
    code, out, err = run(capsys, 'replay', str(bag), '--format', 'json', '--quiet', *args)
    assert code == 0, err
    return json.loads(out), err


#: Speeds across the band: unstable below WEAVE, stable, unstable above CAPSIZE, and
#: two that the node drops (not finite).
SPEEDS = [2.0, 4.0, 5.0, 6.0, math.nan, 7.5, 9.0, 9.5, 11.0, math.inf, 6.0, 3.0]


@pytest.mark.parametrize('type_name,storage', [('Float64', 'mcap'),
                                               ('TwistStamped', 'sqlite3'),
                                               ('Odometry', 'mcap')])
def test_each_message_is_judged_as_the_eigenvalues_say(capsys, tmp_path, type_name,
                                                       storage):
    bag = write_speed_bag(tmp_path / 'ride', type_name,
                          [(0.1 * k, v) for k, v in enumerate(SPEEDS)], storage=storage)
    doc, _ = replay_json(capsys, bag, *VEHICLE)
    line = doc['timeline']
    assert doc['type'] == type_name and doc['topic'] == '/speed'
    assert len(line['time']) == len(SPEEDS)
    np.testing.assert_allclose(line['time'], [0.1 * k for k in range(len(SPEEDS))],
                               rtol=0, atol=1e-12)
    for k, v in enumerate(SPEEDS):
        if not math.isfinite(v):
            assert line['verdict'][k] == 'dropped' and line['margin'][k] is None
            continue
        ref = lateral_margin(v)
        assert line['speed'][k] == v
        assert line['verdict'][k] == ('stable' if ref < 0 else 'unstable'), v
        assert line['margin'][k] == pytest.approx(ref, abs=1e-9)
        assert line['motion'][k] == 'straight'
        nearest = min((WEAVE, CAPSIZE), key=lambda b: abs(b - v))
        assert line['nearest_boundary'][k] == pytest.approx(nearest, abs=1e-6)
        assert line['boundary_distance'][k] == pytest.approx(v - nearest, abs=1e-6)
    assert line['dominant_mode'][0] == 'weave' and line['dominant_mode'][8] == 'capsize'
    s = doc['summary']
    assert (s['messages'], s['answered'], s['dropped']) == (12, 10, 2)
    assert s['stable_speed_ranges'] == [[pytest.approx(WEAVE, abs=1e-6),
                                         pytest.approx(CAPSIZE, abs=1e-6)]]


def test_the_summary_adds_the_time_outside_the_range(capsys, tmp_path):
    # 0-1 s unstable (3 m/s), 1-3 s stable, 3-4.5 s unstable (the NaN at 4 s keeps the
    # verdict), 4.5-5 s stable, 5-6 s unstable: 1 + 1.5 + 1 = 3.5 s, longest 1.5 s.
    samples = [(0.0, 3.0), (1.0, 6.0), (2.0, 6.5), (3.0, 2.0), (4.0, math.nan),
               (4.5, 6.0), (5.0, 10.0), (6.0, 10.0)]
    doc, _ = replay_json(capsys, write_speed_bag(tmp_path / 'ride', 'Float64', samples),
                         *VEHICLE)
    s = doc['summary']
    assert s['duration'] == pytest.approx(6.0)
    assert s['time_unstable'] == pytest.approx(3.5)
    assert s['fraction_unstable'] == pytest.approx(3.5 / 6.0)
    assert s['longest_unstable'] == {'start': pytest.approx(3.0), 'end': pytest.approx(4.5),
                                     'duration': pytest.approx(1.5)}
    code, out, err = run(capsys, 'replay', str(tmp_path / 'ride'), '--quiet', *VEHICLE)
    assert code == 0, err
    assert 'time outside the self-stable range: 3.500 s (58.3 %)' in out
    assert 'longest such stretch: 1.500 s (from 3.000 s to 4.500 s)' in out


def test_csv_parquet_and_plot_hold_the_same_timeline(capsys, tmp_path):
    bag = write_speed_bag(tmp_path / 'ride', 'TwistStamped',
                          [(0.05 * k, 3.0 + 0.5 * k) for k in range(12)])
    doc, _ = replay_json(capsys, bag, *VEHICLE, '--out', str(tmp_path / 't.csv'),
                         '--plot', str(tmp_path / 'ride.png'))
    rows = list(csv.reader(io.StringIO((tmp_path / 't.csv').read_text())))
    assert rows[0][:5] == ['time [s]', 'speed [m/s]', 'yaw_rate [rad/s]', 'verdict',
                           'margin [1/s]']
    assert [float(r[4]) for r in rows[1:]] == doc['timeline']['margin']
    assert (tmp_path / 'ride.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    code, _, err = run(capsys, 'replay', str(bag), '--quiet', *VEHICLE, '--out',
                       str(tmp_path / 't.parquet'))
    assert code == 0, err
    import pandas as pd
    frame = pd.read_parquet(tmp_path / 't.parquet')
    assert list(frame['margin']) == doc['timeline']['margin']
    assert list(frame['verdict']) == doc['timeline']['verdict']


def test_params_file_is_the_nodes_yaml(capsys, tmp_path):
    bag = write_speed_bag(tmp_path / 'ride', 'Float64', [(0.0, 6.0), (0.1, 3.0)])
    params = tmp_path / 'params.yaml'
    params.write_text('escooter_stability:\n  ros__parameters:\n    preset: seat-exs-es2\n'
                      '    handlebar.inertia_scale: 0.1\n')
    by_file, _ = replay_json(capsys, bag, '--params-file', str(params))
    by_set, _ = replay_json(capsys, bag, *VEHICLE)
    assert by_file['timeline'] == by_set['timeline']
    assert by_file['timeline']['verdict'] == ['stable', 'unstable']
    plain, _ = replay_json(capsys, bag)
    assert plain['timeline']['verdict'] == ['unstable', 'unstable']  # ES2 as built


def test_topic_and_type_choice(capsys, tmp_path):
    bag = write_speed_bag(tmp_path / 'two', 'Float64', [(0.0, 6.0)],
                          extra_topics=[('/odom', 'Odometry')])
    code, _, err = run(capsys, 'replay', str(bag), '--quiet')
    assert code == 2 and 'choose one with --topic' in err and len(err.splitlines()) == 1
    doc, _ = replay_json(capsys, bag, '--topic', 'odom')
    assert doc['topic'] == '/odom' and doc['type'] == 'Odometry'
    doc, _ = replay_json(capsys, bag, '--type', 'Float64')
    assert doc['topic'] == '/speed'


@pytest.mark.parametrize('case', ['missing', 'no topic', 'wrong type', 'corrupt', 'empty dir',
                                  'corrupt sqlite'])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, case):
    bag = write_speed_bag(tmp_path / 'ride', 'Float64', [(0.0, 6.0)])
    args = [str(bag)]
    if case == 'missing':
        args = [str(tmp_path / 'nope')]
    elif case == 'no topic':
        args += ['--topic', '/wheel_speed']
    elif case == 'wrong type':
        args += ['--topic', '/speed', '--type', 'Odometry']
    elif case == 'corrupt':
        (tmp_path / 'junk').mkdir()
        (tmp_path / 'junk' / 'junk_0.mcap').write_bytes(b'not an mcap file at all' * 10)
        args = [str(tmp_path / 'junk')]
    elif case == 'empty dir':
        (tmp_path / 'empty').mkdir()
        args = [str(tmp_path / 'empty')]
    else:
        db = write_speed_bag(tmp_path / 'db', 'Float64', [(0.0, 6.0)], storage='sqlite3')
        for f in db.iterdir():
            if f.suffix == '.db3':
                f.write_bytes(b'garbage' * 100)
        args = [str(db)]
    code, out, err = run(capsys, 'replay', *args, '--quiet')
    assert code == 2, (out, err)
    assert len(err.splitlines()) == 1 and err.startswith('escooter-stability: error: '), err
    assert 'Traceback' not in err


def test_a_bag_cut_off_mid_write_is_read_to_its_last_complete_message(capsys, tmp_path):
    samples = [(0.01 * k, 3.0 + 0.004 * k) for k in range(800)]
    whole = write_speed_bag(tmp_path / 'whole', 'TwistStamped', samples)
    full, _ = replay_json(capsys, whole, *VEHICLE)
    data = next(whole.glob('*.mcap')).read_bytes()
    cut = tmp_path / 'cut'
    cut.mkdir()
    (cut / 'cut_0.mcap').write_bytes(data[:len(data) // 2])  # no footer, no metadata.yaml
    doc, err = replay_json(capsys, cut, *VEHICLE)
    assert 'warning' in err and 'cut off mid-write' in err
    n = len(doc['timeline']['time'])
    assert 300 < n < 800  # about half the messages are complete
    for key in ('time', 'speed', 'margin', 'verdict'):
        assert doc['timeline'][key] == full['timeline'][key][:n]
