"""
Periodic motion on the command line: ``slalom`` and ``limit-cycle`` (issue 22).

* ``slalom --speed V --steer-torque sine:AMPLITUDE:FREQUENCY [--lean-torque
  sine:A:F]``: the forced periodic orbit (the speed held by the ideal motor) and its
  Floquet multipliers.  JSON: {"speed", "period", "initial_state", "amplitudes"
  {lean, steer, yaw, lateral}, "drift", "multipliers": [[re, im], ...], "moduli",
  "trivial": [null or what makes it trivial, per multiplier], "exponents": [[re, im],
  ...] (ln mu / T), "is_stable", "residual", "closure", "iterations", "units"}.
* ``limit-cycle --from weave [--amplitudes A1,A2,...]``: the branch of weave limit
  cycles from the Hopf point, followed in the lean amplitude; JSON {"hopf": {"speed",
  "period"}, "orbits": [...], "curvature" (dv/d(A^2)), "exponent" (of A ~ |v -
  v_H|^p), "criticality" ('subcritical' | 'supercritical'), "units"}; ``--csv FILE``
  writes one row per orbit.
"""

from __future__ import annotations

import csv
import io
import math
import sys

from . import common
from ..simulation.periodic import (hopf_fit, hopf_point, limit_cycle_branch,
                                   PeriodicError, Shooter, sine)

__all__ = ['parse_sine', 'register']


def parse_sine(option: str, text: str):
    """Parse 'sine:AMPLITUDE:FREQUENCY' (N m, Hz) into (amplitude, frequency)."""
    parts = text.split(':')
    try:
        if len(parts) != 3 or parts[0] != 'sine':
            raise ValueError
        a, f = float(parts[1]), float(parts[2])
    except ValueError:
        raise common.InputError(f'{option} expects sine:AMPLITUDE:FREQUENCY (N m, Hz), '
                                f'got {text!r}') from None
    if not (math.isfinite(a) and math.isfinite(f) and f > 0):
        raise common.InputError(f'{option}: the amplitude must be finite and the '
                                f'frequency > 0, got {text!r}')
    return a, f


def _forcing(args):
    inputs, frequencies = {}, set()
    for option, name, text in (('--steer-torque', 'steer_torque', args.steer_torque),
                               ('--lean-torque', 'lean_torque', args.lean_torque)):
        if text:
            a, f = parse_sine(option, text)
            inputs[name] = sine(a, f)
            frequencies.add(f)
    if not inputs:
        raise common.InputError('slalom needs --steer-torque or --lean-torque')
    if len(frequencies) > 1:
        raise common.InputError('--steer-torque and --lean-torque need the same frequency '
                                '(one period)')
    return inputs, 1.0 / frequencies.pop()


def cmd_slalom(args) -> int:
    """Solve the forced orbit and write it."""
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise common.InputError(f'--speed must be > 0, got {args.speed:g}')
    inputs, period = _forcing(args)
    try:
        orbit = Shooter(common.parameter_set(args), args.speed, inputs=inputs).forced(period)
    except PeriodicError as err:
        raise common.RunError(f'slalom: {err}') from None
    doc = orbit.as_dict()
    if args.format == 'json':
        sys.stdout.write(common.to_json(doc))
        return 0
    print(f'slalom at v = {orbit.speed:g} m/s, period {orbit.period:g} s: '
          f'{"stable" if orbit.is_stable else "unstable"} (residual {orbit.residual:.1e})')
    print('  amplitudes: ' + ', '.join(f'{k} {v:.6g}' for k, v in orbit.amplitudes.items()))
    for mu, trivial, e in zip(orbit.multipliers, orbit.trivial, orbit.exponents):
        label = f' (trivial: {trivial})' if trivial else ''
        print(f'  mu = {mu.real: .6g} {mu.imag:+.6g}i, |mu| = {abs(mu):.6g}, '
              f'ln(mu)/T = {e.real:.6g} {e.imag:+.6g}i{label}')
    return 0


