"""
Polynomials in the speed of many parameter sets at once: the twin of :mod:`..polynomials`.

``charpoly``, ``hurwitz``, ``real_roots``, ``horner`` and ``quartic_roots`` have the names
and signatures of their one-set twins in :mod:`escooter_stability.analysis.polynomials`
and give, row by row, what those give for one set (``quartic_roots`` is the one-set
function itself, which already takes stacked coefficients);
``test/analysis/batched/test_polynomials.py`` compares each pair on random input.

The lateral blocks' characteristic quartics by Newton's identities, the real roots of
stacked coefficient rows (numpy's companion matrices), their evaluation by Horner's
rule and the roots in many brackets at once (regula falsi, Illinois variant; compiled
for the roots of polynomials).  Coefficient rows hold the lowest degree first.
"""

from __future__ import annotations

import numba
import numpy as np

from ..polynomials import quartic_roots

__all__ = ['bracketed_roots', 'charpoly', 'horner', 'hurwitz', 'polynomial_roots',
           'quartic_roots', 'real_roots']


_jit = numba.njit(cache=True, nogil=True)


@_jit
def _charpolys(L0, L1, L2, out):
    P = np.empty((3, 4, 4))
    P2 = np.empty((5, 4, 4))
    p = np.empty((4, 9))  # traces of L(v)^1..4 as polynomials in v
    e = np.empty((5, 9))  # elementary symmetric functions e0..e4 of the eigenvalues
    for k in range(L0.shape[0]):
        P[0], P[1], P[2] = L0[k], L1[k], L2[k]
        P2[:] = 0.0
        for i in range(3):
            for j in range(3):
                for a in range(4):
                    for b in range(4):
                        acc = 0.0
                        for c in range(4):
                            acc += P[i, a, c] * P[j, c, b]
                        P2[i + j, a, b] += acc
        p[:] = 0.0
        for i in range(3):
            for a in range(4):
                p[0, i] += P[i, a, a]
        for i in range(5):
            for a in range(4):
                p[1, i] += P2[i, a, a]
        for i in range(5):
            for j in range(3):  # tr(L^3) = tr(L^2 L)
                acc = 0.0
                for a in range(4):
                    for b in range(4):
                        acc += P2[i, a, b] * P[j, b, a]
                p[2, i + j] += acc
            for j in range(5):  # tr(L^4) = tr(L^2 L^2)
                acc = 0.0
                for a in range(4):
                    for b in range(4):
                        acc += P2[i, a, b] * P2[j, b, a]
                p[3, i + j] += acc
        # Newton's identities: m e_m = sum_{i=1..m} (-1)^(i-1) e_{m-i} p_i.
        e[:] = 0.0
        e[0, 0] = 1.0
        for m in range(1, 5):
            for i in range(1, m + 1):
                sign = 1.0 if i % 2 == 1 else -1.0
                for d in range(9):
                    if e[m - i, d] != 0.0:
                        for f in range(9 - d):
                            e[m, d + f] += sign * e[m - i, d] * p[i - 1, f]
            for d in range(9):
                e[m, d] /= m
        for d in range(9):
            out[k, 0, d] = -e[1, d]
            out[k, 1, d] = e[2, d]
            out[k, 2, d] = -e[3, d]
            out[k, 3, d] = e[4, d]


def charpoly(L):
    """
    (K, 4, 9): a3, a2, a1, a0 of det(lambda I - L(v)), as polynomials.charpoly per set.

    ``L`` is (L0, L1, L2), each (K, 4, 4): the lateral blocks of K sets.
    """
    L0, L1, L2 = L
    out = np.empty((L0.shape[0], 4, 9))
    _charpolys(*(np.ascontiguousarray(A, dtype=float) for A in (L0, L1, L2)), out)
    return out


@_jit
def _hurwitz_rows(charpoly, out):
    for k in range(charpoly.shape[0]):
        a3, a2, a1, a0 = charpoly[k, 0], charpoly[k, 1], charpoly[k, 2], charpoly[k, 3]
        for n in range(out.shape[1]):
            acc = 0.0
            for i in range(min(n, 2) + 1):  # a3 a2 a1 (degrees 2 + 4 + 6)
                for j in range(min(n - i, 4) + 1):
                    if n - i - j <= 6:
                        acc += a3[i] * a2[j] * a1[n - i - j]
            for i in range(max(0, n - 6), min(n, 6) + 1):  # a1^2
                acc -= a1[i] * a1[n - i]
            for i in range(min(n, 2) + 1):  # a3^2 a0 (degrees 2 + 2 + 8)
                for j in range(min(n - i, 2) + 1):
                    if n - i - j <= 8:
                        acc -= a3[i] * a3[j] * a0[n - i - j]
            out[k, n] = acc


def hurwitz(coefficients):
    """
    (K, 13): H3 = a3 a2 a1 - a1^2 - a3^2 a0 of each row of ``coefficients`` (K, 4, 9).

    Degree 12 at most: a3, a2, a1, a0 have degrees 2, 4, 6, 8 in v (polynomials.hurwitz
    per set, whose higher coefficients are zero).
    """
    out = np.empty((coefficients.shape[0], 13))
    _hurwitz_rows(np.ascontiguousarray(coefficients, dtype=float), out)
    return out


