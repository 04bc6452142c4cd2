"""
``escooter-stability fall-risk``: how hard a push the scooter survives, per speed.

``fall-risk --speeds V0:V1:DV (--kick omega_phi|omega_delta | --impulse
lean_torque|steer_torque=DURATION) [--horizon T] [--speed-hold free|pi]
[--method critical|probability] [--step S] [--max A] [--tolerance TOL]
[--samples N] [--sigma S] [--seed K] [--engine compiled|scipy] [--format text|json]``

``critical``: per speed and sign the smallest amplitude (rad/s of the kick, or N m of
the torque pulse of DURATION s) whose run falls within the horizon: scanned upward in
steps of ``--step`` up to ``--max``, then the first recovering-falling pair bisected to
``--tolerance`` (the falling set need not be an interval; see
:mod:`~..simulation.fall_risk`).  ``probability``: the fall fraction of ``--samples``
amplitudes ~ sign * |N(0, sigma^2)| (seeded) with Wilson's 95 % interval.
JSON: {"speeds", "disturbance", "unit", "horizon", "speed_hold", "method", "search",
"results": [{"speed", "sign", "critical", "bracket", "runs", "reason"}] or
[{"speed", "probability", "interval", "falls", "samples"}]}.
"""

from __future__ import annotations

import math
import sys

from . import common
from ..simulation import ConstraintError, ENGINES, NonlinearEquations
from ..simulation import fall_risk as fr

__all__ = ['cmd_fall_risk', 'register']

_KICKS = ('omega_phi', 'omega_delta')
_PULSES = ('lean_torque', 'steer_torque')


def _disturbance(args):
    """Return (name, pulse duration, unit) of --kick / --impulse."""
    if (args.kick is None) == (args.impulse is None):
        raise common.InputError('give one disturbance: --kick omega_phi|omega_delta or '
                                '--impulse lean_torque|steer_torque=DURATION')
    if args.kick is not None:
        if args.kick not in _KICKS:
            raise common.InputError(f'unknown disturbance --kick {args.kick!r}; known: '
                                    f'{", ".join(_KICKS)}')
        return args.kick, 0.0, 'rad/s'
    name, sep, value = args.impulse.partition('=')
    if name.strip() not in _PULSES or not sep:
        raise common.InputError(f'unknown disturbance --impulse {args.impulse!r}; expected '
                                f'{"|".join(_PULSES)}=DURATION')
    try:
        duration = float(value)
    except ValueError:
        duration = math.nan
    if not (math.isfinite(duration) and duration > 0):
        raise common.InputError(f'--impulse {name.strip()}: the duration must be a number '
                                f'> 0 s, got {value!r}')
    return name.strip(), duration, 'N m'


def _check(args):
    if not (math.isfinite(args.horizon) and args.horizon > 0):
        raise common.InputError(f'--horizon must be > 0 s, got {args.horizon:g}')
    if args.speed_hold == 'ideal':
        raise common.InputError('--speed-hold ideal needs the ideal motor of issue 22, '
                                'not in this version; use free or pi')
    for flag, value in (('--step', args.step), ('--max', args.max),
                        ('--tolerance', args.tolerance), ('--sigma', args.sigma)):
        if not (math.isfinite(value) and value > 0):
            raise common.InputError(f'{flag} must be > 0, got {value:g}')
    if args.samples < 1:
        raise common.InputError(f'--samples must be >= 1, got {args.samples}')


