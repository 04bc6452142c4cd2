"""
``replay`` gives the verdicts the live node gave, over DDS, message by message.

One stability node runs as its own process (the ES2 of the modified design,
``handlebar.inertia_scale`` = 0.1, Odometry on ``odom``), and a test client records
every answer it publishes (``~/stability_margin``, ``~/is_stable``):

1. a hand-made Odometry sequence (across the self-stable band, steady turns among
   straight running, a NaN the node drops), published one message at a time once the
   node's turn table is ready, and also written to a bag with ``rosbags``: replay's
   margins equal the node's, message for message, bit for bit (a small turn table,
   4-7 m/s, so that it is built in seconds);
2. a simulated ride: the simulator node drives the stability node (4 m/s, then a
   6 m/s command on ``cmd_vel``, through the weave speed) and records it
   (``record.path``); every answer the node gave is one of replay's answers to the
   recorded messages (the node may coalesce a backlog, so it answers a subset), with
   the same verdict, and the ride has both verdicts.
"""

import json
import math
import signal
import subprocess
import time

from geometry_msgs.msg import Twist
import pytest
from support.cli_runner import run
from support.speed_bags import write_speed_bag
from support.stability_client import StabilityClient, start_node

from .test_simulator_node import simulator_executable

VEHICLE = ['-p', 'handlebar.inertia_scale:=0.1']
TABLE = ['-p', 'sweep.v_max:=7.0', '-p', 'turning.min_speed:=4.0',
         '-p', 'turning.speed_step:=1.0']
#: (speed, yaw rate): straight, turns, a curvature below turning.min_curvature, a speed
#: above the table (straight), a NaN.
SPEEDS = [(3.0, 0.0), (4.5, 0.0), (5.0, 0.5), (6.0, 0.3), (math.nan, 0.0), (6.5, -0.4),
          (5.5, 0.01), (9.0, 0.5), (2.0, 0.0), (6.5, 0.0), (4.2, 0.6)]


def replay(capsys, bag, *args):
    sets = ['handlebar.inertia_scale=0.1', 'sweep.v_max=7.0', 'turning.min_speed=4.0',
            'turning.speed_step=1.0']
    code, out, err = run(capsys, 'replay', str(bag), '--format', 'json', '--quiet',
                         *[x for s in sets for x in ('--set', s)], *args)
    assert code == 0, err
    return json.loads(out)


def mark(client):
    """Return the numbers of answers so far (margins, verdicts)."""
    return client.count('stability_margin'), client.count('is_stable')


def answers(client, start):
    """Return [(margin, is_stable)] the node published since ``start`` (:func:`mark`)."""
    with client._cond:
        margins = [m.data for _, m in client.messages['stability_margin'][start[0]:]]
        stable = [m.data for _, m in client.messages['is_stable'][start[1]:]]
    return list(zip(margins, stable))


def answered(client, start, n):
    """Return whether the node published ``n`` answers (margin and verdict) since ``start``."""
    return len(answers(client, start)) >= n


@pytest.mark.slow
def test_replay_gives_the_live_nodes_verdicts(tmp_path, start_process, capsys):
    node_log = tmp_path / 'stability.log'
    node = start_node(start_process, node_log, *VEHICLE, *TABLE, '-p', 'speed.topic:=odom',
                      '-p', 'speed.message_type:=Odometry')
    client = StabilityClient()
    sim = None
    try:
        # 1. A hand-made sequence, one message at a time.
        publisher = client.speed_publisher('Odometry', '/odom')
        # A turn until the node answers with one: its table is ready (and both ends
        # have matched, before which a message can be lost).
        turn = client.speed_message(5.0, 'Odometry')
        turn.twist.twist.angular.z = 0.5
        deadline = time.monotonic() + 120
        while client.count('turn') == 0:
            assert time.monotonic() < deadline, 'no steady turn: ' + node_log.read_text()
            publisher.publish(turn)
            time.sleep(0.2)
        time.sleep(0.3)
        live = []
        for v, yaw in SPEEDS:
            before = mark(client)
            msg = client.speed_message(v, 'Odometry')
            msg.twist.twist.angular.z = yaw
            publisher.publish(msg)
            if math.isfinite(v):
                client.wait_until(lambda: answered(client, before, 1), 20,
                                  'the answer to %r' % v)
                live.append(answers(client, before)[0])
        bag = write_speed_bag(tmp_path / 'hand', 'Odometry',
                              [(0.1 * k, v, yaw) for k, (v, yaw) in enumerate(SPEEDS)],
                              topic='/odom')
        doc = replay(capsys, bag)
        line = doc['timeline']
        offline = [(m, verdict == 'stable') for m, verdict in zip(line['margin'],
                                                                  line['verdict'])
                   if verdict != 'dropped']
        assert offline == live
        assert line['verdict'][4] == 'dropped'  # the NaN
        assert {s for _, s in live} == {True, False}
        assert line['motion'] == ['straight', 'straight', 'turn', 'turn', '', 'turn',
                                  'straight', 'straight', 'straight', 'straight', 'turn']

        # 2. A simulated ride, recorded by the simulator.
        client.node.destroy_publisher(publisher)
        ride = tmp_path / 'ride'
        start = mark(client)
        sim_log = tmp_path / 'simulator.log'
        with open(sim_log, 'w') as log:
            sim = start_process([simulator_executable(), '--ros-args', *VEHICLE,
                                 '-p', 'initial_speed:=4.0', '-p', 'record.path:=%s' % ride],
                                stdout=log, stderr=subprocess.STDOUT)
        client.wait_until(lambda: answered(client, start, 20), 60,
                          lambda: 'answers to the odometry; simulator output:\n'
                          + sim_log.read_text())
        cmd_vel = client.node.create_publisher(Twist, '/cmd_vel', 10)
        command = Twist()
        command.linear.x = 6.0
        deadline = time.monotonic() + 30
        while not any(s for _, s in answers(client, start)):
            assert time.monotonic() < deadline, 'no self-stable answer after the command'
            cmd_vel.publish(command)
            time.sleep(0.2)
        time.sleep(1.0)
        sim.send_signal(signal.SIGINT)
        assert sim.wait(timeout=30) == 0, sim_log.read_text()
        time.sleep(0.5)
        ridden = answers(client, start)
    finally:
        client.close()
    node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) == 0, node_log.read_text()

    assert 'recorded' in sim_log.read_text()
    doc = replay(capsys, ride)
    assert doc['topic'] == 'odom' and doc['warning'] is None
    line = doc['timeline']
    assert set(line['motion']) == {'straight'}
    offline = {m: verdict == 'stable' for m, verdict in zip(line['margin'], line['verdict'])}
    assert len(ridden) >= 30
    missing = [(m, s) for m, s in ridden if m not in offline]
    assert not missing, "%d of %d live answers not among replay's" % (
        len(missing), len(ridden))
    assert all(offline[m] == s for m, s in ridden)
    assert {s for _, s in ridden} == {True, False}
    assert set(line['verdict']) == {'stable', 'unstable'}


def test_a_record_path_that_exists_is_refused_at_start(tmp_path):
    """As ``ros2 bag record -o``: an existing directory is not overwritten (exit code 2)."""
    (tmp_path / 'ride').mkdir()
    result = subprocess.run([simulator_executable(), '--ros-args',
                             '-p', 'record.path:=%s' % (tmp_path / 'ride')],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    assert 'record.path' in result.stderr + result.stdout
    assert 'exists' in result.stderr + result.stdout
    assert list((tmp_path / 'ride').iterdir()) == []
