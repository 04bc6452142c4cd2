"""
Tracked, named lateral branches of many parameter sets from a few speeds of the grid.

:mod:`.tracking` matches the four lateral eigenvalues between neighbouring speeds of
the grid (nearest neighbours) and names each tracked column by votes.  Far from any
near-collision of eigenvalues that matching is the identity, so here the eigenvalues
are computed only at nodes (every :data:`STRIDE` grid steps at first) and a grid
interval [v_a, v_b] between two nodes is skipped when a certificate proves that the
step-by-step tracking inside it could not have done anything else:

- Rouché's theorem on the characteristic quartic p(lambda; v): each eigenvalue
  lambda_i of L(v_a) has a disc of radius rho (a fraction :data:`RHO` of the least
  distance between them) that holds exactly one eigenvalue of L(v) for every v in the
  interval, because on its circle |p(lambda; v) - p(lambda; v_a)| < |p(lambda; v_a)|.
  The left side is bounded by the first v-derivative of the coefficients at v_a, a
  bound on the second over the interval, and the growth of lambda^k on the disc; the
  right side by rho prod_{j != i} (|lambda_i - lambda_j| - rho).
- With rho under a quarter of the distances, the nearest neighbour of a value in one
  disc is the value in the same disc at the next speed: the tracked columns keep their
  discs and the number of complex pairs (a disc on the real axis holds a real root)
  stays the same, so the votes of :func:`.tracking.vote_names` over the interval are
  those of its first node times the number of grid speeds.
- A real part can change sign only in a disc that touches the imaginary axis.  For at
  most one such real root (or pair) its sign at each grid speed follows from the sign
  of det L(v) = a0 = prod lambda_j (or of the Hurwitz determinant, by Orlando's
  formula H3 = a3 a2 a1 - a1^2 - a3^2 a0 = prod_{i<j} (lambda_i + lambda_j)) and the
  fixed signs of the other factors, so its crossings are found on the grid.

After a certified interval the next is as long as the last one's Rouché ratio (bound
over what it must stay below) predicts, the bound growing about linearly with the
length; an interval that fails is halved down to :data:`MIN_STRIDE` steps and then
tracked step by step exactly as :func:`.tracking.track` does.  Each set is one pass of a
compiled loop (numba): numpy's vectorized form of the same work spends more time on
temporaries than on arithmetic.  The result, the names of the tracked columns and the
grid steps of the weave and capsize crossings, is what tracking every grid speed
gives; the test suite checks it against :func:`~escooter_stability.analysis.stability`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .. import tracking

__all__ = ['track_and_cross']

#: Grid steps between the first nodes (and after step-by-step tracking).
STRIDE = 20
#: Longest interval tried after certified ones (grid steps).
MAX_STRIDE = 160
#: The next interval's length: this fraction of the length at which the last certified
#: interval's worst Rouché ratio would reach 1.
GROW = 0.85
#: Intervals not certified at this many steps are tracked step by step.
MIN_STRIDE = 5
#: Disc radius as a fraction of the least distance between the eigenvalues at a node.
RHO = 1.0 / 4.5
#: Rouché's inequality must hold with this factor to spare (the roots are computed).
SPARE = 0.9
#: Crossing events kept per set (more: the set is left to the one-set path).
MAX_EVENTS = 64

PERMS = np.ascontiguousarray(tracking.PERMS, dtype=np.int64)
COMPOSE = np.ascontiguousarray(tracking.COMPOSE, dtype=np.int64)
CODE_TO_PERM = np.ascontiguousarray(tracking.CODE_TO_PERM, dtype=np.int64)
_ASSIGN = np.ascontiguousarray(tracking.LATERAL_ASSIGNMENTS, dtype=np.int64)
_WEAVE, _CAPSIZE, _CASTERING = 0, 1, 2  # label indices, as batched._LABELS

# Every compiled function lives in this one module: numba's on-disk cache does not
# notice changes to compiled code in other files (nor to module constants elsewhere).
_jit = numba.njit(cache=True, nogil=True)


@_jit
def _quartic(a, b, c, d, out):
    """polynomials.quartic_roots for one quartic; False where that flags it degenerate."""
    a4 = a * 0.25
    a2 = a4 * a4
    p = b - 6.0 * a2
    q = c - 2.0 * a4 * b + 8.0 * a2 * a4
    r = d - a4 * c + a2 * b - 3.0 * a2 * a2
    A3 = p / 3.0
    B = 0.25 * p * p - r
    P = B - p * A3
    Q = 2.0 * A3 * A3 * A3 - A3 * B - 0.125 * q * q
    D = 0.25 * Q * Q + P * P * P / 27.0
    if D > 0:
        sqD = math.sqrt(D)
        m = np.cbrt(-0.5 * Q + sqD) + np.cbrt(-0.5 * Q - sqD)
    else:
        rad = math.sqrt(-min(P, 0.0) / 3.0)
        arg = 0.0
        if rad > 0:
            arg = min(max(-0.5 * Q / rad ** 3, -1.0), 1.0)
        m = 2.0 * rad * math.cos(math.acos(arg) / 3.0)
    m -= A3
    f = ((m + p) * m + B) * m - 0.125 * q * q
    fp = (3.0 * m + 2.0 * p) * m + B
    if fp != 0:
        m = m - f / fp
    if not m > 1e-300:
        return False
    s = math.sqrt(2.0 * m)
    h = q / (2.0 * s)
    base = 0.5 * p + m
    for k in range(2):
        Bq = -s if k == 0 else s
        Cq = base + h if k == 0 else base - h
        disc = Bq * Bq - 4.0 * Cq
        sq = math.sqrt(abs(disc))
        if disc >= 0:
            z = -(Bq + math.copysign(sq, Bq))
            y2 = 2.0 * Cq / z if z != 0 else 0.0
            out[2 * k] = complex(0.5 * z - a4, 0.0)
            out[2 * k + 1] = complex(y2 - a4, 0.0)
        else:
            out[2 * k] = complex(-0.5 * Bq - a4, 0.5 * sq)
            out[2 * k + 1] = complex(-0.5 * Bq - a4, -0.5 * sq)
    for k in range(4):
        if not (math.isfinite(out[k].real) and math.isfinite(out[k].imag)):
            return False
    return True


@_jit
def _roots_at(coeffs, r, i, out):
    return _quartic(coeffs[r, 0, i], coeffs[r, 1, i], coeffs[r, 2, i], coeffs[r, 3, i], out)


@_jit
def _slopes(charpoly, r, k, va, M):
    """Return a_k'(va) and a bound on |a_k''| for |v| <= M."""
    der = 0.0
    for d in range(8, 0, -1):
        der = der * va + d * charpoly[r, k, d]
    sec = 0.0
    for d in range(8, 1, -1):
        sec = sec * M + d * (d - 1) * abs(charpoly[r, k, d])
    return der, sec