def real_roots(c, lo, hi):
    """
    Real roots in (lo, hi) of each row of c (K, n), as polynomials.real_roots.

    Returns (K, w): each row's roots in increasing order, padded with inf.
    """
    scale_v = max(abs(lo), abs(hi), 1.0)
    weights = np.abs(c) * scale_v ** np.arange(c.shape[1])
    top = weights.max(axis=1)
    keep = weights > 1e-13 * top[:, None]
    length = np.where(top > 0, c.shape[1] - np.argmax(keep[:, ::-1], axis=1), 0)
    found = []
    for n in np.unique(length).tolist():
        if n < 2:
            continue
        rows = np.nonzero(length == n)[0]
        cc = c[rows, :n]
        if n == 2:
            roots = (-cc[:, 0] / cc[:, 1])[:, None].astype(complex)
        else:
            m = n - 1  # numpy's polycompanion, reversed as polyroots does
            mat = np.zeros((len(rows), m, m))
            mat[:, np.arange(1, m), np.arange(m - 1)] = 1.0
            mat[:, :, -1] -= cc[:, :-1] / cc[:, -1:]
            roots = np.sort(np.linalg.eigvals(mat[:, ::-1, ::-1]), axis=1)
        real = np.abs(roots.imag) <= 1e-6 * (1.0 + np.abs(roots.real))
        inside = real & (roots.real > lo) & (roots.real < hi)
        k, j = np.nonzero(inside)
        found.append((rows[k], roots.real[k, j]))
    r = np.concatenate([x[0] for x in found]) if found else np.zeros(0, np.intp)
    v = np.concatenate([x[1] for x in found]) if found else np.zeros(0)
    return _padded(r, v, len(c))


def _padded(rows, values, K):
    """Rows (K, w) of the values of each row in increasing order, padded with inf."""
    order = np.lexsort((values, rows))
    rows, values = rows[order], values[order]
    counts = np.bincount(rows, minlength=K)
    out = np.full((K, max(int(counts.max(initial=0)), 1)), np.inf)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    out[rows, np.arange(len(rows)) - start[rows]] = values
    return out


def horner(c, v):
    """Evaluate rows of c (K, n) at v (K,) by Horner's rule, as polynomials.horner per row."""
    acc = np.zeros_like(v)
    for j in range(c.shape[1] - 1, -1, -1):
        acc = acc * v + c[:, j]
    return acc


def bracketed_roots(f, a, c, fa, fc):
    """
    Roots of f in brackets [a, c] (arrays) with a sign change, to the last bit.

    The Illinois variant of regula falsi, with a bisection step wherever the bracket
    did not halve: the few evaluations of a secant method, the guarantee of bisection.
    f takes the speeds of the rows still open and their row indices.
    """
    a, c, fa, fc = a.copy(), c.copy(), fa.copy(), fc.copy()
    out = np.full(len(a), np.nan)
    open_ = np.arange(len(a))
    slow = np.zeros(len(a), dtype=bool)
    for _ in range(200):
        ao, co, fao, fco = a[open_], c[open_], fa[open_], fc[open_]
        m = 0.5 * (ao + co)
        done = (m == ao) | (m == co)
        out[open_[done]] = m[done]
        keep = ~done
        open_, ao, co, fao, fco, m = (x[keep] for x in (open_, ao, co, fao, fco, m))
        if not open_.size:
            break
        with np.errstate(invalid='ignore', divide='ignore'):
            x = co - fco * (co - ao) / (fco - fao)
        x = np.where(slow[open_] | ~((x > ao) & (x < co)), m, x)
        fx = f(x, open_)
        zero = fx == 0.0
        out[open_[zero]] = x[zero]
        width = co - ao
        left = (fx < 0) == (fao < 0)  # the root is in [x, c]
        # Illinois: halve the value at the end that stays, so that it moves too.
        a[open_] = np.where(left, x, ao)
        c[open_] = np.where(left, co, x)
        fa[open_] = np.where(left, fx, 0.5 * fao)
        fc[open_] = np.where(left, 0.5 * fco, fx)
        slow[open_] = (c[open_] - a[open_]) > 0.5 * width
        open_ = open_[~zero]
    return out


@numba.njit(cache=True, nogil=True)
def _illinois_polynomials(c, a, b, fa, fb, out):
    for t in range(a.shape[0]):
        lo, hi, flo, fhi = a[t], b[t], fa[t], fb[t]
        slow = False
        for _ in range(200):  # as bracketed_roots, one bracket at a time
            m = 0.5 * (lo + hi)
            if m == lo or m == hi:
                out[t] = m
                break
            x = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else m
            if slow or not (x > lo and x < hi):
                x = m
            fx = 0.0
            for j in range(c.shape[1] - 1, -1, -1):
                fx = fx * x + c[t, j]
            if fx == 0.0:
                out[t] = x
                break
            width = hi - lo
            if (fx < 0) == (flo < 0):
                lo, flo, fhi = x, fx, 0.5 * fhi
            else:
                hi, fhi, flo = x, fx, 0.5 * flo
            slow = (hi - lo) > 0.5 * width


def polynomial_roots(c, a, b, fa, fb):
    """
    Roots of the rows of c (K, n) in brackets [a, b] with a sign change, to the last bit.

    :func:`bracketed_roots` with f the polynomial of each row by :func:`horner`, compiled:
    the same steps, one bracket at a time.  ``fa``, ``fb`` are the values at the ends.
    """
    out = np.full(len(a), np.nan)
    _illinois_polynomials(np.ascontiguousarray(c, dtype=float), *(
        np.ascontiguousarray(x, dtype=float) for x in (a, b, fa, fb)), out)
    return out
