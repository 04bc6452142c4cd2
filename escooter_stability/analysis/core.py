"""
Eigenvalues, tracked sweeps and exact self-stability boundaries (paper Sect. 4).

The reduced Jacobian J(v) = J0 + v J1 + v^2 J2 of :class:`LinearizedModel` is block
lower-triangular: the states x_b, v_xb, y_b, psi_b, theta_R, theta_F (the ignorable and
kinematic ones) form a nilpotent block, so their eigenvalues are exactly zero, and the
physical eigenvalues are those of two 4 x 4 blocks that do not couple:

* the lateral block (phi_b, delta, omega_phi, omega_delta): weave, capsize, castering;
* the suspension block (s, theta_SR, v_s, omega_theta_SR, only with suspensions): the
  front and rear suspension modes, which do not depend on v.

Everything here works on those blocks, stacked over speeds, and checks once per model
that the structure holds (:class:`AnalysisError` otherwise).

Mode names
----------
Along a sweep the lateral eigenvalues are tracked continuously (nearest-neighbour
matching between neighbouring speeds on a grid of at most 0.02 m/s, refined
internally when the requested grid is coarser), and each tracked branch keeps one
name over the whole sweep, the one the field gives it where the modes are told apart:
at every speed of 0-10 m/s where the lateral block has exactly one complex pair, that
pair is the **weave** and of the two real eigenvalues the more negative is
**castering**, the other **capsize**; each branch takes the name it has at most of
those speeds.  So the weave pair keeps its name where it is real (at low speed it
splits into two real, inverted-pendulum-like branches: both are 'weave'), and the
weave pair shares one name (two other branches that meet only briefly keep their own:
with toroidal wheels castering and a weave branch form a pair near 0.5 m/s).  If no
speed of 0-10 m/s has one complex pair, the branches are named at the highest speed
from the largest real part down: weave, weave, capsize, castering.  The suspension
eigenvalues are named by their participation factors: the two with the larger share in (s, v_s) are
**front_suspension**, the others **rear_suspension**.  The ignorable and kinematic
states give **trivial** zeros.

A branch can change character along the speed: for some designs the weave pair turns
real again at high speed and one of its real branches then heads for zero.  Zero
crossings (``Boundary.mode``) are therefore named by what crosses: a complex pair
through the imaginary axis is a weave crossing (a Hopf point), a real eigenvalue of a
weave branch through zero is a **capsize** crossing (a divergence, the field's name for
the real lean instability); crossings of other branches take the branch's name.

The names are a property of the model, so :func:`eigenvalues` at one speed names the
eigenvalues by matching them to the model's tracked reference sweep over 0-10 m/s
(extended to cover the speed), computed once per model and cached.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
import math
from typing import Callable, List, Optional, Sequence, Tuple
import weakref

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.optimize import brentq

__all__ = [
    'AnalysisError', 'Boundary', 'CASTERING', 'CAPSIZE', 'EigenResult', 'FRONT_SUSPENSION',
    'MODES', 'REAR_SUSPENSION', 'Sweep', 'StabilityResult', 'TRIVIAL', 'WEAVE',
    'eigenvalues', 'speed_grid', 'speed_grid_size', 'stability', 'stability_margin', 'sweep',
]

TRIVIAL = 'trivial'
WEAVE = 'weave'
CAPSIZE = 'capsize'
CASTERING = 'castering'
REAR_SUSPENSION = 'rear_suspension'
FRONT_SUSPENSION = 'front_suspension'
#: Physical mode names, in the order eigenvalues and sweep columns are listed.
MODES = (WEAVE, CAPSIZE, CASTERING, REAR_SUSPENSION, FRONT_SUSPENSION)

_LATERAL_NAMES = (WEAVE, WEAVE, CAPSIZE, CASTERING)
_RANK = {name: k for k, name in enumerate(MODES)}
_NAMING_RANGE = (0.0, 10.0)
_TRACK_STEP = 0.02
_REFERENCE_STEP = 0.01
_MAX_TRACK_POINTS = 20001
_ROOT_XTOL = 1e-13


class AnalysisError(ValueError):
    """Input the analysis cannot work with (bad speeds, empty range, no structure)."""


# -- results ------------------------------------------------------------------------------
@dataclass(frozen=True)
class EigenResult:
    """
    All eigenvalues of J(v) at one speed, named.

    ``eigenvalues`` holds one complex value per state (n = 14 with suspensions, 10
    rigid): the physical ones first in the order of :data:`MODES` (a complex pair with
    the positive imaginary part first), then the trivial zeros.  ``modes`` names each
    one, ``trivial`` flags the zeros of the ignorable and kinematic states.
    """

    speed: float
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]
    trivial: np.ndarray

    @property
    def margin(self) -> float:
        """Largest real part of the physical (non-trivial) eigenvalues, 1/s."""
        return float(np.max(self.eigenvalues.real[~self.trivial]))

    @property
    def is_stable(self) -> bool:
        """Return True when every physical eigenvalue has a negative real part."""
        return self.margin < 0.0

    @property
    def oscillatory(self) -> np.ndarray:
        """Flag per eigenvalue: True for a member of a complex-conjugate pair."""
        return self.eigenvalues.imag != 0.0

    @property
    def dominant_mode(self) -> str:
        """Name of the physical eigenvalue with the largest real part."""
        real = np.where(self.trivial, -np.inf, self.eigenvalues.real)
        return self.modes[int(np.argmax(real))]


@dataclass(frozen=True)
class Sweep:
    """
    Eigenvalues over a speed range, tracked: column j is one continuous branch.

    ``eigenvalues`` is (N, n) complex, ``modes`` names each column (see the module
    docstring for the naming rule), ``trivial`` flags the trivial columns and
    ``margin`` (N,) is the largest real part of the physical eigenvalues at each speed.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    modes: Tuple[str, ...]
    trivial: np.ndarray
    margin: np.ndarray

    @property
    def is_stable(self) -> np.ndarray:
        """Flag per speed: True where the margin is negative."""
        return self.margin < 0.0

    @property
    def oscillatory(self) -> np.ndarray:
        """(N, n) flags: True where a column is a member of a complex pair."""
        return self.eigenvalues.imag != 0.0

    def columns(self, mode: str) -> List[int]:
        """Return the indices of the columns named ``mode``."""
        return [j for j, name in enumerate(self.modes) if name == mode]


