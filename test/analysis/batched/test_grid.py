"""analysis/batched_grid.py: the Routh-Hurwitz flags against LAPACK's eigenvalues."""

from escooter_stability.analysis.batched.grid import flag_changes, stable_flags
import numpy as np
import pytest


def test_flags_are_where_every_root_has_a_negative_real_part():
    rng = np.random.default_rng(3)
    R, N = 30, 200
    roots = rng.uniform(-3, 1, (R, N, 4)).astype(complex)
    roots[:, ::2, 2] += 1j * rng.uniform(0.5, 2, (R, N // 2))
    roots[:, ::2, 3] = np.conj(roots[:, ::2, 2])
    coeffs = np.empty((R, 4, N))
    for r in range(R):
        for n in range(N):
            coeffs[r, :, n] = np.poly(roots[r, n]).real[1:]
    sus_stable = rng.random(R) < 0.8
    flags = stable_flags(coeffs, sus_stable)
    for r in range(R):
        for n in range(N):
            lam = np.roots(np.concatenate([[1.0], coeffs[r, :, n]]))
            want = bool(np.max(lam.real) < -1e-9) and bool(sus_stable[r])
            if abs(np.max(lam.real)) > 1e-9:
                assert flags[r, n] == want
    assert flags.any() and (~flags).any()


@pytest.mark.parametrize('p_change', [0.01, 0.3])  # few, and more than the first room
def test_flag_changes_are_where_neighbouring_flags_differ(p_change):
    rng = np.random.default_rng(4)
    flags = np.cumsum(rng.random((40, 300)) < p_change, axis=1) % 2 == 1
    flags[7] = True  # a row without changes
    rows, steps = flag_changes(flags)
    want_rows, want_steps = np.nonzero(flags[:, 1:] != flags[:, :-1])
    assert rows.tolist() == want_rows.tolist() and steps.tolist() == want_steps.tolist()
    assert len(rows) > 0
