"""
The simulator holding a steady turn drives the monitor's turn judgement, over DDS.

``escooter_sim`` (ES2, alpha = 0.1, 6 m/s held by its speed controller) with the
steer torque of the 15 m turn at 6 m/s (``TurnSolver``: stable, margin -0.48 1/s)
settles into that turn; the stability node reading its odometry judges it as the
steady turn: curvature 1/15 in the diagnostics, ``~/turn`` with the turn's lean and
steer, and the turn's (stable) verdict.
"""

import os
import shutil
import subprocess
import sys

from escooter_stability.parameters import preset
from escooter_stability.turning import TurnSolver
import pytest
from support.stability_client import diagnostic_values
from support.stability_client import StabilityClient
from support.stability_client import start_node

VEHICLE = ['-p', 'handlebar.inertia_scale:=0.1']
#: A small turn table around 6 m/s, built in seconds.
TABLE = ['-p', 'sweep.v_max:=7.0', '-p', 'turning.min_speed:=5.0',
         '-p', 'turning.speed_step:=1.0']


@pytest.mark.slow
def test_the_simulator_holding_a_turn_drives_the_monitor(tmp_path, start_process):
    turn = TurnSolver(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})).turn(
        6.0, radius=15.0)
    assert turn.is_stable
    simulator = shutil.which('simulator_node', path=os.path.dirname(sys.executable))
    sim_log = tmp_path / 'simulator.log'
    with open(sim_log, 'w') as log:
        sim = start_process([simulator, '--ros-args', *VEHICLE, '-p', 'initial_speed:=6.0',
                             '-p', 'steer_torque:=%r' % turn.steer_torque],
                            stdout=log, stderr=subprocess.STDOUT)
    monitor = start_node(start_process, tmp_path / 'stability.log', *VEHICLE, *TABLE,
                         '-p', 'speed.topic:=odom', '-p', 'speed.message_type:=Odometry')
    c = StabilityClient()
    try:
        verdicts = []  # how many ~/is_stable had arrived when the settled turn did

        def settled():
            msg = c.latest('turn')
            verdicts[:] = [c.count('is_stable')]
            return (msg is not None and abs(msg.data[3] - 1 / 15) < 2e-3
                    and abs(msg.data[0] - turn.lean) < 5e-3)

        c.wait_until(settled, 90, lambda: 'the monitor to see the 15 m turn (last %r); '
                     'simulator output:\n%s' % (c.latest('turn'), sim_log.read_text()))
        lean, steer, torque, _ = c.latest('turn').data
        assert steer == pytest.approx(turn.steer, abs=5e-3)
        assert torque == pytest.approx(turn.steer_torque, abs=0.05)
        # The verdict of a turn follows it (docs/ros.md): wait for the next one, do not
        # assume that it has already arrived with the turn.
        assert c.wait_for_message('is_stable', after=verdicts[0], timeout=5).data is True
        status = c.wait_for_diagnostics(
            lambda s: diagnostic_values(s).get('turning') == 'steady turn', timeout=10,
            after=c.count('diagnostics'))
        curvature = float(diagnostic_values(status)['curvature'])
        assert curvature == pytest.approx(1 / 15, abs=2e-3)
    finally:
        c.close()
        for process in (sim, monitor):
            process.terminate()
            process.wait(timeout=30)