@dataclass(frozen=True)
class Boundary:
    """
    A speed where a mode's real part crosses zero.

    ``direction`` is 'stabilizing' when the real part goes from positive to negative as
    the speed increases, 'destabilizing' otherwise.
    """

    speed: float
    mode: str
    direction: str

    def as_dict(self) -> dict:
        """Return {'speed', 'mode', 'direction'} (the JSON form)."""
        return {'speed': self.speed, 'mode': self.mode, 'direction': self.direction}


@dataclass(frozen=True)
class StabilityResult:
    """
    Self-stable speed ranges, refined by root finding on the margin.

    ``stable_ranges`` lists (v_low, v_high) in m/s (empty when there is none; an end is
    v_min or v_max when the scooter is stable up to the edge of the range).
    ``boundaries`` are the speeds inside (v_min, v_max) where the margin crosses zero,
    each with the mode that crosses there.  ``crossings`` are all zero crossings of the
    physical modes' real parts found on the grid (also where another mode keeps the
    vehicle unstable).  ``weave_speed`` is the lowest speed where the weave mode
    stabilizes, ``capsize_speed`` the lowest where the capsize mode destabilizes (the
    bicycle's v_w and v_c; None when it does not happen in the range).
    """

    stable_ranges: List[Tuple[float, float]]
    boundaries: List[Boundary]
    crossings: List[Boundary]
    weave_speed: Optional[float]
    capsize_speed: Optional[float]
    sweep: Sweep
    v_min: float
    v_max: float

    def as_dict(self) -> dict:
        """Return the JSON form: stable_ranges, boundaries, weave/capsize speeds, range."""
        return {
            'stable_ranges': [[lo, hi] for lo, hi in self.stable_ranges],
            'boundaries': [b.as_dict() for b in self.boundaries],
            'weave_speed': self.weave_speed,
            'capsize_speed': self.capsize_speed,
            'v_min': self.v_min,
            'v_max': self.v_max,
        }


# -- per-model structure (cached) ---------------------------------------------------------
_PERMS = np.array(list(itertools.permutations(range(4))))
_PERM_INDEX = {tuple(p): i for i, p in enumerate(_PERMS.tolist())}
_COMPOSE = [[_PERM_INDEX[tuple(_PERMS[a][_PERMS[b]])] for b in range(24)] for a in range(24)]
_CODE_TO_PERM = np.full(256, -1, dtype=np.intp)
for _i, _p in enumerate(_PERMS.tolist()):
    _CODE_TO_PERM[64 * _p[0] + 16 * _p[1] + 4 * _p[2] + _p[3]] = _i
_LATERAL_ASSIGNMENTS = sorted(set(itertools.permutations((0, 0, 1, 2))))
_PAIR_ORDER = sorted(((i, j) for i in range(4) for j in range(4)))


