"""
analysis/batched_tracking.py: the compiled quartic, the Rouché certificate, Orlando's formula.

The references are independent of the code under test: LAPACK's eigenvalues of L(v)
(numpy.linalg.eigvals), the product of pairwise root sums, numpy.roots, and the
one-set path's own tracking (analysis.sweep).
"""

import itertools

from escooter_stability.analysis import sweep
from escooter_stability.analysis.batched import tracking as bt
from escooter_stability.analysis.batched.polynomials import charpoly
from escooter_stability.analysis.polynomials import quartic_roots
from escooter_stability.analysis.speeds import speed_grid
from escooter_stability.model import LinearizedModel
from escooter_stability.model.batched import build_models
from escooter_stability.parameters import preset
import numpy as np
import pytest


def es2_variants(count, seed):
    rng = np.random.default_rng(seed)
    base = preset('seat-exs-es2')
    return [base.updated({
        'geometry.steer_axis_tilt': rng.uniform(0.2, 0.6),
        'handlebar.inertia_scale': rng.uniform(0.05, 1.5),
        'front_wheel.torus_aspect_ratio': rng.uniform(0.0, 0.4),
        'front_wheel.ellipse_aspect_ratio': rng.uniform(0.8, 1.2)}) for _ in range(count)]


@pytest.fixture(scope='module')
def lateral():
    """Return (sets, (L0, L1, L2), charpoly, grid, coefficients on it) of 40 ES2 variants."""
    sets = es2_variants(40, 5)
    batch = build_models(sets)[0][0]
    lat = list(batch.lateral_indices)
    L = tuple(np.ascontiguousarray(A[:, lat][:, :, lat]) for A in (batch.J0, batch.J1, batch.J2))
    cp = charpoly(L)
    grid = speed_grid(0.0, 10.0, 0.01)
    coeffs = np.einsum('rkd,dn->rkn', cp, grid[None, :] ** np.arange(9)[:, None])
    return sets, L, cp, grid, coeffs


def test_compiled_quartic_is_the_numpy_formula_and_finds_the_roots():
    rng = np.random.default_rng(0)
    cases = []
    for _ in range(400):  # 4 real, 2 real + a pair, 2 pairs
        kind = rng.integers(3)
        re = rng.uniform(-10, 10, 4)
        im = rng.uniform(0.1, 5, 2)
        if kind == 0:
            roots = re
        elif kind == 1:
            roots = [re[0], re[1], re[2] + 1j * im[0], re[2] - 1j * im[0]]
        else:
            roots = [re[0] + 1j * im[0], re[0] - 1j * im[0], re[1] + 1j * im[1],
                     re[1] - 1j * im[1]]
        cases.append(np.poly(roots).real[1:])
    cases = np.array(cases)
    want, bad = quartic_roots(*cases.T)
    out = np.empty(4, complex)
    for c, w, b, coeff in zip(cases, want, bad, cases):
        ok = bt._quartic(*c, out)
        assert ok == (not b)
        assert np.array_equal(out.imag == 0, w.imag == 0)
        assert np.allclose(out, w, rtol=1e-13, atol=1e-13)
        # And they are the roots (numpy.roots: a companion matrix, LAPACK).
        ref = np.sort_complex(np.roots(np.concatenate([[1.0], coeff])))
        assert np.allclose(np.sort_complex(out), ref, rtol=1e-8, atol=1e-8)


def test_orlando_formula_for_the_hurwitz_determinant():
    rng = np.random.default_rng(1)
    for _ in range(200):
        re, im = rng.uniform(-5, 5, 3), rng.uniform(0.1, 3)
        roots = [re[0], re[1], re[2] + 1j * im, re[2] - 1j * im]
        _, a3, a2, a1, a0 = np.poly(roots).real
        h3 = a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0
        pairs = np.prod([x + y for x, y in itertools.combinations(roots, 2)]).real
        assert h3 == pytest.approx(pairs, rel=1e-9, abs=1e-9)


def test_certified_intervals_keep_one_eigenvalue_per_disc(lateral):
    """Where Rouché's certificate holds, LAPACK's eigenvalues at every speed agree."""
    sets, L, cp, grid, coeffs = lateral
    rho = np.zeros(6)
    dist = np.zeros((4, 4))
    lam = np.empty(4, complex)
    certified = failed = 0
    for r in range(len(sets)):
        for i0 in range(0, len(grid) - 20, 20):
            i1 = i0 + 20
            assert bt._roots_at(coeffs, r, i0, lam)
            if not bt._certify(cp, r, grid[i0], grid[i1], lam, rho, dist):
                assert rho[5] >= 1.0 or rho[0] <= 1e-6 * (1 + np.max(np.abs(lam)))
                failed += 1
                continue
            assert 0.0 < rho[5] < 1.0
            certified += 1
            for i in range(i0, i1 + 1):
                v = grid[i]
                ev = np.linalg.eigvals(L[0][r] + v * L[1][r] + v * v * L[2][r])
                d = np.abs(ev[:, None] - lam[None, :])  # [eigenvalue, disc]
                inside = d < rho[0]
                assert np.all(inside.sum(axis=0) == 1) and np.all(inside.sum(axis=1) == 1)
                # ... and in the tighter disc given for its sign, where there is one.
                for k in range(4):
                    assert np.min(d[:, k]) < rho[1 + k] * (1 + 1e-9)
    assert certified > failed > 0  # both outcomes are exercised


def test_names_and_first_crossing_steps_match_the_sweep(lateral):
    sets, L, cp, grid, coeffs = lateral
    names, brackets, exotic = bt.track_and_cross(cp, coeffs, grid)
    rows, kind, k = brackets[:3]
    for r, p in enumerate(sets):
        if exotic[r]:
            continue
        sw = sweep(LinearizedModel(p), grid)
        labels = ('weave', 'capsize', 'castering')
        assert sorted(labels[j] for j in names[r]) == sorted(sw.modes[:4])
        re = sw.eigenvalues[:, :4].real
        for want_kind, name, stabilizing in ((0, 'weave', True), (1, 'capsize', False)):
            steps = k[(rows == r) & (kind == want_kind)]
            # The sweep's columns of that name change sign in their first step too.
            cols = [j for j in range(4) if sw.modes[j] == name]
            if name == 'capsize':  # a real weave branch through zero is a capsize
                cols = list(range(4))
            first = None
            for j in cols:
                neg = re[:, j] < 0
                for s in np.nonzero(neg[1:] != neg[:-1])[0]:
                    real = sw.eigenvalues[s, j].imag == 0 and sw.eigenvalues[s + 1, j].imag == 0
                    named = ('capsize' if sw.modes[j] == 'weave' and real else sw.modes[j])
                    if named == name and bool(neg[s + 1]) == stabilizing:
                        first = s if first is None else min(first, s)
            if first is None:
                assert steps.size == 0
            else:
                assert steps.size and np.all(steps == first)