def _amplitudes(text: str):
    try:
        values = [float(x) for x in text.split(',')]
    except ValueError:
        values = []
    if len(values) < 2 or not all(math.isfinite(a) and 0 < a < 1 for a in values) or \
            sorted(values) != values:
        raise common.InputError(f'--amplitudes takes two or more increasing lean '
                                f'amplitudes in (0, 1) rad, got {text!r}')
    return values


def cmd_limit_cycle(args) -> int:
    """Follow the weave limit cycles from the Hopf point and name the bifurcation."""
    amplitudes = _amplitudes(args.amplitudes)
    params = common.parameter_set(args)
    try:
        hopf = hopf_point(params, args.source)
    except ValueError as err:
        raise common.InputError(str(err)) from None
    try:
        orbits = limit_cycle_branch(params, amplitudes, hopf)
    except PeriodicError as err:
        raise common.RunError(f'limit-cycle: {err}') from None
    curvature, exponent = hopf_fit(orbits, hopf.speed)
    doc = {'hopf': {'speed': hopf.speed, 'period': 2 * math.pi / hopf.omega},
           'orbits': [o.as_dict() for o in orbits], 'curvature': curvature,
           'exponent': exponent,
           'criticality': 'subcritical' if curvature > 0 else 'supercritical',
           'units': {'speed': 'm/s', 'period': 's', 'curvature': 'm/s per rad^2'}}
    if args.csv:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator='\n')
        w.writerow(['lean_amplitude [rad]', 'speed [m/s]', 'period [s]',
                    'steer_amplitude [rad]', 'max_modulus', 'is_stable'])
        for o in orbits:
            w.writerow([o.initial_state['phi_b'], o.speed, o.period, o.amplitudes['steer'],
                        max(abs(m) for m in o.nontrivial()), o.is_stable])
        common.write(args.csv, buf.getvalue())
    if args.format == 'json':
        sys.stdout.write(common.to_json(doc))
        return 0
    print(f'Hopf point (weave): v_H = {hopf.speed:.6f} m/s, 2 pi / omega = '
          f'{2 * math.pi / hopf.omega:.6f} s')
    for o in orbits:
        print(f'  A = {o.initial_state["phi_b"]:.4g} rad: v = {o.speed:.6f} m/s, '
              f'T = {o.period:.6f} s, {"stable" if o.is_stable else "unstable"}')
    print(f'{doc["criticality"]}: dv/d(A^2) = {curvature:.4g} m/s/rad^2, A ~ |v - v_H|^'
          f'{exponent:.3f}')
    return 0


def register(sub, shared) -> None:
    """Add the ``slalom`` and ``limit-cycle`` subcommands."""
    p = sub.add_parser('slalom', parents=[shared],
                       help='forced periodic orbit (sinusoidal torque) with its Floquet '
                       'multipliers; speed held by the ideal motor')
    p.add_argument('--speed', type=float, required=True, help='forward speed in m/s')
    p.add_argument('--steer-torque', metavar='sine:A:F', help='steer torque A (N m) at F Hz')
    p.add_argument('--lean-torque', metavar='sine:A:F', help='lean torque A (N m) at F Hz')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_slalom)

    p = sub.add_parser('limit-cycle', parents=[shared],
                       help='weave limit cycles from the Hopf point: period, amplitude, '
                       'stability, sub- or supercritical')
    p.add_argument('--from', dest='source', choices=('weave', 'capsize'), default='weave',
                   help='the mode whose crossing starts the branch (weave; capsize is '
                   'real, no Hopf point)')
    p.add_argument('--amplitudes', default='0.005,0.01,0.02',
                   help='increasing lean amplitudes A1,A2,... in rad')
    p.add_argument('--csv', metavar='FILE', help='write the branch as CSV')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_limit_cycle)