@_jit
def _modulus(z):
    return math.sqrt(z.real * z.real + z.imag * z.imag)


@_jit
def _certify(charpoly, r, va, vb, lam, rho_out, dist):
    """
    Rouché's certificate of [va, vb] for the eigenvalues lam at va (module docstring).

    ``dist`` (4, 4) is scratch for the distances; the disc radius goes to rho_out[0],
    the radius of a disc that holds each root (no larger) to rho_out[1:5] and the
    largest Rouché ratio of the discs checked to rho_out[5] (below 1 where it holds).
    """
    sep = np.inf
    big = 0.0
    for i in range(4):
        if not (math.isfinite(lam[i].real) and math.isfinite(lam[i].imag)):
            return False
        big = max(big, _modulus(lam[i]))
        for j in range(i + 1, 4):
            d = _modulus(lam[i] - lam[j])
            dist[i, j] = d
            dist[j, i] = d
            sep = min(sep, d)
    rho = RHO * sep
    rho_out[0] = rho
    rho_out[5] = 0.0
    if not rho > 1e-6 * (1.0 + big):
        return False
    h = vb - va
    M = max(abs(va), abs(vb))
    der0, sec0 = _slopes(charpoly, r, 0, va, M)
    der1, sec1 = _slopes(charpoly, r, 1, va, M)
    der2, sec2 = _slopes(charpoly, r, 2, va, M)
    der3, sec3 = _slopes(charpoly, r, 3, va, M)
    hh = 0.5 * h * h
    c0 = h * abs(der0) + hh * sec0  # >= |a_k(v) - a_k(va)| on the interval
    c1 = h * abs(der1) + hh * sec1
    c2 = h * abs(der2) + hh * sec2
    for i in range(4):
        lm = lam[i]
        al = _modulus(lm)
        # |p(lam_i; v)|: the first order exactly, the rest by the bound on a_k''.
        dp = ((der0 * lm + der1) * lm + der2) * lm + der3
        rest = ((sec0 * al + sec1) * al + sec2) * al + sec3
        centre = h * _modulus(dp) + hh * rest
        ratio = _rouche(centre, c0, c1, c2, al, rho, dist, i)
        rho_out[5] = max(rho_out[5], ratio)
        if not ratio < 1.0:
            return False
        rho_out[1 + i] = rho
        if abs(lm.real) <= 1.05 * rho:
            # A tighter disc where Rouché holds too, for the sign of the real part.
            slope = 1.0
            for j in range(4):
                if j != i:
                    slope *= dist[i, j]
            tight = min(rho, 3.0 * centre / slope + 1e-12 * (1.0 + big))
            if _rouche(centre, c0, c1, c2, al, tight, dist, i) < 1.0:
                rho_out[1 + i] = tight
    return True


