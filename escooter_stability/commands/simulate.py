"""
``escooter-stability simulate``: time responses to initial conditions and torques.

``simulate --model linear --speed V --duration T --dt DT [--initial NAME=VALUE ...]
[--input NAME=KIND:A[@T0] ...] [--format text|json|csv] [--plot FILE]``

* ``--initial`` takes the state names of ``LinearizedModel.states`` (``phi_b``,
  ``delta``, ``omega_phi``, ``omega_delta``, ``psi_b``, ...), SI units;
* ``--input`` takes ``lean_torque`` or ``steer_torque`` and ``step:A`` (N m from
  t = 0, or from T0 with ``step:A@T0``), ``impulse:A[@T0]`` (N m s) or
  ``samples:FILE`` (one value per output time, N m, linear in between).

JSON: {"speed", "model": "linear", "time": [...], "states": {"<name>": [...]},
"inputs": {"lean_torque": [...], "steer_torque": [...]}, "units"}.  CSV: a header
``time [s]``, the state names, the input names, then one row per time.

The simulators are looked up by ``--model`` in :data:`SIMULATORS`; each takes the
parsed arguments and returns an object with ``as_dict()``, ``time``, ``states``,
``state_names``, ``inputs`` and ``input_names`` (:class:`~..analysis.LinearResponse`).
"""

from __future__ import annotations

import csv
import io
import math
import sys
from typing import Callable, Dict

import numpy as np

from .. import cli
from ..analysis import Impulse, MAX_TIMES, simulate_linear, Step

__all__ = ['SIMULATORS', 'parse_initial', 'parse_input', 'register', 'time_grid']


def time_grid(duration: float, dt: float) -> np.ndarray:
    """Return 0, dt, 2 dt, ..., duration (duration always included), s."""
    if not (math.isfinite(duration) and math.isfinite(dt)):
        raise cli._InputError('--duration and --dt must be finite')
    if not duration > 0 or not dt > 0:
        raise cli._InputError(f'--duration and --dt must be positive, got {duration:g} '
                              f'and {dt:g}')
    n = int(math.floor(duration / dt + 1e-9))
    if n + 2 > MAX_TIMES:
        raise cli._InputError(f'too many time steps ({n + 1}, at most {MAX_TIMES - 1}); '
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
            raise cli._InputError(f'--initial expects NAME=VALUE, got {item!r}')
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise cli._InputError(f'--initial {name.strip()}: expected a number, got '
                                  f'{value!r}') from None
    return out


def parse_input(item: str, times: np.ndarray):
    """Parse 'NAME=step:A[@T0]', 'NAME=impulse:A[@T0]' or 'NAME=samples:FILE'."""
    name, sep, spec = item.partition('=')
    kind, colon, rest = spec.partition(':')
    kind = kind.strip()
    if not sep or not name.strip() or not colon or \
            kind not in ('step', 'impulse', 'samples'):
        raise cli._InputError(f'--input expects NAME=step:A[@T0], NAME=impulse:A[@T0] or '
                              f'NAME=samples:FILE, got {item!r}')
    name = name.strip()
    if kind == 'samples':
        try:
            values = np.loadtxt(rest.strip(), dtype=float, ndmin=1, delimiter=',')
        except (OSError, ValueError) as exc:
            raise cli._InputError(f'--input {name}: cannot read samples from '
                                  f'{rest.strip()!r}: {exc}') from None
        if values.shape != times.shape:
            raise cli._InputError(f'--input {name}: {values.size} samples for '
                                  f'{times.size} times (one value per line per time)')
        return name, values
    amplitude, _, start = rest.partition('@')
    try:
        a = float(amplitude)
        t0 = float(start) if start.strip() else 0.0
    except ValueError:
        raise cli._InputError(f'--input {name}: expected numbers in {spec!r}') from None
    return name, (Step(a, t0) if kind == 'step' else Impulse(a, t0))


def _linear(args):
    """Simulate the linear model X' = J X + G u (exact)."""
    model = cli._model(args)
    times = time_grid(args.duration, args.dt)
    inputs = {}
    for item in args.input or ():
        name, spec = parse_input(item, times)
        if name in inputs:
            raise cli._InputError(f'--input {name} given twice')
        inputs[name] = spec
    return simulate_linear(model, args.speed, times, initial=parse_initial(args.initial),
                           inputs=inputs)


#: Simulators by the name given to ``--model``.
SIMULATORS: Dict[str, Callable] = {'linear': _linear}


def _csv(response) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(['time [s]'] + list(response.state_names) + list(response.input_names))
    for k, t in enumerate(response.time):
        w.writerow([repr(float(t))] + [repr(float(x)) for x in response.states[k]]
                   + [repr(float(u)) for u in response.inputs[k]])
    return buf.getvalue()


def cmd_simulate(args) -> int:
    """Run the simulator of ``--model`` and write its result."""
    if not math.isfinite(args.speed):
        raise cli._InputError(f'speed must be finite, got {args.speed}')
    response = SIMULATORS[args.model](args)
    if args.plot:
        cli._plot('plot_response', response, args.plot, module='plotting_insight',
                  title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if args.format == 'json':
        sys.stdout.write(cli._json(response.as_dict()))
    elif args.format == 'csv':
        sys.stdout.write(_csv(response))
    else:
        print(f'{args.model} model, v = {response.speed:g} m/s, {len(response.time)} '
              f'times, 0-{response.time[-1]:g} s')
        for name in ('phi_b', 'delta', 'psi_b', 'omega_phi', 'omega_delta'):
            x = response.states[:, response.state_names.index(name)]
            print(f'  {name:<12} final {x[-1]: .6g}, max |.| {np.max(np.abs(x)):.6g}')
    return 0


def register(sub, common) -> None:
    """Add the ``simulate`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('simulate', parents=[common],
                       help='time response to initial conditions and lean/steer torques')
    p.add_argument('--model', choices=sorted(SIMULATORS), default='linear',
                   help='which equations to integrate (default: linear, exact)')
    p.add_argument('--speed', type=float, required=True, help='forward speed in m/s')
    p.add_argument('--duration', type=float, default=5.0, help='end time in s (default 5)')
    p.add_argument('--dt', type=float, default=0.01, help='output step in s (default 0.01)')
    p.add_argument('--initial', action='append', metavar='STATE=VALUE',
                   help='initial value of a state (phi_b, omega_phi, delta, ...); '
                   'repeatable')
    p.add_argument('--input', action='append', metavar='NAME=KIND:A[@T0]',
                   help='lean_torque or steer_torque: step:A, impulse:A or samples:FILE; '
                   'repeatable')
    p.add_argument('--plot', metavar='PNG', help='plot lean, steer, yaw and the inputs')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_simulate)
