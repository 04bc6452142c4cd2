"""
The arms study: the self-stable range over the arms' steer stiffness and damping.

Beyond the paper, which stands in for the rider's arms by one factor, alpha =
``handlebar.inertia_scale`` (Eq. 72): the rider's arms as a passive steer impedance,
T_a = -k_a delta - c_a delta' (``arms.stiffness``, ``arms.damping``), on a grid of
(k_a, c_a) with alpha as the base set has it.  Every cell is judged by
:func:`~.stability.batched_stability` (stable ranges, weave and capsize speeds, to
~1e-12 m/s), all cells at once.

To translate alpha into arm properties, each cell with a weave speed v_w also gets the
*equivalent alpha*: the handlebar inertia scale that, with the arms off, gives the same
weave speed.  The weave speed against alpha is first mapped on a grid of alphas
(:data:`ALPHAS`); each cell's v_w is bracketed there, and alpha is refined on the
Hurwitz determinant H3(v_w; alpha) = a3 a2 a1 - a1^2 - a3^2 a0 of the lateral block's
characteristic quartic (by Orlando's formula, the product of the eigenvalues' pair
sums), which vanishes exactly where the weave pair crosses the imaginary axis at v_w
(regula falsi, Illinois variant, all cells at once).  A cell's
equivalent alpha is NaN when it has no weave speed, or when no alpha on the grid gives
its v_w.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Optional, Sequence

import numpy as np

from .stability import batched_stability
from ..results import AnalysisError, grid_values
from ...model import LinearizedModel, ModelError
from ...model.batched import batchable, build_models
from ...parameters import MODEL_SPECS, ScooterParameters

__all__ = ['ALPHAS', 'ArmsStudy', 'arms_study', 'DAMPING', 'STIFFNESS']

#: Default grid: k_a in 0-5 N m/rad and c_a in 0-10 N m s/rad, 21 values each (on the
#: ES2 at alpha = 0.1 no cell above k_a ~ 3.6 N m/rad is self-stable).
STIFFNESS = tuple(np.linspace(0.0, 5.0, 21).tolist())
DAMPING = tuple(np.linspace(0.0, 10.0, 21).tolist())
#: Default alphas searched for the equivalent alpha: 0.01 to 2, 41 log-spaced values.
ALPHAS = tuple(np.geomspace(0.01, 2.0, 41).tolist())

_ALPHA_RTOL = 1e-12  # relative tolerance of the equivalent alpha
_UNITS = {spec.name: spec.unit for spec in MODEL_SPECS}


@dataclass(frozen=True)
class ArmsStudy:
    """
    The self-stable range, weave speed and equivalent alpha on a (k_a, c_a) grid.

    Arrays are (len(damping), len(stiffness)): row i is ``damping[i]``, column j
    ``stiffness[j]``.  ``lower``, ``upper`` and ``width`` describe the widest stable
    interval (m/s; NaN, NaN, 0 when there is none), ``total_width`` all of them,
    ``n_ranges`` how many; ``weave_speed`` and ``capsize_speed`` are the lowest
    stabilizing weave and destabilizing capsize crossings (NaN: none in the range);
    ``equivalent_alpha`` the alpha that gives ``weave_speed`` with the arms off.
    ``alphas`` and ``alpha_weave_speed`` are the weave speed against alpha (arms off)
    the translation is made on.  ``alpha`` is the base set's handlebar inertia scale.
    """

    alpha: float
    stiffness: np.ndarray
    damping: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    width: np.ndarray
    total_width: np.ndarray
    n_ranges: np.ndarray
    weave_speed: np.ndarray
    capsize_speed: np.ndarray
    equivalent_alpha: np.ndarray
    valid: np.ndarray
    errors: Dict[tuple, str]
    alphas: np.ndarray
    alpha_weave_speed: np.ndarray
    v_min: float
    v_max: float
    step: float
    #: The parameters of the two axes (``study upper-body``: the lean joint's).
    x_name: str = 'arms.stiffness'
    y_name: str = 'arms.damping'

    def as_dict(self) -> Dict[str, Any]:
        """Return a JSON-serializable dict (NaN as None), speeds in m/s."""
        def grid(a):
            return [[None if isinstance(x, float) and math.isnan(x) else x for x in row]
                    for row in np.asarray(a).tolist()]

        def line(a):
            return [None if math.isnan(x) else x for x in np.asarray(a, float).tolist()]
        return {
            'alpha': self.alpha,
            'x': {'name': self.x_name, 'values': self.stiffness.tolist()},
            'y': {'name': self.y_name, 'values': self.damping.tolist()},
            'units': {self.x_name: _UNITS[self.x_name], self.y_name: _UNITS[self.y_name],
                      'lower': 'm/s', 'upper': 'm/s', 'width': 'm/s', 'total_width': 'm/s',
                      'weave_speed': 'm/s', 'capsize_speed': 'm/s', 'equivalent_alpha': '1'},
            'v_min': self.v_min, 'v_max': self.v_max, 'step': self.step,
            'lower': grid(self.lower), 'upper': grid(self.upper), 'width': grid(self.width),
            'total_width': grid(self.total_width),
            'n_ranges': np.asarray(self.n_ranges).tolist(),
            'weave_speed': grid(self.weave_speed), 'capsize_speed': grid(self.capsize_speed),
            'equivalent_alpha': grid(self.equivalent_alpha),
            'valid': np.asarray(self.valid).tolist(),
            'errors': [{'row': i, 'column': j, 'reason': r}
                       for (i, j), r in sorted(self.errors.items())],
            'alpha_curve': {'alpha': self.alphas.tolist(),
                            'weave_speed': line(self.alpha_weave_speed)},
        }


def arms_study(base: ScooterParameters, stiffness: Sequence[float] = STIFFNESS,
               damping: Sequence[float] = DAMPING, v_min: float = 0.0, v_max: float = 10.0,
               step: float = 0.01, alphas: Sequence[float] = ALPHAS,
               progress: Optional[Callable[[int, int], None]] = None,
               names: Sequence[str] = ('arms.stiffness', 'arms.damping'),
               off: Optional[ScooterParameters] = None) -> ArmsStudy:
    """
    Map the self-stable range and the equivalent alpha over ``stiffness`` x ``damping``.

    Parameters
    ----------
    base : ScooterParameters
        The set every cell starts from (its ``handlebar.inertia_scale`` is kept).
    stiffness, damping : sequence of float
        k_a (N m/rad) and c_a (N m s/rad); a value the parameters refuse (negative)
        raises :class:`~escooter_stability.parameters.ParameterError`.
    v_min, v_max, step : float
        The speed range and grid step, m/s.
    alphas : sequence of float
        The alphas (> 0) on which the weave speed with the arms off is bracketed.
    progress : callable, optional
        ``progress(done, total)`` after each of the three stages.
    names : pair of str
        The parameters of the two axes (default the arms'; ``study upper-body`` maps
        the lean joint's, :func:`~.upper_body.upper_body_study`).
    off : ScooterParameters, optional
        The set whose alpha is varied for the equivalent alpha (default ``base`` with
        both ``names`` 0).

    Returns
    -------
    ArmsStudy

    """
    if not isinstance(base, ScooterParameters):
        raise AnalysisError('base must be a ScooterParameters')
    x_name, y_name = names
    ks, cs = grid_values(x_name, stiffness), grid_values(y_name, damping)
    alpha_grid = np.unique(grid_values('alphas', alphas))
    sets = [base.updated({x_name: float(k), y_name: float(c)}) for c in cs for k in ks]
    if off is None:
        off = base.updated({x_name: 0.0, y_name: 0.0})
    alpha_sets = [off.updated({'handlebar.inertia_scale': float(a)}) for a in alpha_grid]
    result = batched_stability(sets, v_min, v_max, step)
    if progress is not None:
        progress(1, 3)
    curve = batched_stability(alpha_sets, v_min, v_max, step)
    if progress is not None:
        progress(2, 3)
    shape = (len(cs), len(ks))
    weave = result.weave_speed.reshape(shape)
    equivalent = equivalent_alpha(off, weave.ravel(), alpha_grid,
                                  curve.weave_speed).reshape(shape)
    if progress is not None:
        progress(3, 3)
    lower, upper = np.full(shape, np.nan), np.full(shape, np.nan)
    width, total = np.zeros(shape), np.zeros(shape)
    n_ranges = np.zeros(shape, dtype=int)
    errors = {}
    for n, ranges in enumerate(result.stable_ranges):
        i, j = divmod(n, len(ks))
        if not result.valid[n]:
            errors[(i, j)] = result.reason[n]
        if ranges:
            lower[i, j], upper[i, j] = max(ranges, key=lambda r: r[1] - r[0])
            width[i, j] = upper[i, j] - lower[i, j]
            total[i, j] = sum(b - a for a, b in ranges)
            n_ranges[i, j] = len(ranges)
    return ArmsStudy(alpha=float(base.get('handlebar.inertia_scale')), stiffness=ks,
                     damping=cs, lower=lower, upper=upper, width=width, total_width=total,
                     n_ranges=n_ranges, weave_speed=weave,
                     capsize_speed=result.capsize_speed.reshape(shape),
                     equivalent_alpha=equivalent, valid=result.valid.reshape(shape),
                     errors=errors, alphas=alpha_grid, alpha_weave_speed=curve.weave_speed,
                     v_min=result.v_min, v_max=result.v_max, step=float(step),
                     x_name=x_name, y_name=y_name)


def hurwitz_at(parameter_sets: Sequence[ScooterParameters], speeds: np.ndarray) -> np.ndarray:
    """
    Return prod_{i<j} (lambda_i + lambda_j) over the eigenvalues of each lateral block L(v).

    By Orlando's formula this is (-1)^(n(n-1)/2) H_(n-1), the last-but-one Hurwitz
    determinant of det(lambda I - L(v)); for the 4 x 4 block it is H3 = a3 a2 a1 - a1^2
    - a3^2 a0.  It vanishes exactly where two eigenvalues sum to zero, a complex pair on
    the imaginary axis.  Each set at its own speed; NaN for a set without a steady
    motion.  Sets with an upper body (a 6 x 6 lateral block) take the one-set model, as
    :func:`~.stability.batched_stability` does.
    """
    speeds = np.asarray(speeds, float)
    out = np.full(len(parameter_sets), np.nan)
    upper = [i for i, p in enumerate(parameter_sets) if not batchable(p)]
    plain = [i for i in range(len(parameter_sets)) if i not in set(upper)]
    batches, _ = build_models([parameter_sets[i] for i in plain])
    for batch in batches:
        idx = np.asarray(plain)[batch.indices]
        v = speeds[idx][:, None, None]
        lat = list(batch.lateral_indices)
        J = batch.J0 + v * batch.J1 + v * v * batch.J2
        out[idx] = _pair_sum_product(np.linalg.eigvals(J[:, lat][:, :, lat]))
    for i in upper:
        try:
            m = LinearizedModel(parameter_sets[i])
        except ModelError:
            continue
        lat = list(m.lateral_indices)
        out[i] = _pair_sum_product(np.linalg.eigvals(m.jacobian(speeds[i])[np.ix_(lat, lat)])
                                   [None])[0]
    return out


def _pair_sum_product(lam):
    """prod_{i<j} (lam_i + lam_j) of each row of eigenvalues (real for a real matrix)."""
    n = lam.shape[1]
    product = np.ones(lam.shape[0], dtype=complex)
    for i in range(n):
        for j in range(i + 1, n):
            product = product * (lam[:, i] + lam[:, j])
    return product.real


def equivalent_alpha(off: ScooterParameters, targets: np.ndarray, alphas: np.ndarray,
                     weave: np.ndarray, iterations: int = 100) -> np.ndarray:
    """
    Return the alpha (arms off) whose weave speed is each of ``targets`` (NaN: none).

    ``weave`` is the weave speed at each of the sorted ``alphas`` (NaN where there is
    none).  The first grid interval whose two weave speeds bracket a target (a missing
    one taken as beyond the speed range) is refined on H3(target; alpha) by the Illinois
    regula falsi, all targets at once, if H3 changes sign over it.
    """
    targets = np.asarray(targets, float)
    out = np.full(targets.shape, np.nan)
    a_lo, a_hi, index = [], [], []
    for n, v in enumerate(targets):
        if math.isnan(v):
            continue
        for k in range(len(alphas) - 1):
            w0, w1 = weave[k], weave[k + 1]
            if math.isnan(w0) and math.isnan(w1):
                continue
            if v == w0:
                out[n] = alphas[k]
                break
            # A weave speed missing next to one below v may be beyond v_max: H3's signs
            # at the two ends decide below.
            w0 = math.inf if math.isnan(w0) else w0
            w1 = math.inf if math.isnan(w1) else w1
            if (w0 - v) * (w1 - v) < 0.0 or v == w1:
                a_lo.append(alphas[k])
                a_hi.append(alphas[k + 1])
                index.append(n)
                break
    if not index:
        return out
    index = np.array(index)
    lo, hi = np.array(a_lo), np.array(a_hi)
    v = targets[index]

    def h3(a, speeds):
        return hurwitz_at([off.updated({'handlebar.inertia_scale': float(x)}) for x in a],
                          speeds)

    f_lo, f_hi = h3(lo, v), h3(hi, v)
    ok = np.isfinite(f_lo) & np.isfinite(f_hi) & (np.sign(f_lo) != np.sign(f_hi))
    at_end = ok & ((f_lo == 0.0) | (f_hi == 0.0))
    out[index[at_end]] = np.where(f_lo[at_end] == 0.0, lo[at_end], hi[at_end])
    inner = np.nonzero(ok & ~at_end)[0]
    if inner.size:
        out[index[inner]] = _illinois(lambda x, idx: h3(x, v[inner][idx]), lo[inner],
                                      hi[inner], f_lo[inner], f_hi[inner], iterations)
    return out


def _illinois(f, lo, hi, f_lo, f_hi, iterations):
    """
    Roots of f in the brackets [lo, hi] (f_lo, f_hi of opposite signs), vectorized.

    ``f(x, idx)`` evaluates the functions ``idx`` at ``x``.  Regula falsi with the
    Illinois rule: when one end is replaced twice in a row the other end's value is
    halved, so both ends converge (superlinearly) instead of one end sticking.
    """
    root = np.full(lo.shape, np.nan)
    active = np.ones(lo.shape, dtype=bool)
    side = np.zeros(lo.shape, dtype=int)  # the end replaced last: -1 lo, +1 hi
    for _ in range(iterations):
        idx = np.nonzero(active)[0]
        if not idx.size:
            break
        x = (lo[idx] * f_hi[idx] - hi[idx] * f_lo[idx]) / (f_hi[idx] - f_lo[idx])
        x = np.clip(x, lo[idx], hi[idx])
        fx = f(x, idx)
        left = np.sign(fx) == np.sign(f_lo[idx])  # the root is in [x, hi]
        f_hi[idx] = np.where(left & (side[idx] == -1), f_hi[idx] / 2, f_hi[idx])
        f_lo[idx] = np.where(~left & (side[idx] == 1), f_lo[idx] / 2, f_lo[idx])
        lo[idx], f_lo[idx] = np.where(left, x, lo[idx]), np.where(left, fx, f_lo[idx])
        hi[idx], f_hi[idx] = np.where(left, hi[idx], x), np.where(left, f_hi[idx], fx)
        side[idx] = np.where(left, -1, 1)
        done = (fx == 0.0) | ~np.isfinite(fx) | (hi[idx] - lo[idx] <= _ALPHA_RTOL * x)
        root[idx[done]] = np.where(np.isfinite(fx[done]), x[done], np.nan)
        active[idx[done]] = False
    root[active] = 0.5 * (lo[active] + hi[active])
    return root