@_jit
def _rouche(centre, c0, c1, c2, al, rho, dist, i):
    """
    Return Rouché's ratio on the circle |lam - lam_i| = rho: the condition holds below 1.

    The ratio is a bound of |p(lam; v) - p(lam; va)| over SPARE |p(lam; va)| there.
    """
    x = al + rho
    # |p(lam; v) - p(lam_i; v) - (the same at va)| on that circle, from |a_k(v) - a_k(va)|.
    bound = centre + c0 * (x * x * x - al * al * al) + c1 * (x * x - al * al) + c2 * rho
    below = rho  # <= |p(lam; va)| on that circle
    for j in range(4):
        if j != i:
            below *= dist[i, j] - rho
    return bound / (SPARE * below)


@_jit
def _nearest_code(old, new):
    """Perm index of the nearest-neighbour matching old -> new, -1 if not one-to-one."""
    code = 0
    for j in range(4):
        best, dist = 0, np.inf
        for i in range(4):
            dd = new[i] - old[j]
            v = dd.real * dd.real + dd.imag * dd.imag
            if v < dist:
                best, dist = i, v
        code = code * 4 + best
    return CODE_TO_PERM[code]


@_jit
def _step_perm(old, new):
    """tracking.track's relative order of one step: nearest, else least total distance."""
    p = _nearest_code(old, new)
    if p >= 0:
        return p
    best, cost = 0, np.inf
    for q in range(24):
        c = 0.0
        for j in range(4):
            dd = new[PERMS[q, j]] - old[j]
            c += dd.real * dd.real + dd.imag * dd.imag
        if c < cost:
            best, cost = q, c
    return best


@_jit
def _vote(values, order, weight, votes):
    """Add the votes of one speed (values in raw slots, column j at slot order[j])."""
    n_c = 0
    for j in range(4):
        if values[order[j]].imag != 0.0:
            n_c += 1
    if n_c != 2 or weight == 0.0:
        return
    lower, low = -1, np.inf
    for j in range(4):  # the first column of least real part, as the stable sort
        z = values[order[j]]
        if z.imag == 0.0 and z.real < low:
            lower, low = j, z.real
    for j in range(4):
        z = values[order[j]]
        if z.imag != 0.0:
            votes[j, _WEAVE] += weight
        elif j == lower:
            votes[j, _CASTERING] += weight
        else:
            votes[j, _CAPSIZE] += weight


