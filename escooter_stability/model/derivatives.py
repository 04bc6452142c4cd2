"""
Derivatives of J(v) = J0 + v J1 + v^2 J2 with respect to every model parameter.

With linear tyres (``tyres.model: linear``, :mod:`.linear_tyres`) J(v) = J_{-1} / v +
J0 + v J1 + v^2 J2, and the tyre coefficients C_alpha, C_gamma, sigma, t_p of both
tyres are parameters too: their derivatives are complex steps of the coefficients
themselves through :func:`~.linear_tyres.tyre_terms`, which also carries the complex
generated inputs of the other parameters (the slip rows, the camber and aligning rows,
the normal loads F_z = -Lambda^0 and the projection).  A relaxation length of 0 is not
differentiable: a positive one adds the force state (another model).

J depends on the parameters p (the dotted names of :mod:`..parameters`) only through
the inputs x of the generated code (``_generated.PARAMETERS``: masses, inertias and the
Appendix A geometry) and, with suspensions, through the equilibrium (theta_0,
theta_SR0, s_0) of Eqs. (44)-(45).  So dJ/dp = dJ/dx dx/dp with

* dJ/dx by the complex step, exact to rounding: the generated functions are evaluated
  with complex inputs x + i h e_k, for all k at once (each generated scalar becomes a
  vector over k), and reduced by the same :class:`~.linearization.Partition` as the
  model; the multipliers solve D D^T Lambda = -D F0 and the equilibrium moves by the
  implicit function theorem, dtheta = -H^-1 dgrad (both analytic, so the complex step
  carries through);
* dx/dp by central differences of :func:`~.linearization.numeric_parameters` (closed
  forms of Appendix A and Eqs. 9-10; steps of 6e-6 max(|p|, 1), one-sided at a bound),
  exact to ~1e-10 relative.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import types
from typing import NamedTuple, Optional, Tuple

import numpy as np

from .linear_tyres import COEFFICIENTS, tyre_terms
from .linearization import (AD_COORDINATES, AI_COORDINATES, generated_case, generated_module,
                            LinearizedModel, numeric_parameters, Partition, SPEED_NAMES)
from .tyres import linear_tyres
from ..parameters import ParameterError, ScooterParameters

__all__ = ['JacobianDerivatives', 'jacobian_derivatives', 'parameter_names', 'parameter_value',
           'with_value']

_H_COMPLEX = 1e-30
_H_RELATIVE = 6e-6
_TYRES = ('rear_tyre', 'front_tyre')


def parameter_names(p: ScooterParameters) -> Tuple[str, ...]:
    """
    Return the dotted name of every real model parameter and array component of ``p``.

    Arrays give one name per component, ``rear_body.inertia[3]``; an empty wheel
    inertia (derived from the torus) has none; booleans are not differentiable; the
    tyres' coefficients are left out with ``tyres.model: nonholonomic``, and the magic
    formula's beyond the linear tyre's always (the linear analysis uses its slope at
    zero slip, which they do not change).
    """
    names = []
    for f in dataclasses.fields(ScooterParameters):
        spec = f.metadata['spec']
        group, _, field = spec.name.partition('.')
        if group in _TYRES and (p.tyres_model == 'nonholonomic' or field not in COEFFICIENTS):
            continue  # coefficients that do not enter J(v)
        if spec.kind == 'double':
            names.append(spec.name)
        elif spec.kind == 'double[]':
            names.extend(f'{spec.name}[{i}]' for i in range(len(p.get(spec.name))))
    return tuple(names)


def parameter_value(p: ScooterParameters, name: str) -> float:
    """Return the value of a scalar parameter or array component ``name``."""
    base, _, index = name.partition('[')
    value = p.get(base)
    return float(value[int(index[:-1])]) if index else float(value)


def _assignment(p, name, value):
    """Return (parameter, value) that sets the parameter or array component ``name``."""
    base, _, index = name.partition('[')
    if not index:
        return base, value
    values = list(p.get(base))
    values[int(index[:-1])] = value
    return base, values


def with_value(p: ScooterParameters, name: str, value: float) -> ScooterParameters:
    """Return ``p`` with the parameter or array component ``name`` set (all checks)."""
    base, value = _assignment(p, name, value)
    return p.updated({base: value})


def _value_derivative(p, name, x0):
    """Return dx/dp by central differences (one-sided next to a bound), or None."""
    q = parameter_value(p, name)
    h = _H_RELATIVE * max(abs(q), 1.0)

    def x(offset):
        try:
            changed = with_value(p, name, q + offset)
        except ParameterError:
            return None
        if changed.has_upper_body != p.has_upper_body:
            return None  # upper_body.mass from 0: another model (a bound, like mass < 0)
        return np.array(numeric_parameters(changed))

    plus, minus = x(h), x(-h)
    if plus is not None and minus is not None:
        return (plus - minus) / (2 * h)
    for sign, one in ((1.0, plus), (-1.0, minus)):
        two = x(2 * sign * h) if one is not None else None
        if two is not None:
            # Differences first: an input the parameter does not move stays exactly 0.
            return sign * (4 * (one - x0) - (two - x0)) / (2 * h)
    return None


class _Batch:
    """The ``np`` of the generated code, making arrays with a trailing batch axis."""

    def __init__(self, k):
        self.k = k

    def zeros(self, shape):
        return np.zeros(tuple(shape) + (self.k,), complex)


def _batched(fn, k):
    """Return the generated ``fn`` for complex inputs with a trailing batch axis."""
    namespace = dict(fn.__globals__, np=_Batch(k), cos=np.cos, sin=np.sin, sqrt=np.sqrt)
    return types.FunctionType(fn.__code__, namespace, fn.__name__)


def _front(a):
    return np.moveaxis(a, -1, 0)


@dataclass(frozen=True)
class JacobianDerivatives:
    """
    dJ0/dp, dJ1/dp, dJ2/dp for each parameter of ``names`` (arrays (P, n, n)).

    ``values`` are the parameters' values; ``skipped`` names the parameters that cannot
    be changed either way without leaving the valid set, or not without changing the
    model (no derivative).  ``dJ_inverse`` is dJ_{-1}/dp of a model with a tyre without
    relaxation, else None.
    """

    names: Tuple[str, ...]
    values: np.ndarray
    dJ0: np.ndarray
    dJ1: np.ndarray
    dJ2: np.ndarray
    skipped: Tuple[str, ...]
    dJ_inverse: Optional[np.ndarray] = None

    def at(self, v: float) -> np.ndarray:
        """Return dJ(v)/dp, (P, n, n)."""
        out = self.dJ0 + v * self.dJ1 + (v * v) * self.dJ2
        return out if self.dJ_inverse is None else out + self.dJ_inverse / v


class _Tyre(NamedTuple):
    """A tyre's coefficients that may be complex (a complex step of one of them)."""

    cornering_coefficient: complex
    camber_coefficient: complex
    relaxation_length: complex
    pneumatic_trail: complex


