"""The rider-population map, cell by cell against stability() of each rider's model."""

from escooter_stability.analysis import stability
from escooter_stability.analysis.rider_population import rider_population
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest

MASSES, HEIGHTS = [50.0, 80.0, 110.0], [1.5, 1.95]


@pytest.fixture(scope='module')
def population():
    return rider_population(MASSES, HEIGHTS, 0.0, 12.0, 0.05)


def test_every_cell_is_the_stability_of_its_rider(population):
    assert population.name_x == 'rider.mass' and population.name_y == 'rider.height'
    assert population.valid.all()
    for i, h in enumerate(HEIGHTS):
        for j, m in enumerate(MASSES):
            p = preset('seat-exs-es2', **{'rider.model': 'yeadon',
                                          'handlebar.inertia_scale': 0.1,
                                          'rider.mass': m, 'rider.height': h})
            assert p.rear_body.mass == pytest.approx(m + p.deck_mass, abs=1e-12)
            ranges = stability(LinearizedModel(p), 0.0, 12.0, 0.05).stable_ranges
            assert len(ranges) == population.n_ranges[i, j] == 1, (m, h, ranges)
            (lo, hi), = ranges
            assert population.lower[i, j] == pytest.approx(lo, abs=1e-9)
            assert population.upper[i, j] == pytest.approx(hi, abs=1e-9)
            assert population.width[i, j] == pytest.approx(hi - lo, abs=1e-9)


def test_heavier_riders_widen_the_range(population):
    assert np.all(np.diff(population.width, axis=1) > 0)


def test_base_changes_win_and_bad_ones_are_reported():
    rigid = rider_population([75.0], [1.75], 0.0, 10.0, 0.5,
                             base_changes={'handlebar.inertia_scale': 1.0})
    assert rigid.valid.all() and rigid.width[0, 0] == 0.0  # alpha = 1: never self-stable
    tall = rider_population([75.0], [1.75, 2.3], 0.0, 10.0, 0.5)  # 2.3 m: grips too low
    assert tall.valid.tolist() == [[True], [False]]
    assert 'the grips are out of reach' in tall.errors[(1, 0)]
