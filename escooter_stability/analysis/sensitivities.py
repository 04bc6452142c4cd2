"""
Sensitivities of the self-stable range to every model parameter.

At a boundary v_b a physical eigenvalue lambda crosses the imaginary axis,
Re lambda(v_b, p) = 0.  By the implicit function theorem

    dv_b/dp = -(d Re lambda / dp) / (d Re lambda / dv),

with the eigenvalue derivatives of a simple eigenvalue from its left and right
eigenvectors u, w of the lateral block L(v) of J (Eq. 54):

    d lambda / dp = u^H (dL/dp) w / (u^H w),   d lambda / dv = u^H (dL/dv) w / (u^H w),

dL/dv = L1 + 2 v L2, and - L_{-1} / v^2 with a linear tyre without relaxation
(J = J_{-1} / v + J0 + v J1 + v^2 J2, :mod:`~escooter_stability.model.linear_tyres`).
dJ/dp comes from :func:`~escooter_stability.model.derivatives.jacobian_derivatives`
(complex step through the generated code; with ``tyres.model: linear`` the tyre
coefficients are ranked with the other parameters).  One :func:`~.boundaries.stability` call
finds the boundaries; no sweep is repeated per parameter.  The elasticity is
(p / v_b) dv_b/dp: the percentage change of the speed per percent change of p.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np
from scipy.linalg import eig

from .blocks import blocks_of, check_model
from .boundaries import stability
from .results import AnalysisError, CAPSIZE, CASTERING, StabilityResult, WEAVE
from ..model.derivatives import jacobian_derivatives

__all__ = ['BoundarySensitivity', 'Sensitivities', 'sensitivities']


@dataclass(frozen=True)
class BoundarySensitivity:
    """
    Derivatives of one boundary speed: {parameter: {"derivative", "elasticity"}}.

    ``kind`` is 'stable_range_end' for a boundary of a self-stable range,
    'weave_speed' or 'capsize_speed' for those speeds of
    :class:`~.results.StabilityResult`.  ``derivative`` is in m/s per unit of the
    parameter; ``elasticity`` is None for a parameter whose value is 0.
    """

    speed: float
    mode: str
    direction: str
    kind: str
    sensitivities: Dict[str, Dict[str, Optional[float]]]

    @property
    def label(self) -> str:
        """Short description, e.g. 'weave_speed (weave, stabilizing)'."""
        return f'{self.kind} ({self.mode}, {self.direction})'

    def as_dict(self) -> dict:
        """Return {"speed", "mode", "direction", "kind", "sensitivities"}."""
        return {'speed': self.speed, 'mode': self.mode, 'direction': self.direction,
                'kind': self.kind, 'sensitivities': self.sensitivities}


@dataclass(frozen=True)
class Sensitivities:
    """
    The sensitivities of every boundary, and the ranking of the parameters.

    ``ranking`` lists (parameter, change of the width of the widest self-stable range
    in m/s per +1 % change of the parameter), largest widening first; empty when there
    is no stable range.  ``skipped`` are parameters that cannot be changed either way
    without leaving the valid parameter set.
    """

    boundaries: Tuple[BoundarySensitivity, ...]
    stable_range: Optional[Tuple[float, float]]
    ranking: Tuple[Tuple[str, float], ...]
    skipped: Tuple[str, ...]
    result: StabilityResult

    def as_dict(self) -> dict:
        """Return the JSON form of the ``sensitivity`` subcommand."""
        return {'boundaries': [b.as_dict() for b in self.boundaries],
                'stable_range': list(self.stable_range) if self.stable_range else None,
                'ranking': [{'parameter': n, 'width_change_per_percent': x}
                            for n, x in self.ranking],
                'skipped': list(self.skipped),
                'units': {'speed': 'm/s', 'derivative': 'm/s per unit of the parameter',
                          'elasticity': '1 (relative change of the speed per relative '
                          'change of the parameter)', 'width_change_per_percent': 'm/s'}}


def _crossing_eigen(L, mode):
    """
    Return the eigenvalue of L on the imaginary axis, and its left and right vectors u, w.

    The one nearest the axis (of a pair, the one with Im > 0); among those within
    rounding of it, one of the crossing's type (a complex pair for the weave, a real
    one for the capsize and the castering), so that two crossings at one speed are told
    apart by the mode's name, but a mode named after its branch that crosses as the
    other type (a tracked branch that has turned complex) is not taken for another.
    """
    values, left, right = eig(L, left=True, right=True)
    upper = [j for j in range(len(values)) if values[j].imag >= 0]
    nearest = min(abs(values[j].real) for j in upper)
    near = [j for j in upper if abs(values[j].real) <= nearest + 1e-9 * max(
        1.0, float(np.max(np.abs(values))))]
    if mode == WEAVE:  # a complex pair through the imaginary axis (Hopf)
        typed = [j for j in near if values[j].imag > 0]
    elif mode in (CAPSIZE, CASTERING):  # a real eigenvalue through zero
        typed = [j for j in near if values[j].imag == 0]
    else:  # the tyre modes and the wobble: a pair when the tyre relaxes, else real
        typed = near
    j = min(typed or near, key=lambda i: abs(values[i].real))
    return values[j], left[:, j], right[:, j]


def _boundary_list(result):
    rows = [(b.speed, b.mode, b.direction, 'stable_range_end') for b in result.boundaries]
    for kind, speed, mode, direction in (
            ('weave_speed', result.weave_speed, WEAVE, 'stabilizing'),
            ('capsize_speed', result.capsize_speed, 'capsize', 'destabilizing')):
        if speed is not None:
            rows.append((speed, mode, direction, kind))
    return rows


def sensitivities(model, v_min: float = 0.0, v_max: float = 10.0,
                  step: float = 0.01) -> Sensitivities:
    """
    Return dv/dp and the elasticity of every boundary for every parameter.

    Parameters
    ----------
    model : LinearizedModel
        The linear model X' = J(v) X (Eqs. 53-54); its parameters are differentiated.
    v_min, v_max, step : float
        The speed range and grid of :func:`~.boundaries.stability`, m/s.

    Returns
    -------
    Sensitivities
        Per boundary of the stable ranges and for the weave and capsize speeds: the
        derivative (m/s per unit) and the elasticity of the speed for every scalar
        parameter and array component (``rear_body.inertia[3]``); and the ranking of
        the parameters by how much a 1 % increase widens the widest stable range.

    """
    check_model(model)
    result = stability(model, v_min, v_max, step)
    rows = _boundary_list(result)
    derivs = jacobian_derivatives(model)
    lat = blocks_of(model).lat
    sel = np.ix_(range(len(derivs.names)), lat, lat)
    out = []
    speed_derivative = {}
    for speed, mode, direction, kind in rows:
        L = model.jacobian(speed)[np.ix_(lat, lat)]
        lam, u, w = _crossing_eigen(L, mode)
        scale = u.conj() @ w
        dJ_dv = model.J1 + 2.0 * speed * model.J2
        if model.J_inverse is not None:
            dJ_dv = dJ_dv - model.J_inverse / (speed * speed)
        dL_dv = dJ_dv[np.ix_(lat, lat)]
        dlam_dv = (u.conj() @ dL_dv @ w) / scale
        if dlam_dv.real == 0.0:
            raise AnalysisError(f'the {mode} crossing at {speed:g} m/s is tangential: '
                                'its speed is not differentiable')
        dlam_dp = np.einsum('a,pab,b->p', u.conj(), derivs.at(speed)[sel], w) / scale
        dv = -dlam_dp.real / dlam_dv.real
        speed_derivative[(speed, kind)] = dv
        table = {}
        for name, value, d in zip(derivs.names, derivs.values, dv.tolist()):
            table[name] = {'derivative': d,
                           'elasticity': value * d / speed if value != 0 and speed != 0
                           else None}
        out.append(BoundarySensitivity(speed=speed, mode=mode, direction=direction,
                                       kind=kind, sensitivities=table))
    stable_range, ranking = _ranking(result, speed_derivative, derivs)
    return Sensitivities(boundaries=tuple(out), stable_range=stable_range,
                         ranking=ranking, skipped=derivs.skipped, result=result)


def _ranking(result, speed_derivative, derivs):
    """Rank parameters by the width change of the widest stable range per +1 %."""
    if not result.stable_ranges:
        return None, ()
    lo, hi = max(result.stable_ranges, key=lambda r: r[1] - r[0])
    zero = np.zeros(len(derivs.names))
    d_lo = speed_derivative.get((lo, 'stable_range_end'), zero)
    d_hi = speed_derivative.get((hi, 'stable_range_end'), zero)
    change = (d_hi - d_lo) * derivs.values / 100.0
    order = np.argsort(-change, kind='stable')
    items: List[Tuple[str, float]] = [(derivs.names[i], float(change[i])) for i in order]
    return (lo, hi), tuple(items)
