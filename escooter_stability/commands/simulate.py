"""
``escooter-stability simulate``: time responses of the nonlinear (default) or linear model.

Output (``--format json``), stable: {"speed", "model", "time": [...], "states":
{"<linear state name>": [...]}, "inputs": {"lean_torque", "steer_torque",
"motor_torque"}, "units"}, and for the nonlinear model also "coordinates" (all 15 of
Eq. 1), "forward_speed" (of the rear contact point), "energy" (total mechanical),
"contacts" (rear_x, rear_y, front_x, front_y), "normal_forces", "residuals" and "fall"
(null, or why the run ended early).  ``--compare-linear`` adds "linear": {"states"}.
``--format csv`` writes one row per time: time, the states, ``coordinates.<name>``,
the contacts, the inputs, forward_speed, energy and ``linear.<state>``.
"""

from __future__ import annotations

import csv
import io
import math
import sys
from typing import Dict

import numpy as np
from scipy.linalg import expm

from ..model import LinearizedModel
from ..simulation import ConstraintError, simulate_nonlinear, SpeedController

__all__ = ['register', 'cmd_simulate', 'linear_response', 'parse_input']

_UNITS = {'time': 's', 'speed': 'm/s', 'angles': 'rad', 'lengths': 'm',
          'rates': 'rad/s or m/s', 'torques': 'N m', 'energy': 'J', 'forces': 'N'}
_INPUTS = ('lean_torque', 'steer_torque', 'motor_torque')


def parse_input(name: str, spec: str):
    """
    Return a function of t for ``step:A`` (A from t = 0) or ``pulse:A:T0:T1``.

    Raises ValueError with the reason on anything else.
    """
    kind, _, rest = spec.partition(':')
    try:
        values = [float(x) for x in rest.split(':')] if rest else []
    except ValueError:
        raise ValueError(f'{name}: bad number in {spec!r}') from None
    if not all(math.isfinite(x) for x in values):
        raise ValueError(f'{name}: values must be finite, got {spec!r}')
    if kind == 'step' and len(values) == 1:
        amplitude = values[0]
        return lambda t: amplitude
    if kind == 'pulse' and len(values) == 3 and values[1] < values[2]:
        amplitude, start, end = values
        return lambda t: amplitude if start <= t < end else 0.0
    raise ValueError(f'{name}: expected step:A or pulse:A:T0:T1 (T0 < T1), got {spec!r}')


def linear_response(model: LinearizedModel, speed: float, times: np.ndarray,
                    initial: Dict[str, float]) -> Dict[str, np.ndarray]:
    """Return the free linear response expm(J t) X0 at uniform ``times`` by state."""
    x = np.zeros(model.size)
    for name, value in initial.items():
        if name not in model.states:
            raise ValueError(f'unknown state names [{name!r}]; known: '
                             f'{", ".join(model.states)}')
        x[model.states.index(name)] = value
    dt = times[1] - times[0] if len(times) > 1 else 0.0
    step = expm(model.jacobian(speed) * dt)
    rows = [x]
    for _ in times[1:]:
        rows.append(step @ rows[-1])
    out = np.array(rows)
    return {name: out[:, i] for i, name in enumerate(model.states)}


def register(sub, common) -> None:
    """Register the ``simulate`` subcommand on the subparsers ``sub``."""
    p = sub.add_parser('simulate', parents=[common],
                       help='time response to an initial kick and input torques')
    p.add_argument('--model', choices=('nonlinear', 'linear'), default='nonlinear',
                   help='nonlinear equations (27)-(29) (default) or the linearization')
    p.add_argument('--speed', type=float, required=True,
                   help='forward speed v of the reference motion at t = 0, m/s')
    p.add_argument('--duration', type=float, default=5.0, help='seconds (default 5)')
    p.add_argument('--dt', type=float, default=0.01, help='output step, s (default 0.01)')
    p.add_argument('--initial', action='append', metavar='STATE=VALUE',
                   help='perturbation of a state, e.g. omega_phi=0.5; repeatable')
    p.add_argument('--input', action='append', metavar='NAME=SPEC',
                   help='lean_torque|steer_torque|motor_torque=step:A or pulse:A:T0:T1')
    p.add_argument('--speed-command', type=float, metavar='V',
                   help='hold this forward speed with the hub motor (PI controller)')
    p.add_argument('--gains', metavar='KP,KI', help='PI gains of --speed-command '
                   f'(default {SpeedController.k_p:g},{SpeedController.k_i:g})')
    p.add_argument('--drive', choices=('rear', 'front'), default='rear',
                   help='wheel with the hub motor (default rear)')
    p.add_argument('--fall-lean', type=float, default=math.pi / 3,
                   help='|lean| in rad at which a fall ends the run (default pi/3)')
    p.add_argument('--compare-linear', action='store_true',
                   help='also compute (and plot) the linear response')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.add_argument('--plot', metavar='PNG', help='lean, steer, yaw, speed and ground track')
    p.set_defaults(func=cmd_simulate)


