"""
:class:`CompiledSimulator`: the :class:`~.integrator.Simulator` on the compiled path.

The same interface (``reset``, ``step`` with its dense output, ``perturb``, ``impulse``,
``stop_at``, ``outputs``, ``set_inputs``, a mutable ``controller``), the same state
y = (x_f, u_i, z), the same choice of the independent speeds and the same integrator
(DOP853 step for step as scipy takes it, :mod:`.compiled_dop853`), with every
evaluation compiled (:mod:`.compiled_model`, :mod:`.compiled_outputs`; set up by
:mod:`.compiled`).  Beyond the scipy path it checks the normal contact forces at the
end of every step (``lift_off`` after a step is (time, wheel, force) of a lift-off
located inside it, else None) and never lets a step straddle a jump of an input.

Inputs are numbers, :class:`~.inputs.InputTable` (piecewise linear) or
:class:`~.inputs.Sinusoid`; other functions of time need the scipy path.  :meth:`flow`
integrates one stretch with the variational equations, for the shooting of periodic
orbits (:class:`~.periodic.Shooter`).
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

import numpy as np

from . import compiled as cc
from . import compiled_dop853 as dop853
from . import compiled_model, compiled_outputs
from .equations import ConstraintError, NonlinearEquations
from .inputs import InputTable, Sinusoid
from .integrator import compiled_refusal, FallError, MAX_STEP, Simulator, SpeedController
from ..model import FALL_LEAN
from ..parameters import ScooterParameters

__all__ = ['CompiledSimulator']

_NAMES = ('lean_torque', 'steer_torque', 'motor_torque')
_FAILED = (dop853.FAILED_CONTACT, dop853.TOO_SMALL)


class _Dense:
    """The dense output of one step: call it at a time of the step."""

    def __init__(self, t_old, t_new, y_old, F):
        self.t_old, self.t, self._y_old, self._F = t_old, t_new, y_old, F
        self.t_min, self.t_max = min(t_old, t_new), max(t_old, t_new)  # as scipy's

    def __call__(self, t):
        return dop853._dense(self.t_old, self.t, self._y_old, self._F, float(t))


class CompiledSimulator(Simulator):
    """
    Integrates the nonlinear model on the compiled path (see :class:`.Simulator`).

    Parameters are those of :class:`.Simulator`; ``method`` must be 'DOP853'.
    """

    engine = 'compiled'

    def __init__(self, parameters: ScooterParameters, speed: float,
                 initial: Optional[Mapping[str, float]] = None,
                 inputs: Optional[Mapping[str, object]] = None,
                 controller: Optional[SpeedController] = None, drive: str = 'rear',
                 fall_lean: float = FALL_LEAN, method: Optional[str] = 'DOP853',
                 rtol: float = 1e-10, atol: float = 1e-10,
                 equations: Optional[NonlinearEquations] = None,
                 speed_hold: Optional[str] = None):
        if method != 'DOP853':
            raise ValueError(f'the compiled engine integrates with DOP853, not {method!r} '
                             '(use the scipy engine for other methods)')
        if not (rtol > 0 and atol > 0):
            raise ValueError('rtol and atol must be > 0')
        refusal = compiled_refusal(parameters)
        if refusal:
            raise ValueError(refusal)
        cc.announce_compilation()
        eq = equations if equations is not None else NonlinearEquations(parameters, drive)
        self._model = cc.model_tuple(eq)
        self._i_phi = int(np.flatnonzero(eq.free == eq.index['phi_b'])[0])
        self.lift_off = None
        super().__init__(parameters, speed, initial=initial, inputs=inputs,
                         controller=controller, drive=drive, fall_lean=fall_lean,
                         method=method, rtol=rtol, atol=atol, equations=eq,
                         speed_hold=speed_hold)

    @staticmethod
    def supports(parameters: ScooterParameters) -> bool:
        """
        Tell whether the compiled engine integrates this vehicle.

        It has the paper's bodies rolling without slip (:func:`.compiled_refusal`).
        """
        return compiled_refusal(parameters) is None

    # -- set-up --------------------------------------------------------------------
    def set_inputs(self, inputs):
        """Set the input torques {name: number, InputTable or Sinusoid}."""
        inputs = dict(inputs or {})
        # The checks of the names, of the controller and of the ideal motor.
        super().set_inputs({name: 0.0 for name in inputs})
        found = []
        for name in _NAMES:
            value = inputs.get(name, 0.0)
            if isinstance(value, (InputTable, Sinusoid)):
                found.append(value)
            elif callable(value):
                raise ValueError(f'{name}: the compiled engine takes a number, an '
                                 'InputTable (piecewise linear) or a Sinusoid; use the scipy '
                                 'engine for other functions of time')
            else:
                try:
                    found.append(InputTable.constant(float(value)))
                except (TypeError, ValueError):
                    raise ValueError(f'{name} must be a number, an InputTable or a '
                                     'Sinusoid') from None
        self._inputs = found
        self._tables = cc.tables(found)
        self._jumps = np.unique(np.concatenate([t.jumps for t in found]))
        if hasattr(self, '_y'):
            self._f = self._derivative(self.t, self._y, self._qdep, self._left(self.t))

    def _ctrl(self):
        """Return the motor's mode and gains as the compiled code reads them."""
        if self.speed_hold == 'ideal':
            return np.array([2.0, 0.0, 0.0, 0.0, 0.0])
        c = self.controller
        if c is None:
            return np.zeros(5)
        return np.array([1.0, c.command, c.k_p, c.k_i, c.max_torque], dtype=float)

    def _next_jump(self, t):
        later = self._jumps[self._jumps > t]
        return float(later[0]) if later.size else math.inf

    def _left(self, t):
        return math.nan

    def _derivative(self, t, y, qprev, left_at):
        f, ok = compiled_model._rhs(self._model, self._part, self._tables, self._ctrl(),
                                    float(t), np.ascontiguousarray(y, dtype=float), qprev,
                                    left_at)
        if not ok:
            raise ConstraintError('no configuration keeps both wheels on the ground')
        return f

    def _start(self, t, q, u, z, choose=False):
        """(Re)start the integrator at (t, q, u, z), as the scipy path does."""
        if choose:
            self._repartition = False
            self.independent, self._cond = self._choose(q)
            names = tuple(self.eq.coordinates[i] for i in self.independent)
            if not self.partitions or self.partitions[-1][1] != names:
                self.partitions.append((t, names))
        self._part = cc.partition(self.eq, self.independent)
        self._qdep = np.array(q, dtype=float)
        self.t, self._q, self._u, self._z = t, q, u, z
        y0 = np.concatenate([q[self.eq.free], u[self.independent], [z]])
        self._y = np.ascontiguousarray(y0, dtype=float)
        self._f = self._derivative(t, self._y, self._qdep, math.nan)
        system = (self._model, self._part, self._tables, self._ctrl(), self._qdep.copy())
        self._h = dop853._initial_step(system, float(t), self._y, self._f,
                                       max(self._bound, t), MAX_STEP, self.rtol, self.atol)

    @property
    def stopped(self) -> bool:
        """Tell whether the steps have reached the time set by :meth:`stop_at`."""
        return self.t >= self._bound

    @property
    def y(self):
        """Return the integrated state (x_f, u_i, z) at the end of the last step."""
        return self._y.copy()

    def derivative(self, t, y):
        """Return y' of the integrated state ``y`` = (x_f, u_i, z) at time ``t``."""
        return self._derivative(t, y, self._qdep.copy(), math.nan)

    def configuration(self, y):
        """Return (x, x') (all coordinates and their rates) of an integrated state y."""
        q, u, *_, ok = compiled_model._state(self._model, self._part,
                                             np.ascontiguousarray(y, dtype=float),
                                             self._qdep.copy())
        if not ok:
            raise ConstraintError('no configuration keeps both wheels on the ground')
        return q, u

    # -- stepping ------------------------------------------------------------------
    def step(self):
        """
        Take one integrator step; return (t_old, dense output over it).

        Raises ``FallError`` on a lost contact constraint (the state stays at the last
        good step); sets ``lift_off`` when a normal force reached zero in the step.  A
        change of partition is made at the next step, as :meth:`.Simulator.step` does.
        """
        if self.stopped:
            raise RuntimeError('the steps reached the time of stop_at')
        if self._repartition:  # called for by the last step (see Simulator.step)
            self._start(self.t, self._q, self._u, self._z, choose=True)
        t_old, y_old = self.t, self._y
        jump = self._next_jump(t_old)
        t_bound = min(self._bound, jump)
        left_at = jump if jump <= self._bound else math.nan
        (status, t_new, y_new, f_new, h, F, cond, _t_fall, t_lift, wheel,
         force, q, u) = dop853._step_and_check(
            self._model, self._part, self._tables, self._ctrl(), float(t_old), y_old,
            self._f, self._h, float(t_bound), MAX_STEP, self.rtol, self.atol, self._qdep,
            left_at, self._i_phi, self.fall_lean)
        if status == dop853.FAILED_CONTACT:
            raise FallError(f'lost contact after t = {t_old:.4f} s: no configuration keeps '
                            'both wheels on the ground')
        if status != dop853.OK:
            raise FallError(f'integration failed after t = {t_old:.4f} s: the step size '
                            'fell below the spacing of the times')
        self._y, self._h, self.t = y_new, h, t_new
        self._f = (self._derivative(t_new, y_new, self._qdep, math.nan)
                   if t_new == left_at else f_new)
        self._q, self._u, self._z = q, u, y_new[-1]
        self.lift_off = None if math.isnan(t_lift) else (
            t_lift, ('rear', 'front')[wheel], force)
        dense = _Dense(t_old, t_new, y_old, F)
        self._repartition = bool(cond > 10 * self._cond)
        return t_old, dense

    def advance(self, times, index: int, strict: bool = False, max_steps: int = 10 ** 9):
        """
        Step on until something needs Python; sample the outputs at ``times`` on the way.

        Starting at ``times[index]`` (the samples after ``index`` not yet taken), steps
        until the time of :meth:`stop_at`, the last sample, a fall or a lift-off inside
        a step, a change of the partition (made here), or ``max_steps`` steps, without
        returning to Python in between.  With ``strict``, a sample at the stop time is
        left for after it (an impulse due there).  Return (index of the next sample,
        the outputs of the samples taken (a dict of arrays, see :meth:`outputs`), the
        reason of a fall or lift-off, else None).  Raises ``FallError`` as :meth:`step`.
        """
        if self._repartition:
            self._start(self.t, self._q, self._u, self._z, choose=True)
        times = np.ascontiguousarray(times, dtype=float)
        ys = np.empty((times.size, self._y.size))
        qdep0 = self._qdep.copy()
        ctrl = self._ctrl()
        t_old = self.t
        (code, t, y, f, h, stop, t_event, wheel, force, q, u) = dop853._advance(
            self._model, self._part, self._tables, ctrl, float(self.t), self._y,
            self._f, self._h, float(self._bound), self._jumps, MAX_STEP, self.rtol,
            self.atol, self._qdep, self._i_phi, self.fall_lean, self._cond, times,
            int(index), ys, bool(strict), int(max_steps))
        if t > t_old:
            # A failed step leaves the state at the last good step, as step() does.
            self._keep(t, y, f, h, *((q, u) if code not in _FAILED else ()))
        done, fall = self._sampled(times[index:stop], ys[index:stop], qdep0, ctrl)
        self.lift_off = None
        if fall is not None:
            stop = index + done['t'].size
        elif code == dop853.FAILED_CONTACT:
            fall = (f'lost contact after t = {self.t:.4f} s: no configuration keeps '
                    'both wheels on the ground')
        elif code == dop853.TOO_SMALL:
            fall = (f'integration failed after t = {self.t:.4f} s: the step size fell '
                    'below the spacing of the times')
        elif code == dop853.FELL:
            fall = (f'fell at t = {t_event:.4f} s: |phi_b| reached the limit '
                    f'{self.fall_lean:.4g} rad')
        elif code == dop853.LIFTED:
            self.lift_off = (t_event, ('rear', 'front')[wheel], force)
            fall = (f'lost contact: the {self.lift_off[1]} wheel lifted off at '
                    f't = {t_event:.4f} s (normal force 0 N, found between the steps)')
        elif code == dop853.REPARTITION:
            self._start(self.t, self._q, self._u, self._z, choose=True)
        return stop, done, fall

    def _keep(self, t, y, f, h, q=None, u=None):
        """Take (t, y, y', next step) as the end of the last step."""
        self.t, self._y, self._f, self._h = float(t), y, f, h
        if q is None:
            q, u = self.configuration(y)
        self._q, self._u, self._z = q, u, float(y[-1])

    def _sampled(self, times, ys, qdep, ctrl):
        """
        Return (the outputs of the states ``ys`` at ``times`` as arrays, None).

        Cut before a sample whose contact constraints have no solution, with the
        reason instead of None.
        """
        Q, U, inputs, normal, contacts, scalars, good = compiled_outputs._samples(
            self._model, self._part, self._tables, ctrl, times, ys, qdep)
        m, fall = times.size, None
        if not np.all(good):
            m = int(np.flatnonzero(~good)[0])
            fall = f'lost contact at t = {times[m]:.4f} s'
        return {'t': times[:m], 'q': Q[:m], 'u': U[:m], 'z': ys[:m, -1],
                'inputs': inputs[:m], 'energy': scalars[:m, 0],
                'forward_speed': scalars[:m, 1], 'normal': normal[:m],
                'contacts': contacts[:m], 'holonomic': scalars[:m, 2],
                'nonholonomic': scalars[:m, 3]}, fall

    def outputs(self, t, y):
        """Return the outputs of a state y (see :meth:`.Simulator.outputs`)."""
        (q, u, inputs, energy, forward, normal, contacts, hol, non,
         ok) = compiled_outputs._sample(self._model, self._part, self._tables, self._ctrl(),
                                        float(t), np.ascontiguousarray(y, dtype=float),
                                        self._qdep.copy(), math.nan)
        if not ok:
            raise FallError(f'lost contact at t = {t:.4f} s')
        return {'q': q, 'u': u, 'z': float(y[-1]), 'inputs': tuple(float(x) for x in inputs),
                'energy': float(energy), 'forward_speed': float(forward),
                'normal': (float(normal[0]), float(normal[1])),
                'contacts': tuple(float(c) for c in contacts),
                'holonomic': float(hol), 'nonholonomic': float(non)}

    def flow(self, y0, duration: float, columns=(), step: float = 1e-5,
             sensitivity_atol: float = 1e-9, times=()):
        """
        Integrate y from (t = 0, ``y0``) to ``duration``, with its sensitivity matrix.

        Compiled (:func:`.compiled_dop853._flow`), the twin of :meth:`.Simulator.flow`.  Raises
        ``FallError`` on a lean past ``fall_lean`` (with its time) or a lost contact.
        No change of partition inside (the ideal motor's is fixed) and no input jumps:
        a shooting's flow.  The state of the simulator is not changed but for the warm
        start of x_d.

        Parameters
        ----------
        y0 : array
            Integrated state at t = 0 (:attr:`y`'s layout).
        duration : float
            End time T (s).
        columns : sequence of int
            Rows P of y whose sensitivity Phi = dy_P(T)/dy_P(0) is integrated with y:
            Phi' = A(t) Phi, A = df_P/dy_P by central differences of step ``step``
            (empty: y alone).
        step : float
            Step h of the central differences (in y's units).
        sensitivity_atol : float
            Absolute tolerance of Phi's entries (``atol`` is y's).
        times : sequence of float
            Times in [0, T] at which y is sampled (from the steps' dense output).

        Returns
        -------
        y_T, Phi, samples : ndarray
            y(T), Phi (k x k, or None without ``columns``) and y at ``times``
            (len(times) x len(y)).

        """
        y0 = np.ascontiguousarray(y0, dtype=float)
        cols = np.ascontiguousarray(columns, dtype=np.int64)
        k = cols.size
        # One compiled system for both (no columns: y alone).
        system = (self._model, self._part, self._tables, self._ctrl(), self.warm_start,
                  cols, float(step))
        Y0 = np.concatenate([y0, np.eye(k).ravel()])
        atol = np.concatenate([np.full(y0.size, self.atol),
                               np.full(k * k, float(sensitivity_atol))])
        times = np.ascontiguousarray(times, dtype=float)
        code, t, Y, samples, filled, t_fall = dop853._flow(
            system, Y0, float(duration), MAX_STEP, self.rtol, atol, self._i_phi,
            self.fall_lean, times)
        self._qdep = system[4]
        if code == dop853.FELL:
            raise FallError(f'fell at t = {t_fall:.4g} s: |phi_b| reached the limit '
                            f'{self.fall_lean:.4g} rad')
        if code == dop853.FAILED_CONTACT:
            raise FallError(f'lost contact after t = {t:.4g} s: no configuration keeps '
                            'both wheels on the ground')
        if code != dop853.OK:
            raise FallError(f'integration failed after t = {t:.4g} s: the step size fell '
                            'below its minimum')
        n = y0.size
        phi = Y[n:].reshape(k, k) if k else None
        return Y[:n], phi, samples[:, :n]