@_jit
def _touching_events(lam, rho, order, coeffs, r, i0, i1, ev, evz, n_ev):
    """
    Crossings in a certified interval, from the signs of a0 or H3 on the grid.

    ``rho`` (4,) are radii of discs around ``lam`` that hold the roots over the interval.

    Returns (simple, n_ev): simple is False where the signs cannot be read off (two
    discs touch the imaginary axis, a sign is not fixed, or a polynomial is zero).
    """
    slot = -1
    n_real = 0
    n_cplx = 0
    for i in range(4):
        if abs(lam[i].real) <= 1.05 * rho[i]:
            if lam[i].imag == 0.0:
                n_real += 1
            else:
                n_cplx += 1
            if slot < 0:
                slot = i
    if slot < 0:
        return True, n_ev
    if n_real + n_cplx // 2 > 1:
        return False, n_ev
    pair = lam[slot].imag != 0.0
    conj = slot
    rest = 1.0
    if not pair:
        for j in range(4):
            if j != slot and lam[j].imag == 0.0:
                rest *= 1.0 if lam[j].real > 0 else -1.0
    else:
        best = np.inf
        for j in range(4):
            if j != slot and abs(lam[j] - lam[slot].conjugate()) < best:
                conj, best = j, abs(lam[j] - lam[slot].conjugate())
        total = 0.0
        spread = 0.0
        other_c = False
        re_c = 0.0
        for j in range(4):
            if j != slot and j != conj:
                total += lam[j].real
                spread += 1.05 * rho[j]
                if lam[j].imag != 0.0:
                    other_c = True
                    re_c = lam[j].real
        if other_c:
            rest = 1.0 if re_c > 0 else -1.0
        else:
            if not abs(total) > spread:
                return False, n_ev
            rest = 1.0 if total > 0 else -1.0
    col = -1
    col2 = -1
    mask = 0
    for j in range(4):
        if order[j] == slot:
            col = j
        if order[j] == conj:
            col2 = j
        if lam[order[j]].imag != 0.0:
            mask |= 1 << j
    prev = 0.0
    for i in range(i0, i1 + 1):
        a3, a2, a1, a0 = coeffs[r, 0, i], coeffs[r, 1, i], coeffs[r, 2, i], coeffs[r, 3, i]
        f = a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0 if pair else a0
        if f == 0.0:
            return False, n_ev
        sign = rest if f > 0 else -rest
        if i > i0 and (sign < 0) != (prev < 0):
            stab = 1 if sign < 0 else 0
            z = lam[slot]
            if n_ev < MAX_EVENTS:
                evz[n_ev, 0] = z
                evz[n_ev, 1] = z
            n_ev = _put(ev, n_ev, i - 1, col, 0 if pair else 1, 1 if pair else 0, stab,
                        col2 if pair else -1, mask)
            if pair:
                z = lam[conj]
                if n_ev < MAX_EVENTS:
                    evz[n_ev, 0] = z
                    evz[n_ev, 1] = z
                n_ev = _put(ev, n_ev, i - 1, col2, 0, 1, stab, col, mask)
        prev = sign
    return True, n_ev


@_jit
def _put(ev, n_ev, k, col, real, both, stabilizing, partner, complex_mask):
    """Record a crossing; complex_mask has bit j set where column j is complex at both ends."""
    if n_ev < MAX_EVENTS:
        ev[n_ev, 0] = k
        ev[n_ev, 1] = col
        ev[n_ev, 2] = real
        ev[n_ev, 3] = both
        ev[n_ev, 4] = stabilizing
        ev[n_ev, 5] = partner
        ev[n_ev, 6] = complex_mask
    return n_ev + 1


@_jit
def _stepwise(coeffs, r, i0, i1, v0, v1, order, weights, votes, ev, evz, n_ev, old, new, nxt):
    """Track i0..i1 step by step (tracking.track); votes and crossings. False: degenerate."""
    old[:] = v0
    for i in range(i0 + 1, i1 + 1):
        if i == i1:
            new[:] = v1
        elif not _roots_at(coeffs, r, i, new):
            return False, n_ev
        _vote(old, order, weights[i - 1], votes)
        p = _step_perm(old, new)
        for j in range(4):
            nxt[j] = PERMS[p, order[j]]
        mask = 0
        for j in range(4):
            if old[order[j]].imag != 0.0 and new[nxt[j]].imag != 0.0:
                mask |= 1 << j
        for j in range(4):
            z0, z1 = old[order[j]], new[nxt[j]]
            if (z0.real < 0.0) != (z1.real < 0.0):
                real = z0.imag == 0.0 and z1.imag == 0.0
                both = z0.imag != 0.0 and z1.imag != 0.0
                partner = -1
                if both:
                    for q in range(4):
                        if q != j and old[order[q]] == z0.conjugate() and \
                                new[nxt[q]] == z1.conjugate():
                            partner = q
                if n_ev < MAX_EVENTS:
                    evz[n_ev, 0] = z0
                    evz[n_ev, 1] = z1
                n_ev = _put(ev, n_ev, i - 1, j, 1 if real else 0, 1 if both else 0,
                            1 if z1.real < 0.0 else 0, partner, mask)
        order[:] = nxt
        old[:] = new
    return True, n_ev


