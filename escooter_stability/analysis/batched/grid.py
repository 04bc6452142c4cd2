"""
The Routh-Hurwitz stability flags of many parameter sets on the speed grid, compiled.

The lateral quartic lambda^4 + a3 lambda^3 + a2 lambda^2 + a1 lambda + a0 has all roots
in the open left half-plane exactly when a3, a2, a1, a0 > 0 and the Hurwitz determinant
H3 = a3 a2 a1 - a1^2 - a3^2 a0 > 0 (the test :mod:`.design` applies).  One pass over
the coefficients per set (numba), where numpy would make five temporaries of the grid.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ['flag_changes', 'stable_flags']


_jit = numba.njit(cache=True, nogil=True)


@_jit
def _flags(coeffs, sus_stable, out):
    for r in range(coeffs.shape[0]):
        if not sus_stable[r]:
            continue
        for i in range(coeffs.shape[2]):
            a3, a2, a1, a0 = coeffs[r, 0, i], coeffs[r, 1, i], coeffs[r, 2, i], coeffs[r, 3, i]
            h3 = a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0
            out[r, i] = a3 > 0.0 and a2 > 0.0 and a1 > 0.0 and a0 > 0.0 and h3 > 0.0


def stable_flags(coeffs: np.ndarray, sus_stable: np.ndarray) -> np.ndarray:
    """
    Return the flags (R, N) of the grid speeds where the set's lateral block is stable.

    Parameters
    ----------
    coeffs : ndarray (R, 4, N)
        a3, a2, a1, a0 of each set's lateral quartic at the grid speeds.
    sus_stable : ndarray (R,) of bool
        Whether the set's suspension block (which does not depend on the speed) is
        stable; where it is not, no speed is.

    """
    out = np.zeros((coeffs.shape[0], coeffs.shape[2]), dtype=bool)
    _flags(np.ascontiguousarray(coeffs, dtype=float), np.asarray(sus_stable, dtype=bool), out)
    return out


@_jit
def _changes(flags, rows, steps):
    n = 0
    for r in range(flags.shape[0]):
        for k in range(flags.shape[1] - 1):
            if flags[r, k] != flags[r, k + 1]:
                if n < rows.shape[0]:
                    rows[n], steps[n] = r, k
                n += 1
    return n


def flag_changes(flags: np.ndarray):
    """
    Return (rows, steps): the grid steps k of each row where flags[r, k] != flags[r, k + 1].

    In row-major order, as ``numpy.nonzero(flags[:, 1:] != flags[:, :-1])``.
    """
    flags = np.ascontiguousarray(flags, dtype=bool)
    rows, steps = np.empty(64, np.int64), np.empty(64, np.int64)
    n = _changes(flags, rows, steps)
    if n > rows.shape[0]:  # rare: room for all of them, and again
        rows, steps = np.empty(n, np.int64), np.empty(n, np.int64)
        _changes(flags, rows, steps)
    return rows[:n], steps[:n]
