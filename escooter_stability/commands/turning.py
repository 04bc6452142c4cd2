"""
Steady turns on the command line: ``turn``, ``turn-map`` and ``hands-free``.

* ``turn --speed V --radius R [--format json]``: the steady turn of the rear contact at
  V (m/s) on the signed radius R (m; R > 0 turns left, x forward, y left, z up).
  JSON: {"speed", "radius", "lean", "steer", "pitch", "steer_torque", "yaw_rate",
  "eigenvalues": [[re, im], ...] (physical), "modes": [name per eigenvalue],
  "trivial": [[re, im]] (the zero of the family of turns), "margin", "is_stable",
  "units"}; lean > 0 is to the right (the model's phi_b), steer > 0 to the left.
  With tyres (``tyres.model`` linear or magic-formula) also "slip_angles" and
  "lateral_forces" {"rear", "front"} (rad, N; alpha > 0 slips to the wheel's left) and
  "motor_torque" (N m, the hub motor's torque that holds the speed).
* ``turn-map --speeds A:B[:STEP] --radii R1,R2,... | START:STOP:COUNT``: the stable
  region over (v, R) as a plot (``--plot``), a CSV (``--csv``) and JSON (``--format
  json``: {"speeds", "radii", "lean", "steer", "steer_torque", "margin" (rows per
  speed, null where no turn), "is_stable", "errors", "units"}).
* ``hands-free``: the branch of turns with T_delta = 0 leaving straight running at the
  capsize speed, as a plot, a CSV and JSON ({"capsize_speed", "speed", "curvature",
  "radius", "lean", "steer", "margin", "is_stable", "stable_speed_ranges", "stop",
  "units"}).
"""

from __future__ import annotations

import csv
import io
import math
import sys

import numpy as np

from . import common
from ..turning import hands_free_branch, TurnError, TurnSolver
from ..turning.maps import turn_map

__all__ = ['register']

_UNITS = {'speed': 'm/s', 'radius': 'm', 'lean': 'rad', 'steer': 'rad', 'pitch': 'rad',
          'steer_torque': 'N m', 'yaw_rate': 'rad/s', 'eigenvalues': '1/s',
          'margin': '1/s'}
_TYRE_UNITS = {'slip_angles': 'rad', 'lateral_forces': 'N', 'motor_torque': 'N m'}


def _solver(args):
    try:
        return TurnSolver(common.parameter_set(args))
    except TurnError as err:
        raise common.InputError(str(err)) from None


def turn_dict(turn):
    """Return the JSON object of a :class:`SteadyTurn`."""
    doc = {'speed': turn.speed, 'radius': turn.radius, 'lean': turn.lean,
           'steer': turn.steer, 'pitch': turn.pitch, 'steer_torque': turn.steer_torque,
           'yaw_rate': turn.yaw_rate,
           'eigenvalues': [common.pair(z) for z in turn.eigenvalues],
           'modes': list(turn.modes), 'trivial': [common.pair(z) for z in turn.trivial],
           'margin': turn.margin, 'is_stable': turn.is_stable, 'units': dict(_UNITS)}
    if turn.slip_angles is not None:
        doc['slip_angles'] = dict(zip(('rear', 'front'), turn.slip_angles))
        doc['lateral_forces'] = dict(zip(('rear', 'front'), turn.lateral_forces))
        doc['motor_torque'] = turn.motor_torque
        doc['units'].update(_TYRE_UNITS)
    return doc


def check_turn_input(speed: float, radius: float) -> None:
    """Refuse a speed or radius that gives no physical turn, with the reason."""
    if not math.isfinite(speed):
        raise common.InputError(f'--speed: speed must be finite, got {speed:g}')
    if speed <= 0:
        raise common.InputError(f'--speed must be a speed > 0 m/s (a steady turn needs '
                                f'forward motion), got {speed:g}')
    if not math.isfinite(radius) or radius == 0:
        raise common.InputError(f'--radius: radius must be nonzero (> 0 turns left) and '
                                f'finite, got {radius:g}')