@_jit
def _track_set(charpoly, coeffs, grid, weights, cum, r, names, found, found_z, count,
               exotic):
    """Tracking, names and the first weave/capsize crossings of set r (track_and_cross)."""
    N = grid.shape[0]
    votes = np.zeros((4, 3))
    order = np.arange(4)
    ev = np.zeros((MAX_EVENTS, 7), np.int64)
    evz = np.zeros((MAX_EVENTS, 2), np.complex128)
    n_ev = 0
    v0 = np.empty(4, np.complex128)
    if not _roots_at(coeffs, r, 0, v0):
        exotic[r] = 1
        return
    stack_i = np.empty(64, np.int64)
    stack_v = np.empty((64, 4), np.complex128)
    rho = np.zeros(6)
    dist = np.zeros((4, 4))
    old = np.empty(4, np.complex128)
    new = np.empty(4, np.complex128)
    nxt = np.empty(4, np.int64)
    i0 = 0
    top = 0
    span = STRIDE
    while i0 < N - 1:
        if top == 0:  # the next first-level node
            stack_i[0] = min(i0 + span, N - 1)
            if not _roots_at(coeffs, r, stack_i[0], stack_v[0]):
                exotic[r] = 1
                return
            top = 1
        i1 = stack_i[top - 1]
        v1 = stack_v[top - 1]
        ok = _certify(charpoly, r, grid[i0], grid[i1], v0, rho, dist)
        perm = _nearest_code(v0, v1) if ok else -1
        ok = perm >= 0
        if ok:
            n_save = n_ev
            ok, n_ev = _touching_events(v0, rho[1:5], order, coeffs, r, i0, i1, ev, evz,
                                        n_ev)
            if not ok:
                n_ev = n_save
        if ok:
            _vote(v0, order, cum[i1] - cum[i0], votes)
            for j in range(4):
                order[j] = PERMS[perm, order[j]]
            # A step-size control: the ratio grows about linearly with the length.
            grown = GROW * (i1 - i0) / rho[5] if rho[5] > 0.0 else 2.0 * (i1 - i0)
            span = max(1, min(int(grown), MAX_STRIDE))
        elif i1 - i0 > MIN_STRIDE:
            mid = (i0 + i1) // 2
            if top == 64 or not _roots_at(coeffs, r, mid, stack_v[top]):
                exotic[r] = 1
                return
            stack_i[top] = mid
            top += 1
            continue
        else:
            good, n_ev = _stepwise(coeffs, r, i0, i1, v0, v1, order, weights, votes, ev,
                                   evz, n_ev, old, new, nxt)
            if not good:
                exotic[r] = 2
                return
            span = STRIDE
        v0[:] = v1
        i0 = i1
        top -= 1
    _vote(v0, order, weights[N - 1], votes)
    if n_ev > MAX_EVENTS:
        exotic[r] = 3
        return
    # Names: the assignment with the most votes (the first of equals).
    best, score = 0, -1.0
    for a in range(_ASSIGN.shape[0]):
        s = 0.0
        for j in range(4):
            s += votes[j, _ASSIGN[a, j]]
        if s > score:
            best, score = a, s
    any_vote = False
    for j in range(4):
        for label in range(3):
            if votes[j, label] != 0.0:
                any_vote = True
    if any_vote:
        for j in range(4):
            names[r, j] = _ASSIGN[best, j]
    else:  # no speed with one pair: by rank at the last speed, largest real part first
        last = np.empty(4)
        for j in range(4):
            last[j] = -v0[order[j]].real
        ranked = np.argsort(last, kind='mergesort')
        by_rank = (_WEAVE, _WEAVE, _CAPSIZE, _CASTERING)
        for t in range(4):
            names[r, ranked[t]] = by_rank[t]
    # Crossings by name; of each kind the lowest step's records.
    first = np.array([N, N])
    kinds = np.full(n_ev, -1)
    for e in range(n_ev):
        k, col, real, both, stab, partner = ev[e, 0], ev[e, 1], ev[e, 2], ev[e, 3], \
            ev[e, 4], ev[e, 5]
        branch = names[r, col]
        if both == 1 and branch == _WEAVE:
            # The one-set path skips the second weave column's crossing where both
            # weave columns are complex at both ends: the same crossing when they are
            # partners; otherwise which is second depends on the mean imaginary parts.
            if partner >= 0 and names[r, partner] == _WEAVE:
                if col > partner:
                    continue
            else:
                for j in range(4):
                    if j != col and names[r, j] == _WEAVE and (ev[e, 6] >> j) & 1:
                        exotic[r] = 4
                        return
        name = _CAPSIZE if (branch == _WEAVE and real == 1) else branch
        kind = -1
        if name == _WEAVE and stab == 1:
            kind = 0
        elif name == _CAPSIZE and stab == 0:
            kind = 1
        if kind >= 0:
            kinds[e] = kind
            first[kind] = min(first[kind], k)
    for kind in range(2):
        n = 0
        for e in range(n_ev):
            if kinds[e] == kind and ev[e, 0] == first[kind] and n < found.shape[2]:
                found[r, kind, n, 0] = ev[e, 0]
                found[r, kind, n, 1] = ev[e, 2]
                found[r, kind, n, 2] = ev[e, 3]
                found_z[r, kind, n, 0] = evz[e, 0]
                found_z[r, kind, n, 1] = evz[e, 1]
                n += 1
            elif kinds[e] == kind and ev[e, 0] == first[kind]:
                n += 1  # more than the room: counted, the set goes to the one-set path
        count[r, kind] = n


