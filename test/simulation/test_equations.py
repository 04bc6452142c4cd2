"""
The generated nonlinear equations, linearized numerically, are the linear model.

Central differences of the integrator's right-hand side about straight running
(states x_f = (x_ai, x_ad) and the Eq. 50 speeds, the linear model's states in another
order) must give J(v) of ``LinearizedModel`` (differentiated symbolically, with the
approximated profile) and its ``input_matrix()`` for the lean and steer torques.  A
hub-motor torque only changes the forward speed at first order.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.simulation import Simulator
import numpy as np
import pytest
from support.simulation_cases import ALPHA, es2, SUSPENDED, TORUS

CASES = {
    'rigid-hoop': lambda: preset('seat-exs-es2'),
    'suspended-torus': lambda: preset('seat-exs-es2-full'),
    'suspended-elliptic-torus-alpha-0.1': lambda: es2(ALPHA, TORUS, SUSPENDED),
    'bicycle': lambda: preset('meijaard2007-bicycle'),
}


def numeric_linearization(sim, h=1e-6):
    """Return (A, B) of the RHS about the simulator's start, B for the 3 inputs."""
    y0 = sim.y
    n = len(y0) - 1  # without the controller's integral

    def f(y, inputs=(0.0, 0.0, 0.0)):
        sim.set_inputs(dict(zip(('lean_torque', 'steer_torque', 'motor_torque'), inputs)))
        return sim.derivative(0.0, np.append(y, 0.0))[:n]

    A = np.column_stack([(f(y0[:n] + h * e) - f(y0[:n] - h * e)) / (2 * h)
                         for e in np.eye(n)])
    B = np.column_stack([(f(y0[:n], h * e) - f(y0[:n], -h * e)) / (2 * h)
                         for e in np.eye(3)])
    return A, B


@pytest.mark.parametrize('case', CASES)
@pytest.mark.parametrize('speed', [2.0, 5.0])
def test_numeric_linearization_is_the_linear_model(case, speed):
    p = CASES[case]()
    sim = Simulator(p, speed)
    names = [sim.eq.coordinates[i] for i in sim.eq.free]
    speeds = {'x_b': 'v_xb', 'phi_b': 'omega_phi', 'delta': 'omega_delta', 's': 'v_s',
              'theta_SR': 'omega_theta_SR'}
    names += [speeds[sim.eq.coordinates[i]] for i in sim.independent]
    model = LinearizedModel(p)
    order = [names.index(s) for s in model.states]
    A, B = numeric_linearization(sim)
    A, B = A[np.ix_(order, order)], B[order]
    J = model.jacobian(speed)
    np.testing.assert_allclose(A, J, atol=1e-8 * np.max(np.abs(J)))
    G = model.input_matrix()
    np.testing.assert_allclose(B[:, :2], G, atol=1e-8 * np.max(np.abs(G)))
    # The motor torque drives the forward speed, not the lateral motion.
    motor = dict(zip(model.states, B[:, 2]))
    assert motor['v_xb'] > 0
    assert abs(motor['omega_phi']) < 1e-8 and abs(motor['omega_delta']) < 1e-8
