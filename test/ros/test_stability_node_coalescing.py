"""
Fresh answers at sensor rates: the node answers the newest speed, never an older one.

A node process gets a flood of 10,000 distinct speeds in about a second from
this process. Each ``~/eigenvalues`` answer is matched to the speed it
answers by content (the eigenvalues of each speed, computed in this process).
The answers must come in the order of the speeds, the last speed must be
answered within 10 ms of the end of the flood, and the diagnostics must count
the superseded speeds. An answer's time is when DDS delivered it to this
process (the message info's ``received_timestamp``), so a backlog in this
process' own Python callbacks does not count against the node.
"""

import subprocess
import threading
import time

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ScooterParameters
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray
from support.stability_client import diagnostic_values
from support.stability_client import LATCHED
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient

pytestmark = pytest.mark.slow

COUNT = 10000
SPEEDS = 1.0 + 0.0005 * np.arange(COUNT)


def key(values):
    """Return a hashable key of the (re, im) pairs of the physical eigenvalues."""
    return tuple(np.round(np.asarray(values, dtype=float)[:8], 7))


@pytest.fixture(scope='module')
def client(tmp_path_factory):
    """Start a node; return a client connected to it."""
    log_path = tmp_path_factory.mktemp('coalescing') / 'stability_node.log'
    with open(log_path, 'w') as log:
        process = subprocess.Popen([stability_node_executable()], stdout=log,
                                   stderr=subprocess.STDOUT)
    c = StabilityClient(name='coalescing_client')
    try:
        try:
            c.wait_for_services()
        except AssertionError:
            raise AssertionError('node not reachable:\n' + log_path.read_text())
        yield c
    finally:
        c.close()
        process.kill()
        process.wait(timeout=10)


def test_flood_is_answered_freshly_and_in_order(client):
    """10,000 speeds in about 1 s: in-order answers, the last one within 10 ms."""
    model = LinearizedModel(ScooterParameters())
    index = {}
    for k, v in enumerate(SPEEDS):
        e = analysis.eigenvalues(model, float(v)).eigenvalues
        index.setdefault(key(np.column_stack([e.real, e.imag]).ravel()), k)
    assert len(index) == COUNT  # every speed has answers of its own
    answers = []
    got_last = threading.Event()

    def record(msg, info):
        k = index.get(key(msg.data))
        answers.append((info['received_timestamp'], k))
        if k == COUNT - 1:
            got_last.set()
    client.node.create_subscription(Float64MultiArray, '/escooter_stability/eigenvalues',
                                    record, LATCHED)
    publisher = client.speed_publisher(qos=10)
    client.drive(0.5, lambda m: True)  # the subscription is matched and answering
    before = diagnostic_values(client.wait_for_diagnostics(
        lambda s: diagnostic_values(s)['speed'] == '0.500000'))
    before_diag = client.count('diagnostics')
    time.sleep(0.2)
    start = len(answers)
    message = client.speed_message(0.0)
    began = time.monotonic()
    for k, v in enumerate(SPEEDS):
        message.twist.linear.x = float(v)
        publisher.publish(message)
        if k % 100 == 99 and k < COUNT - 1:  # about 10,000 speeds per second
            ahead = began + (k + 1) / COUNT - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
    ended_ns = time.time_ns()  # the last speed is sent (system clock, as DDS stamps)
    ended = time.monotonic()
    assert got_last.wait(10.0), 'the last speed got no answer'
    flood = answers[start:]
    order = [k for _, k in flood]
    assert all(k is not None for k in order), 'an answer matches no speed'
    assert order == sorted(set(order)), 'an answer came out of order or twice'
    assert order[-1] == COUNT - 1
    assert 0.5 < ended - began < 3.0, ended - began
    lag_ms = (flood[-1][0] - ended_ns) * 1e-6
    assert lag_ms < 10.0, 'the last speed was answered %.1f ms after the flood ended' % lag_ms
    status = client.wait_for_diagnostics(
        lambda s: diagnostic_values(s)['speed'] == '%.6f' % SPEEDS[-1], after=before_diag)
    kv = diagnostic_values(status)
    read = int(kv['speed_messages']) - int(before['speed_messages'])
    superseded = int(kv['speeds_superseded']) - int(before['speeds_superseded'])
    # Best effort: DDS may lose some of the flood; what the node read is either
    # answered (each answer at most once, len(order) of them seen here) or superseded.
    assert len(order) <= read <= COUNT, (read, kv)
    assert 0 < superseded <= read - len(order), (superseded, read, len(order))
    assert kv['model_error'] == '', kv


def test_max_rate_caps_the_answers_and_still_answers_the_last_speed(client):
    """publish.max_rate = 20 Hz: at most 20 answers/s of a 1 kHz input; the last is answered."""
    model = LinearizedModel(ScooterParameters())
    speeds = 2.0 + 0.001 * np.arange(1000)
    index = {}
    for k, v in enumerate(speeds):
        e = analysis.eigenvalues(model, float(v)).eigenvalues
        index.setdefault(key(np.column_stack([e.real, e.imag]).ravel()), k)
    answers = []

    def record(msg, info):
        answers.append((info['received_timestamp'], index.get(key(msg.data))))
    client.node.create_subscription(Float64MultiArray, '/escooter_stability/eigenvalues',
                                    record, LATCHED)
    assert client.set_parameter('publish.max_rate', 20.0).successful
    try:
        publisher = client.speed_publisher(qos=10)
        time.sleep(0.3)
        start = len(answers)
        message = client.speed_message(0.0)
        began_ns = time.time_ns()
        began = time.monotonic()
        for k, v in enumerate(speeds):
            message.twist.linear.x = float(v)
            publisher.publish(message)
            ahead = began + (k + 1) / 1000.0 - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
        ended_ns = time.time_ns()
        client.wait_until(lambda: any(k == len(speeds) - 1 for _, k in answers[start:]), 5.0,
                          'the answer to the last speed')
        flood = [(t, k) for t, k in answers[start:] if k is not None]
        order = [k for _, k in flood]
        assert order == sorted(set(order)), 'out of order'
        during = [t for t, _ in flood if t <= ended_ns]
        seconds = (ended_ns - began_ns) * 1e-9
        assert len(during) <= 20 * seconds + 2, (len(during), seconds)
        assert len(during) >= 10 * seconds, (len(during), seconds)  # it does answer
        assert (flood[-1][0] - ended_ns) * 1e-9 < 0.2  # held for at most ~1/20 s
    finally:
        assert client.set_parameter('publish.max_rate', 0.0).successful
