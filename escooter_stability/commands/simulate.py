"""
``escooter-stability simulate``: time responses to initial conditions and torques.

``simulate [--model nonlinear|linear] --speed V --duration T --dt DT
[--initial NAME=VALUE ...] [--input NAME=KIND:A[@T0] ...] [--format text|json|csv]
[--plot FILE]``, and for the nonlinear model (the default) ``--speed-hold
free|pi|ideal``, ``--speed-command V [--gains KP,KI]``, ``--engine compiled|scipy``,
``--drive rear|front``, ``--fall-lean RAD``, ``--compare-linear`` and ``--bag DIR``.

* ``--speed-hold``: 'free' (the motor torque is an input; the default without
  ``--speed-command``), 'pi' (the PI controller holds ``--speed-command``, or
  ``--speed`` when it is not given; the default with it) or 'ideal' (the rear wheel's
  rate is held at v / r_R, the motor supplying whatever torque that takes; the
  ``motor_torque`` output is that torque);
* ``--engine``: 'compiled' (the default: numba, the same equations and integrator,
  compiled once and cached on disk, ``make compile``) or 'scipy' (inputs may be any
  function of time; a lift-off is checked at the samples only; the default with an
  upper body, ``upper_body.mass`` > 0, or tyres, ``tyres.model`` linear or
  magic-formula, which the compiled engine does not have);
* ``--bag DIR`` writes the run as the simulator node's ``record.path`` does: a rosbag2
  MCAP bag with ``odom``, ``joint_states`` (at each output time) and ``cmd_vel`` (the
  speed command, once at t = 0), stamped from t = 0 (:mod:`..ros.core.recording`);
  ``escooter-stability replay DIR`` judges it;
* ``--initial`` takes the state names of ``LinearizedModel.states`` (``phi_b``,
  ``delta``, ``omega_phi``, ``omega_delta``, ``psi_b``, ...), SI units;
* ``--input`` takes ``lean_torque`` or ``steer_torque`` (and, nonlinear,
  ``motor_torque``) and ``step:A`` (N m from t = 0, or from T0 with ``step:A@T0``),
  ``impulse:A[@T0]`` (N m s) or ``samples:FILE`` (one value per output time, N m,
  linear in between).

JSON: {"speed", "model", "time": [...], "states": {"<name>": [...]}, "inputs":
{"lean_torque": [...], "steer_torque": [...]}, "units"}.  CSV: a header ``time [s]``,
the state names, the input names, each with its unit (``phi_b [rad]``,
``steer_torque [N m]``; :func:`unit`), then one row per time.  The nonlinear model's
states are the deviations from the reference motion at the starting speed (the
linear model's states); it adds "coordinates" (all 15 of Eq. 1), "forward_speed" (of
the rear contact point), "energy" (total mechanical), "contacts" (rear_x, rear_y,
front_x, front_y), "normal_forces" (rear, front), "residuals", "fall" (null, or why the
run ended early), with tyres "tyres" ({rear,front}_{lateral_force,slip_angle,camber}),
with ``--compare-linear`` "linear": {"states": {...}}, and an input
"motor_torque"; in the CSV these follow the states as ``coordinates.<name>``,
``forward_speed``, ``energy``, the contacts and ``linear.<state>``, the inputs last.

The simulators are looked up by ``--model`` in :data:`SIMULATORS`; each takes the
parsed arguments and returns an object with ``as_dict()``, ``time``, ``states``,
``state_names``, ``inputs`` and ``input_names`` (:class:`~..analysis.LinearResponse`).
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
from typing import Callable, Dict

import numpy as np

from . import common
from ..analysis import Impulse, MAX_TIMES, simulate_linear, Step
from ..model import FALL_LEAN
from ..simulation import (ConstraintError, default_engine, ENGINES, InputTable,
                          simulate_nonlinear)
from ..simulation import SpeedController

__all__ = ['SIMULATORS', 'parse_initial', 'parse_input', 'register', 'time_grid', 'unit']


def time_grid(duration: float, dt: float) -> np.ndarray:
    """Return 0, dt, 2 dt, ..., duration (duration always included), s."""
    if not (math.isfinite(duration) and math.isfinite(dt)):
        raise common.InputError('--duration and --dt must be finite')
    if not duration > 0 or not dt > 0:
        raise common.InputError(f'--duration and --dt must be positive, got {duration:g} '
                                f'and {dt:g}')
    n = int(math.floor(duration / dt + 1e-9))
    if n + 2 > MAX_TIMES:
        raise common.InputError(f'too many time steps ({n + 1}, at most {MAX_TIMES - 1}); '
                                'use a larger --dt')
    times = dt * np.arange(n + 1)
    if duration - times[-1] > 1e-9 * dt:
        times = np.append(times, duration)
    else:
        times[-1] = duration
    return times


def parse_initial(items) -> Dict[str, float]:
    """Parse ['NAME=VALUE', ...] into {state name: value}."""
    out = {}
    for item in items or ():
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise common.InputError(f'--initial expects NAME=VALUE, got {item!r}')
        out[name.strip()] = common.finite(f'--initial {name.strip()}', value)
    return out


def parse_input(item: str, times: np.ndarray):
    """Parse 'NAME=step:A[@T0]', 'NAME=impulse:A[@T0]' or 'NAME=samples:FILE'."""
    name, sep, spec = item.partition('=')
    kind, colon, rest = spec.partition(':')
    kind = kind.strip()
    if not sep or not name.strip() or not colon or \
            kind not in ('step', 'impulse', 'samples'):
        raise common.InputError(f'--input expects NAME=step:A[@T0], NAME=impulse:A[@T0] or '
                                f'NAME=samples:FILE, got {item!r}')
    name = name.strip()
    if kind == 'samples':
        try:
            values = np.loadtxt(rest.strip(), dtype=float, ndmin=1, delimiter=',')
        except (OSError, ValueError) as exc:
            raise common.InputError(f'--input {name}: cannot read samples from '
                                    f'{rest.strip()!r}: {exc}') from None
        if not np.all(np.isfinite(values)):
            raise common.InputError(f'--input {name}: the samples in {rest.strip()!r} must '
                                    'be finite')
        if values.shape != times.shape:
            raise common.InputError(f'--input {name}: {values.size} samples for '
                                    f'{times.size} times (one value per line per time)')
        return name, values
    amplitude, _, start = rest.partition('@')
    a = common.finite(f'--input {name} amplitude', amplitude)
    t0 = common.finite(f'--input {name} start time', start) if start.strip() else 0.0
    return name, (Step(a, t0) if kind == 'step' else Impulse(a, t0))


def _linear(args, times=None):
    """Simulate the linear model X' = J X + G u (exact)."""
    model = common.linearized_model(args)
    if times is None:
        times = time_grid(args.duration, args.dt)
    inputs = {}
    for item in args.input or ():
        name, spec = parse_input(item, times)
        if name in inputs:
            raise common.InputError(f'--input {name} given twice')
        inputs[name] = spec
    return simulate_linear(model, args.speed, times, initial=parse_initial(args.initial),
                           inputs=inputs)


