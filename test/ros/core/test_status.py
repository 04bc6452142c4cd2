"""
What the nodes report about themselves, without ROS (:mod:`escooter_stability.ros.core.status`).

The expected texts are the diagnostics of ``docs/ros.md`` ("Topics", ``/diagnostics``)
written out; the inputs are plain stand-ins, not the node's objects.
"""

import os
import re
from types import SimpleNamespace

from escooter_stability.ros.core import status as ns
import pytest
from support.paths import PACKAGE_ROOT

with open(os.path.join(PACKAGE_ROOT, 'docs', 'ros.md'), encoding='utf-8') as f:
    ROS_DOCS = f.read()


def test_the_counters_are_the_documented_ones_and_start_at_zero():
    row = next(line for line in ROS_DOCS.splitlines()
               if line.startswith('| `/diagnostics`'))
    listed = re.findall(r'`(\w+)`', row[row.index('the counters'):row.index('(speeds read')])
    assert set(ns.COUNTERS) == set(listed) and len(ns.COUNTERS) == 10
    assert ns.new_counts() == {name: 0 for name in listed}
    a, b = ns.new_counts(), ns.new_counts()
    a['sweeps'] += 1
    assert b['sweeps'] == 0


def test_ranges_and_speeds_as_text():
    assert ns.format_ranges([]) == 'none'
    assert ns.format_ranges([(4.29238253634111, 6.02426201538837)]) == '4.2924-6.0243 m/s'
    assert ns.format_ranges([(1, 2), (3.5, 4.25)]) == '1.0000-2.0000 m/s, 3.5000-4.2500 m/s'
    assert ns.format_speed(None) == 'none'
    assert ns.format_speed(5) == '5.000000'
    assert ns.format_speed(-0.1234567) == '-0.123457'


def status(**changes):
    """Return stability_status of a healthy node at a stable speed, with ``changes``."""
    kw = {'model_error': None, 'has_model': True, 'subscription_error': None,
          'subscribed': True, 'topic': '/speed', 'speed': 5.0, 'speed_age': 0.5,
          'timeout': 0.0, 'margin': -0.3, 'result': SimpleNamespace(dominant_mode='capsize')}
    kw.update(changes)
    return ns.stability_status(**kw)


def test_status_reports_the_first_problem_first():
    assert status() == ('OK', 'self-stable at the measured speed')
    assert status(margin=0.2, result=SimpleNamespace(dominant_mode='weave')) == (
        'WARN', 'not self-stable at the measured speed (weave mode unstable)')
    # margin 0 is not self-stable (the eigenvalue is on the imaginary axis)
    assert status(margin=0.0)[0] == 'WARN'
    assert status(timeout=0.4) == ('ERROR', 'speed is stale (older than 0.4 s)')
    assert status(timeout=0.5) == status()  # exactly the timeout is not stale yet
    assert status(speed=None, speed_age=None) == (
        'ERROR', 'no speed received yet on /speed')
    assert status(subscribed=False, subscription_error='no such type', speed=None) == (
        'ERROR', 'no speed subscription: no such type')
    assert status(has_model=False, model_error='mass must be positive', subscribed=False) \
        == ('ERROR', 'no valid model: mass must be positive')


def test_values_list_the_state_in_order_and_the_counters_sorted():
    analysis = SimpleNamespace(
        ranges=[(4.5, 9.25)], model=SimpleNamespace(size=10),
        stability=SimpleNamespace(weave_speed=4.5, capsize_speed=None))
    result = SimpleNamespace(margin=-0.001234567, is_stable=True, dominant_mode='capsize')
    counts = {'sweeps': 2, 'dropped_unusable': 1}
    values = ns.stability_values(5.5, 'seat-exs-es2', analysis, result,
                                 [('turning', 'straight running')], '', counts)
    assert values == [
        ('speed', '5.500000'), ('preset', 'seat-exs-es2'),
        ('stable_speed_ranges', '4.5000-9.2500 m/s'), ('weave_speed', '4.500000'),
        ('capsize_speed', 'none'), ('states', '10'), ('stability_margin', '-0.00123457'),
        ('is_stable', 'true'), ('dominant_unstable_mode', 'none'),
        ('turning', 'straight running'), ('model_error', ''),
        ('dropped_unusable', '1'), ('sweeps', '2')]
    unstable = SimpleNamespace(margin=0.5, is_stable=False, dominant_mode='weave')
    keyed = dict(ns.stability_values(3.0, 'p', analysis, unstable, [], None, {}))
    assert keyed['is_stable'] == 'false' and keyed['dominant_unstable_mode'] == 'weave'


