"""
The arms' steer impedance in the nonlinear simulator (issue 20).

* Central differences of the simulator's right-hand side with k_a, c_a are J(v) of the
  linear model (the two are generated from one registry of force elements, but the
  simulator's equations are nonlinear and differentiated numerically here).
* With c_a = 0 the arms are a conservative spring: the total energy, with 1/2 k_a delta^2,
  is conserved; the spring's share is large enough that leaving it out would fail.
* The arms damp: with c_a > 0 and no other damper the energy decreases.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.simulation import simulate_nonlinear, Simulator
import numpy as np
import pytest
from simulation.test_equations import numeric_linearization
from support.simulation_cases import ALPHA, es2, SUSPENDED, TORUS, UNDAMPED

ARMS = {'arms.stiffness': 20.0, 'arms.damping': 1.5}


@pytest.mark.parametrize('case', ['rigid-hoop', 'suspended-torus'])
def test_numeric_linearization_with_arms_is_the_linear_model(case):
    p = (es2(ALPHA) if case == 'rigid-hoop' else es2(ALPHA, TORUS, SUSPENDED)).updated(ARMS)
    speed = 4.0
    sim = Simulator(p, speed)
    names = [sim.eq.coordinates[i] for i in sim.eq.free]
    speeds = {'x_b': 'v_xb', 'phi_b': 'omega_phi', 'delta': 'omega_delta', 's': 'v_s',
              'theta_SR': 'omega_theta_SR'}
    names += [speeds[sim.eq.coordinates[i]] for i in sim.independent]
    model = LinearizedModel(p)
    order = [names.index(s) for s in model.states]
    A = numeric_linearization(sim)[0][np.ix_(order, order)]
    J = model.jacobian(speed)
    np.testing.assert_allclose(A, J, atol=1e-8 * np.max(np.abs(J)))


@pytest.mark.parametrize('suspended', [False, True])
def test_energy_with_the_arms_spring_is_conserved(suspended):
    p = (es2(ALPHA, TORUS, SUSPENDED, UNDAMPED) if suspended else es2(ALPHA, TORUS))
    p = p.updated({'arms.stiffness': 20.0})
    # A stiff steer does not steer into the fall (test/model/test_arms.py): a short run.
    r = simulate_nonlinear(p, 5.0, 1.0, dt=0.05, initial={'omega_phi': 0.2})
    assert r.fall is None
    drift = np.max(np.abs(r.energy - r.energy[0])) / abs(r.energy[0])
    assert drift < 1e-7, drift
    spring = 0.5 * 20.0 * np.max(r.states['delta'] ** 2) / abs(r.energy[0])
    assert spring > 100 * 1e-7, spring


def test_arms_damping_dissipates():
    p = es2(ALPHA).updated({'arms.damping': 2.0})
    r = simulate_nonlinear(p, 5.0, 1.0, dt=0.05, initial={'omega_phi': 0.5})
    assert np.all(np.diff(r.energy) < 1e-9)
    assert r.energy[-1] < r.energy[0] - 1e-3
