"""
Nonlinear time responses: run a :class:`Simulator` and sample it on a time grid.

``simulate_nonlinear`` returns a :class:`NonlinearResponse` with the states of the
linear model (deviations from the reference motion at the starting speed, so that
they compare one to one with the linear response), all 15 coordinates of Eq. (1), the
forward speed of the rear contact point, the total mechanical energy, the ground
track of both contact points, the normal contact forces, the inputs and the largest
constraint residuals.  A fall ends the run early with ``fall`` set to the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import brentq

from ._generated import SUSPENDED_COORDINATES as COORDINATES
from .equations import NonlinearEquations
from .integrator import (compiled_refusal, FallError, sample_times, Simulator, SPEED_NAMES,
                         SpeedController)
from .tyre_contact import FREED_SPEEDS
from ..parameters import ScooterParameters

__all__ = ['ENGINES', 'NonlinearResponse', 'default_engine', 'simulate_nonlinear']


def _compiled():
    from .compiled_simulator import CompiledSimulator
    return CompiledSimulator


#: Steps between two progress reports on the compiled path (a report costs about a
#: step: the call back into Python).
_STEPS_PER_REPORT = 4
#: The simulator classes by engine name (the compiled one imported on first use).
ENGINES = {'compiled': _compiled, 'scipy': lambda: Simulator}


def default_engine(parameters: ScooterParameters) -> str:
    """
    Return the engine a parameter set runs on by default: 'compiled' or 'scipy'.

    Scipy's where the compiled engine cannot (:func:`.integrator.compiled_refusal`).
    """
    return 'compiled' if compiled_refusal(parameters) is None else 'scipy'


@dataclass
class NonlinearResponse:
    """
    Sampled nonlinear response (SI units; angles in rad).

    Attributes
    ----------
    speed : float
        Forward speed of the reference motion at t = 0.
    time : ndarray
        Sample times (s), up to the fall if there was one.
    states : dict
        Linear model states (Eqs. 55-68) as deviations from the reference motion.
    coordinates : dict
        All 15 coordinates of Eq. (1) (s = s*, theta_SR = 0 when rigid).
    forward_speed, energy : ndarray
        Rear-contact speed along the heading (m/s); kinetic + potential energy (J).
    contacts : dict
        Ground track x, y of the rear (P) and front (Q) contact points (m).
    normal_forces : dict
        Normal contact forces at the rear and front wheel (N).
    inputs : dict
        Lean, steer and motor torques (N m).
    residuals : dict
        Largest |C(x)| (m) and |B(x) x'| (m/s) over the samples.
    fall : str or None
        Why the run stopped early, or None.
    partitions : list
        (time, independent speeds) each time the partition was chosen.
    velocities : dict
        The time derivative of each of the 15 coordinates (0 for s and theta_SR when
        rigid): the generalized speeds u, e.g. psi_b' the yaw rate.
    tyres : dict
        With tyres: ``rear_lateral_force``, ``front_lateral_force`` (N),
        ``rear_slip_angle``, ``front_slip_angle``, ``rear_camber``, ``front_camber``
        (rad); empty without.

    """

    speed: float
    time: np.ndarray
    states: Dict[str, np.ndarray]
    coordinates: Dict[str, np.ndarray]
    forward_speed: np.ndarray
    energy: np.ndarray
    contacts: Dict[str, np.ndarray]
    normal_forces: Dict[str, np.ndarray]
    inputs: Dict[str, np.ndarray]
    residuals: Dict[str, float] = field(default_factory=dict)
    fall: Optional[str] = None
    partitions: list = field(default_factory=list)
    velocities: Dict[str, np.ndarray] = field(default_factory=dict)
    tyres: Dict[str, np.ndarray] = field(default_factory=dict)


class _Recorder:
    """Collects the outputs of the samples."""

    def __init__(self, sim: Simulator):
        self.sim = sim
        self.rows = []
        self.tyres = []
        self.worst = {'holonomic': 0.0, 'nonholonomic': 0.0}

    def record(self, t, y):
        sim, eq = self.sim, self.sim.eq
        out = sim.outputs(t, y)
        for key in self.worst:
            self.worst[key] = max(self.worst[key], out[key])
        q, normal = out['q'], out['normal']
        if 'contacts' in out:
            track = out['contacts']
        else:
            rear, front = eq.contacts(q)
            track = (rear[0], rear[1], front[0], front[1])
        self.rows.append((t, q, out['u'], out['forward_speed'], out['energy'], track,
                          normal, out['inputs']))
        if 'tyres' in out:
            self.tyres.append(out['tyres'])
        return self._lifted(t, normal)

    def record_block(self, block):
        """Record the samples of :meth:`.CompiledSimulator.advance` (arrays)."""
        for key in self.worst:
            if block[key].size:
                self.worst[key] = max(self.worst[key], float(np.max(block[key])))
        for i, t in enumerate(block['t']):
            normal = tuple(block['normal'][i])
            self.rows.append((float(t), block['q'][i], block['u'][i],
                              float(block['forward_speed'][i]), float(block['energy'][i]),
                              tuple(block['contacts'][i]), normal,
                              tuple(block['inputs'][i])))
            lifted = self._lifted(t, normal)
            if lifted:
                return lifted
        return None

    @staticmethod
    def _lifted(t, normal):
        if min(normal) <= 0.0:
            wheel = 'rear' if normal[0] <= 0.0 else 'front'
            return (f'lost contact: the {wheel} wheel lifted off at t = {t:.4f} s '
                    f'(normal force {min(normal):.3g} N)')
        return None


def _response(sim: Simulator, rec: _Recorder, fall) -> NonlinearResponse:
    eq, p, v = sim.eq, sim.parameters, sim.speed0
    t = np.array([r[0] for r in rec.rows])
    q = np.array([r[1] for r in rec.rows]).reshape(len(t), eq.n)
    u = np.array([r[2] for r in rec.rows]).reshape(len(t), eq.n)
    k = eq.index
    fixed = {'s': p.geometry.spring_natural_length, 'theta_SR': 0.0}
    names = COORDINATES + tuple(n for n in eq.coordinates if n not in COORDINATES)
    coordinates = {n: (q[:, k[n]] if n in k else np.full(len(t), fixed[n])) for n in names}
    velocities = {n: (u[:, k[n]] if n in k else np.zeros(len(t))) for n in names}
    ref = sim.reference
    base = {'x_b': v * t, 'theta_R': v * t / p.rear_wheel_radius,
            'theta_F': v * t / p.front_wheel_radius, 's': ref.s_0, 'theta_SR': ref.theta_SR0}
    tyres = {}
    for key in ('lateral_force', 'slip_angle', 'camber'):
        for j, wheel in enumerate(('rear', 'front')):
            if rec.tyres:
                tyres[f'{wheel}_{key}'] = np.array([row[key][j] for row in rec.tyres])
    states = {}
    speed_of = {rate: (c, v if c == 'x_b' else 0.0)
                for c, rate in {**SPEED_NAMES, **FREED_SPEEDS}.items()}
    for name in sim.states:
        if name in ('F_yR', 'F_yF'):
            states[name] = tyres[('rear' if name == 'F_yR' else 'front') + '_lateral_force']
        elif name in speed_of:
            coordinate, offset = speed_of[name]
            states[name] = u[:, k[coordinate]] - offset
        else:
            states[name] = q[:, k[name]] - base.get(name, 0.0)
    track = np.array([r[5] for r in rec.rows]).reshape(len(t), 4)
    normal = np.array([r[6] for r in rec.rows]).reshape(len(t), 2)
    torques = np.array([r[7] for r in rec.rows]).reshape(len(t), 3)
    return NonlinearResponse(
        speed=v, time=t, states=states, coordinates=coordinates,
        forward_speed=np.array([r[3] for r in rec.rows]),
        energy=np.array([r[4] for r in rec.rows]),
        contacts={'rear_x': track[:, 0], 'rear_y': track[:, 1],
                  'front_x': track[:, 2], 'front_y': track[:, 3]},
        normal_forces={'rear': normal[:, 0], 'front': normal[:, 1]},
        inputs={'lean_torque': torques[:, 0], 'steer_torque': torques[:, 1],
                'motor_torque': torques[:, 2]},
        residuals=dict(rec.worst), fall=fall, partitions=list(sim.partitions),
        velocities=velocities, tyres=tyres)


def simulate_nonlinear(parameters: ScooterParameters, speed: float, duration: float,
                       dt: float = 0.01, initial: Optional[Mapping[str, float]] = None,
                       inputs: Optional[Mapping[str, object]] = None,
                       speed_command: Optional[float] = None,
                       controller: Optional[SpeedController] = None,
                       equations: Optional[NonlinearEquations] = None,
                       impulses: Sequence[Tuple[str, float, float]] = (),
                       times: Optional[Sequence[float]] = None,
                       speed_hold: Optional[str] = None, engine: str = 'scipy',
                       progress: Optional[Callable[[float, float], None]] = None,
                       **options) -> NonlinearResponse:
    """
    Integrate the nonlinear model (Eqs. 27-29) from the reference motion.

    Parameters
    ----------
    parameters : ScooterParameters
        The vehicle.
    speed : float
        Forward speed v (m/s) of the reference motion (Eq. 33) at t = 0.
    duration, dt : float
        Length of the run and sampling step of the output (s).
    initial : mapping, optional
        {state name: perturbation} in the linear model's names (``omega_phi`` ...).
    inputs : mapping, optional
        {'lean_torque' | 'steer_torque' | 'motor_torque': float or callable of t}.
    speed_command : float, optional
        Forward speed held by the PI motor controller.
    controller : SpeedController, optional
        Gains of that controller (the defaults of :class:`SpeedController` if None).
    speed_hold : str, optional
        'free', 'pi' or 'ideal' (:data:`~.integrator.SPEED_HOLDS`); by default 'pi'
        with ``speed_command`` or ``controller``, else 'free'.  'ideal' holds the rear
        wheel's rate at v / r_R with whatever motor torque that takes.
    equations : NonlinearEquations, optional
        Reuse generated equations already set up for ``parameters``.
    times : sequence of float, optional
        Output times (increasing, from 0) instead of the grid 0, dt, ..., duration.
    impulses : sequence of (name, amplitude, time)
        Impulsive inputs (N m s): the speeds jump at that time
        (:meth:`Simulator.impulse`).
    engine : str
        'compiled' (:class:`.CompiledSimulator`: numba, inputs numbers or
        :class:`.InputTable`, lift-off checked at every step) or 'scipy'
        (:class:`.Simulator`: any function of time, lift-off checked at the samples).
    progress : callable, optional
        ``progress(t, t_end)`` (s) after each integration step.
    **options
        ``drive``, ``fall_lean``, ``method``, ``rtol``, ``atol`` of :class:`Simulator`.

    Returns
    -------
    NonlinearResponse
        Sampled up to ``duration``, or up to the fall with ``fall`` set.

    """
    if times is None:
        times = sample_times(duration, dt)
    else:
        times = np.asarray(times, dtype=float)
        if times.ndim != 1 or times[0] != 0 or not np.all(np.diff(times) > 0):
            raise ValueError('times must increase from 0')
    if speed_command is not None:
        controller = controller or SpeedController(command=float(speed_command))
        controller.command = float(speed_command)
    if engine not in ENGINES:
        raise ValueError(f'unknown engine {engine!r}; known: {", ".join(ENGINES)}')
    refusal = compiled_refusal(parameters) if engine != 'scipy' else None
    if refusal:
        raise ValueError(refusal)
    if speed_hold == 'pi' and controller is None:
        controller = SpeedController(command=float(speed))
    options['speed_hold'] = speed_hold
    sim = ENGINES[engine]()(parameters, speed, initial=initial, inputs=inputs,
                            controller=controller, equations=equations, **options)
    pending = sorted(((str(n), float(a), float(t)) for n, a, t in impulses),
                     key=lambda i: i[2])
    for name, amplitude, at in pending:
        if not (math.isfinite(amplitude) and math.isfinite(at) and at >= 0):
            raise ValueError(f'impulse {name}: amplitude and time must be finite, '
                             'time >= 0')
    pending = _apply_due(sim, pending)
    rec = _Recorder(sim)
    fall = rec.record(0.0, sim.y)
    index = 1
    while fall is None and index < len(times):
        if sim.stopped:
            pending = _apply_due(sim, pending)
            # A sample at the impulse's time shows the state after the jump.
            while fall is None and index < len(times) and times[index] <= sim.t + 1e-12:
                fall = rec.record(times[index], sim.y)
                index += 1
            continue
        if hasattr(sim, 'advance'):  # the compiled path: many steps per call
            index, block, fall = sim.advance(
                times, index, strict=bool(pending),
                max_steps=_STEPS_PER_REPORT if progress is not None else 10 ** 9)
            fall = rec.record_block(block) or fall
            if progress is not None:
                progress(min(sim.t, float(times[-1])), float(times[-1]))
            continue
        try:
            t_old, dense = sim.step()
        except FallError as err:
            fall = str(err)
            break
        fall, t_end = _lean_fall(sim, dense, t_old)
        lift = getattr(sim, 'lift_off', None)
        if lift is not None and lift[0] < t_end:
            t_end = lift[0]
            fall = (f'lost contact: the {lift[1]} wheel lifted off at t = {t_end:.4f} s '
                    '(normal force 0 N, found between the steps)')
        if progress is not None:
            progress(min(t_end, float(times[-1])), float(times[-1]))
        before_jump = sim.stopped and fall is None and pending
        while index < len(times) and (times[index] < t_end - 1e-12 if before_jump
                                      else times[index] <= t_end):
            lifted = rec.record(times[index], dense(times[index]))
            index += 1
            if lifted:
                fall = lifted
                break
    return _response(sim, rec, fall)


def _apply_due(sim: Simulator, pending):
    """Apply the impulses due now; stop the steps at the next one; return the rest."""
    while pending and pending[0][2] <= sim.t + 1e-12:
        name, amplitude, _ = pending.pop(0)
        sim.impulse(name, amplitude)
    sim.stop_at(pending[0][2] if pending else math.inf)
    return pending


def _lean_fall(sim: Simulator, dense, t_old):
    """Return (message, time) of a fall during the last step, else (None, t)."""
    phi = sim.position[1][sim.eq.index['phi_b']]
    if sim.check_fall(sim.position[1]) is None:
        return None, sim.t
    i_phi = list(sim.eq.free).index(sim.eq.index['phi_b'])
    limit = math.copysign(sim.fall_lean, phi)
    if abs(dense(t_old)[i_phi]) >= sim.fall_lean:  # beyond the limit at the step's start
        t_fall = t_old
    else:
        t_fall = brentq(lambda t: dense(t)[i_phi] - limit, t_old, sim.t, xtol=1e-9)
    return (f'fell at t = {t_fall:.4f} s: |phi_b| reached the limit '
            f'{sim.fall_lean:.4g} rad', t_fall)
