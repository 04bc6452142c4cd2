"""
Polynomials in the speed of many parameter sets at once (stacked :mod:`.polynomials`).

The lateral blocks' characteristic quartics by Newton's identities, the real roots of
stacked coefficient rows (numpy's companion matrices), their evaluation by Horner's
rule and the roots in many brackets at once (regula falsi, Illinois variant; compiled
for the roots of polynomials).  Coefficient rows hold the lowest degree first.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = []


def _conv(a, b):
    """Row-wise polynomial products of (K, m) and (K, n) coefficients, lowest first."""
    out = np.zeros((a.shape[0], a.shape[1] + b.shape[1] - 1))
    for i in range(a.shape[1]):
        out[:, i:i + b.shape[1]] += a[:, i:i + 1] * b
    return out


def _charpoly(L0, L1, L2):
    """(K, 4, 9): a3, a2, a1, a0 of det(lambda I - L(v)), as polynomials._charpoly per set."""
    P = np.stack([L0, L1, L2], axis=1)  # (K, 3, 4, 4)
    K = len(P)
    P2 = np.zeros((K, 5, 4, 4))
    for i in range(3):
        for j in range(3):
            P2[:, i + j] += P[:, i] @ P[:, j]

    def trace_product(A, B):
        T = np.einsum('kiab,kjba->kij', A, B)
        out = np.zeros((K, A.shape[1] + B.shape[1] - 1))
        for i in range(A.shape[1]):
            out[:, i:i + B.shape[1]] += T[:, i]
        return out
    p1 = np.trace(P, axis1=2, axis2=3)
    p2 = np.trace(P2, axis1=2, axis2=3)
    p3 = trace_product(P2, P)
    p4 = trace_product(P2, P2)

    def sub(a, b):
        n = max(a.shape[1], b.shape[1])
        out = np.zeros((K, n))
        out[:, :a.shape[1]] += a
        out[:, :b.shape[1]] -= b
        return out
    e1 = p1
    e2 = sub(_conv(e1, p1), p2) / 2
    e3 = sub(sub(_conv(e2, p1), _conv(e1, p2)), -p3) / 3
    e4 = sub(sub(sub(_conv(e3, p1), _conv(e2, p2)), -_conv(e1, p3)), p4) / 4
    out = np.zeros((K, 4, 9))
    for k, e in enumerate((-e1, e2, -e3, e4)):
        out[:, k, :min(9, e.shape[1])] = e[:, :9]
    return out


def _real_roots(c, lo, hi):
    """
    Real roots in (lo, hi) of each row of c (K, n), as polynomials._real_roots.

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


def _horner(c, v):
    """Evaluate rows of c (K, n) at v (K,), highest degree first as polynomials._horner."""
    acc = np.zeros_like(v)
    for j in range(c.shape[1] - 1, -1, -1):
        acc = acc * v + c[:, j]
    return acc


def _bracketed_roots(f, a, c, fa, fc):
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
        for _ in range(200):  # as _bracketed_roots, one bracket at a time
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


def _polynomial_roots(c, a, b, fa, fb):
    """
    Roots of the rows of c (K, n) in brackets [a, b] with a sign change, to the last bit.

    :func:`_bracketed_roots` with f the polynomial of each row by :func:`_horner`, compiled:
    the same steps, one bracket at a time.  ``fa``, ``fb`` are the values at the ends.
    """
    out = np.full(len(a), np.nan)
    _illinois_polynomials(np.ascontiguousarray(c, dtype=float), *(
        np.ascontiguousarray(x, dtype=float) for x in (a, b, fa, fb)), out)
    return out
