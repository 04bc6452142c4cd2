"""
Floquet stability of a periodic orbit: multipliers, exponents, the verdict, the orbit.

Floquet multipliers mu_i are the eigenvalues of the monodromy matrix Phi = dr(T)/dr_0
of the reduced states (:mod:`.periodic`).  Trivial
multipliers, set apart like the trivial eigenvalues: exactly 1 for each ignorable
coordinate (x_b, y_b, psi_b, theta_R, theta_F: the equations do not depend on them, so
the full monodromy is block triangular with identity blocks), and for an autonomous
orbit the phase multiplier (the eigenvalue closest to 1, eigenvector r'(0)).  The
orbit is stable when every other multiplier lies inside the unit circle; the Floquet
exponents ln(mu) / T compare with the eigenvalues (for the straight motion seen as
periodic, mu_i = exp(lambda_i T)).

:class:`PeriodicOrbit` holds what the shooting (:class:`~.periodic.Shooter`) finds;
:func:`first_harmonic` reads an orbit's response for the linear frequency response.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Dict, Optional

import numpy as np

__all__ = ['IGNORABLE', 'PeriodicError', 'PeriodicOrbit', 'first_harmonic', 'floquet']

#: Ignorable coordinates: each adds a trivial multiplier 1.
IGNORABLE = ('x_b', 'y_b', 'psi_b', 'theta_R', 'theta_F')


class PeriodicError(RuntimeError):
    """No periodic orbit: the shooting did not converge, or the vehicle fell."""


@dataclass
class PeriodicOrbit:
    """
    A periodic orbit with its Floquet multipliers (SI units, angles in rad).

    Attributes
    ----------
    speed, period : float
        Forward speed v held by the ideal motor (m/s) and period T (s).
    autonomous : bool
        A limit cycle (no forcing; T and v solved for) or a forced orbit.
    initial_state : dict
        r_0: the reduced states at t = 0, deviations from the reference motion.
    residual, closure : float
        max |r(T) - r_0| of the last Newton step, and of the re-integration from r_0
        that gives the monodromy matrix (its own steps).
    iterations : int
        Newton iterations.
    monodromy : ndarray
        Phi = dr(T)/dr_0 (reduced states, in the order of ``initial_state``).
    multipliers : ndarray (complex)
        All multipliers: the reduced states' eigenvalues of Phi, then the ignorable
        coordinates' 1s.
    trivial : list of str or None
        Per multiplier: what makes it trivial ('x_b', ..., 'phase'), or None.
    exponents : ndarray (complex)
        ln(mu) / T (1/s).
    is_stable : bool
        Every non-trivial |mu| < 1.
    amplitudes : dict
        Half the peak-to-peak over a period of lean, steer, yaw (psi_b) and lateral
        position (y_b across the mean heading).
    drift : dict
        Change over one period of the heading psi_b (rad) and the position along and
        across the mean heading (m).
    time, trajectory : ndarray, dict
        One period sampled: the reduced states and psi_b, y_b, the motor torque.
    sensitivity, end_rate : ndarray or None
        Limit cycles: d(r(T), theta_R'(T))/d(r_0, theta_R'(0)) and r'(T), which make
        the Newton matrix of a neighbouring orbit (continuation).

    """

    speed: float
    period: float
    autonomous: bool
    initial_state: Dict[str, float]
    residual: float
    closure: float
    iterations: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    trivial: list
    exponents: np.ndarray
    is_stable: bool
    amplitudes: Dict[str, float] = field(default_factory=dict)
    drift: Dict[str, float] = field(default_factory=dict)
    time: np.ndarray = None
    trajectory: Dict[str, np.ndarray] = field(default_factory=dict)
    sensitivity: Optional[np.ndarray] = None
    end_rate: Optional[np.ndarray] = None

    def nontrivial(self) -> np.ndarray:
        """Return the multipliers that are not trivial."""
        return np.array([m for m, t in zip(self.multipliers, self.trivial) if t is None])

    def as_dict(self, samples: bool = False) -> dict:
        """Return the JSON document of the orbit (with ``samples`` one period sampled)."""
        pairs = (lambda z: [[float(c.real), float(c.imag)] for c in z])
        extra = {} if not samples else {
            'time': [float(x) for x in self.time],
            'trajectory': {k: [float(x) for x in v] for k, v in self.trajectory.items()}}
        return extra | {
            'speed': self.speed, 'period': self.period, 'autonomous': self.autonomous,
            'initial_state': dict(self.initial_state), 'residual': self.residual,
            'closure': self.closure, 'iterations': self.iterations,
            'amplitudes': dict(self.amplitudes), 'drift': dict(self.drift),
            'multipliers': pairs(self.multipliers),
            'moduli': [float(abs(m)) for m in self.multipliers],
            'trivial': list(self.trivial), 'exponents': pairs(self.exponents),
            'is_stable': self.is_stable,
            'units': {'speed': 'm/s', 'period': 's', 'initial_state': 'SI (rad, m, rad/s)',
                      'amplitudes': 'rad (lean, steer, yaw), m (lateral)',
                      'drift': 'rad (heading), m', 'exponents': '1/s',
                      'multipliers': '1'}}


def floquet(monodromy: np.ndarray, period: float, phase: bool = False):
    """
    Return (multipliers, trivial, exponents, is_stable) of a reduced monodromy matrix.

    The ignorable coordinates' multipliers 1 are appended; with ``phase`` the
    eigenvalue closest to 1 is the trivial phase multiplier of an autonomous orbit.
    """
    mu = np.linalg.eigvals(monodromy)
    mu = mu[np.argsort(-np.abs(mu))]
    trivial = [None] * len(mu)
    if phase:
        trivial[int(np.argmin(np.abs(mu - 1.0)))] = 'phase'
    mu = np.concatenate([mu, np.ones(len(IGNORABLE), dtype=complex)])
    trivial += list(IGNORABLE)
    with np.errstate(divide='ignore'):
        exponents = np.log(mu.astype(complex)) / period
    stable = all(abs(m) < 1.0 for m, t in zip(mu, trivial) if t is None)
    return mu, trivial, exponents, bool(stable)


def first_harmonic(time: np.ndarray, values: np.ndarray, period: float) -> complex:
    """Return c_1 = (2/T) int_0^T x(t) e^{-i w t} dt over one sampled period."""
    w = 2 * math.pi / period
    z = values[:-1] * np.exp(-1j * w * time[:-1])
    return complex(2.0 * np.mean(z))
