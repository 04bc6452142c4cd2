"""
Inputs the compiled simulator can read: tables and sinusoids.

An :class:`InputTable` is piecewise linear in time, with jumps at repeated times; a
:class:`Sinusoid` is A sin(2 pi f t + phase), the forcing of a slalom.  Both simulator
paths take either (they are callable); the compiled one reads their numbers and never
lets a step straddle a jump of a table.
"""

import math

import numpy as np

__all__ = ['InputTable', 'Sinusoid']


class InputTable:
    """
    A piecewise-linear input u(t): the samples (t_k, u_k), constant outside them.

    At a time given twice the value jumps (right-continuous): ``InputTable.step(a, t0)``
    is zero before t0 and ``a`` from t0 on.  Callable, so the scipy path takes it too.
    """

    def __init__(self, times, values):
        self.times = np.ascontiguousarray(times, dtype=float).ravel()
        self.values = np.ascontiguousarray(values, dtype=float).ravel()
        if self.times.shape != self.values.shape or self.times.size == 0:
            raise ValueError('an input table needs as many values as times (at least one)')
        if not (np.all(np.isfinite(self.times)) and np.all(np.isfinite(self.values))):
            raise ValueError('an input table must be finite')
        if np.any(np.diff(self.times) < 0):
            raise ValueError('the times of an input table must not decrease')

    @classmethod
    def constant(cls, value: float) -> 'InputTable':
        """Return the constant input ``value``."""
        return cls([0.0], [float(value)])

    @classmethod
    def step(cls, amplitude: float, start: float = 0.0) -> 'InputTable':
        """Return ``amplitude`` from ``start`` on, zero before."""
        return cls([start, start], [0.0, amplitude])

    @property
    def jumps(self) -> np.ndarray:
        """Return the times at which the input jumps."""
        return self.times[1:][np.diff(self.times) == 0]

    def __call__(self, t: float) -> float:
        """Return u(t)."""
        i = int(np.searchsorted(self.times, t, side='right'))
        if i == 0:
            return float(self.values[0])
        if i == self.times.size:
            return float(self.values[-1])
        t0, t1 = self.times[i - 1], self.times[i]
        w = (t - t0) / (t1 - t0)
        return float(self.values[i - 1] + w * (self.values[i] - self.values[i - 1]))


class Sinusoid:
    """
    A sinusoidal input u(t) = A sin(2 pi f t + phase).

    Callable, so the scipy path takes it too; the compiled path evaluates the same
    ``sin`` of the C library, so both read the same values.

    Parameters
    ----------
    amplitude : float
        A (the input's unit, N m for the torques).
    frequency : float
        f (Hz).
    phase : float
        Phase at t = 0 (rad).

    """

    jumps = np.zeros(0)

    def __init__(self, amplitude: float, frequency: float, phase: float = 0.0):
        values = (float(amplitude), float(frequency), float(phase))
        if not all(math.isfinite(x) for x in values):
            raise ValueError('a sinusoid needs a finite amplitude, frequency and phase')
        self.amplitude, self.frequency, self.phase = values
        self.omega = 2.0 * math.pi * self.frequency

    def __call__(self, t: float) -> float:
        """Return u(t)."""
        return self.amplitude * math.sin(self.omega * t + self.phase)

    def __repr__(self) -> str:
        return f'Sinusoid({self.amplitude!r}, {self.frequency!r}, {self.phase!r})'