def cmd_turn(args) -> int:
    """Print (or write as JSON) the steady turn at --speed, --radius."""
    check_turn_input(args.speed, args.radius)
    solver = _solver(args)
    try:
        turn = solver.turn(args.speed, radius=args.radius)
    except TurnError as err:
        raise common.InputError(str(err)) from None
    if args.format == 'json':
        sys.stdout.write(common.to_json(turn_dict(turn)))
        return 0
    side = 'left' if turn.curvature > 0 else 'right'
    print(f'v = {turn.speed:g} m/s, R = {turn.radius:g} m ({side} turn), yaw rate '
          f'{turn.yaw_rate:.6g} rad/s')
    print(f'lean {turn.lean:.6g} rad ({math.degrees(turn.lean):.2f} deg, > 0 right), '
          f'steer {turn.steer:.6g} rad ({math.degrees(turn.steer):.2f} deg, > 0 left), '
          f'pitch {turn.pitch:.6g} rad')
    print(f'steer torque {turn.steer_torque:.6g} N m; margin {turn.margin:.6g} 1/s, '
          f'{"stable" if turn.is_stable else "unstable"}')
    if turn.slip_angles is not None:
        (a_r, a_f), (f_r, f_f) = turn.slip_angles, turn.lateral_forces
        print(f'slip angles {a_r:.6g}, {a_f:.6g} rad (rear, front; > 0 to the left), lateral '
              f'forces {f_r:.6g}, {f_f:.6g} N, motor torque {turn.motor_torque:.6g} N m')
    print(f'{"mode":<18}{"Re [1/s]":>16}{"Im [1/s]":>16}')
    for z, m in zip(turn.eigenvalues, turn.modes):
        print(f'{m:<18}{z.real:>16.8f}{z.imag:>16.8f}')
    return 0


def parse_radii(text: str) -> np.ndarray:
    """Parse R1,R2,... or START:STOP:COUNT (m, signed, nonzero)."""
    try:
        if ':' in text:
            start, stop, count = text.split(':')
            values = np.linspace(float(start), float(stop), int(count))
        else:
            values = np.array([float(x) for x in text.split(',')])
    except ValueError:
        raise common.InputError(f'--radii: expected R1,R2,... or START:STOP:COUNT, got '
                                f'{text!r}') from None
    if not values.size or not np.all(np.isfinite(values)) or np.any(values == 0):
        raise common.InputError('--radii: radii must be finite and nonzero')
    return values


