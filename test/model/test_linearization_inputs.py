"""
The lean and steer torque inputs: X' = J X + G u against Meijaard's closed form.

For hoop wheels, rigid and undamped, the lean/steer rows of G are [0; M^-1] with
Meijaard's M of test/support/meijaard2007.py (an independent implementation), in the convention
of ``lean_steer_matrices()`` (steer to the right positive, so T_delta flips too).
"""

from escooter_stability.model import INPUTS, LinearizedModel, RIGID_STATES, SUSPENDED_STATES
from escooter_stability.parameters import preset
import numpy as np
import pytest
from support import meijaard2007 as mj
from support.escooter_meijaard import random_parameters, to_meijaard

FLIP = np.diag([1.0, -1.0])
LATERAL = ('phi_b', 'delta', 'omega_phi', 'omega_delta')


def assert_input_matrix_matches(p, rel=1e-10):
    model = LinearizedModel(p)
    G = model.input_matrix()
    assert G.shape == (model.size, 2)
    M = mj.benchmark_matrices(to_meijaard(p))[0]
    expected = np.vstack([np.zeros((2, 2)), FLIP @ np.linalg.inv(M) @ FLIP])
    rows = [model.states.index(n) for n in LATERAL]
    scale = np.max(np.abs(expected))
    assert np.max(np.abs(G[rows] - expected)) <= rel * scale, (G[rows], expected)
    others = [i for i in range(model.size) if i not in rows]
    assert np.max(np.abs(G[others])) <= rel * scale


def test_escooter_input_matrix_equals_meijaard_inverse_mass():
    assert_input_matrix_matches(preset('seat-exs-es2'))


def test_benchmark_bicycle_input_matrix_equals_meijaard_inverse_mass():
    assert_input_matrix_matches(preset('meijaard2007-bicycle'))


@pytest.mark.parametrize('seed', range(100))
def test_random_vehicles_input_matrix_equals_meijaard_inverse_mass(seed):
    assert_input_matrix_matches(random_parameters(np.random.default_rng(seed)))


def test_names_and_independence_of_speed():
    model = LinearizedModel(preset('seat-exs-es2-full'))
    assert model.inputs == INPUTS == ('lean_torque', 'steer_torque')
    assert model.states == SUSPENDED_STATES
    assert LinearizedModel(preset('seat-exs-es2')).states == RIGID_STATES
    G = model.input_matrix()
    G[0, 0] = 1.0  # a copy: the model is unchanged
    assert model.input_matrix()[0, 0] == 0.0


def test_suspended_model_inputs_drive_only_the_lateral_rates():
    # With suspensions the lean/steer rows are the inverse of the lateral block of the
    # projected mass matrix; the suspension rows get nothing (the blocks decouple).
    model = LinearizedModel(preset('seat-exs-es2-full'))
    G = model.input_matrix()
    i = [model.independent.index(n) for n in ('phi_b', 'delta')]
    rates = [model.states.index(n) for n in ('omega_phi', 'omega_delta')]
    M_lat = model.mass_matrix[np.ix_(i, i)]
    np.testing.assert_allclose(G[rates], np.linalg.inv(M_lat), rtol=1e-12, atol=0)
    others = [k for k in range(model.size) if k not in rates]
    assert np.max(np.abs(G[others])) <= 1e-12 * np.max(np.abs(G))
