"""
Time responses of the linear model X' = J(v) X + G u (Eqs. 53-54 with the inputs).

:func:`simulate_linear` is exact for the linear system: on each interval between
output times the state is propagated with the matrix exponential of the augmented
matrix [[J h, G h, 0], [0, 0, I], [0, 0, 0]] (Van Loan), which integrates exactly an
input that is linear in time on the interval.  Steps are piecewise constant, sampled
inputs piecewise linear between their samples and impulses jump the state by G a, so
every input kind is exact; no numerical integrator is involved.

Initial conditions are given by state name (:data:`~escooter_stability.model.
SUSPENDED_STATES`, e.g. ``phi_b``, ``omega_phi``, ``delta``, ``omega_delta``) and
inputs by input name (:data:`~escooter_stability.model.INPUTS`: ``lean_torque``,
``steer_torque``, N m).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Tuple, Union

import numpy as np
from scipy.linalg import expm

from .blocks import check_model
from .results import AnalysisError
from .speeds import check_speed, finite_number

__all__ = ['Impulse', 'LinearResponse', 'MAX_TIMES', 'simulate_linear', 'Step']

#: Largest number of output times of one simulation.
MAX_TIMES = 1_000_001


@dataclass(frozen=True)
class Step:
    """An input that is 0 before ``start`` and ``amplitude`` (N m) from then on."""

    amplitude: float
    start: float = 0.0


@dataclass(frozen=True)
class Impulse:
    """An impulsive input of ``amplitude`` (N m s) at time ``at``: X jumps by G a."""

    amplitude: float
    at: float = 0.0


InputSpec = Union[Step, Impulse, np.ndarray]


@dataclass(frozen=True)
class LinearResponse:
    """
    States and inputs of a linear simulation at the output times.

    ``states`` is (len(time), n) in the order ``state_names``; ``inputs`` (len(time), 2)
    the input values at the output times (steps and samples; an impulse shows as 0).
    """

    speed: float
    time: np.ndarray
    states: np.ndarray
    state_names: Tuple[str, ...]
    inputs: np.ndarray
    input_names: Tuple[str, ...]

    def state(self, name: str) -> np.ndarray:
        """Return the time history of the state ``name``."""
        return self.states[:, self.state_names.index(name)]

    def as_dict(self) -> dict:
        """Return {"speed", "model": "linear", "time", "states", "inputs", "units"}."""
        return {'speed': self.speed, 'model': 'linear', 'time': self.time.tolist(),
                'states': {n: self.states[:, i].tolist()
                           for i, n in enumerate(self.state_names)},
                'inputs': {n: self.inputs[:, i].tolist()
                           for i, n in enumerate(self.input_names)},
                'units': {'speed': 'm/s', 'time': 's', 'states': 'SI (m, rad, m/s, rad/s)',
                          'inputs': 'N m'}}


def _check_times(times):
    try:
        t = np.array(times, dtype=float)
    except (TypeError, ValueError):
        raise AnalysisError('times must be numbers') from None
    if t.ndim != 1 or t.size == 0:
        raise AnalysisError('times must be a non-empty 1-D sequence')
    if t.size > MAX_TIMES:
        raise AnalysisError(f'too many times ({t.size}, at most {MAX_TIMES})')
    if not np.all(np.isfinite(t)):
        raise AnalysisError('times must be finite')
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise AnalysisError('times must be strictly increasing')
    return t


def _initial_state(model, initial):
    x0 = np.zeros(model.size)
    for name, value in (initial or {}).items():
        if name not in model.states:
            raise AnalysisError(f'unknown state {name!r} in the initial conditions; the '
                                f'states are: {", ".join(model.states)}')
        x0[model.states.index(name)] = finite_number(f'initial {name}', value)
    return x0


def _input_specs(model, inputs, times):
    """Return per input column: a list of steps, impulses and sampled values."""
    steps, impulses, samples = [], [], np.zeros((len(times), len(model.inputs)))
    for name, spec in (inputs or {}).items():
        if name not in model.inputs:
            raise AnalysisError(f'unknown input {name!r}; the inputs are: '
                                f'{", ".join(model.inputs)}')
        j = model.inputs.index(name)
        if isinstance(spec, Step):
            steps.append((j, finite_number(f'{name} step', spec.amplitude),
                          finite_number(f'{name} step start', spec.start)))
        elif isinstance(spec, Impulse):
            impulses.append((j, finite_number(f'{name} impulse', spec.amplitude),
                             finite_number(f'{name} impulse time', spec.at)))
        else:
            try:
                values = np.array(spec, dtype=float)
            except (TypeError, ValueError):
                raise AnalysisError(f'{name}: expected a Step, an Impulse or one sample '
                                    'per time') from None
            if values.shape != (len(times),) or not np.all(np.isfinite(values)):
                raise AnalysisError(f'{name}: expected {len(times)} finite samples (one '
                                    f'per time), got shape {values.shape}')
            samples[:, j] += values
    return steps, impulses, samples


class _Propagator:
    """Exact one-interval maps of X' = J X + G u for u linear on the interval (cached)."""

    def __init__(self, J, G):
        self.J, self.G = J, G
        self.n, self.m = G.shape
        self.cache: Dict[float, Tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def maps(self, h):
        # Steps equal to 12 digits share one exponential (a uniform grid's steps differ
        # in the last bits); the time error that makes is 1e-12 relative.
        key = h = float(f'{h:.12g}')
        if key not in self.cache:
            n, m = self.n, self.m
            A = np.zeros((n + 2 * m, n + 2 * m))
            A[:n, :n] = self.J * h
            A[:n, n:n + m] = self.G * h
            A[n:n + m, n + m:] = np.eye(m)
            E = expm(A)
            # X(h) = Phi X(0) + Gamma0 u(0) + Gamma1 (u(h) - u(0)).
            self.cache[key] = (E[:n, :n], E[:n, n:n + m], E[:n, n + m:])
        return self.cache[key]


def simulate_linear(model, speed: float, times, initial: Optional[Mapping[str, float]] = None,
                    inputs: Optional[Mapping[str, InputSpec]] = None) -> LinearResponse:
    """
    Simulate X' = J(v) X + G u exactly, from X(times[0]) given by ``initial``.

    Parameters
    ----------
    model : LinearizedModel
        The reduced linear model (Eqs. 53-54) with its input matrix G.
    speed : float
        Forward speed v of the reference motion (Eq. 33), m/s.
    times : sequence of float
        Output times, strictly increasing, s; the simulation starts at ``times[0]``.
    initial : mapping, optional
        Initial value per state name (e.g. ``{'omega_phi': 0.5}``, rad/s); the other
        states start at 0.
    inputs : mapping, optional
        Per input name (``lean_torque``, ``steer_torque``): a :class:`Step`, an
        :class:`Impulse` or an array with one sample per output time (N m, linear in
        between).  Inputs of the same name add up if given as samples.

    Returns
    -------
    LinearResponse
        The states at every output time and the inputs there.

    """
    check_model(model)
    v = check_speed(speed)
    t = _check_times(times)
    x = _initial_state(model, initial)
    steps, impulses, samples = _input_specs(model, inputs, t)
    if any(when < t[0] for _, _, when in impulses):
        raise AnalysisError('an impulse before the first time has no effect on the '
                            'simulated interval; give it at or after times[0]')
    J, G = model.jacobian(v), model.input_matrix()
    prop = _Propagator(J, G)

    def input_at(at, k, right):
        """u(at+) (right) or u(at-) in [t[k-1], t[k]]: steps plus interpolated samples."""
        if k == 0:
            u = samples[0].copy()
        else:
            frac = (at - t[k - 1]) / (t[k] - t[k - 1])
            u = samples[k - 1] + frac * (samples[k] - samples[k - 1])
        for j, amp, start in steps:
            if at > start or (right and at == start):
                u[j] += amp
        return u

    def kick(at):
        # An impulse at ``at`` jumps the state by G a, once (the state at ``at`` is the
        # one just after it).
        nonlocal x
        for j, amp, when in impulses:
            if when == at:
                x = x + G[:, j] * amp

    events = sorted({s for _, _, s in steps} | {a for _, _, a in impulses})
    out = np.zeros((len(t), model.size))
    kick(t[0])
    out[0] = x
    for k in range(1, len(t)):
        a, b = t[k - 1], t[k]
        inner = [e for e in events if a < e < b]
        for lo, hi in zip([a] + inner, inner + [b]):
            if lo != a:
                kick(lo)
            u_lo, u_hi = input_at(lo, k, True), input_at(hi, k, False)
            Phi, Gamma0, Gamma1 = prop.maps(hi - lo)
            x = Phi @ x + Gamma0 @ u_lo + Gamma1 @ (u_hi - u_lo)
        kick(b)
        out[k] = x
    values = np.array([input_at(tk, k, True) for k, tk in enumerate(t)])
    return LinearResponse(speed=v, time=t, states=out, state_names=tuple(model.states),
                          inputs=values, input_names=tuple(model.inputs))
