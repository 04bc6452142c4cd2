"""
Small dense linear algebra for the compiled simulator, in numba without LAPACK.

The systems of one right-hand side are small (the 6 x 6 Newton Jacobian, the 10 x 10
dependent block of D, the k x k reduced mass matrix T^T M T with k = 3 or 5): LU
factorization with partial pivoting (the unblocked algorithm of LAPACK's ``dgetf2``)
written out in loops costs far less than a LAPACK call through numba, which copies
to Fortran order and allocates its work arrays every time.

Not cached on its own: its functions are compiled into their callers of
:mod:`.compiled_model` and :mod:`.compiled_outputs`, whose caches are trusted only while
this file has the hash they record (:mod:`.compiled_cache`).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ['lu_factor', 'lu_solve', 'lu_solve_transposed', 'solve']

_jit = numba.njit(nogil=True)


@_jit
def lu_factor(A):
    """
    Return (LU, pivots, ok) of the square matrix A (not modified).

    P A = L U with unit lower L below the diagonal of ``LU`` and U on and above it;
    ``pivots[k]`` is the row swapped with row k at step k; ``ok`` is False for an
    exactly singular or non-finite pivot.
    """
    n = A.shape[0]
    LU = A.copy()
    piv = np.empty(n, dtype=np.int64)
    ok = True
    for k in range(n):
        p = k
        big = abs(LU[k, k])
        for i in range(k + 1, n):
            a = abs(LU[i, k])
            if a > big:
                big, p = a, i
        piv[k] = p
        if not big > 0.0 or not np.isfinite(big):
            ok = False
            continue
        if p != k:
            for j in range(n):
                LU[k, j], LU[p, j] = LU[p, j], LU[k, j]
        inv = 1.0 / LU[k, k]
        for i in range(k + 1, n):
            LU[i, k] *= inv
            m = LU[i, k]
            if m != 0.0:
                for j in range(k + 1, n):
                    LU[i, j] -= m * LU[k, j]
    return LU, piv, ok


@_jit
def lu_solve(LU, piv, b):
    """Return x of A x = b (b a vector) from :func:`lu_factor`'s (LU, pivots)."""
    n = LU.shape[0]
    x = b.copy()
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= LU[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * x[j]
        x[i] = s / LU[i, i]
    return x


@_jit
def lu_solve_transposed(LU, piv, b):
    """Return x of A^T x = b from :func:`lu_factor`'s (LU, pivots) of A."""
    n = LU.shape[0]
    x = b.copy()
    # A^T = U^T L^T P: solve U^T z = b, then L^T w = z, then x = P^T w.
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= LU[j, i] * x[j]
        x[i] = s / LU[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= LU[j, i] * x[j]
        x[i] = s
    for k in range(n - 1, -1, -1):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    return x


@_jit
def solve(A, b):
    """Return (x, ok) of A x = b (b a vector)."""
    LU, piv, ok = lu_factor(A)
    if not ok:
        return np.zeros(b.shape[0]), False
    return lu_solve(LU, piv, b), True