def _nonlinear_inputs(args, times):
    """Return ({name: function of t}, [(name, amplitude, time)]) of the --input items."""
    functions, impulses, seen = {}, [], set()
    for item in args.input or ():
        name, spec = parse_input(item, times)
        if name in seen:
            raise common.InputError(f'--input {name} given twice')
        seen.add(name)
        if isinstance(spec, Step):
            functions[name] = InputTable.step(spec.amplitude, spec.start)
        elif isinstance(spec, Impulse):
            impulses.append((name, spec.amplitude, spec.at))
        else:
            functions[name] = InputTable(times, spec)
    return functions, impulses


def speed_hold(args) -> str:
    """Return the --speed-hold of ``args`` ('free', 'pi', 'ideal'), checked."""
    hold = args.speed_hold
    if hold is None:
        return 'free' if args.speed_command is None else 'pi'
    if hold != 'pi' and (args.speed_command is not None or args.gains):
        raise common.InputError(f'--speed-command and --gains go with --speed-hold pi, '
                                f'not {hold}')
    return hold


def _controller(args):
    if speed_hold(args) == 'pi' and args.speed_command is None:
        args.speed_command = args.speed
    if args.speed_command is None:
        if args.gains is not None:
            raise common.InputError('--gains needs --speed-command')
        return None
    gains = (SpeedController.k_p, SpeedController.k_i)
    if args.gains is not None:
        try:
            gains = tuple(float(x) for x in args.gains.split(','))
        except ValueError:
            gains = ()
        if len(gains) != 2 or not all(math.isfinite(g) and g >= 0 for g in gains):
            raise common.InputError(f'--gains takes KP,KI (two numbers >= 0), got '
                                    f'{args.gains!r}')
    if not math.isfinite(args.speed_command):
        raise common.InputError('--speed-command must be finite')
    return SpeedController(args.speed_command, *gains)