def test_values_without_a_model_or_a_speed():
    values = ns.stability_values(None, 'p', None, None, [], 'no model', {'sweeps': 0})
    assert values == [('speed', 'none'), ('preset', 'p'), ('stable_speed_ranges', 'unknown'),
                      ('model_error', 'no model'), ('sweeps', '0')]
    result = SimpleNamespace(margin=-1.0, is_stable=True, dominant_mode='weave')
    keys = [k for k, _ in ns.stability_values(None, 'p', None, result, [], '', {})]
    assert 'stability_margin' not in keys


def test_simulator_status_and_values():
    assert ns.simulator_status(None, 0.01, 0.05) == ('OK', 'real time')
    assert ns.simulator_status('', 0.05, 0.05) == ('OK', 'real time')
    assert ns.simulator_status(None, 0.0512, 0.05) == (
        'WARN', 'not keeping up with real time: 0.051 s behind')
    assert ns.simulator_status('lean 1.2 rad', 2.0, 0.05) == (
        'ERROR', 'lean 1.2 rad; call ~/reset')
    values = ns.simulator_values(1.23456, 0.00012, 5.0, None, ('u1', 'u2'),
                                 {'steps': 7, 'resyncs': 0})
    assert values == [('sim_time', '1.235'), ('lag', '0.0001'), ('speed_command', '5'),
                      ('fallen', 'false'), ('independent_speeds', 'u1 u2'),
                      ('steps', '7'), ('resyncs', '0')]
    assert dict(ns.simulator_values(0, 0, 0.5, 'fell', (), {}))['fallen'] == 'true'


def test_throttle_lets_one_event_per_key_and_period_through():
    throttle = ns.Throttle(5.0)
    assert throttle.due('a', 100.0)
    assert not throttle.due('a', 104.9)
    assert throttle.due('b', 104.9)  # keys are independent
    assert throttle.due('a', 105.0)
    assert not throttle.due('a', 109.0)
    assert throttle.due('a', 110.0)


@pytest.mark.parametrize('period', [0.0, 1.0])
def test_the_first_event_always_passes(period):
    assert ns.Throttle(period).due('x', -1e9)


def test_counters_count_every_event_and_warn_once_per_key_and_period():
    warned, now = [], [100.0]
    counters = ns.Counters(warned.append, 5.0, clock=lambda: now[0])
    assert counters.counts == {name: 0 for name in ns.COUNTERS}
    counters.count('dropped_non_finite', 'non-finite speed nan dropped')
    now[0] = 104.9
    counters.count('dropped_non_finite', 'non-finite speed inf dropped')
    counters.count('dropped_out_of_range', 'speed 99 m/s dropped')
    now[0] = 105.0
    counters.count('dropped_non_finite', 'non-finite speed -inf dropped')
    assert counters.counts['dropped_non_finite'] == 3
    assert counters.counts['dropped_out_of_range'] == 1
    assert warned == ['non-finite speed nan dropped (1 so far)',
                      'speed 99 m/s dropped (1 so far)',
                      'non-finite speed -inf dropped (3 so far)']
    warned.clear()
    counters.internal_error('_on_speed', RuntimeError('boom'))
    counters.internal_error('_on_sweep', RuntimeError('bang'))  # another place: warned
    counters.internal_error('_on_speed', RuntimeError('again'))  # throttled
    counters.refused('sweep.step = -1.0 m/s is refused')
    assert counters.counts['internal_errors'] == 3 and counters.counts['parameters_refused'] == 1
    assert warned == ["unexpected error in _on_speed: RuntimeError('boom')",
                      "unexpected error in _on_sweep: RuntimeError('bang')",
                      'parameter update refused: sweep.step = -1.0 m/s is refused']


def test_the_log_lines_at_start_and_after_an_update():
    assert ns.start_text('0.1.0', 'seat-exs-es2', False, [(4.5601, 9.1799)], '/speed',
                         'TwistStamped') == (
        'escooter_stability 0.1.0 started: preset seat-exs-es2, rigid; stable speed ranges '
        '4.5601-9.1799 m/s; speed from /speed (TwistStamped)')
    assert ns.start_text('0.1.0', 'p', True, None, '/odom', 'Odometry') == (
        'escooter_stability 0.1.0 started: preset p, suspensions; stable speed ranges '
        'unknown; speed from /odom (Odometry)')
    assert ns.start_text('0.1.0', 'p', True, [], '/s', 'Float64').count('ranges none;') == 1
    assert ns.update_text({'rear_body.mass', 'gravity'}, []) == (
        'parameters updated (gravity, rear_body.mass); stable speed ranges: none')
    assert ns.update_text({'a', 'b', 'c', 'd', 'e'}, [(1.0, 2.0)]) == (
        'parameters updated (5 parameters); stable speed ranges: 1.0000-2.0000 m/s')
