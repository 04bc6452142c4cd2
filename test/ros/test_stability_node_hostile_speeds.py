"""
Hostile speeds against the node over DDS (issue 25, defect 1 and its done-when).

One node process with ``handlebar.inertia_scale:=0.1`` (the issue's setting) and a
reliable speed subscription (so no message is lost and every counter is exact). Its
first answer at 3 m/s, before any other input, is a fresh node's answer. Then each
hostile speed is published: NaN, +-inf, +-1e300, the issue's 1e80 and 1e100, -0,
negative speeds, and the values just above, at and just below the bound
``speed.max`` (``analysis.MAX_SPEED``). After each, the answer at 3 m/s must equal
the fresh one bit for bit: the eigenvalues with their mode labels, the verdict, the
margin, the Jacobian, and the diagnostics values. On main, 1e80 m/s put castering's
eigenvalue in the capsize slot from then on.
"""

import math
import subprocess
import time

from escooter_stability import analysis
import pytest
from support.stability_client import diagnostic_values
from support.stability_client import multiarray
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient

pytestmark = pytest.mark.slow

BOUND = analysis.MAX_SPEED
VALID = 3.0
#: (speed, the counter that refuses it, or None when it is answered).
HOSTILE = [
    (math.nan, 'dropped_non_finite'), (math.inf, 'dropped_non_finite'),
    (-math.inf, 'dropped_non_finite'), (1e300, 'dropped_out_of_range'),
    (-1e300, 'dropped_out_of_range'), (1.0e80, 'dropped_out_of_range'),
    (1.0e100, 'dropped_out_of_range'), (-5.0, 'dropped_out_of_range'),
    (-1e-300, 'dropped_out_of_range'), (math.nextafter(BOUND, math.inf),
                                        'dropped_out_of_range'),
    (BOUND, None), (math.nextafter(BOUND, 0.0), None), (-0.0, None), (1e-300, None),
]
#: Diagnostics values that describe the answer (the counters and the turn table's
#: build time are the node's history, not the answer).
ANSWER_KEYS = ('speed', 'stable_speed_ranges', 'weave_speed', 'capsize_speed', 'states',
               'stability_margin', 'is_stable', 'dominant_unstable_mode', 'model_error',
               'turning')
OUTPUTS = ('eigenvalues', 'is_stable', 'stability_margin', 'jacobian')


@pytest.fixture(scope='module')
def client(tmp_path_factory):
    """Start the node (inertia scale 0.1, reliable speeds) and connect a client."""
    log_path = tmp_path_factory.mktemp('hostile') / 'node.log'
    log = open(log_path, 'w')
    process = subprocess.Popen(
        [stability_node_executable(), '--ros-args', '-p', 'handlebar.inertia_scale:=0.1',
         '-p', 'speed.reliability:=reliable'], stdout=log, stderr=subprocess.STDOUT)
    log.close()
    c = StabilityClient()
    try:
        c.wait_for_services()
        yield c
        assert process.poll() is None, log_path.read_text()
    except AssertionError:
        raise AssertionError('node output:\n' + log_path.read_text())
    finally:
        c.close()
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)


def answer(client, publisher, v):
    """Publish ``v``; return its answer: {output: (data tuple, dimension labels)}."""
    start = {topic: client.count(topic) for topic in OUTPUTS}
    publisher.publish(client.speed_message(v))
    out = {}
    for topic in OUTPUTS:
        msg = client.wait_for_message(topic, after=start[topic])
        if topic in ('eigenvalues', 'jacobian'):
            out[topic] = (tuple(msg.data), multiarray(msg)[1])
        else:
            out[topic] = msg.data
    return out


def diagnostics(client, predicate):
    """Return the diagnostics values of the next status (1 Hz) meeting ``predicate``."""
    status = client.wait_for_diagnostics(lambda s: predicate(diagnostic_values(s)),
                                         after=client.count('diagnostics'))
    return diagnostic_values(status)


def test_after_any_hostile_speed_the_next_answer_is_a_fresh_nodes(client):
    """Defect 1: no speed, refused or answered, changes what later answers say."""
    publisher = client.speed_publisher()
    fresh = answer(client, publisher, VALID)
    fresh_zero = answer(client, publisher, 0.0)
    answer(client, publisher, VALID)
    fresh_diagnostics = diagnostics(client, lambda kv: kv['speed'] == '%.6f' % VALID)
    expected = {'dropped_non_finite': 0, 'dropped_out_of_range': 0}
    for v, counter in HOSTILE:
        if counter is None:
            got = answer(client, publisher, v)
            if v == 0.0:
                assert got == fresh_zero, v  # -0 is answered as 0
        else:
            expected[counter] += 1
            publisher.publish(client.speed_message(v))
        after = answer(client, publisher, VALID)
        assert after == fresh, 'the answer at %g m/s changed after %r m/s' % (VALID, v)
        kv = diagnostics(client, lambda kv: kv['speed'] == '%.6f' % VALID)
        assert {k: kv.get(k) for k in ANSWER_KEYS} == \
            {k: fresh_diagnostics.get(k) for k in ANSWER_KEYS}, v
    kv = diagnostics(client, lambda kv: int(kv['dropped_out_of_range'])
                     >= expected['dropped_out_of_range'])
    assert {k: int(kv[k]) for k in expected} == expected, kv
    assert kv['dropped_unusable'] == '0' and kv['internal_errors'] == '0', kv
    # The labels: castering is the most negative real eigenvalue, in its slot.
    data, labels = fresh['eigenvalues']
    assert 'castering' in labels[0], labels


def test_speed_max_lower_than_the_bound_refuses_above_it(client):
    """Defect 1: ``speed.max`` is the node's bound; above it a speed is refused, counted."""
    publisher = client.speed_publisher()
    fresh = answer(client, publisher, VALID)
    assert client.set_parameter('speed.max', 20.0).successful
    before = diagnostics(client, lambda kv: True)
    publisher.publish(client.speed_message(20.5))
    assert answer(client, publisher, VALID) == fresh
    kv = diagnostics(client, lambda kv: int(kv['dropped_out_of_range'])
                     > int(before['dropped_out_of_range']))
    assert int(kv['dropped_out_of_range']) == int(before['dropped_out_of_range']) + 1
    result = client.set_parameter('speed.max', BOUND * 2)
    assert not result.successful and 'speed.max' in result.reason, result.reason
    assert client.set_parameter('speed.max', BOUND).successful
    time.sleep(0.1)
