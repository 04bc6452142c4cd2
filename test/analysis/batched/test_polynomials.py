"""analysis/batched_polynomials.py: stacked polynomials against numpy's one at a time."""

from escooter_stability.analysis.batched.polynomials import (
    _bracketed_roots, _charpoly, _horner, _hurwitz, _polynomial_roots)
import numpy as np
from numpy.polynomial import polynomial as P


def _random_blocks(K, seed):
    rng = np.random.default_rng(seed)
    return tuple(rng.normal(size=(K, 4, 4)) * s for s in (3.0, 1.0, 0.3))


def test_characteristic_polynomials_are_det_of_lambda_minus_L():
    L = _random_blocks(20, 1)
    cp = _charpoly(*L)
    for k in range(20):
        for v in (-1.3, 0.0, 0.7, 4.0):
            Lv = L[0][k] + v * L[1][k] + v * v * L[2][k]
            want = np.poly(Lv)[1:]  # a3, a2, a1, a0 from the eigenvalues
            got = [P.polyval(v, cp[k, j]) for j in range(4)]
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * (1 + v * v) ** 4)


def test_hurwitz_polynomials_are_the_products_of_the_coefficients():
    cp = _charpoly(*_random_blocks(20, 2))
    h = _hurwitz(cp)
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
    fa, fb = _horner(c, a), _horner(c, b)
    go = (fa < 0) != (fb < 0)
    assert go.sum() > 10
    got = _polynomial_roots(c[go], a[go], b[go], fa[go], fb[go])
    want = _bracketed_roots(lambda v, k: _horner(c[go][k], v), a[go], b[go], fa[go], fb[go])
    assert got.tolist() == want.tolist()
    assert np.all(np.abs(_horner(c[go], got)) < 1e-14 * np.sum(np.abs(c[go]), axis=1))