class NonlinearCliResponse:
    """A :class:`~..simulation.NonlinearResponse` seen as the linear one is."""

    def __init__(self, response, linear=None):
        """Wrap ``response`` (and the ``linear`` response of --compare-linear)."""
        self.response, self.linear = response, linear
        self.speed, self.time, self.fall = response.speed, response.time, response.fall
        self.state_names = tuple(response.states)
        self.states = np.column_stack([response.states[n] for n in self.state_names])
        self.input_names = tuple(response.inputs)
        self.inputs = np.column_stack([response.inputs[n] for n in self.input_names])

    def extra_columns(self):
        """Return {CSV column: values} beyond the states and the inputs."""
        r = self.response
        cols = {f'coordinates.{k}': v for k, v in r.coordinates.items()}
        cols['forward_speed'], cols['energy'] = r.forward_speed, r.energy
        cols.update(r.contacts)
        cols.update({f'normal_force.{k}': v for k, v in r.normal_forces.items()})
        cols.update({f'tyres.{k}': v for k, v in r.tyres.items()})
        if self.linear is not None:
            cols.update({f'linear.{n}': self.linear.state(n)
                         for n in self.linear.state_names})
        return cols

    def as_dict(self) -> dict:
        """Return the JSON document (see the module docstring)."""
        r = self.response
        doc = {'speed': r.speed, 'model': 'nonlinear', 'time': r.time.tolist(),
               'states': {n: v.tolist() for n, v in r.states.items()},
               'inputs': {n: v.tolist() for n, v in r.inputs.items()},
               'coordinates': {n: v.tolist() for n, v in r.coordinates.items()},
               'forward_speed': r.forward_speed.tolist(), 'energy': r.energy.tolist(),
               'contacts': {n: v.tolist() for n, v in r.contacts.items()},
               'normal_forces': {n: v.tolist() for n, v in r.normal_forces.items()},
               'residuals': dict(r.residuals), 'fall': r.fall,
               'units': {'speed': 'm/s', 'time': 's', 'states': 'SI (m, rad, m/s, rad/s)',
                         'inputs': 'N m', 'coordinates': 'm, rad', 'forward_speed': 'm/s',
                         'energy': 'J', 'contacts': 'm', 'normal_forces': 'N'}}
        if r.tyres:
            doc['tyres'] = {n: v.tolist() for n, v in r.tyres.items()}
            doc['units']['tyres'] = 'N (lateral_force), rad (slip_angle, camber)'
        if self.linear is not None:
            doc['linear'] = {'states': self.linear.as_dict()['states']}
        return doc


def _nonlinear(args):
    """Integrate the nonlinear equations (27)-(29) (:mod:`..simulation`)."""
    params = common.parameter_set(args)
    times = time_grid(args.duration, args.dt)
    functions, impulses = _nonlinear_inputs(args, times)
    initial = parse_initial(args.initial)
    lean = initial.get('phi_b', 0.0)
    if abs(lean) >= args.fall_lean:
        raise common.InputError(f'--initial phi_b={lean:g}: the scooter would start fallen '
                                f'(|lean| >= --fall-lean {args.fall_lean:.4g} rad)')
    try:
        response = simulate_nonlinear(
            params, args.speed, float(times[-1]), args.dt, times=times, initial=initial,
            inputs=functions, impulses=impulses, controller=_controller(args),
            speed_hold=speed_hold(args), drive=args.drive, fall_lean=args.fall_lean,
            engine=args.engine or default_engine(params),
            progress=common.Progress('simulate', args.quiet, unit=' s simulated',
                                     always=False))
    except ConstraintError as exc:
        raise common.InputError(f'no start from these --initial values: {exc}; give a '
                                'smaller lean, steer or pitch') from None
    except ValueError as exc:
        raise common.InputError(str(exc)) from None
    linear = None
    if args.compare_linear:
        linear = _linear(args, times=response.time)
    return NonlinearCliResponse(response, linear)