assert _Tyre._fields == COEFFICIENTS  # the same coefficients as LinearTyre's


def _tyre_coefficient(name: str) -> bool:
    """Tell whether ``name`` is a linear tyre coefficient (``rear_tyre.pneumatic_trail``)."""
    group, _, field = name.partition('.')
    return group in _TYRES and field in COEFFICIENTS


def jacobian_derivatives(model: LinearizedModel) -> JacobianDerivatives:
    """
    Return the derivatives of J0, J1, J2 (Eq. 54) with respect to every parameter.

    Parameters
    ----------
    model : LinearizedModel
        The model whose ``parameters`` are differentiated.

    Returns
    -------
    JacobianDerivatives
        One (n, n) derivative of each of J0, J1, J2 (and J_{-1} with a tyre without
        relaxation) per name of :func:`parameter_names`, in that order.

    """
    p = model.parameters
    tyres = model.tyres is not None
    x0 = np.array(numeric_parameters(p))
    names, rows, skipped, direct = [], [], [], []
    for name in parameter_names(p):
        if tyres and _tyre_coefficient(name):
            if name.endswith('.relaxation_length') and parameter_value(p, name) == 0.0:
                skipped.append(name)
            else:
                direct.append(name)
            continue
        d = _value_derivative(p, name, x0)
        if d is None or not np.all(np.isfinite(d)):
            skipped.append(name)
            continue
        names.append(name)
        rows.append(d)
    dxdp = np.array(rows).reshape(len(rows), len(x0))
    used = np.nonzero(np.any(dxdp != 0.0, axis=0))[0]
    k = len(used)
    n = model.size
    powers = 4 if tyres else 3  # (J_{-1},) J0, J1, J2
    columns = k + (1 if direct else 0)  # the last: no input moved, for the tyres' steps
    if columns == 0:
        dJ = np.zeros((len(names), powers, n, n))
    else:
        X = np.repeat(x0[:, None] + 0j, columns, axis=1)
        X[used, np.arange(k)] += 1j * _H_COMPLEX
        steps = (_tyre_steps if tyres else _steps)(model, X, columns)
        dJ = np.einsum('pk,kqab->pqab', dxdp[:, used], steps(None, k))
        if direct:
            dJ = np.concatenate([dJ, np.stack([steps(name, k) for name in direct])])
    order = [q for q in parameter_names(p) if q not in skipped]
    index = {q: i for i, q in enumerate(names + direct)}
    dJ = dJ[[index[q] for q in order]]
    return JacobianDerivatives(
        names=tuple(order), values=np.array([parameter_value(p, q) for q in order]),
        dJ0=dJ[:, -3], dJ1=dJ[:, -2], dJ2=dJ[:, -1], skipped=tuple(skipped),
        dJ_inverse=dJ[:, 0] if tyres and model.J_inverse is not None else None)