class _Blocks:
    """Blocks of J(v) for one model, their characteristic polynomials and names."""

    def __init__(self, model):
        self.n = model.size
        lat = list(model.lateral_indices)
        sus = list(model.suspension_indices)
        triv = list(model.trivial_indices)
        if len(lat) != 4 or len(sus) not in (0, 4) or sorted(lat + sus + triv) != list(
                range(self.n)):
            raise AnalysisError('the model does not have the lateral/suspension/trivial '
                                'partition this analysis needs')
        self.lat, self.sus, self.triv = lat, sus, triv
        J = (model.J0, model.J1, model.J2)
        scale = max(float(np.max(np.abs(A))) for A in J) or 1.0
        phys = lat + sus
        for A in J:
            for rows, cols in ((phys, triv), (lat, sus), (sus, lat)):
                if rows and cols and float(np.max(np.abs(A[np.ix_(rows, cols)]))) > \
                        1e-9 * scale:
                    raise AnalysisError('J(v) is not block triangular: the trivial '
                                        'states or the suspension feed into other modes')
        T = (J[0] + 3.0 * J[1] + 9.0 * J[2])[np.ix_(triv, triv)]
        if triv and float(np.max(np.abs(np.linalg.matrix_power(T, len(triv))))) > \
                1e-9 * max(1.0, scale) ** len(triv):
            raise AnalysisError('the block of the trivial states is not nilpotent')
        self.L = tuple(np.ascontiguousarray(A[np.ix_(lat, lat)]) for A in J)
        if sus and max(float(np.max(np.abs(A[np.ix_(sus, sus)]))) for A in J[1:]) > \
                1e-9 * scale:
            # Eqs. (63)-(64): the suspension rows have no speed-dependent coefficient.
            raise AnalysisError('the suspension block of J depends on the speed')
        self.n_phys = len(phys)
        self.trivial = np.zeros(self.n, dtype=bool)
        self.trivial[self.n_phys:] = True
        self.trivial.setflags(write=False)
        if sus:
            front_rows = [sus.index(model.states.index(n)) for n in ('s', 'v_s')]
            self.sus_values, self.sus_names = _name_suspension(J[0][np.ix_(sus, sus)],
                                                               front_rows)
            self.sus_max = float(np.max(self.sus_values.real))
        self.charpoly = _charpoly(self.L)  # (4, D): a3, a2, a1, a0, lowest degree first
        a3, a2, a1, a0 = self.charpoly
        conv = np.convolve
        self.hurwitz = _trim(_sub(_sub(conv(conv(a3, a2), a1), conv(a1, a1)),
                                  conv(conv(a3, a3), a0)))
        self.det = _trim(a0)
        self.reference = None

    # -- lateral block ---------------------------------------------------------------------
    def lateral(self, v):
        L0, L1, L2 = self.L
        return L0 + v * L1 + (v * v) * L2

    def lateral_stack(self, speeds):
        L0, L1, L2 = self.L
        v = speeds[:, None, None]
        return L0 + v * L1 + (v * v) * L2

    def lateral_values(self, speeds):
        """
        Eigenvalues (N, 4) of the lateral block at each speed.

        Roots of the characteristic quartic, whose coefficients are polynomials in v
        (closed form, real arithmetic; a real root has an imaginary part of exactly 0);
        LAPACK's eigenvalues where the closed form is degenerate.
        """
        V = speeds[:, None] ** np.arange(self.charpoly.shape[1])
        a3, a2, a1, a0 = (V @ self.charpoly.T).T
        values, bad = _quartic_roots(a3, a2, a1, a0)
        if np.any(bad):
            values[bad] = np.linalg.eigvals(self.lateral_stack(speeds[bad]))
        return values

    def suspension_stack(self, speeds):
        """Return ((N, 4) values, (N, 4) names) of the suspension modes."""
        if not self.sus:
            return np.zeros((len(speeds), 0), complex), np.zeros((len(speeds), 0), object)
        return (np.broadcast_to(self.sus_values, (len(speeds), 4)),
                np.broadcast_to(np.array(self.sus_names, object), (len(speeds), 4)))

    def margin(self, v):
        """Largest real part of the physical eigenvalues at speed v (LAPACK)."""
        m = float(np.max(np.linalg.eigvals(self.lateral(v)).real))
        return max(m, self.sus_max) if self.sus else m

    def margins(self, speeds):
        m = np.max(self.lateral_values(speeds).real, axis=1)
        if self.sus:
            sus_values, _ = self.suspension_stack(speeds)
            m = np.maximum(m, np.max(sus_values.real, axis=1))
        return m

    def candidate_roots(self, lo, hi):
        """
        Real roots in (lo, hi) of det L(v) and of the Hurwitz determinant H3(v).

        The margin of the lateral block can change sign only at these speeds (a real
        eigenvalue through zero, or a pair through the imaginary axis).
        """
        return np.array(sorted(_real_roots(self.det, lo, hi)
                               + _real_roots(self.hurwitz, lo, hi)))

    # -- names -----------------------------------------------------------------------------
    def reference_for(self, lo, hi):
        """
        Return the tracked, named lateral sweep covering [lo, hi] and 0-10 m/s (cached).

        The cache is one tuple (speeds, tracked, names, lo, hi, uniform, step), replaced
        whole, so threads that share a model always see a consistent reference.
        """
        ref = self.reference
        lo, hi = min(lo, _NAMING_RANGE[0]), max(hi, _NAMING_RANGE[1])
        if ref is not None and ref[3] <= lo and ref[4] >= hi:
            return ref
        if ref is not None:
            lo, hi = min(lo, ref[3]), max(hi, ref[4])
        count = int(math.ceil((hi - lo) / _REFERENCE_STEP)) + 1
        speeds = np.linspace(lo, hi, min(max(count, 2), _MAX_TRACK_POINTS))
        tracked = _track(self.lateral_values(speeds))
        return self._set_reference(speeds, tracked, _vote_names(speeds, tracked))

    def _set_reference(self, speeds, tracked, names):
        uniform = len(speeds) > 1 and bool(
            np.allclose(np.diff(speeds), speeds[1] - speeds[0], rtol=1e-9, atol=0.0))
        h = float(speeds[1] - speeds[0]) if len(speeds) > 1 else 1.0
        ref = (speeds, tracked, tuple(names), float(speeds[0]), float(speeds[-1]), uniform,
               h)
        self.reference = ref
        return ref

    def names_for_columns(self, speeds, tracked):
        """Name tracked lateral columns: by votes if they cover 0-10 m/s, else by ref."""
        if speeds[0] <= _NAMING_RANGE[0] + 1e-12 and speeds[-1] >= _NAMING_RANGE[1] - 1e-12 \
                and (len(speeds) < 2 or np.max(np.diff(speeds)) <= _TRACK_STEP * (1 + 1e-9)):
            names = _vote_names(speeds, tracked)
            if self.reference is None:
                self._set_reference(speeds, tracked, names)
            return names
        ref_speeds, ref_tracked, ref_names = self.reference_for(speeds[0], speeds[-1])[:3]
        R = _interp_columns(ref_speeds, ref_tracked, speeds)
        cost = (np.abs(tracked[:, :, None] - R[:, None, :]) ** 2).sum(axis=0)  # col x ref
        best = _PERMS[np.argmin(cost[np.arange(4)[None, :], _PERMS].sum(axis=1))]
        return tuple(ref_names[best[j]] for j in range(4))

    def reference_row(self, v):
        """Return (the reference's four branch values at v, interpolated; their names)."""
        ref = self.reference
        if ref is None or not ref[3] <= v <= ref[4]:
            ref = self.reference_for(v, v)
        speeds, tracked, names, lo, _, uniform, h = ref
        if uniform:
            x = (v - lo) / h
            k = min(max(int(x), 0), len(speeds) - 2)
        else:
            k = min(max(int(np.searchsorted(speeds, v)) - 1, 0), len(speeds) - 2)
            x = k + (v - speeds[k]) / (speeds[k + 1] - speeds[k])
        t = x - k
        r0, r1 = tracked[k].tolist(), tracked[k + 1].tolist()
        return [(1.0 - t) * a + t * b for a, b in zip(r0, r1)], names

    def names_at(self, v, values):
        """Name four lateral eigenvalues at speed v by the reference sweep."""
        row, names = self.reference_row(v)
        vals = values.tolist()
        # Fast path: the branches that are not weave pick their nearest eigenvalue; the
        # other two are the weave pair.  The greedy assignment when they collide.
        out = [WEAVE] * 4
        taken = set()
        for j, name in enumerate(names):
            if name != WEAVE:
                r = row[j]
                d = [abs(x - r) for x in vals]
                i = d.index(min(d))
                if i in taken:
                    break
                taken.add(i)
                out[i] = name
        else:
            if names.count(WEAVE) == 2:
                return out
        match = _greedy_match(vals, row)
        return [names[match[i]] for i in range(4)]


