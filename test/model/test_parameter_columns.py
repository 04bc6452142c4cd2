"""parameter_columns.py: the model inputs of many sets at once equal those of each set."""

from escooter_stability.model import numeric_parameters
from escooter_stability.model.parameter_columns import ParameterColumns
from escooter_stability.parameters import preset
import numpy as np
import pytest


def _mixed_sets(suspended):
    """Presets with random geometry, explicit wheel inertias, hoops and posed riders."""
    rng = np.random.default_rng(11)
    sets = []
    for k in range(30):
        name = ('seat-exs-es2', 'seat-exs-es2-full', 'meijaard2007-bicycle')[k % 3]
        changes = {'suspension.enabled': suspended,
                   'geometry.steer_axis_tilt': rng.uniform(0.1, 0.5),
                   'handlebar.inertia_scale': rng.uniform(0.2, 2.0),
                   'front_wheel.torus_aspect_ratio': rng.choice([0.0, rng.uniform(0.0, 0.4)]),
                   'front_wheel.ellipse_aspect_ratio': rng.uniform(0.8, 1.2),
                   'rear_wheel.ellipse_aspect_ratio': rng.uniform(0.8, 1.2)}
        if k % 4 == 1:
            changes['rear_wheel.inertia'] = [rng.uniform(0.1, 0.2), rng.uniform(0.1, 0.2)]
        if k % 5 == 2 and name != 'meijaard2007-bicycle':
            changes['rider.model'] = 'yeadon'
        sets.append(preset(name, **changes))
    return sets


@pytest.mark.parametrize('suspended', [False, True])
def test_columns_give_each_sets_model_inputs(suspended):
    sets = _mixed_sets(suspended)
    columns = np.array(np.broadcast_arrays(
        *numeric_parameters(ParameterColumns(sets, suspended))))
    for k, p in enumerate(sets):
        one = np.array(numeric_parameters(p))
        # numpy's and math's cos and sin may differ in the last bit
        np.testing.assert_allclose(columns[:, k], one, rtol=1e-15, atol=1e-16)
    assert np.any(columns[:, 1] != columns[:, 0])


def test_columns_give_each_sets_total_mass():
    sets = _mixed_sets(True)
    totals = ParameterColumns(sets, True).total_mass
    assert totals.tolist() == [p.total_mass for p in sets]
