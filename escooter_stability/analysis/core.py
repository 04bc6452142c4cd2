"""Eigenvalues, tracked sweeps and exact self-stability boundaries (paper Sect. 4).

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
splits into two real, inverted-pendulum-like branches: both are 'weave'), and a
complex-conjugate pair shares one name.  If no speed of 0-10 m/s has one complex pair,
the branches are named at the highest speed from the largest real part down: weave,
weave, capsize, castering.  The suspension eigenvalues are named by their
participation factors: the two with the larger share in (s, v_s) are
**front_suspension**, the others **rear_suspension**.  The ignorable and kinematic
states give **trivial** zeros.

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
    'eigenvalues', 'speed_grid', 'stability', 'stability_margin', 'sweep',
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
    """All eigenvalues of J(v) at one speed, named.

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
        """True when every physical eigenvalue has a negative real part."""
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
    """Eigenvalues over a speed range, tracked: column j is one continuous branch.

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
    """A speed where a mode's real part crosses zero.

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
    """Self-stable speed ranges, refined by root finding on the margin.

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
_PERMS = {m: np.array(list(itertools.permutations(range(m)))) for m in (2, 3, 4)}


def _composition_table(m):
    perms = _PERMS[m]
    index = {tuple(p): i for i, p in enumerate(perms)}
    return [[index[tuple(perms[a][perms[b]])] for b in range(len(perms))]
            for a in range(len(perms))]


_COMPOSE = {m: _composition_table(m) for m in _PERMS}
_LATERAL_ASSIGNMENTS = sorted(set(itertools.permutations(range(4))))


class _Blocks:
    """Blocks of J(v) for one model, their characteristic polynomials and names."""

    def __init__(self, model):
        self.model = weakref.ref(model)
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
        couplings = [np.ix_(phys, triv), np.ix_(lat, sus), np.ix_(sus, lat)]
        for A in J:
            for sel in couplings:
                if A[sel].size and float(np.max(np.abs(A[sel]))) > 1e-9 * scale:
                    raise AnalysisError('J(v) is not block triangular: the trivial states '
                                        'or the suspension feed into other modes')
        for v in (1.0, 7.0):
            T = (J[0] + v * J[1] + v * v * J[2])[np.ix_(triv, triv)]
            if triv and float(np.max(np.abs(np.linalg.matrix_power(T, len(triv))))) > \
                    1e-9 * scale ** len(triv):
                raise AnalysisError('the block of the trivial states is not nilpotent')
        self.L = tuple(np.ascontiguousarray(A[np.ix_(lat, lat)]) for A in J)
        self.S = tuple(np.ascontiguousarray(A[np.ix_(sus, sus)]) for A in J) if sus else ()
        self.sus_constant = bool(sus) and not (np.any(self.S[1]) or np.any(self.S[2]))
        self.sus_front_rows = [sus.index(model.states.index(n)) for n in ('s', 'v_s')] \
            if sus else []
        # Physical eigenvalues first, then the trivial zeros.
        self.n_phys = len(phys)
        self.trivial = np.zeros(self.n, dtype=bool)
        self.trivial[self.n_phys:] = True
        if self.sus_constant:
            self.sus_values, self.sus_names = _name_suspension(self.S[0], self.sus_front_rows)
            self.sus_max = float(np.max(self.sus_values.real))
        self.charpoly = _charpoly(self.L)
        a3, a2, a1, a0 = self.charpoly
        self.hurwitz = npoly.polysub(npoly.polysub(
            npoly.polymul(npoly.polymul(a3, a2), a1), npoly.polymul(a1, a1)),
            npoly.polymul(npoly.polymul(a3, a3), a0))
        self.reference = None  # (speeds, tracked (M, 4), names (4,))

    # -- lateral block ---------------------------------------------------------------------
    def lateral(self, v):
        L0, L1, L2 = self.L
        return L0 + v * L1 + (v * v) * L2

    def lateral_stack(self, speeds):
        L0, L1, L2 = self.L
        v = speeds[:, None, None]
        return L0 + v * L1 + (v * v) * L2

    def suspension_stack(self, speeds):
        """Return ((N, 4) values, (N, 4) names) of the suspension modes."""
        if not self.sus:
            return np.zeros((len(speeds), 0), complex), np.zeros((len(speeds), 0), object)
        if self.sus_constant:
            return (np.broadcast_to(self.sus_values, (len(speeds), 4)),
                    np.broadcast_to(np.array(self.sus_names, object), (len(speeds), 4)))
        S0, S1, S2 = self.S
        values, names = [], []
        for v in speeds:
            vals, nms = _name_suspension(S0 + v * S1 + v * v * S2, self.sus_front_rows)
            values.append(vals)
            names.append(nms)
        return np.array(values), np.array(names, object)

    def margin(self, v):
        """Largest real part of the physical eigenvalues at speed v."""
        m = float(np.max(np.linalg.eigvals(self.lateral(v)).real))
        if self.sus:
            if self.sus_constant:
                return max(m, self.sus_max)
            S0, S1, S2 = self.S
            m = max(m, float(np.max(np.linalg.eigvals(S0 + v * S1 + v * v * S2).real)))
        return m

    def margins(self, speeds):
        m = np.max(np.linalg.eigvals(self.lateral_stack(speeds)).real, axis=1)
        if self.sus:
            sus_values, _ = self.suspension_stack(speeds)
            m = np.maximum(m, np.max(sus_values.real, axis=1))
        return m

    def candidate_roots(self, lo, hi):
        """Real roots in (lo, hi) of det L(v) and of the Hurwitz determinant H3(v).

        The margin of the lateral block can change sign only at these speeds (a real
        eigenvalue through zero, or a pair through the imaginary axis).
        """
        out = []
        for c in (self.charpoly[3], self.hurwitz):
            out.extend(_real_roots(c, lo, hi))
        return np.array(sorted(out))

    # -- names -----------------------------------------------------------------------------
    def reference_for(self, lo, hi):
        ref = self.reference
        lo, hi = min(lo, _NAMING_RANGE[0]), max(hi, _NAMING_RANGE[1])
        if ref is not None and ref[0][0] <= lo and ref[0][-1] >= hi:
            return ref
        if ref is not None:
            lo, hi = min(lo, ref[0][0]), max(hi, ref[0][-1])
        count = int(math.ceil((hi - lo) / _REFERENCE_STEP)) + 1
        speeds = np.linspace(lo, hi, min(max(count, 2), _MAX_TRACK_POINTS))
        raw = np.linalg.eigvals(self.lateral_stack(speeds))
        tracked = _apply_order(raw, _track(raw))
        self.reference = (speeds, tracked, _vote_names(speeds, tracked))
        return self.reference

    def names_for_columns(self, speeds, tracked):
        """Name tracked lateral columns: by votes if they cover 0-10 m/s, else by ref."""
        if speeds[0] <= _NAMING_RANGE[0] + 1e-12 and speeds[-1] >= _NAMING_RANGE[1] - 1e-12 \
                and np.max(np.diff(speeds), initial=0.0) <= _TRACK_STEP * (1 + 1e-9):
            names = _vote_names(speeds, tracked)
            if self.reference is None:
                self.reference = (speeds, tracked, names)
            return names
        ref_speeds, ref_tracked, ref_names = self.reference_for(speeds[0], speeds[-1])
        R = _interp_columns(ref_speeds, ref_tracked, speeds)
        cost = np.abs(tracked[:, :, None] - R[:, None, :]) ** 2  # (N, col, ref)
        cost = cost.sum(axis=0)
        perms = _PERMS[4]
        best = perms[np.argmin(cost[np.arange(4)[None, :], perms].sum(axis=1))]
        return tuple(ref_names[best[j]] for j in range(4))

    def names_at(self, v, values):
        """Name four lateral eigenvalues at speed v by the reference sweep."""
        ref_speeds, ref_tracked, ref_names = self.reference_for(v, v)
        R = _interp_columns(ref_speeds, ref_tracked, np.array([v]))[0]
        D = np.abs(values[:, None] - R[None, :]) ** 2
        perms = _PERMS[4]
        best = perms[np.argmin(D[np.arange(4)[None, :], perms].sum(axis=1))]
        return [ref_names[best[j]] for j in range(4)]


_BLOCKS: 'weakref.WeakKeyDictionary' = weakref.WeakKeyDictionary()


def _blocks(model) -> _Blocks:
    try:
        return _BLOCKS[model]
    except KeyError:
        blocks = _BLOCKS[model] = _Blocks(model)
        return blocks


# -- helpers ------------------------------------------------------------------------------
def _pmatmul(A, B):
    """Product of matrix polynomials in v, coefficient arrays (deg + 1, n, n)."""
    out = np.zeros((len(A) + len(B) - 1,) + A.shape[1:])
    for i in range(len(A)):
        for j in range(len(B)):
            out[i + j] += A[i] @ B[j]
    return out


def _charpoly(L):
    """Return (a3, a2, a1, a0), det(lambda I - L(v)) = lambda^4 + a3 lambda^3 + ... + a0.

    Each a_k is a polynomial in v (coefficients lowest degree first), from the traces
    of the powers of the matrix polynomial L(v) = L0 + v L1 + v^2 L2 and Newton's
    identities: exact up to rounding.
    """
    P = np.stack(L)
    powers = [P]
    for _ in range(3):
        powers.append(_pmatmul(powers[-1], P))
    p1, p2, p3, p4 = (np.trace(Q, axis1=1, axis2=2) for Q in powers)
    mul, add, sub = npoly.polymul, npoly.polyadd, npoly.polysub
    e1 = p1
    e2 = sub(mul(e1, p1), p2) / 2
    e3 = add(sub(mul(e2, p1), mul(e1, p2)), p3) / 3
    e4 = sub(add(sub(mul(e3, p1), mul(e2, p2)), mul(e1, p3)), p4) / 4
    return -e1, e2, -e3, e4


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
    return [float(r) for r in real if lo < r < hi]


def _track(raw):
    """Return the column order (N, m) that makes raw eigenvalues (N, m) continuous."""
    N, m = raw.shape
    order = np.empty((N, m), dtype=np.intp)
    order[:] = np.arange(m)
    if N < 2 or m < 2:
        return order
    perms = _PERMS[m]
    diff = raw[1:, perms] - raw[:-1, None, :]  # (N-1, P, m)
    cost = (diff.real ** 2 + diff.imag ** 2).sum(axis=2)
    best = np.argmin(cost, axis=1).tolist()
    compose = _COMPOSE[m]
    idx = [0] * N
    current = 0
    for k, b in enumerate(best, start=1):
        current = compose[b][current]
        idx[k] = current
    return perms[np.array(idx)]


def _apply_order(raw, order):
    return np.take_along_axis(raw, order, axis=1)


def _vote_names(speeds, tracked):
    """Name the four tracked lateral columns by the rule of the module docstring."""
    inside = (speeds >= _NAMING_RANGE[0] - 1e-12) & (speeds <= _NAMING_RANGE[1] + 1e-12)
    T = tracked[inside] if np.any(inside) else tracked
    complex_ = T.imag != 0.0
    rows = complex_.sum(axis=1) == 2
    votes = np.zeros((4, 3))  # columns x (weave, capsize, castering)
    if np.any(rows):
        Tr, Cr = T[rows], complex_[rows]
        key = np.where(Cr, np.inf, Tr.real)
        order = np.argsort(key, axis=1)
        for label, cols in ((2, order[:, 0]), (1, order[:, 1]), (0, order[:, 2]),
                            (0, order[:, 3])):
            np.add.at(votes, (cols, label), 1.0)
    if not np.any(votes):
        top = tracked[-1]
        order = np.argsort(-top.real, kind='stable')
        names = [None] * 4
        for rank, col in enumerate(order):
            names[col] = _LATERAL_NAMES[rank]
        return tuple(names)
    labels = (0, 0, 1, 2)
    best, best_score = None, -1.0
    for assign in _LATERAL_ASSIGNMENTS:  # column j gets labels[assign[j]]
        score = sum(votes[j, labels[assign[j]]] for j in range(4))
        if score > best_score + 1e-9:
            best, best_score = assign, score
    return tuple(_LATERAL_NAMES[best[j]] for j in range(4))


def _interp_columns(speeds, tracked, at):
    out = np.empty((len(at), tracked.shape[1]), complex)
    for j in range(tracked.shape[1]):
        out[:, j] = (np.interp(at, speeds, tracked[:, j].real)
                     + 1j * np.interp(at, speeds, tracked[:, j].imag))
    return out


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


def _canonical_order(names, values):
    """Order columns by MODES, a pair's positive imaginary part first."""
    return sorted(range(len(names)), key=lambda j: (MODES.index(names[j]), -values[j].imag))