_BLOCKS: 'weakref.WeakKeyDictionary' = weakref.WeakKeyDictionary()


def _blocks(model) -> _Blocks:
    try:
        return _BLOCKS[model]
    except KeyError:
        blocks = _BLOCKS[model] = _Blocks(model)
        return blocks


# -- helpers ------------------------------------------------------------------------------
def _sub(a, b):
    n = max(len(a), len(b))
    out = np.zeros(n)
    out[:len(a)] += a
    out[:len(b)] -= b
    return out


def _add(a, b):
    return _sub(a, -np.asarray(b))


def _trim(c):
    c = np.asarray(c, float)
    nz = np.nonzero(c)[0]
    return c[:nz[-1] + 1] if nz.size else c[:1]


def _poly_trace_product(A, B):
    """tr(A(v) B(v)) for matrix polynomials (da, n, n), (db, n, n): coefficients."""
    T = np.einsum('iab,jba->ij', A, B)
    out = np.zeros(len(A) + len(B) - 1)
    for i in range(len(A)):
        out[i:i + len(B)] += T[i]
    return out


def _charpoly(L):
    """
    Return (4, 9) coefficients of det(lambda I - L(v)) = lambda^4 + a3 lambda^3 + ... + a0.

    Row k holds a3, a2, a1, a0 as polynomials in v, lowest degree first, from the traces
    of the powers of the matrix polynomial L(v) = L0 + v L1 + v^2 L2 and Newton's
    identities: exact up to rounding.
    """
    P = np.stack(L)
    P2 = np.zeros((5,) + P.shape[1:])
    for i in range(3):
        for j in range(3):
            P2[i + j] += P[i] @ P[j]
    p1 = np.trace(P, axis1=1, axis2=2)
    p2 = np.trace(P2, axis1=1, axis2=2)
    p3 = _poly_trace_product(P2, P)
    p4 = _poly_trace_product(P2, P2)
    conv = np.convolve
    e1 = p1
    e2 = _sub(conv(e1, p1), p2) / 2
    e3 = _add(_sub(conv(e2, p1), conv(e1, p2)), p3) / 3
    e4 = _sub(_add(_sub(conv(e3, p1), conv(e2, p2)), conv(e1, p3)), p4) / 4
    out = np.zeros((4, 9))
    for k, e in enumerate((-e1, e2, -e3, e4)):
        out[k, :len(e)] = e[:9]
    return out


