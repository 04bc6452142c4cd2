"""The plots' axes and scales (issue 25, defect 29); the figures are caught at close."""

from escooter_stability.analysis.design import design_map
from escooter_stability.parameters import preset
import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest

matplotlib.use('Agg')


@pytest.fixture
def figures(monkeypatch):
    """Return the list the figures closed during the test are appended to."""
    closed, close = [], plt.close
    monkeypatch.setattr(plt, 'close', lambda fig=None: closed.append(fig))
    yield closed
    for fig in closed:
        close(fig)


def test_defect_29_map_axes_carry_units_and_colours_span_the_data(figures, tmp_path):
    from escooter_stability.plotting.sweeps import plot_design_map
    dmap = design_map(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}),
                      'rider.mass', [60.0, 80.0], 'rear_body.com[1]', [0.95, 1.0], 0, 15, 0.1)
    plot_design_map(dmap, str(tmp_path / 'map.png'))
    axes = figures[0].axes[:3]  # the three maps (then their colour bars)
    assert [ax.get_xlabel() for ax in axes] == ['rider.mass [kg]'] * 3
    assert [ax.get_ylabel() for ax in axes] == ['rear_body.com[1] [m]'] * 3
    lower = axes[0].collections[0]
    low, high = lower.get_clim()
    assert (low, high) == (np.nanmin(dmap.lower), np.nanmax(dmap.lower)), (low, high)
    assert high - low < 1.0  # not 0-15 m/s


def test_defect_29_ground_track_at_equal_aspect(figures, tmp_path, capsys):
    from support.cli_runner import run
    code, out, err = run(capsys, 'simulate', '--speed', '6', '--duration', '1', '--initial',
                         'omega_phi=0.5', '--plot', str(tmp_path / 'sim.png'), '--quiet')
    assert code == 0, err
    track = [ax for ax in figures[0].axes if ax.get_title() == 'ground track']
    assert track and track[0].get_aspect() == 1.0


def test_defect_29_explore_first_row_has_x_labels(figures, tmp_path):
    import pandas as pd
    from escooter_stability.plotting.exploration import plot_exploration
    rng = np.random.default_rng(0)
    frame = pd.DataFrame({'geometry.steer_axis_tilt': rng.uniform(0.2, 0.6, 200),
                          'rider.mass': rng.uniform(50, 100, 200), 'valid': True,
                          'self_stable': rng.uniform(size=200) > 0.5,
                          'widest_width': rng.uniform(0, 4, 200)})
    plot_exploration(frame, ['geometry.steer_axis_tilt', 'rider.mass'],
                     str(tmp_path / 'x.png'))
    labels = [ax.get_xlabel() for ax in figures[0].axes[:2]]
    assert labels == ['geometry.steer_axis_tilt [rad]', 'rider.mass [kg]'], labels


def test_defect_29_sensitivity_green_means_a_wider_range(figures, tmp_path):
    from escooter_stability.analysis import sensitivities
    from escooter_stability.model import LinearizedModel
    from escooter_stability.plotting.insight import NARROWS, plot_sensitivities, WIDENS
    from matplotlib.colors import to_hex
    result = sensitivities(LinearizedModel(preset('seat-exs-es2', **{
        'handlebar.inertia_scale': 0.1})), 0, 10, 0.1)
    plot_sensitivities(result, str(tmp_path / 's.png'), top=5)
    fig = figures[0]
    panels = {ax.get_title().split()[0]: ax for ax in fig.axes}
    for name, widen_if_positive in (('weave', False), ('capsize', True)):
        for bar in panels[name].patches:
            colour = to_hex(bar.get_facecolor())
            positive = bar.get_width() > 0
            assert colour == (WIDENS if positive == widen_if_positive else NARROWS), name


def test_tyre_study_shows_the_scenarios_with_a_range_or_a_wobble(figures, tmp_path):
    from escooter_stability.analysis.tyre_study import tyre_study
    from escooter_stability.plotting.tyres import plot_tyre_study
    no_trail = {f'{w}_tyre.pneumatic_trail': 0.0 for w in ('rear', 'front')}
    base = preset('seat-exs-es2', **no_trail)
    study = tyre_study(base, [10.0, 40.0], [0.0, 0.3], 0.0, 10.0, 0.05)
    plot_tyre_study(study, str(tmp_path / 'tyres.png'))
    fig = figures[0]
    maps = [ax for ax in fig.axes if ax.get_xlabel()]  # not the colour bars
    assert len(maps) == 3 * 2  # alpha = 0.1 hoop and torus; alpha = 1 has neither
    assert 'alpha = 1, hoop; alpha = 1, torus: never self-stable' in fig._suptitle.get_text()
    assert maps[0].get_title().startswith('alpha = 0.1, hoop')
    assert all(ax.get_xscale() == 'log' for ax in maps)
    upper = maps[2].collections[0].get_clim()  # hoop, upper end: the wobble closes it
    assert upper == (np.nanmin(study.upper[2]), np.nanmax(study.upper[2]))
