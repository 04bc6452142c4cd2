"""
The turn table (turning/table.py) and the node's judge (turning/monitor.py).

Lookups off the grid agree with exactly solved turns (``TurnSolver.turn``) within the
error the table states; right turns mirror left ones; outside the table, or below the
curvature threshold, the judge answers None (straight running).
"""

import threading

from escooter_stability.parameters import ParameterError
from escooter_stability.ros.core.stability_config import Config, node_specs
from escooter_stability.turning import TurnError
from escooter_stability.turning.monitor import TurnMonitor
from escooter_stability.turning.table import TurnTable
import numpy as np
import pytest
from support.turn_cases import solver


@pytest.fixture(scope='module')
def table():
    return TurnTable(solver('bicycle'), [4.0, 4.5, 5.0, 5.5, 6.0], max_acceleration=4.0,
                     acceleration_points=9, check_every=1)


def test_lookups_agree_with_exact_turns_within_the_stated_error(table):
    s = solver('bicycle')
    assert set(table.error) == {'lean', 'steer', 'steer_torque', 'margin', 'eigenvalues'}
    assert 0 < table.error['lean'] < 0.01 and table.error['margin'] < 0.2
    rng = np.random.default_rng(3)
    for _ in range(3):
        v, a = rng.uniform(4.0, 6.0), rng.uniform(0.3, 3.8)
        got, exact = table.lookup(v, a / v ** 2), s.turn(v, curvature=a / v ** 2)
        for name in ('lean', 'steer', 'steer_torque', 'margin'):
            assert abs(getattr(got, name) - getattr(exact, name)) <= 2 * table.error[name]
        assert got.modes == exact.modes


def test_right_turns_are_mirror_images_and_outside_is_none(table):
    left, right = table.lookup(5.2, 0.05), table.lookup(5.2, -0.05)
    assert right.lean == -left.lean and right.steer == -left.steer
    assert right.steer_torque == -left.steer_torque
    np.testing.assert_array_equal(right.eigenvalues, left.eigenvalues)
    assert table.lookup(3.0, 0.05) is None           # below the table's speeds
    assert table.lookup(5.0, 4.5 / 25) is None       # beyond its lateral acceleration
    assert table.lookup(float('nan'), 0.1) is None
    with pytest.raises(TurnError):
        TurnTable(solver('bicycle'), [5.0])


def _config(**changes):
    values = {s.name: s.default for s in node_specs()}
    values.update({'speed.message_type': 'Odometry', 'sweep.v_max': 5.0,
                   'turning.min_speed': 4.0, 'turning.speed_step': 1.0})
    values.update(changes)
    return Config(values)


class _State:
    parameters = solver('bicycle').parameters


def test_the_judge_builds_at_the_first_turn_and_falls_back_to_straight():
    monitor, done = TurnMonitor(), threading.Event()
    config = _config()
    assert config.turn_speeds() == [4.0, 5.0]
    monitor.rebuild(_State(), config, done.set)
    assert monitor.status == 'waiting for the first turn'
    assert monitor.judge(_State(), config, 4.5, 0.001) is None   # straight: no build
    assert monitor.status == 'waiting for the first turn'
    assert monitor.judge(_State(), config, 4.5, 0.3) is None     # starts the build
    assert monitor.status == 'building the turn table'
    assert done.wait(120) and monitor.status == 'ready'
    turn = monitor.judge(_State(), config, 4.5, 0.3)
    assert turn.curvature == pytest.approx(0.3 / 4.5) and monitor.last == 'steady turn'
    assert monitor.judge(_State(), config, 4.5, 0.001) is None
    assert 'below turning.min_curvature' in monitor.last
    assert monitor.judge(_State(), config, 4.5, None) is None
    assert monitor.judge(_State(), _config(**{'turning.enabled': False}), 4.5, 0.3) is None
    keys = dict(monitor.diagnostics(4.5, 0.3))
    assert keys['curvature'] == '%.6g' % (0.3 / 4.5) and 'turn_table_error_margin' in keys


def test_turn_parameters_are_checked():
    assert _config(**{'turning.min_speed': 6.0}).turn_key() is None   # no table speeds
    with pytest.raises(ParameterError):
        _config(**{'turning.speed_step': 0.0})
    assert _config(**{'speed.message_type': 'TwistStamped'}).turn_key() is None


def test_a_newer_model_cancels_the_build_under_way():
    monitor, done = TurnMonitor(), threading.Event()
    config = _config()
    monitor.rebuild(_State(), config, done.set)
    monitor.judge(_State(), config, 4.5, 0.3)
    assert monitor.status == 'building the turn table'
    monitor.rebuild(_State(), config, None)     # before the first build is through
    assert monitor.status == 'waiting for the first turn' and monitor.table is None
    assert not done.wait(3.0)                   # the cancelled build never finishes
    assert monitor.table is None