def _quartic_roots(a, b, c, d):
    """
    Roots (N, 4) of x^4 + a x^3 + b x^2 + c x + d, and a flag per degenerate row.

    Ferrari's method with the largest real root of the resolvent cubic, so both
    quadratic factors have real coefficients: real roots come out with an imaginary
    part of exactly zero and complex ones in conjugate pairs.
    """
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
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        sqD = np.sqrt(np.maximum(D, 0.0))
        t1 = np.cbrt(-0.5 * Q + sqD) + np.cbrt(-0.5 * Q - sqD)
        rad = np.sqrt(-np.minimum(P, 0.0) / 3.0)
        pos = rad > 0
        arg = np.clip(np.where(pos, -0.5 * Q / np.where(pos, rad, 1.0) ** 3, 0.0), -1.0, 1.0)
        t3 = 2.0 * rad * np.cos(np.arccos(arg) / 3.0)
        m = np.where(D > 0, t1, t3) - A3
        f = ((m + p) * m + B) * m - 0.125 * q * q
        fp = (3.0 * m + 2.0 * p) * m + B
        m = np.where(fp != 0, m - f / np.where(fp != 0, fp, 1.0), m)
        s = np.sqrt(2.0 * m)
        h = q / (2.0 * s)
        base = 0.5 * p + m
        out = np.empty(a.shape + (4,), complex)
        for k, (Bq, Cq) in enumerate(((-s, base + h), (s, base - h))):
            disc = Bq * Bq - 4.0 * Cq
            real = disc >= 0
            sq = np.sqrt(np.abs(disc))
            z = -(Bq + np.copysign(sq, Bq))
            y1 = np.where(real, 0.5 * z, -0.5 * Bq)
            y2 = np.where(real, np.where(z != 0, 2.0 * Cq / np.where(z != 0, z, 1.0), 0.0),
                          -0.5 * Bq)
            im = np.where(real, 0.0, 0.5 * sq)
            out[..., 2 * k].real = y1
            out[..., 2 * k].imag = im
            out[..., 2 * k + 1].real = y2
            out[..., 2 * k + 1].imag = -im
    out -= a4[..., None]
    bad = ~(m > 1e-300) | ~np.isfinite(out.real).all(axis=-1) | \
        ~np.isfinite(out.imag).all(axis=-1)
    return out, bad


def _real_roots(c, lo, hi):
    c = np.array(c, dtype=float)
    scale_v = max(abs(lo), abs(hi), 1.0)
    weights = np.abs(c) * scale_v ** np.arange(len(c))
    if not np.any(weights):
        return []
    keep = np.nonzero(weights > 1e-13 * weights.max())[0]
    c = c[:keep[-1] + 1]
    if len(c) < 2:
        return []
    roots = npoly.polyroots(c)
    real = roots[np.abs(roots.imag) <= 1e-6 * (1.0 + np.abs(roots.real))].real
    return [float(x) for x in real if lo < x < hi]


def _track(raw):
    """
    Reorder the columns of raw eigenvalues (N, 4) so that each is continuous.

    Between neighbouring speeds the four values are matched by the assignment of least
    total squared distance (nearest neighbours where those are a one-to-one match, all
    24 assignments otherwise); the relative orders are then composed along the sweep.
    """
    N = raw.shape[0]
    if N < 2:
        return raw.copy()
    diff = raw[1:, :, None] - raw[:-1, None, :]  # [k, new i, old j]
    D = diff.real ** 2 + diff.imag ** 2
    nn = np.argmin(D, axis=1)  # for each old j, the nearest new i
    code = 64 * nn[:, 0] + 16 * nn[:, 1] + 4 * nn[:, 2] + nn[:, 3]
    rel = _CODE_TO_PERM[code]
    bad = np.nonzero(rel < 0)[0]
    if bad.size:
        Db = D[bad]
        cost = Db[:, _PERMS, np.arange(4)].sum(axis=2)  # perms[p][j] = new for old j
        rel[bad] = np.argmin(cost, axis=1)
    compose = _COMPOSE
    idx = [0] * N
    current = 0
    k = 1
    for b in rel.tolist():
        current = compose[b][current]
        idx[k] = current
        k += 1
    order = _PERMS[np.array(idx)]
    return np.take_along_axis(raw, order, axis=1)


def _vote_names(speeds, tracked):
    """Name the four tracked lateral columns by the rule of the module docstring."""
    inside = (speeds >= _NAMING_RANGE[0] - 1e-12) & (speeds <= _NAMING_RANGE[1] + 1e-12)
    T = tracked[inside] if np.any(inside) else tracked
    complex_ = T.imag != 0.0
    rows = complex_.sum(axis=1) == 2
    votes = np.zeros((4, 3))  # columns x (weave, capsize, castering)
    if np.any(rows):
        key = np.where(complex_[rows], np.inf, T[rows].real)
        order = np.argsort(key, axis=1)
        votes[:, 2] = np.bincount(order[:, 0], minlength=4)
        votes[:, 1] = np.bincount(order[:, 1], minlength=4)
        votes[:, 0] = np.bincount(order[:, 2:].ravel(), minlength=4)
    if not np.any(votes):
        order = np.argsort(-tracked[-1].real, kind='stable')
        names = [None] * 4
        for rank, col in enumerate(order):
            names[col] = _LATERAL_NAMES[rank]
        return tuple(names)
    best, best_score = None, -1.0
    for assign in _LATERAL_ASSIGNMENTS:  # column j gets label assign[j]
        score = sum(votes[j, assign[j]] for j in range(4))
        if score > best_score + 1e-9:
            best, best_score = assign, score
    return tuple((WEAVE, CAPSIZE, CASTERING)[best[j]] for j in range(4))