#: Defaults of the nonlinear-only options (None in the parser, so that the linear
#: model can refuse them when they are given).
DRIVE = 'rear'

#: Simulators by the name given to ``--model``.
SIMULATORS: Dict[str, Callable] = {'nonlinear': _nonlinear, 'linear': _linear}


#: Units of the columns by name (the last part of a dotted name): lengths, speeds, rates.
_METRES = {'x_b', 'y_b', 'z_b', 's', 'rear_x', 'rear_y', 'front_x', 'front_y'}
_UNIT_OF = {'forward_speed': 'm/s', 'energy': 'J', 'v_xb': 'm/s', 'v_s': 'm/s',
            'v_yb': 'm/s', 'F_yR': 'N', 'F_yF': 'N', 'rear_lateral_force': 'N',
            'front_lateral_force': 'N',
            'lean_torque': 'N m', 'steer_torque': 'N m', 'motor_torque': 'N m'}


def unit(name: str) -> str:
    """
    Return the SI unit of a state, coordinate or output column ``name``.

    Lengths (the positions x_b, y_b, z_b, the suspension travel s and the contact
    points) in m, their rates in m/s, the other coordinates (angles) in rad and their
    rates ``omega_*`` in rad/s; normal forces N, energy J, torques N m.
    """
    last = name.rsplit('.', 1)[-1]
    if name.startswith('normal_force.'):
        return 'N'
    if last in _UNIT_OF:
        return _UNIT_OF[last]
    if last in _METRES:
        return 'm'
    return 'rad/s' if last.startswith('omega_') else 'rad'


def _csv(response) -> str:
    extra = response.extra_columns() if hasattr(response, 'extra_columns') else {}
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(['time [s]'] + [f'{n} [{unit(n)}]' for n in (
        list(response.state_names) + list(extra) + list(response.input_names))])
    for k, t in enumerate(response.time):
        w.writerow([repr(float(t))] + [repr(float(x)) for x in response.states[k]]
                   + [repr(float(v[k])) for v in extra.values()]
                   + [repr(float(u)) for u in response.inputs[k]])
    if getattr(response, 'fall', None):
        buf.write(f'# {response.fall}\n')
    return buf.getvalue()


def _check_options(args):
    """Refuse the nonlinear-only options with the linear model, and bad numbers."""
    if args.model == 'linear':
        used = [flag for flag, value in (('--speed-hold', args.speed_hold),
                                         ('--speed-command', args.speed_command),
                                         ('--gains', args.gains),
                                         ('--drive', args.drive),
                                         ('--fall-lean', args.fall_lean),
                                         ('--compare-linear', args.compare_linear or None),
                                         ('--bag', args.bag))
                if value is not None]
        if used:
            raise common.InputError(f'{", ".join(used)}: only with --model nonlinear')
        return
    args.drive = args.drive or DRIVE
    args.fall_lean = FALL_LEAN if args.fall_lean is None else args.fall_lean
    if not (math.isfinite(args.fall_lean) and 0 < args.fall_lean <= math.pi / 2):
        raise common.InputError(f'--fall-lean must be in (0, pi/2], got {args.fall_lean:g}')