@_jit
def _track_all(charpoly, coeffs, grid, weights, names, found, found_z, count, exotic):
    cum = np.zeros(weights.shape[0] + 1)  # cum[i] = sum of weights[:i]
    for i in range(weights.shape[0]):
        cum[i + 1] = cum[i] + weights[i]
    for r in range(coeffs.shape[0]):
        _track_set(charpoly, coeffs, grid, weights, cum, r, names, found, found_z, count,
                   exotic)


def track_and_cross(charpoly, coeffs, grid):
    """
    Name the tracked lateral columns of each set and find its weave and capsize steps.

    Parameters
    ----------
    charpoly : ndarray (R, 4, 9)
        a3, a2, a1, a0 of each set's lateral quartic as polynomials in v.
    coeffs : ndarray (R, 4, N)
        The same coefficients at the grid speeds.
    grid : ndarray (N,)
        The speeds, covering the naming range of :mod:`.tracking` in steps of at most
        its tracking step.

    Returns
    -------
    names : ndarray (R, 4)
        Label index (0 weave, 1 capsize, 2 castering) of each tracked column, the
        columns in the order of the eigenvalues at grid[0].
    brackets : tuple
        As batched._crossing_speeds takes them: (set row, kind 0 weave / 1 capsize,
        grid step k, real at both ends, complex at both ends, the column's values at
        both ends (n, 2)), for the lowest stabilizing weave and destabilizing capsize
        crossings' steps of each set.
    exotic : ndarray (R,) of bool
        Sets the one-set path must do (a degenerate quartic, two weave columns complex
        in different pairs at a crossing, too many crossings).

    """
    R = coeffs.shape[0]
    weights = tracking.in_naming_range(grid).astype(float)
    names = np.zeros((R, 4), np.int64)
    width = 8
    found = np.zeros((R, 2, width, 3), np.int64)
    found_z = np.zeros((R, 2, width, 2), np.complex128)
    count = np.zeros((R, 2), np.int64)
    exotic = np.zeros(R, np.int64)
    _track_all(np.ascontiguousarray(charpoly, float), np.ascontiguousarray(coeffs, float),
               np.ascontiguousarray(grid, float), weights, names, found, found_z, count,
               exotic)
    exotic[np.any(count > width, axis=1)] = 5
    exotic = exotic > 0
    r, kind, n = np.nonzero(np.arange(width)[None, None, :] < count[:, :, None])
    keep = ~exotic[r]
    r, kind, n = r[keep], kind[keep], n[keep]
    rec = found[r, kind, n]
    brackets = (r, kind, rec[:, 0], rec[:, 1].astype(bool), rec[:, 2].astype(bool),
                found_z[r, kind, n])
    return names, brackets, exotic
