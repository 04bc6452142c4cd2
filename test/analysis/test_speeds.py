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
