"""Speed arguments and grids (analysis/speeds.py): bad input is refused."""

from escooter_stability.analysis import AnalysisError, eigenvalues, speed_grid, stability, sweep
import pytest


def test_bad_speeds_are_refused(bicycle):
    with pytest.raises(AnalysisError, match='empty speed range'):
        stability(bicycle, 5.0, 5.0)
    with pytest.raises(AnalysisError, match='step must be positive'):
        speed_grid(0.0, 1.0, 0.0)
    with pytest.raises(AnalysisError, match='increasing'):
        sweep(bicycle, [1.0, 0.5])
    with pytest.raises(AnalysisError, match='finite'):
        eigenvalues(bicycle, float('nan'))
    assert speed_grid(0.0, 1.0, 0.3).tolist() == pytest.approx([0.0, 0.3, 0.6, 0.9, 1.0])
    assert len(speed_grid(0.0, 10.0, 0.01)) == 1001


def test_defect1_a_huge_speed_relabelled_every_later_speed():
    """
    One query at 1e80 m/s stretched the cached naming reference; later labels were wrong.

    At inertia scale 0.1 and 3 m/s castering is the most negative real eigenvalue
    (about -18.95 1/s) and capsize the other real one (independent of any reference:
    the naming rule of the module docstring). Now 1e80 is refused, and speeds inside
    the bound (up to +-100 m/s) leave every later answer bit for bit as it was.
    """
    from escooter_stability.analysis import MAX_SPEED
    from escooter_stability.model import LinearizedModel
    from escooter_stability.parameters import ScooterParameters
    import math
    import numpy as np
    model = LinearizedModel(ScooterParameters().updated({'handlebar.inertia_scale': 0.1}))
    fresh = eigenvalues(model, 3.0)
    real = sorted((z.real, m) for z, m in zip(fresh.eigenvalues[:4], fresh.modes[:4])
                  if z.imag == 0.0)
    assert [m for _, m in real] == ['castering', 'capsize']
    for v in (1e80, 1e100, MAX_SPEED * 1.0000001, -1e300):
        with pytest.raises(AnalysisError, match='speed bound'):
            eigenvalues(model, v)
    for v in (MAX_SPEED, -MAX_SPEED, math.nextafter(MAX_SPEED, 0.0), 55.55, -0.0, 13.0):
        eigenvalues(model, v)
        again = eigenvalues(model, 3.0)
        assert again.modes == fresh.modes, v
        assert np.array_equal(again.eigenvalues, fresh.eigenvalues), v
    # A sweep that names itself used to become the reference of a model without one.
    other = LinearizedModel(ScooterParameters().updated({'handlebar.inertia_scale': 0.1}))
    sweep(other, speed_grid(0.0, 12.0, 0.02))
    again = eigenvalues(other, 3.0)
    assert again.modes == fresh.modes and np.array_equal(again.eigenvalues, fresh.eigenvalues)


def test_defect5_speed_grids_beyond_the_bound_are_refused():
    with pytest.raises(AnalysisError, match='v_max must be within'):
        speed_grid(0.0, 1e300, 1e299)
    with pytest.raises(AnalysisError, match='v_min must be within'):
        speed_grid(-101.0, 0.0, 0.5)
    assert speed_grid(-100.0, 100.0, 50.0).tolist() == [-100.0, -50.0, 0.0, 50.0, 100.0]