def _pairs(items, what):
    from ..cli import _InputError
    out = {}
    for item in items or []:
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise _InputError(f'expected {what}=VALUE, got {item!r}')
        out[name.strip()] = value.strip()
    return out


def cmd_simulate(args) -> int:
    """Run ``simulate``."""
    from ..cli import _InputError, _json, _parameters, _RunError
    p = _parameters(args)
    try:
        initial = {k: float(v) for k, v in _pairs(args.initial, 'STATE').items()}
        inputs = {k: parse_input(k, v) for k, v in _pairs(args.input, 'NAME').items()}
        if not (math.isfinite(args.speed) and math.isfinite(args.duration)
                and math.isfinite(args.dt) and args.duration > 0 and args.dt > 0):
            raise ValueError('speed, duration and dt must be finite (duration, dt > 0)')
        controller = None
        if args.speed_command is not None:
            gains = (SpeedController.k_p, SpeedController.k_i)
            if args.gains:
                gains = tuple(float(x) for x in args.gains.split(','))
                if len(gains) != 2:
                    raise ValueError('--gains takes KP,KI')
            controller = SpeedController(args.speed_command, *gains)
        model = LinearizedModel(p) if args.model == 'linear' or args.compare_linear else None
        if args.model == 'linear':
            if inputs or controller:
                raise ValueError('the linear model here takes no inputs (initial states only)')
            times = np.arange(int(math.floor(args.duration / args.dt + 1e-9)) + 1) * args.dt
            out = {'speed': args.speed, 'model': 'linear', 'time': times,
                   'states': linear_response(model, args.speed, times, initial),
                   'inputs': {name: np.zeros(len(times)) for name in _INPUTS}}
        else:
            r = simulate_nonlinear(p, args.speed, args.duration, args.dt, initial=initial,
                                   inputs=inputs, controller=controller, drive=args.drive,
                                   fall_lean=args.fall_lean)
            out = {'speed': r.speed, 'model': 'nonlinear', 'time': r.time,
                   'states': r.states, 'inputs': r.inputs, 'coordinates': r.coordinates,
                   'forward_speed': r.forward_speed, 'energy': r.energy,
                   'contacts': r.contacts, 'normal_forces': r.normal_forces,
                   'residuals': r.residuals, 'fall': r.fall}
        if args.compare_linear:
            out['linear'] = {'states': linear_response(model, args.speed, out['time'],
                                                       initial)}
    except (ValueError, ConstraintError) as exc:
        raise _InputError(str(exc)) from None
    if args.plot:
        from .. import plotting_simulation as plots
        try:
            plots.plot_simulation(out, args.plot)
        except plots.PlottingError as exc:
            raise _RunError(str(exc)) from None
        except OSError as exc:
            raise _RunError(f'cannot write the plot: {exc.strerror or exc}') from None
    if args.format == 'json':
        sys.stdout.write(_json(_lists(dict(out, units=dict(_UNITS)))))
    elif args.format == 'csv':
        sys.stdout.write(_csv(out))
    else:
        _text(out)
    return 0


def _lists(obj):
    if isinstance(obj, dict):
        return {k: _lists(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def _columns(out):
    cols = {'time': out['time']}
    cols.update(out['states'])
    cols.update({f'coordinates.{k}': v for k, v in out.get('coordinates', {}).items()})
    for group in ('contacts', 'inputs'):
        cols.update(out.get(group, {}))
    for key in ('forward_speed', 'energy'):
        if key in out:
            cols[key] = out[key]
    for k, v in out.get('linear', {}).get('states', {}).items():
        cols[f'linear.{k}'] = v
    return cols


def _csv(out) -> str:
    cols = _columns(out)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(list(cols))
    for i in range(len(out['time'])):
        w.writerow([repr(float(v[i])) for v in cols.values()])
    if out.get('fall'):
        buf.write(f'# {out["fall"]}\n')
    return buf.getvalue()


def _text(out) -> None:
    t = out['time']
    s = out['states']
    print(f'{out["model"]} model, v = {out["speed"]:g} m/s, {t[-1]:g} s '
          f'({len(t)} samples)')
    print(f'{"t [s]":>8}{"phi_b":>12}{"delta":>12}{"psi_b":>12}'
          + (f'{"speed":>10}' if 'forward_speed' in out else ''))
    stride = max(1, len(t) // 20)
    for i in list(range(0, len(t), stride)) + ([len(t) - 1] if (len(t) - 1) % stride else []):
        line = f'{t[i]:>8.3f}{s["phi_b"][i]:>12.6f}{s["delta"][i]:>12.6f}{s["psi_b"][i]:>12.6f}'
        if 'forward_speed' in out:
            line += f'{out["forward_speed"][i]:>10.4f}'
        print(line)
    if out.get('fall'):
        print(out['fall'])
