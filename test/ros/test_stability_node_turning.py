"""
The node judges turns, end to end over DDS (node.py with turning/monitor.py).

The benchmark bicycle at 5 m/s is self-stable running straight, but its steady turn of
radius 10 m is not (capsize, +0.099 1/s; ``TurnSolver`` solves it exactly): an Odometry
message with the yaw rate 0.5 rad/s must give the turn's verdict, lean, steer and steer
torque on ``~/turn`` (within the table error the diagnostics state) and the curvature
in the diagnostics; the same speed with no yaw rate gives straight running's verdict.
"""

from escooter_stability.parameters import preset
from escooter_stability.turning import TurnSolver
from nav_msgs.msg import Odometry
import pytest
from support.stability_client import diagnostic_values
from support.stability_client import multiarray
from support.stability_client import StabilityClient
from support.stability_client import start_node

#: A small turn table (4..7 m/s, 1 m/s steps) so that it is built in seconds.
ARGS = ('-p', 'preset:=meijaard2007-bicycle', '-p', 'speed.message_type:=Odometry',
        '-p', 'sweep.v_max:=7.0', '-p', 'turning.min_speed:=4.0',
        '-p', 'turning.speed_step:=1.0')


def odometry(v, yaw_rate):
    msg = Odometry()
    msg.twist.twist.linear.x = v
    msg.twist.twist.angular.z = yaw_rate
    return msg


def drive(c, publisher, msg, topic, predicate, timeout=20.0):
    """Publish ``msg`` every 0.2 s until a ``topic`` message meets ``predicate``."""
    start = c.count(topic)
    for _ in range(int(timeout / 0.2)):
        publisher.publish(msg)
        try:
            return c.wait_for_message(topic, predicate, timeout=0.2, after=start)
        except AssertionError:
            pass
    raise AssertionError('no matching %s message within %g s' % (topic, timeout))


def test_an_odometry_yaw_rate_gives_the_steady_turn_verdict(tmp_path, start_process):
    exact = TurnSolver(preset('meijaard2007-bicycle')).turn(5.0, radius=10.0)
    assert not exact.is_stable
    process = start_node(start_process, tmp_path / 'node.log', *ARGS)
    c = StabilityClient()
    try:
        publisher = c.speed_publisher('Odometry')
        # The first turn starts the table; until it is ready the node answers straight.
        turn = drive(c, publisher, odometry(5.0, 0.5), 'turn',
                     lambda m: m.data[3] == pytest.approx(0.1), timeout=120)
        data, labels = multiarray(turn)
        assert labels == ['quantity:lean,steer,steer_torque,curvature']
        status = c.wait_for_diagnostics(
            lambda s: diagnostic_values(s).get('turning') == 'steady turn', timeout=10)
        values = diagnostic_values(status)
        assert float(values['curvature']) == pytest.approx(0.1)
        for k, name in enumerate(('lean', 'steer', 'steer_torque')):
            stated = float(values['turn_table_error_%s' % name])
            assert data[k] == pytest.approx(getattr(exact, name), abs=2 * stated + 1e-4)
        assert c.latest('is_stable').data is False
        stated = float(values['turn_table_error_margin'])
        assert c.latest('stability_margin').data == pytest.approx(exact.margin,
                                                                  abs=2 * stated + 1e-3)
        # The same speed running straight is self-stable.
        drive(c, publisher, odometry(5.0, 0.0), 'is_stable', lambda m: m.data)
    finally:
        c.close()
        process.terminate()
        process.wait(timeout=20)
    assert process.returncode == 0
