"""
Steady turns against a second derivation (``turn_oracle`` on ``mechanics_oracle``).

Kane's method on 11 coordinates with the contact point in closed form, the turn
conditions written again (rear contact speed and curvature from the contact point's
own velocity) and the linearization about the turn done on the oracle's minimal state
equations: lean, steer, torque and every eigenvalue agree to 1e-9.
"""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from support.turn_cases import solver
from support.turn_oracle import TurnOracle


@pytest.mark.parametrize('name,speed,radius', [('bicycle', 6.0, 10.0),
                                               ('es2-hoop', 5.0, -8.0),
                                               ('es2-torus', 5.0, 8.0),
                                               ('es2-torus', 7.0, -20.0)])
def test_turns_and_their_eigenvalues_agree_with_the_second_derivation(name, speed,
                                                                      radius):
    s = solver(name)
    turn = s.turn(speed, radius=radius)
    oracle = TurnOracle(s.parameters)
    # Started off the solution, with the linear estimate of the torque.
    guess = [turn.lean * 0.9, turn.steer * 1.1, speed, 0.0]
    y = oracle.solve(speed, 1.0 / radius, guess)
    assert y[0] == pytest.approx(turn.lean, abs=1e-9)
    assert y[1] == pytest.approx(turn.steer, abs=1e-9)
    assert y[3] == pytest.approx(turn.steer_torque, abs=1e-9)
    ours = np.concatenate([turn.eigenvalues, turn.trivial])
    theirs = oracle.eigenvalues(y)
    rows, cols = linear_sum_assignment(np.abs(ours[:, None] - theirs[None, :]))
    assert np.max(np.abs(ours[rows] - theirs[cols])) < 1e-9 * max(1.0, np.max(np.abs(ours)))