def _interp_columns(speeds, tracked, at):
    out = np.empty((len(at), tracked.shape[1]), complex)
    for j in range(tracked.shape[1]):
        out[:, j].real = np.interp(at, speeds, tracked[:, j].real)
        out[:, j].imag = np.interp(at, speeds, tracked[:, j].imag)
    return out


def _greedy_match(values, targets):
    """Match values[i] to distinct targets: pairs taken by increasing distance."""
    dist = sorted([(abs(x - y), i, j) for i, x in enumerate(values)
                   for j, y in enumerate(targets)])
    match, used = {}, set()
    for _, i, j in dist:
        if i not in match and j not in used:
            match[i] = j
            used.add(j)
            if len(match) == len(values):
                break
    return match


def _name_suspension(S, front_rows):
    """Eigenvalues of the suspension block and names by participation factors."""
    values, V = np.linalg.eig(S)
    W = np.linalg.inv(V)
    participation = np.abs(V * W.T)  # [state k, mode i]
    share = participation[front_rows].sum(axis=0) / participation.sum(axis=0)
    front = set(np.argsort(-share, kind='stable')[:2].tolist())
    names = [FRONT_SUSPENSION if i in front else REAR_SUSPENSION for i in range(4)]
    order = sorted(range(4), key=lambda i: (MODES.index(names[i]), -values[i].imag))
    return values[order], tuple(names[i] for i in order)


def _check_model(model):
    if not hasattr(model, 'J0') or not hasattr(model, 'lateral_indices'):
        raise AnalysisError(f'expected a LinearizedModel, got {type(model).__name__}')


def _finite_number(name, x):
    if isinstance(x, bool):
        raise AnalysisError(f'{name} must be a number, got {x!r}')
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise AnalysisError(f'{name} must be a number, got {x!r}') from None
    if not math.isfinite(x):
        raise AnalysisError(f'{name} must be finite, got {x}')
    return x


def _check_speed(v):
    return _finite_number('speed', v)


# -- public API ---------------------------------------------------------------------------
def eigenvalues(model, v: float) -> EigenResult:
    """
    Return the n eigenvalues of J(v), named, with the trivial zeros flagged.

    Cost: the 4 x 4 lateral block of J(v) and its eigenvalues (LAPACK); the suspension
    block does not depend on v and is solved once per model.
    """
    _check_model(model)
    v = _check_speed(v)
    b = _blocks(model)
    lat = np.linalg.eigvals(b.lateral(v))
    names = b.names_at(v, lat)
    imag = lat.imag.tolist()
    order = sorted(range(4), key=lambda j: (_RANK[names[j]], -imag[j]))
    values = np.zeros(b.n, complex)
    values[:4] = lat[order]
    modes = [names[j] for j in order]
    if b.sus:
        values[4:8] = b.sus_values
        modes.extend(b.sus_names)
    modes.extend([TRIVIAL] * (b.n - b.n_phys))
    return EigenResult(speed=v, eigenvalues=values, modes=tuple(modes), trivial=b.trivial)


def stability_margin(model, v: float) -> float:
    """Return the largest real part of the physical eigenvalues of J(v), 1/s."""
    _check_model(model)
    return _blocks(model).margin(_check_speed(v))


def _grid_steps(v_min, v_max, step):
    """Return (v_min, v_max, step, n, tail) with n whole steps and a short last one."""
    v_min, v_max, step = (_finite_number(name, x) for name, x in
                          (('v_min', v_min), ('v_max', v_max), ('step', step)))
    if not v_max > v_min:
        raise AnalysisError(f'empty speed range: v_max ({v_max:g}) must be greater than '
                            f'v_min ({v_min:g})')
    if not step > 0.0:
        raise AnalysisError(f'step must be positive, got {step:g}')
    n = int(math.floor((v_max - v_min) / step + 1e-9))
    tail = v_max - (v_min + step * n) > 1e-9 * step
    return v_min, v_max, step, n, tail


def speed_grid_size(v_min: float = 0.0, v_max: float = 10.0, step: float = 0.01) -> int:
    """Return the number of speeds of :func:`speed_grid` without making the grid."""
    *_, n, tail = _grid_steps(v_min, v_max, step)
    return n + 1 + int(tail)