def _complex_case(model, X, k):
    """
    Return the complex-stepped case: (coords, F0, Cx, B, Lambda^0, theta, s_0, dyn).

    Each array has the ``k`` columns of X in front; ``dyn(v)`` is (M, C, K, N) at v.
    """
    p = model.parameters
    h = _H_COMPLEX
    x0 = X[:, -1].real
    coords, constraint_terms, dynamic_terms, _ = generated_case(p)
    gen = generated_module(p)  # the paper's generated model, or the one with U
    ref = model.reference
    if p.suspension_enabled:
        th = np.array([ref.theta_0, ref.theta_SR0])
        eq = _batched(gen.equilibrium_terms, k)
        _, grad, _ = eq(X, tuple(th))
        hess = gen.equilibrium_terms(tuple(x0), th)[2]
        dth = -np.linalg.solve(hess, grad[:, 0, :].imag / h)
        thc = th[:, None] + 1j * h * dth
        config, _, _ = eq(X, (thc[0], thc[1]))
        theta, s_0 = (thc[0], thc[1]), config[1, 0, :]
    else:  # Eq. (46): s = s* exactly
        theta, s_0 = (0.0, 0.0), X[gen.PARAMETERS.index('s_star')]
    F0, Cx, B = (_front(a) for a in _batched(constraint_terms, k)(X, theta + (s_0, 0.0)))
    D = np.concatenate([Cx, B], axis=1)
    lam = np.linalg.solve(D @ np.swapaxes(D, 1, 2), -D @ F0)[:, :, 0]
    batched = _batched(dynamic_terms, k)

    def dyn(v):
        return tuple(_front(a) for a in batched(X, theta + (s_0, v), lam[:, :6].T))
    return coords, F0, Cx, B, lam, theta, s_0, dyn


def _steps(model, X, k):
    """Return steps(None, k) -> (k, 3, n, n): dJ0, dJ1, dJ2 / dx of each column of X."""
    coords, _, Cx, B, _, _, _, dyn = _complex_case(model, X, k)
    partition = Partition(coords, Cx, B)
    J = {v: partition.reduce(*dyn(v))[0].imag / _H_COMPLEX for v in (0.0, 1.0, -1.0)}
    out = np.stack([J[0.0], (J[1.0] - J[-1.0]) / 2, (J[1.0] + J[-1.0]) / 2 - J[0.0]],
                   axis=1)
    return lambda name, used: out


def _tyre_steps(model, X, k):
    """
    Return steps(name, used): the complex steps of d(J_{-1}, J0, J1, J2).

    ``name`` None: (used, 4, n, n), the first ``used`` columns' steps of the generated
    inputs; a tyre coefficient (``front_tyre.relaxation_length``): (4, n, n), the step
    of that coefficient on the last column of X (real inputs).
    """
    p = model.parameters
    coords, _, Cx, B, lam, theta, s_0, dyn = _complex_case(model, X, k)
    gen = generated_module(p)
    tag = 'suspended' if p.suspension_enabled else 'rigid'
    camber, aligning = (_front(a) for a in _batched(getattr(gen, f'tyre_terms_{tag}'), k)(
        X, theta + (s_0, 0.0)))
    speeds = {v: dyn(v) for v in (0.0, 1.0, -1.0)}
    E = generated_case(p)[3](tuple(X[:, -1].real), (model.reference.theta_0,
                                                    model.reference.theta_SR0,
                                                    model.reference.s_0, 0.0))
    base = {wheel: _Tyre(*(getattr(tyre, c) for c in COEFFICIENTS))
            for wheel, tyre in linear_tyres(p).items()}

    def column(i, tyres):
        module = types.SimpleNamespace(
            REPLACED_CONSTRAINTS=gen.REPLACED_CONSTRAINTS,
            **{f'tyre_terms_{tag}': lambda values, reference: (camber[i], aligning[i])})
        reference = types.SimpleNamespace(theta_0=None, theta_SR0=None, s_0=None,
                                          multipliers=lam[i])
        terms = tyre_terms(p, module, None, coords, Cx[i], B[i],
                           lambda v: tuple(a[i] for a in speeds[v]), E, reference,
                           AI_COORDINATES, AD_COORDINATES, SPEED_NAMES, Partition,
                           tyres=tyres)
        return np.stack([A.imag / _H_COMPLEX for A in terms.J])

    def steps(name, used):
        if name is None:
            return np.stack([column(i, base) for i in range(used)]) if used else \
                np.zeros((0, 4) + model.J0.shape)
        group, _, field = name.partition('.')
        wheel = group.split('_')[0]
        tyre = base[wheel]._replace(**{field: getattr(base[wheel], field) + 1j * _H_COMPLEX})
        return column(k - 1, dict(base, **{wheel: tyre}))
    return steps