def cmd_fall_risk(args) -> int:
    """Compute the fall-risk map and write it."""
    name, duration, unit = _disturbance(args)
    _check(args)
    speeds = common.parse_speeds(args.speeds)
    if len(speeds) == 0:
        raise common.InputError(f'--speeds {args.speeds!r} is empty')
    params = common.parameter_set(args)
    eq = NonlinearEquations(params)
    results = []
    for v in speeds:
        def fell(a, v=float(v)):
            try:
                return fr.falls(params, v, name, a, args.horizon, args.speed_hold,
                                duration=duration, engine=args.engine, equations=eq,
                                fall_lean=args.fall_lean)
            except ConstraintError as exc:
                return f'lost contact at the start: {exc}'
        if args.method == 'critical':
            for sign in (1.0, -1.0):
                c = fr.critical_amplitude(fell, sign, args.step, args.max, args.tolerance)
                results.append({'speed': float(v), 'sign': int(sign), 'critical': c.amplitude,
                                'bracket': list(c.bracket), 'runs': c.runs,
                                'reason': c.reason})
                if not args.quiet:
                    print(f'v = {v:g} m/s, {"+-"[sign < 0]}: critical {c.amplitude} {unit} '
                          f'({c.runs} runs)', file=sys.stderr)
        else:
            p = fr.fall_probability(fell, args.samples, args.sigma, args.seed)
            results.append({'speed': float(v), **{k: p[k] for k in (
                'probability', 'interval', 'falls', 'samples')}})
    search = (f'scan upward in steps of {args.step:g} {unit} up to {args.max:g}, then '
              f'bisection of the first recovering-falling pair to {args.tolerance:g}; a '
              'falling window narrower than the step below the first falling scan point '
              'can be missed' if args.method == 'critical' else
              f'amplitudes ~ sign * |N(0, {args.sigma:g}^2)| {unit}, random sign, '
              f'numpy default_rng({args.seed}); Wilson 95 % interval')
    doc = {'speeds': [float(v) for v in speeds], 'disturbance': name, 'unit': unit,
           'pulse_duration': duration or None, 'horizon': args.horizon,
           'speed_hold': args.speed_hold, 'fall_lean': args.fall_lean,
           'method': args.method, 'search': search, 'results': results}
    if args.format == 'json':
        sys.stdout.write(common.to_json(doc))
        return 0
    print(f'fall risk of {name} within {args.horizon:g} s, speed hold {args.speed_hold} '
          f'({search})')
    for r in results:
        if args.method == 'critical':
            value = ('none up to the max' if r['critical'] is None
                     else f'{r["critical"]:.6g} {unit}')
            print(f'  v = {r["speed"]:6.3f} m/s  {"+" if r["sign"] > 0 else "-"}  '
                  f'smallest falling {value}')
        else:
            lo, hi = r['interval']
            print(f'  v = {r["speed"]:6.3f} m/s  P(fall) = {r["probability"]:.3f} '
                  f'[{lo:.3f}, {hi:.3f}] ({r["falls"]}/{r["samples"]})')
    return 0


def register(sub, shared) -> None:
    """Add the ``fall-risk`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('fall-risk', parents=[shared],
                       help='smallest kick that makes the nonlinear model fall, or the fall '
                       'probability, per speed')
    p.add_argument('--speeds', required=True, metavar='V0:V1:DV', help='speed grid, m/s')
    p.add_argument('--kick', metavar='omega_phi|omega_delta',
                   help='lean- or steer-rate kick at t = 0 (rad/s)')
    p.add_argument('--impulse', metavar='lean_torque|steer_torque=DURATION',
                   help='rectangular torque pulse of DURATION s from t = 0 (N m)')
    p.add_argument('--horizon', type=float, default=10.0, help='s (default 10)')
    p.add_argument('--speed-hold', choices=('free', 'pi', 'ideal'), default='free',
                   help='hub motor: free (no torque, default here), pi (the PI controller '
                   'of simulate --speed-command at the starting speed); ideal: issue 22')
    p.add_argument('--method', choices=('critical', 'probability'), default='critical')
    p.add_argument('--step', type=float, default=0.25, help='critical: scan step (0.25)')
    p.add_argument('--max', type=float, default=5.0, help='critical: largest amplitude (5)')
    p.add_argument('--tolerance', type=float, default=1e-3,
                   help='critical: width of the final bracket (1e-3)')
    p.add_argument('--samples', type=int, default=100, help='probability: runs (100)')
    p.add_argument('--sigma', type=float, default=1.0,
                   help='probability: scale of |N(0, sigma^2)| (1)')
    p.add_argument('--seed', type=int, default=0, help='probability: seed (0)')
    p.add_argument('--fall-lean', type=float, default=math.pi / 3,
                   help='|lean| in rad counted as a fall (pi/3)')
    p.add_argument('--engine', choices=sorted(ENGINES), default='compiled')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_fall_risk)
