"""
analysis/batched/polynomials.py: stacked polynomials against numpy's one at a time.

And against its twin, analysis/polynomials.py: each function that both modules define
(same name, same signature) gives row by row what the one-set function gives for one set.
"""

import inspect

from escooter_stability.analysis import polynomials as one
from escooter_stability.analysis.batched import polynomials as many
from escooter_stability.analysis.batched.polynomials import (
    bracketed_roots, charpoly, horner, hurwitz, polynomial_roots)
import numpy as np
from numpy.polynomial import polynomial as P


def _random_blocks(K, seed):
    rng = np.random.default_rng(seed)
    return tuple(rng.normal(size=(K, 4, 4)) * s for s in (3.0, 1.0, 0.3))


def test_characteristic_polynomials_are_det_of_lambda_minus_L():
    L = _random_blocks(20, 1)
    cp = charpoly(L)
    for k in range(20):
        for v in (-1.3, 0.0, 0.7, 4.0):
            Lv = L[0][k] + v * L[1][k] + v * v * L[2][k]
            want = np.poly(Lv)[1:]  # a3, a2, a1, a0 from the eigenvalues
            got = [P.polyval(v, cp[k, j]) for j in range(4)]
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * (1 + v * v) ** 4)


def test_hurwitz_polynomials_are_the_products_of_the_coefficients():
    cp = charpoly(_random_blocks(20, 2))
    h = hurwitz(cp)
    for k in range(20):
        a3, a2, a1, a0 = (np.trim_zeros(cp[k, j], 'b') for j in range(4))
        want = P.polysub(P.polysub(P.polymul(P.polymul(a3, a2), a1), P.polymul(a1, a1)),
                         P.polymul(P.polymul(a3, a3), a0))
        scale = np.max(np.abs(want))
        np.testing.assert_allclose(h[k, :len(want)], want, rtol=0, atol=1e-13 * scale)
        assert not np.any(h[k, len(want):])


def test_polynomial_roots_are_those_of_the_generic_bracketing():
    rng = np.random.default_rng(3)
    c = rng.normal(size=(50, 9))
    a, b = np.full(50, -0.5), np.full(50, 0.5)
    c[:, 0] = rng.uniform(-0.1, 0.1, 50)  # a root near 0 in most rows
    fa, fb = horner(c, a), horner(c, b)
    go = (fa < 0) != (fb < 0)
    assert go.sum() > 10
    got = polynomial_roots(c[go], a[go], b[go], fa[go], fb[go])
    want = bracketed_roots(lambda v, k: horner(c[go][k], v), a[go], b[go], fa[go], fb[go])
    assert got.tolist() == want.tolist()
    assert np.all(np.abs(horner(c[go], got)) < 1e-14 * np.sum(np.abs(c[go]), axis=1))


TWINS = ('charpoly', 'horner', 'hurwitz', 'quartic_roots', 'real_roots')


def test_the_twins_have_the_same_public_names_and_signatures():
    assert set(TWINS) <= set(one.__all__) & set(many.__all__)
    for name in TWINS:
        assert (inspect.signature(getattr(many, name))
                == inspect.signature(getattr(one, name))), name


def test_batched_charpoly_and_hurwitz_are_the_one_set_ones_per_row():
    L = _random_blocks(30, 4)
    cp = many.charpoly(L)
    h = many.hurwitz(cp)
    for k in range(30):
        want = one.charpoly(tuple(x[k] for x in L))
        # Same Newton's identities, summed in another order (compiled loops, einsum).
        np.testing.assert_allclose(cp[k], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        hk = one.hurwitz(cp[k])  # on the same coefficients: only the summation order differs
        np.testing.assert_allclose(h[k], hk[:13], rtol=0, atol=1e-13 * np.abs(hk).max())
        assert not np.any(hk[13:])


def test_batched_real_roots_are_the_one_set_ones_per_row():
    rng = np.random.default_rng(5)
    c = rng.normal(size=(200, 9))
    c[:40, 5:] = 0.0  # lower degrees
    c[40:60, 1:] = 0.0  # constants: no roots
    c[60:80, 2:] = 0.0  # straight lines
    c[80:90] = 0.0  # zero polynomials
    c[90:100, -1] = 1e-16  # a negligible top coefficient, dropped by both
    lo, hi = -1.5, 2.0
    got = many.real_roots(c, lo, hi)
    total = 0
    for k in range(len(c)):
        want = sorted(one.real_roots(c[k], lo, hi))
        row = got[k][np.isfinite(got[k])].tolist()
        assert len(row) == len(want), k
        np.testing.assert_allclose(row, want, rtol=0, atol=1e-12)
        total += len(want)
    assert total == np.isfinite(got).sum() and total > 100


def test_batched_horner_is_the_one_set_horner_per_row():
    rng = np.random.default_rng(6)
    c = rng.normal(size=(100, 13)) * 10.0 ** rng.integers(-5, 5, size=(100, 13))
    v = rng.uniform(-12.0, 12.0, 100)
    got = many.horner(c, v)
    assert got.tolist() == [one.horner(c[k], float(v[k])) for k in range(100)]


def test_batched_quartic_roots_is_the_one_set_function():
    assert many.quartic_roots is one.quartic_roots