def cmd_simulate(args) -> int:
    """Run the simulator of ``--model`` and write its result."""
    if not math.isfinite(args.speed):
        raise common.InputError(f'speed must be finite, got {args.speed}')
    _check_options(args)
    if args.bag and os.path.exists(args.bag):
        raise common.InputError(f'--bag {args.bag} exists: a bag is written to a new '
                                'directory')
    response = SIMULATORS[args.model](args)
    if args.bag:
        from ..ros.core.bags import BagError
        from ..ros.core.recording import record_response
        command = args.speed if args.speed_command is None else args.speed_command
        try:
            record_response(args.bag, response.response, command)
        except (BagError, OSError) as exc:
            raise common.RunError(f'cannot write the bag {args.bag}: {exc}') from None
    if args.plot:
        title = f'{args.preset} {" ".join(args.set or [])}'.strip()
        if args.model == 'nonlinear':
            from ..plotting.simulation import plot_simulation
            common.plot(plot_simulation, response.as_dict(), args.plot, title=title)
        else:
            from ..plotting.insight import plot_response
            common.plot(plot_response, response, args.plot,
                        title=title)
    if args.format == 'json':
        sys.stdout.write(common.to_json(response.as_dict()))
    elif args.format == 'csv':
        sys.stdout.write(_csv(response))
    else:
        print(f'{args.model} model, v = {response.speed:g} m/s, {len(response.time)} '
              f'times, 0-{response.time[-1]:g} s')
        for name in ('phi_b', 'delta', 'psi_b', 'omega_phi', 'omega_delta'):
            x = response.states[:, response.state_names.index(name)]
            u = unit(name)
            print(f'  {name:<12} final {x[-1]: .6g} {u}, max |.| {np.max(np.abs(x)):.6g} {u}')
        if getattr(response, 'fall', None):
            print(response.fall)
    return 0


def register(sub, shared) -> None:
    """Add the ``simulate`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('simulate', parents=[shared],
                       help='time response to initial conditions and torques, nonlinear '
                       '(default) or linear')
    p.add_argument('--model', choices=sorted(SIMULATORS), default='nonlinear',
                   help='nonlinear equations (27)-(29) (default) or the linear model '
                   '(exact)')
    p.add_argument('--speed', type=common.speed_arg, required=True,
                   help='forward speed of the reference motion at t = 0, m/s')
    p.add_argument('--duration', type=float, default=5.0, help='end time in s (default 5)')
    p.add_argument('--dt', type=float, default=0.01, help='output step in s (default 0.01)')
    p.add_argument('--initial', action='append', metavar='STATE=VALUE',
                   help='initial value of a state (phi_b, omega_phi, delta, ...); '
                   'repeatable')
    p.add_argument('--input', action='append', metavar='NAME=KIND:A[@T0]',
                   help='lean_torque, steer_torque (or, nonlinear, motor_torque): '
                   'step:A, impulse:A or samples:FILE; repeatable')
    p.add_argument('--speed-hold', choices=('free', 'pi', 'ideal'),
                   help='nonlinear: how the forward speed is held: free (motor torque an '
                   'input; default), pi (PI controller on --speed-command, default '
                   '--speed) or ideal (rear wheel rate held at v / r_R)')
    p.add_argument('--speed-command', type=float, metavar='V',
                   help='nonlinear: hold this forward speed with the hub motor (PI)')
    p.add_argument('--gains', metavar='KP,KI', help='PI gains of --speed-command '
                   f'(default {SpeedController.k_p:g},{SpeedController.k_i:g})')
    p.add_argument('--drive', choices=('rear', 'front'), default=None,
                   help=f'nonlinear: wheel with the hub motor (default {DRIVE})')
    p.add_argument('--fall-lean', type=float, default=None, metavar='RAD',
                   help='nonlinear: |lean| in rad that ends the run as a fall (default '
                   f'pi/3 = {FALL_LEAN:.4f})')
    p.add_argument('--engine', choices=sorted(ENGINES), default=None,
                   help='nonlinear: compiled (numba, default: 20-30x faster; the first run '
                   'compiles for 2-3 min and caches it, or `make compile`) or scipy: '
                   'the same equations and integrator (DOP853; the default with an upper '
                   'body)')
    p.add_argument('--compare-linear', action='store_true',
                   help='nonlinear: also compute and plot the linear response')
    p.add_argument('--plot', metavar='PNG', help='plot lean, steer, yaw and the inputs '
                   '(nonlinear: lean, steer, yaw, speed and the ground track)')
    p.add_argument('--bag', metavar='DIR', help='nonlinear: also write odom, joint_states '
                   'and cmd_vel to a new rosbag2 MCAP bag DIR (as the simulator node '
                   'records them)')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_simulate)
