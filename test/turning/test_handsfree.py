"""
The hands-free branch (turning/handsfree.py) of the benchmark bicycle.

It leaves straight running at the published capsize speed 6.02426201538837 m/s
(Meijaard et al. 2007); every point is a steady turn with zero steer torque when solved
the other way round (given v and R, for the torque: ``TurnSolver.turn``), with the same
lean, steer and verdict; near v_c it is a pitchfork, v - v_c proportional to kappa^2.
"""

import functools

from escooter_stability.parameters import preset
from escooter_stability.turning import hands_free_branch, TurnError
import numpy as np
import pytest
from support.turn_cases import solver


@functools.lru_cache(maxsize=None)
def branch():
    return hands_free_branch(None, v_max=8.0, step=0.1, max_points=25,
                             solver=solver('bicycle'))


def test_the_branch_leaves_straight_running_at_the_capsize_speed():
    b = branch()
    assert b.capsize_speed == pytest.approx(6.02426201538837, abs=1e-8)
    assert len(b.speed) == 25
    # Pitchfork: the first points have v - v_c ~ c kappa^2 with one c.
    c = (b.speed[:3] - b.capsize_speed) / b.curvature[:3] ** 2
    assert c[1] == pytest.approx(c[0], rel=0.05)
    assert np.all(b.curvature > 0) and np.all(b.lean < 0)


@pytest.mark.parametrize('i', [3, 12, 24])
def test_every_point_is_a_hands_free_turn(i):
    b = branch()
    turn = solver('bicycle').turn(b.speed[i], curvature=b.curvature[i])
    assert abs(turn.steer_torque) < 1e-9
    assert turn.lean == pytest.approx(b.lean[i], abs=1e-9)
    assert turn.steer == pytest.approx(b.steer[i], abs=1e-9)
    assert turn.margin == pytest.approx(b.margin[i], abs=1e-8)


def test_no_capsize_speed_is_a_clear_error():
    es2 = preset('seat-exs-es2')   # alpha = 1: capsize only above 9.18 m/s
    with pytest.raises(TurnError, match='no capsize speed'):
        hands_free_branch(es2, v_max=5.0)
