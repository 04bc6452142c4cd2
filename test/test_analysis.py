"""
The stability analysis against independent references.

References: the published benchmark of Meijaard et al. (2007) (test/meijaard2007.py
PUBLISHED), the closed-form lean/steer equations of the same oracle for the e-scooter
(converted from the paper's definitions, as in test_model_meijaard.py), the ranges the
paper reports, numpy's own eigenvalue and polynomial routines, and step-size bounds.
"""

import math

from escooter_meijaard import to_meijaard
from escooter_stability.analysis import (AnalysisError, CAPSIZE, CASTERING,
                                         design_map, eigenvalues, FRONT_SUSPENSION,
                                         REAR_SUSPENSION, speed_grid, stability,
                                         stability_margin, STUDIES, sweep, TRIVIAL, WEAVE)
from escooter_stability.analysis import core
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ALTERNATIVE_RIDER_INERTIA, preset
import meijaard2007 as mj
import numpy as np
import pytest

V_W, V_C = mj.PUBLISHED['v_w'], mj.PUBLISHED['v_c']
TORUS = {'rear_wheel.torus_aspect_ratio': 0.3, 'rear_wheel.ellipse_aspect_ratio': 1.0,
         'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0}


def model_of(name='seat-exs-es2', **changes):
    return LinearizedModel(preset(name, **changes))


@pytest.fixture(scope='module')
def bicycle():
    return model_of('meijaard2007-bicycle')


def oracle_speeds(alpha, weave_bracket, capsize_bracket, **changes):
    p = preset('seat-exs-es2', **dict(changes, **{'handlebar.inertia_scale': alpha}))
    M, C1, K0, K2 = mj.benchmark_matrices(to_meijaard(p))
    return mj.weave_capsize_speeds(M, C1, K0, K2, p.gravity, method='determinant',
                                   weave_bracket=weave_bracket,
                                   capsize_bracket=capsize_bracket)


# -- the benchmark bicycle ----------------------------------------------------------------
def test_bicycle_boundaries_from_a_coarse_grid(bicycle):
    r = stability(bicycle, 0.0, 10.0, 0.5)
    assert len(r.stable_ranges) == 1
    lo, hi = r.stable_ranges[0]
    assert abs(lo - V_W) < 1e-8 and abs(hi - V_C) < 1e-8
    assert [(b.mode, b.direction) for b in r.boundaries] == [
        (WEAVE, 'stabilizing'), (CAPSIZE, 'destabilizing')]
    assert abs(r.boundaries[0].speed - V_W) < 1e-8
    assert abs(r.weave_speed - V_W) < 1e-8 and abs(r.capsize_speed - V_C) < 1e-8


@pytest.mark.parametrize('v_min, v_max, step', [
    (0.123, 9.9, 0.37),  # boundaries between grid points, irregular end
    (0.0, 10.0, 4.0),  # the whole stable window lies between two grid points
    (3.0, 7.0, 1.0),  # a grid point exactly at 6 m/s, just below v_c
])
def test_bicycle_boundaries_between_grid_points(bicycle, v_min, v_max, step):
    r = stability(bicycle, v_min, v_max, step)
    assert len(r.stable_ranges) == 1
    np.testing.assert_allclose(r.stable_ranges[0], (V_W, V_C), rtol=0, atol=1e-8)
    grid = speed_grid(v_min, v_max, step)
    assert np.min(np.abs(grid - V_W)) > 1e-3  # never a grid value


def test_whole_range_stable_unstable_and_edges(bicycle):
    r = stability(bicycle, 4.5, 5.5, 0.1)
    assert r.stable_ranges == [(4.5, 5.5)] and r.boundaries == []
    r = stability(bicycle, 7.0, 10.0, 0.1)
    assert r.stable_ranges == [] and r.boundaries == []
    r = stability(bicycle, 5.0, 8.0, 0.25)
    assert len(r.stable_ranges) == 1 and r.stable_ranges[0][0] == 5.0
    assert abs(r.stable_ranges[0][1] - V_C) < 1e-8
    r = stability(bicycle, 2.0, 5.0, 0.25)
    assert r.stable_ranges[0][1] == 5.0 and abs(r.stable_ranges[0][0] - V_W) < 1e-8


@pytest.mark.parametrize('v', range(1, 11))
def test_bicycle_mode_names_match_the_published_table(bicycle, v):
    sw = sweep(bicycle, np.linspace(0.0, 10.0, 1001))
    k = int(round(v * 100))
    values = dict(zip(sw.modes, sw.eigenvalues[k]))
    weave = sw.eigenvalues[k, sw.columns(WEAVE)]
    re, im = mj.PUBLISHED['weave'][v]
    np.testing.assert_allclose(sorted(weave.imag), [-im, im], atol=1e-9)
    np.testing.assert_allclose(weave.real, [re, re], atol=1e-9)
    assert abs(values[CAPSIZE] - mj.PUBLISHED['capsize'][v]) < 1e-9
    assert abs(values[CASTERING] - mj.PUBLISHED['castering'][v]) < 1e-9
    # One speed on its own names them the same way.
    e = eigenvalues(bicycle, float(v))
    one = dict(zip(e.modes, e.eigenvalues))
    assert abs(one[CAPSIZE] - mj.PUBLISHED['capsize'][v]) < 1e-9
    assert abs(one[CASTERING] - mj.PUBLISHED['castering'][v]) < 1e-9
    assert e.modes[:2] == (WEAVE, WEAVE) and e.eigenvalues[0].imag > 0


def test_bicycle_standstill_names(bicycle):
    # At v = 0 the weave pair is two real 'inverted pendulum' branches (+3.13, +5.53);
    # the negative ones continue as capsize (-3.13) and castering (-5.53), Table 2.
    a, b = mj.PUBLISHED['standstill']
    e = eigenvalues(bicycle, 0.0)
    named = dict(zip(e.modes[2:4], e.eigenvalues[2:4]))
    np.testing.assert_allclose(sorted(e.eigenvalues[:2].real), [a, b], atol=1e-9)
    assert abs(named[CAPSIZE] + a) < 1e-9 and abs(named[CASTERING] + b) < 1e-9


def test_eigenvalues_are_those_of_the_full_jacobian(bicycle):
    for name in ('meijaard2007-bicycle', 'seat-exs-es2-full'):
        model = model_of(name)
        for v in (0.3, 2.0, 5.0, 9.0):
            e = eigenvalues(model, v)
            assert len(e.eigenvalues) == model.size
            full = np.linalg.eigvals(model.jacobian(v))
            for z in e.eigenvalues[~e.trivial]:
                assert np.min(np.abs(full - z)) < 1e-8 * max(1.0, abs(z))
            assert np.all(e.eigenvalues[e.trivial] == 0)
            assert list(e.modes).count(TRIVIAL) == 6 == int(e.trivial.sum())
            margin = max(z.real for z in full if abs(z) > 1e-4)
            assert abs(e.margin - margin) < 1e-8
            assert abs(stability_margin(model, v) - margin) < 1e-8
            assert e.is_stable == (margin < 0)


def test_sweep_matches_the_oracle_at_every_speed(bicycle):
    M, C1, K0, K2 = mj.benchmark_matrices(mj.BENCHMARK_PARAMETERS)
    speeds = np.linspace(0.0, 10.0, 201)
    sw = sweep(bicycle, speeds)
    assert sw.eigenvalues.shape == (201, 10) and sw.margin.shape == (201,)
    for k, v in enumerate(speeds):
        ref = mj.eigenvalues(M, C1, K0, K2, v, 9.81)
        ours = np.sort_complex(sw.eigenvalues[k, ~sw.trivial])
        # Near the weave double root (0.684 m/s) both are only sqrt(eps)-accurate.
        tol = 1e-6 if abs(v - mj.PUBLISHED['v_d']) < 0.05 else 1e-9
        assert np.max(np.abs(ours - ref)) < tol * max(1.0, np.max(np.abs(ref))), v
        assert abs(sw.margin[k] - ref.real.max()) < tol * 10


# -- the e-scooter: the paper's ranges and the closed form --------------------------------
def test_escooter_alpha_1_has_no_self_stable_speed():
    r = stability(model_of())
    assert r.stable_ranges == [] and r.boundaries == []
    assert np.all(r.sweep.margin > 0)


def test_escooter_alpha_0_1_range_as_published_and_closed_form():
    r = stability(model_of(**{'handlebar.inertia_scale': 0.1}), 0.0, 10.0, 0.5)
    assert len(r.stable_ranges) == 1
    lo, hi = r.stable_ranges[0]
    assert abs(lo - 4.56) <= 0.01 and abs(hi - 9.18) <= 0.01  # paper, Sect. 4
    weave, capsize = oracle_speeds(0.1, (3.5, 5.5), (8.5, 9.8))
    assert abs(lo - weave) < 1e-8 and abs(hi - capsize) < 1e-8
    assert [b.mode for b in r.boundaries] == [WEAVE, CAPSIZE]


def test_escooter_alpha_0_5_range_matches_the_closed_form():
    # The paper prints 6.22 < v < 9.18; the closed form gives 6.17 (README).
    r = stability(model_of(**{'handlebar.inertia_scale': 0.5}))
    weave, capsize = oracle_speeds(0.5, (5.5, 7.5), (8.5, 9.8))
    np.testing.assert_allclose(r.stable_ranges, [(weave, capsize)], rtol=0, atol=1e-8)


def test_alternative_rider_alpha_0_1_range_as_published():
    r = stability(model_of(**{'handlebar.inertia_scale': 0.1,
                              'rear_body.inertia': list(ALTERNATIVE_RIDER_INERTIA)}))
    assert len(r.stable_ranges) == 1
    np.testing.assert_allclose(r.stable_ranges[0], (4.53, 9.18), atol=0.01)
    # The upper end is a real eigenvalue through zero: a capsize (divergence).
    assert [(b.mode, b.direction) for b in r.boundaries] == [
        (WEAVE, 'stabilizing'), (CAPSIZE, 'destabilizing')]


@pytest.mark.parametrize('alpha', [1.0, 0.1])
def test_toroidal_wheels_leave_no_self_stable_range(alpha):
    r = stability(model_of(**dict(TORUS, **{'handlebar.inertia_scale': alpha})))
    assert r.stable_ranges == [] and r.boundaries == []


def test_suspension_modes_are_named_and_do_not_depend_on_speed():
    model = model_of('seat-exs-es2-full')
    sw = sweep(model, np.linspace(0, 10, 101))
    assert len(sw.modes) == 14 and int(sw.trivial.sum()) == 6
    for name in (REAR_SUSPENSION, FRONT_SUSPENSION):
        cols = sw.columns(name)
        assert len(cols) == 2
        values = sw.eigenvalues[:, cols]
        assert np.all(values.imag[:, 0] > 0) and np.allclose(values, values[0])
    # Stiffer springs raise their own pair's frequency, about as sqrt(k).
    base = eigenvalues(model, 3.0)
    for name, param in ((REAR_SUSPENSION, 'rear_suspension.stiffness'),
                        (FRONT_SUSPENSION, 'front_suspension.stiffness')):
        stiff = eigenvalues(model_of('seat-exs-es2-full', **{
            param: 4 * preset('seat-exs-es2-full').get(param)}), 3.0)
        ratio = (max(z.imag for z, m in zip(stiff.eigenvalues, stiff.modes) if m == name)
                 / max(z.imag for z, m in zip(base.eigenvalues, base.modes) if m == name))
        assert 1.8 < ratio < 2.2, (name, ratio)


# -- tracking -----------------------------------------------------------------------------
@pytest.mark.parametrize('changes', [
    {}, {'handlebar.inertia_scale': 0.1}, TORUS,
    {'handlebar.inertia_scale': 0.1, 'rear_body.inertia': list(ALTERNATIVE_RIDER_INERTIA)},
])
def test_tracked_curves_are_continuous(changes):
    model = model_of(**changes)
    h = 0.01
    sw = sweep(model, np.arange(0, 1001) * h)
    jumps = np.abs(np.diff(sw.eigenvalues[:, ~sw.trivial], axis=0))
    # Smooth branches move by |d lambda/dv| h; at a double root a branch turns like
    # sqrt(v - v*), so one step moves it by at most ~ c sqrt(h); a swap of two modes
    # would jump by their distance (> 1 / s here).
    assert jumps.max() < 3.0 * math.sqrt(h)
    # The same branches on a grid four times finer.
    fine = sweep(model, np.arange(0, 4001) * (h / 4))
    assert fine.modes == sw.modes
    np.testing.assert_allclose(fine.eigenvalues[::4], sw.eigenvalues, atol=1e-9)
    # A coarse grid is tracked on a refined grid inside: the same columns.
    coarse = sweep(model, np.arange(0, 21) * 0.5)
    assert coarse.modes == sw.modes
    np.testing.assert_allclose(coarse.eigenvalues, sw.eigenvalues[::50], atol=1e-9)


def test_sweep_columns_keep_a_pair_together(bicycle):
    sw = sweep(bicycle, np.linspace(0, 10, 501))
    a, b = sw.columns(WEAVE)
    complex_rows = sw.eigenvalues[:, a].imag != 0
    assert complex_rows.sum() > 400
    np.testing.assert_allclose(sw.eigenvalues[complex_rows, a],
                               np.conj(sw.eigenvalues[complex_rows, b]), atol=1e-9)


# -- internals against numpy --------------------------------------------------------------
def test_characteristic_polynomial_and_quartic_against_numpy():
    rng = np.random.default_rng(7)
    for name in ('meijaard2007-bicycle', 'seat-exs-es2-full'):
        b = core._blocks(model_of(name))
        for v in rng.uniform(-2, 12, 20):
            L = b.lateral(v)
            ref = np.poly(L)[1:]
            ours = (v ** np.arange(9)) @ b.charpoly.T
            np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    coeffs = rng.normal(size=(500, 4)) * rng.uniform(0.1, 50, size=(500, 1))
    roots, bad = core._quartic_roots(*coeffs.T)
    for k in np.nonzero(~bad)[0]:
        ref = np.roots(np.concatenate([[1.0], coeffs[k]]))
        d = np.abs(roots[k][:, None] - ref[None, :]).min(axis=1)
        assert d.max() < 1e-7 * max(1.0, np.abs(ref).max())
        assert np.all((roots[k].imag == 0) | (np.abs(roots[k].imag) > 0))


# -- input checks -------------------------------------------------------------------------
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


# -- design maps and studies --------------------------------------------------------------
def test_design_map_cells_match_the_closed_form():
    alphas = [0.1, 0.5, 1.0]
    dm = design_map(preset('seat-exs-es2'), 'handlebar.inertia_scale', alphas,
                    'gravity', [9.81], 0.0, 10.0, 0.05)
    assert dm.lower.shape == (1, 3) and dm.valid.all()
    for j, (alpha, brackets) in enumerate(zip(alphas, [((3.5, 5.5), (8.5, 9.8)),
                                                       ((5.5, 7.5), (8.5, 9.8)), None])):
        if brackets is None:
            assert math.isnan(dm.lower[0, j]) and dm.width[0, j] == 0
            continue
        weave, capsize = oracle_speeds(alpha, *brackets)
        assert abs(dm.lower[0, j] - weave) < 1e-8 and abs(dm.upper[0, j] - capsize) < 1e-8
        assert dm.width[0, j] == pytest.approx(capsize - weave, abs=1e-8)


def test_design_map_agrees_with_stability_and_flags_invalid_cells():
    nus = np.radians([14.0, 18.0, 22.0])
    alphas = [0.05, 0.2, 0.6]
    dm = design_map(preset('seat-exs-es2'), 'handlebar.inertia_scale', alphas,
                    'geometry.steer_axis_tilt', nus)
    for i, nu in enumerate(nus):
        for j, alpha in enumerate(alphas):
            r = stability(model_of(**{'handlebar.inertia_scale': alpha,
                                      'geometry.steer_axis_tilt': nu}))
            if r.stable_ranges:
                lo, hi = max(r.stable_ranges, key=lambda x: x[1] - x[0])
                assert abs(dm.lower[i, j] - lo) < 1e-8 and abs(dm.upper[i, j] - hi) < 1e-8
            else:
                assert dm.width[i, j] == 0
    bad = design_map(preset('seat-exs-es2'), 'rear_body.mass', [-1.0, 70.0],
                     'gravity', [9.81], 0, 10, 0.1)
    assert bad.valid.tolist() == [[False, True]] and 'rear_body.mass' in bad.errors[(0, 0)]


def test_studies_reproduce_the_paper_ranges():
    # Paper Sect. 4: alpha = 0.5: 6.22-9.18 (closed form: 6.17, README); alpha = 0.1:
    # 4.56-9.18; Alt rider alpha = 0.1: 4.53-9.18; every other scenario none.
    published = {('handlebar-inertia', 'alpha = 0.1'): (4.56, 9.18),
                 ('rider-inertia', 'Bm'): (4.56, 9.18),
                 ('rider-inertia', 'Alt'): (4.53, 9.18),
                 ('torus-aspect-ratio', 'hoop'): (4.53, 9.18)}
    assert set(STUDIES) == {'bicycle-vs-escooter', 'handlebar-inertia', 'rider-inertia',
                            'torus-aspect-ratio', 'ellipse-aspect-ratio',
                            'steer-axis-tilt', 'suspension'}
    for name, func in STUDIES.items():
        study = func(0.0, 10.0, 0.05)
        assert study.panels
        for panel in study.panels:
            for curve in panel.curves:
                ranges = curve.result.stable_ranges
                if curve.label in ('bicycle', 'alpha = 0.5'):
                    assert len(ranges) == 1
                    continue
                key = (name, curve.label)
                alpha = curve.parameters.handlebar_inertia_scale
                if key in published and alpha == 0.1:
                    np.testing.assert_allclose(ranges, [published[key]], atol=0.01)
                else:
                    assert ranges == [], (name, panel.title, curve.label)


@pytest.mark.parametrize('changes', [
    {}, TORUS, {'handlebar.inertia_scale': 0.1,
                'rear_body.inertia': list(ALTERNATIVE_RIDER_INERTIA)},
])
def test_one_speed_names_agree_with_the_sweep(changes):
    model = model_of(**changes)
    sw = sweep(model, np.linspace(0, 10, 1001))
    for v in (0.0, 0.55, 1.0, 3.3, 5.0, 7.77, 10.0):
        e = eigenvalues(model, v)
        k = int(round(v * 100))
        for z, mode in zip(e.eigenvalues[:4], e.modes[:4]):
            j = int(np.argmin(np.abs(sw.eigenvalues[k, :4] - z)))
            assert sw.modes[j] == mode, (v, z, mode)