def _grid(a):
    """Return an array as nested lists with NaN as None (JSON has no NaN)."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isnan(a), None, a).tolist()


def _csv(header, rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def cmd_turn_map(args) -> int:
    """Compute the (v, R) map of steady turns; plot and CSV."""
    speeds = common.parse_speeds(args.speeds)
    radii = parse_radii(args.radii)
    solver = _solver(args)
    m = turn_map(None, speeds, radii, solver=solver,
                 progress=common.Progress('turn-map', args.quiet))
    rows = []
    for i, v in enumerate(m.speeds):
        for j, r in enumerate(m.radii):
            rows.append([repr(float(v)), repr(float(r))] + [
                repr(float(a[i, j])) for a in (m.lean, m.steer, m.steer_torque, m.margin)]
                + [str(bool(m.is_stable[i, j])).lower(), m.errors[i][j]])
    if args.csv:
        common.write(args.csv, _csv(['speed [m/s]', 'radius [m]', 'lean [rad]', 'steer [rad]',
                                     'steer_torque [N m]', 'margin [1/s]', 'is_stable',
                                     'error'], rows))
    if args.plot:
        from ..plotting.turning import plot_turn_map
        common.plot(plot_turn_map, m, args.plot,
                    title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if args.format == 'json':
        sys.stdout.write(common.to_json({
            'speeds': m.speeds.tolist(), 'radii': m.radii.tolist(),
            **{name: _grid(getattr(m, name))
               for name in ('lean', 'steer', 'steer_torque', 'margin')},
            'is_stable': np.asarray(m.is_stable).tolist(), 'errors': m.errors,
            'units': {k: _UNITS[k] for k in ('speed', 'radius', 'lean', 'steer',
                                             'steer_torque', 'margin')}}))
        return 0
    stable = int(np.count_nonzero(m.is_stable))
    missing = int(np.count_nonzero(np.isnan(m.margin)))
    print(f'{m.margin.size} turns: {stable} stable, {m.margin.size - stable - missing} '
          f'unstable, {missing} without a steady turn')
    return 0


def cmd_hands_free(args) -> int:
    """Trace the hands-free branch; plot and CSV."""
    solver = _solver(args)
    try:
        b = hands_free_branch(None, v_max=args.v_max, step=args.step,
                              max_points=args.max_points, solver=solver,
                              progress=common.Progress('hands-free', args.quiet,
                                                       unit=' points', always=False))
    except TurnError as err:
        raise common.InputError(str(err)) from None
    if args.csv:
        rows = [[repr(float(x)) for x in (v, k, r, lean, steer, mg)] + [
            str(bool(s)).lower()] for v, k, r, lean, steer, mg, s in zip(
            b.speed, b.curvature, b.radius, b.lean, b.steer, b.margin, b.is_stable)]
        common.write(args.csv, _csv(['speed [m/s]', 'curvature [1/m]', 'radius [m]',
                                     'lean [rad]', 'steer [rad]', 'margin [1/s]',
                                     'is_stable'], rows))
    if args.plot:
        from ..plotting.turning import plot_hands_free
        common.plot(plot_hands_free, b, args.plot,
                    title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if not len(b.speed):
        raise common.InputError(f'no hands-free turn found from the capsize speed '
                                f'{b.capsize_speed:.6f} m/s: {b.stop}; try a smaller --step')
    if args.format == 'json':
        sys.stdout.write(common.to_json({
            'capsize_speed': b.capsize_speed,
            **{name: _grid(getattr(b, name))
               for name in ('speed', 'curvature', 'radius', 'lean', 'steer', 'margin')},
            'is_stable': np.asarray(b.is_stable).tolist(),
            'stable_speed_ranges': [list(r) for r in b.stable_speed_ranges()],
            'stop': b.stop,
            'units': {'capsize_speed': 'm/s', 'speed': 'm/s', 'curvature': '1/m',
                      'radius': 'm', 'lean': 'rad', 'steer': 'rad', 'margin': '1/s'}}))
        return 0
    ranges = ', '.join(f'{a:.4f}-{c:.4f} m/s' for a, c in b.stable_speed_ranges())
    print(f'leaves straight running at the capsize speed {b.capsize_speed:.6f} m/s; '
          f'{len(b.speed)} points, speeds {b.speed.min():.4f}-{b.speed.max():.4f} m/s; '
          f'stable: {ranges or "nowhere"}; stopped: {b.stop}')
    return 0


def register(sub, shared) -> None:
    """Add the ``turn``, ``turn-map`` and ``hands-free`` subcommands."""
    p = sub.add_parser('turn', parents=[shared],
                       help='steady turn at one speed and radius: lean, steer, torque, '
                       'stability')
    p.add_argument('--speed', type=common.speed_arg, required=True,
                   help='speed of the rear contact point in m/s')
    p.add_argument('--radius', type=float, required=True,
                   help='signed radius of its path in m (> 0 turns left)')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_turn)

    p = sub.add_parser('turn-map', parents=[shared],
                       help='stability of steady turns over speeds x radii (plot, CSV)')
    p.add_argument('--speeds', default='1:10:0.5', help='v_min:v_max[:step] in m/s')
    p.add_argument('--radii', default='2:50:25',
                   help='R1,R2,... or START:STOP:COUNT in m (> 0 turns left)')
    p.add_argument('--plot', metavar='PNG', help='write the map to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write every turn as CSV')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_turn_map)

    p = sub.add_parser('hands-free', parents=[shared],
                       help='hands-free turns (T_delta = 0) from the capsize speed '
                       '(plot, CSV)')
    p.add_argument('--v-max', type=float, default=12.0,
                   help='highest speed in m/s; the capsize speed is sought below it '
                   '(default 12)')
    p.add_argument('--step', type=float, default=0.05,
                   help='arclength step of the continuation in (lean, steer, curvature, '
                   'speed) (default 0.05)')
    p.add_argument('--max-points', type=int, default=400,
                   help='most points of the branch (default 400)')
    p.add_argument('--plot', metavar='PNG', help='write the branch to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write the branch as CSV')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_hands_free)
