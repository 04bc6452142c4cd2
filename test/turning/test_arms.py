"""
Steady turns with the arms' steer impedance (issue 20).

A steady turn is fixed by the total torque about the steer axis: the arms' -k_a delta
(c_a does nothing at constant steer) only changes who supplies it, so the turn has the
same lean, steer and pitch and the rider's T_delta grows by exactly k_a delta.
"""

from escooter_stability.parameters import preset
from escooter_stability.turning import steady_turn
import pytest


@pytest.mark.parametrize('name,speed,radius', [('seat-exs-es2', 5.0, 8.0),
                                               ('seat-exs-es2-full', 4.0, -6.0),
                                               ('meijaard2007-bicycle', 6.0, 10.0)])
def test_arms_add_k_delta_to_the_steer_torque_of_a_steady_turn(name, speed, radius):
    k = 35.0
    base = steady_turn(preset(name), speed, radius)
    arms = steady_turn(preset(name, **{'arms.stiffness': k, 'arms.damping': 3.0}),
                       speed, radius)
    for a, b in ((arms.lean, base.lean), (arms.steer, base.steer), (arms.pitch, base.pitch)):
        assert a == pytest.approx(b, abs=1e-11)
    assert arms.steer_torque == pytest.approx(base.steer_torque + k * base.steer, abs=1e-9)