def speed_grid(v_min: float = 0.0, v_max: float = 10.0, step: float = 0.01) -> np.ndarray:
    """Return v_min, v_min + step, ..., v_max (v_max always included), m/s."""
    v_min, v_max, step, n, tail = _grid_steps(v_min, v_max, step)
    if n + 1 > MAX_SPEEDS:
        raise AnalysisError(f'too many speeds ({n + 1}, at most {MAX_SPEEDS}); use a larger '
                            'step or a smaller range')
    grid = v_min + step * np.arange(n + 1)
    if tail:
        grid = np.append(grid, v_max)
    else:
        grid[-1] = v_max
    return grid


#: Largest number of speeds :func:`speed_grid` makes.
MAX_SPEEDS = 1_000_001


def _check_speeds(speeds):
    try:
        s = np.array(speeds, dtype=float)
    except (TypeError, ValueError):
        raise AnalysisError('speeds must be numbers') from None
    if s.ndim == 0:
        s = s[None]
    if s.ndim != 1 or s.size == 0:
        raise AnalysisError('speeds must be a non-empty 1-D sequence')
    if not np.all(np.isfinite(s)):
        raise AnalysisError('speeds must be finite')
    if s.size > 1 and not np.all(np.diff(s) > 0):
        raise AnalysisError('speeds must be strictly increasing')
    return s


def _tracked_lateral(b, speeds):
    """Return tracked lateral eigenvalues (N, 4) on ``speeds`` and the column names."""
    gaps = np.diff(speeds)
    if gaps.size and gaps.max() > _TRACK_STEP * (1 + 1e-9):
        pieces = np.maximum(np.ceil(gaps / _TRACK_STEP - 1e-9).astype(int), 1)
        if pieces.sum() + 1 <= _MAX_TRACK_POINTS:
            at = np.concatenate([[0], np.cumsum(pieces)])
            fine = np.concatenate([speeds[:1]] + [
                speeds[k] + gaps[k] * np.arange(1, p + 1) / p for k, p in enumerate(pieces)])
            fine[at] = speeds
            tracked = _track(b.lateral_values(fine))
            return tracked[at], b.names_for_columns(fine, tracked)
    tracked = _track(b.lateral_values(speeds))
    return tracked, b.names_for_columns(speeds, tracked)


def sweep(model, speeds: Sequence[float]) -> Sweep:
    """Return the tracked, named eigenvalues of J(v) at each of ``speeds`` (increasing)."""
    _check_model(model)
    s = _check_speeds(speeds)
    b = _blocks(model)
    lat, lat_names = _tracked_lateral(b, s)
    values = np.zeros((len(s), b.n), complex)
    mean_imag = lat.imag.mean(axis=0)
    order = sorted(range(4), key=lambda j: (MODES.index(lat_names[j]), -mean_imag[j]))
    values[:, :4] = lat[:, order]
    modes = [lat_names[j] for j in order]
    if b.sus:
        sus_values, sus_names = b.suspension_stack(s)
        values[:, 4:8] = sus_values
        modes.extend(sus_names[0])
    modes.extend([TRIVIAL] * (b.n - b.n_phys))
    margin = np.max(values.real[:, :b.n_phys], axis=1)
    return Sweep(speeds=s, eigenvalues=values, modes=tuple(modes), trivial=b.trivial,
                 margin=margin)


def _brent(f: Callable[[float], float], a: float, b: float, fa: float, fb: float) -> float:
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa < 0) == (fb < 0):  # rounding disagreement at a bracket end
        return a if abs(fa) <= abs(fb) else b
    return float(brentq(f, a, b, xtol=_ROOT_XTOL, rtol=4 * np.finfo(float).eps,
                        maxiter=200))


def _refine_margin(b, a, c, hints):
    """
    Return the root of the margin in [a, c].

    First in a tight bracket around a hint (a root of det L or H3), else in the whole
    bracket; Brent's method on the margin either way.
    """
    f = b.margin
    for r in hints:
        if a < r < c:
            d = max(1e-9, 1e-10 * abs(r))
            lo, hi = max(a, r - d), min(c, r + d)
            flo, fhi = f(lo), f(hi)
            if (flo < 0) != (fhi < 0):
                return _brent(f, lo, hi, flo, fhi)
    return _brent(f, a, c, f(a), f(c))


def _horner(c):
    coeffs = [float(x) for x in c[::-1]]

    def f(v):
        acc = 0.0
        for x in coeffs:
            acc = acc * v + x
        return acc
    return f


def _crossing_name(branch, real):
    """Name of a zero crossing: the branch's, but a real weave crossing is a capsize."""
    return CAPSIZE if branch == WEAVE and real else branch


def _mode_on_unstable_side(b, sw, v, unstable_above):
    """Name of the physical mode with the largest real part just on the unstable side."""
    delta = max(1e-7, 1e-9 * abs(v))
    u = v + delta if unstable_above else v - delta
    lat = np.linalg.eigvals(b.lateral(u))
    if len(sw.speeds) > 1:
        row = _interp_columns(sw.speeds, sw.eigenvalues[:, :4], np.array([u]))[0].tolist()
    else:
        row = sw.eigenvalues[0, :4].tolist()
    match = _greedy_match(lat.tolist(), row)
    j = int(np.argmax(lat.real))
    name, re = _crossing_name(sw.modes[match[j]], lat[j].imag == 0.0), lat.real[j]
    if b.sus:
        k = int(np.argmax(b.sus_values.real))
        if b.sus_values.real[k] > re:
            name = b.sus_names[k]
    return name


