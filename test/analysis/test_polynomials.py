"""The characteristic polynomial and the quartic solver (analysis/polynomials.py) against numpy."""

from escooter_stability.analysis.blocks import blocks_of
from escooter_stability.analysis.polynomials import quartic_roots
import numpy as np

from support.analysis_models import model_of


def test_characteristic_polynomial_and_quartic_against_numpy():
    rng = np.random.default_rng(7)
    for name in ('meijaard2007-bicycle', 'seat-exs-es2-full'):
        b = blocks_of(model_of(name))
        for v in rng.uniform(-2, 12, 20):
            L = b.lateral(v)
            ref = np.poly(L)[1:]
            ours = (v ** np.arange(9)) @ b.charpoly.T
            np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    coeffs = rng.normal(size=(500, 4)) * rng.uniform(0.1, 50, size=(500, 1))
    roots, bad = quartic_roots(*coeffs.T)
    for k in np.nonzero(~bad)[0]:
        ref = np.roots(np.concatenate([[1.0], coeffs[k]]))
        d = np.abs(roots[k][:, None] - ref[None, :]).min(axis=1)
        assert d.max() < 1e-7 * max(1.0, np.abs(ref).max())
        assert np.all((roots[k].imag == 0) | (np.abs(roots[k].imag) > 0))
