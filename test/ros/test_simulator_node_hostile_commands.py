"""
Hostile speed commands on ``cmd_vel`` against the simulator node over DDS (issue 25).

The done-when of issue 25 asks for the hostile-input test of the speeds for the
``cmd_vel`` of the simulator too: NaN, +-inf, +-1e300, -0, a negative command, and the
values just above, at and just below the bound (``MAX_COMMAND_SPEED``, the bound of
``initial_speed``). Each refused command is counted (``commands_refused``) and leaves
the command in force; each accepted one replaces it; after every input the next valid
command is the one the simulator holds, and the simulation runs on (finite odometry,
not fallen).
"""

import math
import subprocess

from escooter_stability.ros.core.simulator_config import MAX_COMMAND_SPEED
from geometry_msgs.msg import Twist
import pytest
from support.stability_client import diagnostic_values

from .test_simulator_node import SimClient, simulator_executable, VEHICLE

pytestmark = pytest.mark.slow

VALID = 5.0
BOUND = MAX_COMMAND_SPEED
#: (command, refused?).
HOSTILE = [
    (math.nan, True), (math.inf, True), (-math.inf, True), (1e300, True), (-1e300, True),
    (-5.0, True), (-1e-300, True), (math.nextafter(BOUND, math.inf), True),
    (BOUND, False), (math.nextafter(BOUND, 0.0), False), (-0.0, False), (1e-300, False),
]


def simulator_status(client):
    """Return the simulator's latest diagnostics key/values, or None."""
    for _, msg in reversed(client.since('diagnostics', 0.0)):
        for status in msg.status:
            if status.name.startswith('escooter_sim'):
                return diagnostic_values(status)
    return None


def command(value):
    """Return a Twist with linear.x = ``value``."""
    msg = Twist()
    msg.linear.x = value
    return msg


def test_after_any_hostile_command_the_next_valid_one_holds(tmp_path, start_process):
    with open(tmp_path / 'simulator.log', 'w') as log:
        start_process([simulator_executable(), '--ros-args', *VEHICLE,
                       '-p', 'initial_speed:=6.0'], stdout=log, stderr=subprocess.STDOUT)
    client = SimClient()
    try:
        client.wait_until(lambda: simulator_status(client) is not None, 60,
                          'the simulator diagnostics')
        refused = int(simulator_status(client)['commands_refused'])
        assert refused == 0
        for value, is_refused in HOSTILE:
            client.cmd_vel.publish(command(value))
            if is_refused:
                refused += 1
                client.wait_until(
                    lambda: int(simulator_status(client)['commands_refused']) == refused,
                    10, f'cmd_vel {value!r} refused and counted')
                # the command in force is the last valid one (6 at first, then VALID)
                assert float(simulator_status(client)['speed_command']) in (6.0, VALID)
            client.cmd_vel.publish(command(VALID))
            client.wait_until(
                lambda: (simulator_status(client)['speed_command'] == '%g' % VALID
                         and int(simulator_status(client)['commands_refused']) == refused),
                10, f'the valid command held after {value!r}')
        status = simulator_status(client)
        assert status['fallen'] == 'false'
        assert int(status['commands_refused']) == sum(r for _, r in HOSTILE)
        assert math.isfinite(client.latest('odom').twist.twist.linear.x)
    finally:
        client.close()