def stability(model, v_min: float = 0.0, v_max: float = 10.0,
              step: float = 0.01) -> StabilityResult:
    """
    Return the self-stable speed ranges in [v_min, v_max], exact to ~1e-12 m/s.

    The margin (largest real part of the physical eigenvalues) is sampled on the grid
    and, in addition, on both sides of every real root of det L(v) and of the Hurwitz
    determinant H3(v) of the lateral block (the only speeds where it can change sign),
    so a stable window narrower than the grid step is found too.  Each sign change is
    then refined by Brent's method on the margin itself.
    """
    _check_model(model)
    grid = speed_grid(v_min, v_max, step)
    v_min, v_max = float(grid[0]), float(grid[-1])
    b = _blocks(model)
    sw = sweep(model, grid)
    cand = b.candidate_roots(v_min, v_max)
    if cand.size:
        pts = np.unique(np.concatenate([grid, cand]))
        idx = np.searchsorted(pts, cand)
        left = pts[np.maximum(idx - 1, 0)]
        right = pts[np.minimum(idx + 1, len(pts) - 1)]
        extra = np.unique(np.concatenate([(left + cand) / 2, (cand + right) / 2]))
        extra = extra[(extra > v_min) & (extra < v_max)]
        sv = np.concatenate([grid, extra])
        sm = np.concatenate([sw.margin, b.margins(extra)])
        order = np.argsort(sv, kind='stable')
        sv, sm = sv[order], sm[order]
    else:
        sv, sm = grid, sw.margin
    stable = sm < 0.0
    boundaries = []
    for k in np.nonzero(stable[1:] != stable[:-1])[0].tolist():
        root = _refine_margin(b, float(sv[k]), float(sv[k + 1]), cand.tolist())
        becomes_stable = bool(stable[k + 1])
        mode = _mode_on_unstable_side(b, sw, root, unstable_above=not becomes_stable)
        boundaries.append(Boundary(speed=root, mode=mode,
                                   direction='stabilizing' if becomes_stable
                                   else 'destabilizing'))
    ranges = []
    start = v_min if stable[0] else None
    for bd in boundaries:
        if bd.direction == 'stabilizing':
            start = bd.speed
        elif start is not None:
            ranges.append((start, bd.speed))
            start = None
    if start is not None:
        ranges.append((start, v_max))
    crossings = _mode_crossings(b, sw)
    weave = [c.speed for c in crossings if c.mode == WEAVE and c.direction == 'stabilizing']
    capsize = [c.speed for c in crossings
               if c.mode == CAPSIZE and c.direction == 'destabilizing']
    return StabilityResult(stable_ranges=ranges, boundaries=boundaries, crossings=crossings,
                           weave_speed=min(weave) if weave else None,
                           capsize_speed=min(capsize) if capsize else None,
                           sweep=sw, v_min=v_min, v_max=v_max)


def _mode_crossings(b, sw):
    """
    Zero crossings of each tracked lateral column's real part, refined.

    A real branch crosses zero where det L(v) does, a complex pair where the Hurwitz
    determinant does: Brent's method on that polynomial in the grid bracket, or on the
    branch's real part itself when the branch changes type inside the bracket.
    """
    out = []
    speeds = sw.speeds
    det, hurwitz = _horner(b.det), _horner(b.hurwitz)
    for j in range(4):
        if j == 1 and sw.modes[0] == sw.modes[1]:
            col0, col1 = sw.eigenvalues[:, 0], sw.eigenvalues[:, 1]
            pair = (col0.imag != 0) & (col1.imag != 0)
        else:
            pair = None
        re = sw.eigenvalues[:, j].real
        neg = re < 0.0
        for k in np.nonzero(neg[1:] != neg[:-1])[0].tolist():
            if pair is not None and pair[k] and pair[k + 1]:
                continue  # the conjugate of column 0 crosses at the same speed
            a, c = float(speeds[k]), float(speeds[k + 1])
            ends = sw.eigenvalues[k:k + 2, j]
            if ends[0].imag == 0 and ends[1].imag == 0:
                f = det
            elif ends[0].imag != 0 and ends[1].imag != 0:
                f = hurwitz
            else:
                f = None
            fa = fc = None
            if f is not None:
                fa, fc = f(a), f(c)
            if f is None or (fa < 0) == (fc < 0):
                def f(v, a=a, c=c, ends=ends):
                    t = (v - a) / (c - a)
                    guess = (1 - t) * ends[0] + t * ends[1]
                    lat = np.linalg.eigvals(b.lateral(v))
                    return float(lat[np.argmin(np.abs(lat - guess))].real)
                fa, fc = f(a), f(c)
            root = _brent(f, a, c, fa, fc)
            direction = 'stabilizing' if neg[k + 1] else 'destabilizing'
            real = bool(ends[0].imag == 0 and ends[1].imag == 0)
            out.append(Boundary(speed=root, mode=_crossing_name(sw.modes[j], real),
                                direction=direction))
    out.sort(key=lambda c: c.speed)
    return out