def _check_model(model):
    if not hasattr(model, 'J0') or not hasattr(model, 'lateral_indices'):
        raise AnalysisError(f'expected a LinearizedModel, got {type(model).__name__}')


def _check_speed(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise AnalysisError(f'speed must be a number, got {v!r}') from None
    if not math.isfinite(v):
        raise AnalysisError(f'speed must be finite, got {v}')
    return v


# -- public API ---------------------------------------------------------------------------
def eigenvalues(model, v: float) -> EigenResult:
    """Return the n eigenvalues of J(v), named, with the trivial zeros flagged.

    Cost: J(v) on the 4 x 4 lateral block and one 4 x 4 eigenvalue problem (the
    suspension block does not depend on v and is solved once per model).
    """
    _check_model(model)
    v = _check_speed(v)
    b = _blocks(model)
    lat = np.linalg.eigvals(b.lateral(v))
    names = b.names_at(v, lat)
    order = sorted(range(4), key=lambda j: (MODES.index(names[j]), -lat[j].imag))
    values = np.zeros(b.n, complex)
    values[:4] = lat[order]
    modes = [names[j] for j in order]
    if b.sus:
        sus_values, sus_names = b.suspension_stack(np.array([v]))
        values[4:8] = sus_values[0]
        modes.extend(sus_names[0])
    modes.extend([TRIVIAL] * (b.n - b.n_phys))
    return EigenResult(speed=v, eigenvalues=values, modes=tuple(modes),
                       trivial=b.trivial.copy())


def stability_margin(model, v: float) -> float:
    """Return the largest real part of the physical eigenvalues of J(v), 1/s."""
    _check_model(model)
    return _blocks(model).margin(_check_speed(v))


def speed_grid(v_min: float = 0.0, v_max: float = 10.0, step: float = 0.01) -> np.ndarray:
    """Return v_min, v_min + step, ..., v_max (v_max always included), m/s."""
    values = []
    for name, x in (('v_min', v_min), ('v_max', v_max), ('step', step)):
        try:
            x = float(x)
        except (TypeError, ValueError):
            raise AnalysisError(f'{name} must be a number, got {x!r}') from None
        if not math.isfinite(x):
            raise AnalysisError(f'{name} must be finite, got {x}')
        values.append(x)
    v_min, v_max, step = values
    if not v_max > v_min:
        raise AnalysisError(f'empty speed range: v_max ({v_max:g}) must be greater than '
                            f'v_min ({v_min:g})')
    if not step > 0.0:
        raise AnalysisError(f'step must be positive, got {step:g}')
    count = (v_max - v_min) / step
    n = int(math.floor(count + 1e-9))
    if n + 1 > 10_000_000:
        raise AnalysisError(f'too many speeds ({n + 1}); use a larger step')
    grid = v_min + step * np.arange(n + 1)
    if v_max - grid[-1] > 1e-9 * step:
        grid = np.append(grid, v_max)
    else:
        grid[-1] = v_max
    return grid


def _check_speeds(speeds):
    try:
        s = np.asarray(speeds, dtype=float)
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
        pieces = np.maximum(np.ceil(gaps / _TRACK_STEP).astype(int), 1)
        if pieces.sum() + 1 <= _MAX_TRACK_POINTS:
            fine = [speeds[:1]]
            for k, p in enumerate(pieces):
                fine.append(speeds[k] + gaps[k] * np.arange(1, p + 1) / p)
            fine = np.concatenate(fine)
            fine[np.concatenate([[0], np.cumsum(pieces)])] = speeds
            raw = np.linalg.eigvals(b.lateral_stack(fine))
            tracked = _apply_order(raw, _track(raw))
            names = b.names_for_columns(fine, tracked)
            return tracked[np.concatenate([[0], np.cumsum(pieces)])], names
    raw = np.linalg.eigvals(b.lateral_stack(speeds))
    tracked = _apply_order(raw, _track(raw))
    return tracked, b.names_for_columns(speeds, tracked)


def sweep(model, speeds: Sequence[float]) -> Sweep:
    """Return the tracked, named eigenvalues of J(v) at each of ``speeds`` (increasing)."""
    _check_model(model)
    s = _check_speeds(speeds)
    b = _blocks(model)
    lat, lat_names = _tracked_lateral(b, s)
    values = np.zeros((len(s), b.n), complex)
    # Column order by MODES; a pair's columns ordered by the sign of Im where complex.
    mean_imag = np.where(lat.imag != 0, lat.imag, 0).mean(axis=0)
    order = sorted(range(4), key=lambda j: (MODES.index(lat_names[j]), -mean_imag[j]))
    values[:, :4] = lat[:, order]
    modes = [lat_names[j] for j in order]
    if b.sus:
        sus_values, sus_names = b.suspension_stack(s)
        values[:, 4:8] = sus_values
        modes.extend(sus_names[0])
    modes.extend([TRIVIAL] * (b.n - b.n_phys))
    margin = np.max(values.real[:, :b.n_phys], axis=1)
    return Sweep(speeds=s, eigenvalues=values, modes=tuple(modes), trivial=b.trivial.copy(),
                 margin=margin)


def _refine(f: Callable[[float], float], a: float, b: float) -> float:
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    return float(brentq(f, a, b, xtol=_ROOT_XTOL, rtol=4 * np.finfo(float).eps,
                        maxiter=200))


def _mode_crossing_at(b, sw, v, unstable_side):
    """Name of the mode with the largest real part just on the unstable side of v."""
    delta = max(1e-7, 1e-9 * abs(v))
    u = v + delta if unstable_side > 0 else v - delta
    lat = np.linalg.eigvals(b.lateral(u))
    R = _interp_columns(sw.speeds, sw.eigenvalues[:, :4], np.array([u]))[0] \
        if len(sw.speeds) > 1 else sw.eigenvalues[0, :4]
    D = np.abs(lat[:, None] - R[None, :]) ** 2
    perms = _PERMS[4]
    best = perms[np.argmin(D[np.arange(4)[None, :], perms].sum(axis=1))]
    j = int(np.argmax(lat.real))
    name, re = sw.modes[best[j]], lat.real[j]
    if b.sus:
        sus_values, sus_names = b.suspension_stack(np.array([u]))
        k = int(np.argmax(sus_values[0].real))
        if sus_values[0].real[k] > re:
            name = sus_names[0][k]
    return name


def stability(model, v_min: float = 0.0, v_max: float = 10.0,
              step: float = 0.01) -> StabilityResult:
    """Return the self-stable speed ranges in [v_min, v_max], exact to ~1e-12 m/s.

    The margin (largest real part of the physical eigenvalues) is sampled on the grid
    and, in addition, on both sides of every real root of det L(v) and of the Hurwitz
    determinant of the lateral block (the only speeds where it can change sign), so a
    stable window narrower than the grid step is found too.  Each sign change is then
    refined by Brent's method on the margin itself.
    """
    _check_model(model)
    grid = speed_grid(v_min, v_max, step)
    v_min, v_max = float(grid[0]), float(grid[-1])
    b = _blocks(model)
    sw = sweep(model, grid)
    # Extra samples next to the candidate roots.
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
    for k in np.nonzero(stable[1:] != stable[:-1])[0]:
        root = _refine(b.margin, float(sv[k]), float(sv[k + 1]))
        direction = 'stabilizing' if stable[k + 1] else 'destabilizing'
        mode = _mode_crossing_at(b, sw, root, -1 if stable[k + 1] else 1)
        boundaries.append(Boundary(speed=root, mode=mode, direction=direction))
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
    """Zero crossings of each tracked lateral column's real part, refined."""
    out = []
    speeds = sw.speeds
    seen = []
    for j in range(4):
        re = sw.eigenvalues[:, j].real
        neg = re < 0.0
        for k in np.nonzero(neg[1:] != neg[:-1])[0]:
            a, c = float(speeds[k]), float(speeds[k + 1])
            target = sw.eigenvalues[k:k + 2, j]

            def f(v, a=a, c=c, target=target):
                t = (v - a) / (c - a)
                guess = (1 - t) * target[0] + t * target[1]
                lat = np.linalg.eigvals(b.lateral(v))
                return float(lat[np.argmin(np.abs(lat - guess))].real)

            try:
                root = _refine(f, a, c)
            except ValueError:  # no sign change of the matched branch: keep the bracket
                root = 0.5 * (a + c)
            direction = 'stabilizing' if neg[k + 1] else 'destabilizing'
            key = (sw.modes[j], direction)
            if any(key == s[0] and abs(root - s[1]) < 1e-9 * max(1.0, abs(root))
                   for s in seen):
                continue
            seen.append((key, root))
            out.append(Boundary(speed=root, mode=sw.modes[j], direction=direction))
    out.sort(key=lambda c: c.speed)
    return out

