"""
The ``escooter-stability`` command line: sweeps, boundaries, studies and design maps.

Every subcommand takes ``--preset NAME`` (default ``seat-exs-es2``) and any number of
``--set name=value`` (the dotted parameter names of :mod:`escooter_stability.parameters`;
values are JSON: ``0.5``, ``true``, ``[13.5, 13.4, 1.0, -0.2]``).  Speeds are in m/s,
eigenvalues in 1/s.  Exit codes: 0 success, 2 bad input (a one-line reason on stderr,
argparse style: unknown parameter, invalid value, empty speed range, ...), 1 when the
work could not be done (an output file that cannot be written, matplotlib missing).

Machine-readable output (``--format json``), stable:

* ``eigenvalues --speed V``: {"speed", "eigenvalues": [[re, im], ...] (all n states),
  "modes": [name per eigenvalue], "trivial": [flag per eigenvalue], "margin",
  "is_stable", "units"};
* ``jacobian --speed V``: {"speed", "states": [n names], "matrix": [n rows of n],
  "inputs": ["lean_torque", "steer_torque"], "input_matrix": [n rows of 2] (G of
  X' = J X + G u), "units"};
* ``boundaries``: {"stable_ranges": [[v_low, v_high], ...] ([] when none), "boundaries":
  [{"speed", "mode", "direction"}, ...], "weave_speed", "capsize_speed", "v_min",
  "v_max", "step", "units"}.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import __version__
from .analysis import (AnalysisError, design_map, eigenvalues, speed_grid, stability,
                       STUDIES, sweep)
from .model import LinearizedModel, ModelError
from .parameters import MODEL_SPECS, ParameterError, preset, PRESETS

__all__ = ['main']

PROG = 'escooter-stability'
_UNITS = {'speed': 'm/s', 'eigenvalues': '1/s', 'margin': '1/s'}


class _InputError(Exception):
    """Bad input: exit code 2."""


class _RunError(Exception):
    """The work could not be done: exit code 1."""


# -- parsing helpers ----------------------------------------------------------------------
def parse_value(text: str) -> Any:
    """Parse a --set value: JSON numbers, true/false and [lists] (also True/False)."""
    text = text.strip()
    aliases = {'True': True, 'False': False, 'inf': math.inf, '-inf': -math.inf,
               'nan': math.nan}
    if text in aliases:
        return aliases[text]
    try:
        return json.loads(text)
    except ValueError:
        raise _InputError(f'invalid value {text!r}: expected a number, true/false or a '
                          'JSON list such as [1.0, 2.0]') from None


def parse_assignments(items: Optional[Sequence[str]]) -> Dict[str, Any]:
    """Turn ['name=value', ...] into {name: value}; string parameters take the text as is."""
    strings = {spec.name for spec in MODEL_SPECS if spec.kind == 'string'}
    out: Dict[str, Any] = {}
    for item in items or ():
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise _InputError(f'--set expects name=value, got {item!r}')
        name = name.strip()
        text = value.strip()
        out[name] = text if name in strings and not text.startswith('"') else parse_value(value)
    return out


def parse_speeds(text: str) -> np.ndarray:
    """Parse 'v_min:v_max[:step]' (step 0.01 by default) into a speed grid."""
    parts = text.split(':')
    if len(parts) not in (2, 3):
        raise _InputError(f'--speeds expects v_min:v_max[:step], got {text!r}')
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise _InputError(f'--speeds expects numbers, got {text!r}') from None
    if len(values) == 2:
        values.append(0.01)
    return speed_grid(*values)


def parse_axis(text: str):
    """Parse a map axis 'name=start:stop:count' or 'name=v1,v2,...'."""
    name, sep, spec = text.partition('=')
    if not sep or not name.strip() or not spec.strip():
        raise _InputError(f'expected name=start:stop:count or name=v1,v2,..., got {text!r}')
    spec = spec.strip()
    if ':' in spec and not spec.startswith('['):
        parts = spec.split(':')
        if len(parts) != 3:
            raise _InputError(f'expected start:stop:count, got {spec!r}')
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise _InputError(f'expected start:stop:count with an integer count, got '
                              f'{spec!r}') from None
        if count < 1 or count > 1000:
            raise _InputError(f'count must be between 1 and 1000, got {count}')
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise _InputError(f'start and stop must be finite, got {spec!r}')
        return name.strip(), np.linspace(start, stop, count).tolist()
    value = parse_value(spec if spec.startswith('[') else f'[{spec}]')
    if not isinstance(value, list) or not value:
        raise _InputError(f'expected a list of values, got {spec!r}')
    return name.strip(), value


def _parameters(args):
    changes = parse_assignments(args.set)
    return preset(args.preset, **changes)


def _model(args):
    return LinearizedModel(_parameters(args))


# -- progress -----------------------------------------------------------------------------
class _Progress:
    """Progress on stderr: a live counter on a terminal, a few lines otherwise."""

    def __init__(self, label: str, quiet: bool):
        self.label, self.quiet = label, quiet
        self.tty = sys.stderr.isatty()
        self.start = self.last = time.monotonic()
        self.reported = 0

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        if self.tty:
            if now - self.last >= 0.1 or done == total:
                self.last = now
                end = '\n' if done == total else ''
                print(f'\r{self.label}: {done}/{total} ({now - self.start:.1f} s)', end=end,
                      file=sys.stderr, flush=True)
        else:
            quarter = (4 * done) // total
            if quarter > self.reported or done == total:
                self.reported = quarter
                print(f'{self.label}: {done}/{total} ({now - self.start:.1f} s)',
                      file=sys.stderr, flush=True)


# -- output helpers -----------------------------------------------------------------------
def _write(path: str, text: str) -> None:
    try:
        with open(path, 'w', encoding='utf-8', newline='') as f:
            f.write(text)
    except OSError as exc:
        raise _RunError(f'cannot write {path}: {exc.strerror or exc}') from None


def _json(obj) -> str:
    return json.dumps(obj, indent=2, allow_nan=False) + '\n'


def _pair(z) -> List[float]:
    return [float(z.real), float(z.imag)]


def _branch_labels(modes, trivial):
    counts = {m: modes.count(m) for m in modes}
    seen: Dict[str, int] = {}
    labels = []
    for m, t in zip(modes, trivial):
        seen[m] = seen.get(m, 0) + 1
        labels.append(m if counts[m] == 1 else f'{m}_{seen[m]}')
    return labels


def _sweep_csv(sw) -> str:
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    labels = _branch_labels(list(sw.modes), list(sw.trivial))
    phys = [j for j in range(len(sw.modes)) if not sw.trivial[j]]
    header = ['speed [m/s]']
    for j in phys:
        header += [f'{labels[j]} Re [1/s]', f'{labels[j]} Im [1/s]']
    w.writerow(header + ['margin [1/s]'])
    for k, v in enumerate(sw.speeds):
        row = [repr(float(v))]
        for j in phys:
            z = sw.eigenvalues[k, j]
            row += [repr(float(z.real)), repr(float(z.imag))]
        w.writerow(row + [repr(float(sw.margin[k]))])
    return buf.getvalue()


def _sweep_json(sw) -> Dict[str, Any]:
    return {'speeds': sw.speeds.tolist(), 'modes': list(sw.modes),
            'trivial': sw.trivial.tolist(),
            'eigenvalues': np.stack([sw.eigenvalues.real, sw.eigenvalues.imag],
                                    axis=-1).tolist(),
            'margin': sw.margin.tolist(), 'units': dict(_UNITS)}


def _ranges_text(ranges) -> str:
    return ', '.join(f'{a:.6f} < v < {b:.6f}' for a, b in ranges) or 'none'


def _plot(kind, *args, module='plotting', **kwargs):
    import importlib
    from . import plotting
    try:
        return getattr(importlib.import_module(f'.{module}', __package__), kind)(
            *args, **kwargs)
    except plotting.PlottingError as exc:
        raise _RunError(str(exc)) from None
    except OSError as exc:
        raise _RunError(f'cannot write the plot: {exc.strerror or exc}') from None


# -- subcommands --------------------------------------------------------------------------
def cmd_eigenvalues(args) -> int:
    model = _model(args)
    r = eigenvalues(model, args.speed)
    if args.format == 'json':
        sys.stdout.write(_json({
            'speed': r.speed, 'eigenvalues': [_pair(z) for z in r.eigenvalues],
            'modes': list(r.modes), 'trivial': r.trivial.tolist(), 'margin': r.margin,
            'is_stable': r.is_stable, 'units': dict(_UNITS)}))
        return 0
    print(f'v = {r.speed:g} m/s, margin = {r.margin:.6g} 1/s, '
          f'{"stable" if r.is_stable else "unstable"}')
    print(f'{"mode":<18}{"Re [1/s]":>16}{"Im [1/s]":>16}')
    for z, m in zip(r.eigenvalues, r.modes):
        print(f'{m:<18}{z.real:>16.8f}{z.imag:>16.8f}')
    return 0


def cmd_jacobian(args) -> int:
    model = _model(args)
    v = float(args.speed)
    if not math.isfinite(v):
        raise _InputError(f'speed must be finite, got {v}')
    J = model.jacobian(v)
    if args.format == 'json':
        sys.stdout.write(_json({'speed': v, 'states': list(model.states),
                                'matrix': J.tolist(), 'inputs': list(model.inputs),
                                'input_matrix': model.input_matrix().tolist(),
                                'units': {'speed': 'm/s', 'matrix': 'SI, d/dt of each '
                                          'state per unit of each state',
                                          'input_matrix': 'SI, d/dt of each state per '
                                          'N m of each input'}}))
    elif args.format == 'csv':
        w = csv.writer(sys.stdout, lineterminator='\n')
        w.writerow(['state'] + list(model.states))
        for name, row in zip(model.states, J):
            w.writerow([name] + [repr(float(x)) for x in row])
    else:
        print(f'J(v = {v:g} m/s), rows and columns: {", ".join(model.states)}')
        with np.printoptions(linewidth=200, precision=5, suppress=True):
            print(J)
    return 0


def cmd_coefficients(args) -> int:
    model = _model(args)
    ref = model.reference
    M, C1, K0, K2 = model.lean_steer_matrices()
    doc = {
        'coefficients': model.coefficients(),
        'lean_steer': {'M': M.tolist(), 'C1': C1.tolist(), 'K0': K0.tolist(),
                       'K2': K2.tolist()},
        'reference': {'theta_0': ref.theta_0, 'theta_SR0': ref.theta_SR0, 's_0': ref.s_0,
                      'z_0': ref.z_0, 'zeta_R': ref.zeta_R, 'zeta_F': ref.zeta_F,
                      'Lambda_1': ref.multipliers[0], 'Lambda_2': ref.multipliers[1]},
        'units': {'coefficients': 'SI (rho_k, gamma_p of Eqs. 60-68; the v and v^2 '
                  'factors are not included)',
                  'lean_steer': 'Meijaard et al. (2007) Eq. (69) convention: q = (phi, '
                  'delta), lean and steer to the right positive; M kg m^2, C1 kg m, '
                  'K0 kg m, K2 kg', 'reference': 'rad, m, N'},
    }
    if args.format == 'json':
        sys.stdout.write(_json(doc))
        return 0
    for name, value in doc['coefficients'].items():
        print(f'{name:9s} {value: .10g}')
    for name, mat in doc['lean_steer'].items():
        print(f'{name} = {np.array2string(np.array(mat), precision=10)}')
    for name, value in doc['reference'].items():
        print(f'{name:9s} {value: .10g}')
    return 0


def cmd_sweep(args) -> int:
    model = _model(args)
    speeds = parse_speeds(args.speeds)
    if args.plot or args.format == 'text':
        result = stability(model, speeds[0], speeds[-1], _step(args.speeds))
        sw = result.sweep
    else:
        result, sw = None, sweep(model, speeds)
    if args.csv:
        _write(args.csv, _sweep_csv(sw))
    if args.json:
        _write(args.json, _json(_sweep_json(sw)))
    if args.plot:
        _plot('plot_stability', result, args.plot,
              title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    if args.format == 'json':
        sys.stdout.write(_json(_sweep_json(sw)))
    elif args.format == 'csv':
        sys.stdout.write(_sweep_csv(sw))
    else:
        print(f'{len(sw.speeds)} speeds {sw.speeds[0]:g}-{sw.speeds[-1]:g} m/s; modes: '
              f'{", ".join(m for m, t in zip(sw.modes, sw.trivial) if not t)}')
        print(f'self-stable: {_ranges_text(result.stable_ranges)} (m/s)')
    return 0


def _step(text: str) -> float:
    parts = text.split(':')
    return float(parts[2]) if len(parts) == 3 else 0.01


def cmd_boundaries(args) -> int:
    model = _model(args)
    speeds = parse_speeds(args.speeds)
    step = _step(args.speeds)
    result = stability(model, speeds[0], speeds[-1], step)
    if args.plot:
        _plot('plot_stability', result, args.plot,
              title=f'{args.preset} {" ".join(args.set or [])}'.strip())
    doc = result.as_dict()
    doc['step'] = step
    doc['units'] = {'speed': 'm/s'}
    if args.format == 'json':
        sys.stdout.write(_json(doc))
        return 0
    print(f'self-stable: {_ranges_text(result.stable_ranges)} (m/s)')
    for b in result.boundaries:
        print(f'  {b.speed:.9f} m/s  {b.mode:<16} {b.direction}')
    for name, value in (('weave speed', result.weave_speed),
                        ('capsize speed', result.capsize_speed)):
        print(f'{name}: ' + (f'{value:.9f} m/s' if value is not None else 'none'))
    return 0


def cmd_study(args) -> int:
    from .commands import rider_population
    if args.name == rider_population.NAME:  # a map, not sweeps: its own module
        return rider_population.cmd_study(args)
    if args.name not in STUDIES:
        raise _InputError(f"unknown study {args.name!r}; known: {', '.join(STUDIES)}, "
                          f'{rider_population.NAME}')
    speeds = parse_speeds(args.speeds)
    step = _step(args.speeds)
    changes = parse_assignments(args.set)
    preset(args.preset, **changes)  # validate before running
    progress = _Progress(f'study {args.name}', args.quiet)
    study = STUDIES[args.name](speeds[0], speeds[-1], step, base_preset=args.preset,
                               base_changes=changes, progress=progress)
    if args.plot:
        _plot('plot_study', study, args.plot)
    rows = study.summary()
    doc = {'study': study.name, 'title': study.title, 'figures': study.figures,
           'v_min': float(speeds[0]), 'v_max': float(speeds[-1]), 'step': step,
           'curves': rows, 'units': {'speed': 'm/s'}}
    if args.json:
        _write(args.json, _json(doc))
    if args.csv:
        _write(args.csv, _study_csv(study))
    if args.format == 'json':
        sys.stdout.write(_json(doc))
        return 0
    print(f'{study.title} ({study.figures})')
    for row in rows:
        ranges = _ranges_text(row['stable_ranges'])
        print(f'  {row["panel"]} | {row["label"]}: self-stable {ranges}')
    return 0


def _study_csv(study) -> str:
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    curves = [(p, c) for p in study.panels for c in p.curves]
    labels: List[str] = []
    for _, c in curves:
        sw = c.sweep
        for lab, t in zip(_branch_labels(list(sw.modes), list(sw.trivial)), sw.trivial):
            if not t and lab not in labels:
                labels.append(lab)
    header = ['panel', 'scenario', 'speed [m/s]']
    for lab in labels:
        header += [f'{lab} Re [1/s]', f'{lab} Im [1/s]']
    w.writerow(header + ['margin [1/s]'])
    for panel, c in curves:
        sw = c.sweep
        col = {lab: j for j, lab in enumerate(_branch_labels(list(sw.modes),
                                                             list(sw.trivial)))}
        for k, v in enumerate(sw.speeds):
            row = [panel.title, c.label, repr(float(v))]
            for lab in labels:
                if lab in col:
                    z = sw.eigenvalues[k, col[lab]]
                    row += [repr(float(z.real)), repr(float(z.imag))]
                else:
                    row += ['', '']
            w.writerow(row + [repr(float(sw.margin[k]))])
    return buf.getvalue()


def cmd_map(args) -> int:
    name_x, values_x = parse_axis(args.x)
    name_y, values_y = parse_axis(args.y)
    base = _parameters(args)
    speeds = parse_speeds(args.speeds)
    progress = _Progress('map', args.quiet)
    dmap = design_map(base, name_x, values_x, name_y, values_y, speeds[0], speeds[-1],
                      _step(args.speeds), progress=progress)
    if args.plot:
        _plot('plot_design_map', dmap, args.plot)
    if args.json:
        _write(args.json, _json(dmap.as_dict()))
    if args.csv:
        _write(args.csv, _map_csv(dmap))
    if args.format == 'json':
        sys.stdout.write(_json(dmap.as_dict()))
        return 0
    stable = int(np.count_nonzero(dmap.width > 0))
    print(f'{dmap.name_y} x {dmap.name_x}: {len(values_y)} x {len(values_x)} cells, '
          f'{stable} with a self-stable interval in {dmap.v_min:g}-{dmap.v_max:g} m/s, '
          f'{int(np.count_nonzero(~dmap.valid))} invalid')
    if stable:
        i, j = np.unravel_index(int(np.argmax(dmap.width)), dmap.width.shape)
        print(f'widest: {dmap.lower[i, j]:.4f}-{dmap.upper[i, j]:.4f} m/s at '
              f'{dmap.name_x} = {values_x[j]}, {dmap.name_y} = {values_y[i]}')
    return 0


def _map_csv(dmap) -> str:
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow([dmap.name_x, dmap.name_y, 'lower [m/s]', 'upper [m/s]', 'width [m/s]',
                'total_width [m/s]', 'n_ranges', 'valid'])
    for i, y in enumerate(dmap.values_y):
        for j, x in enumerate(dmap.values_x):
            def num(a):
                value = float(a[i, j])
                return '' if math.isnan(value) else repr(value)
            w.writerow([json.dumps(x), json.dumps(y), num(dmap.lower), num(dmap.upper),
                        num(dmap.width), num(dmap.total_width), int(dmap.n_ranges[i, j]),
                        'true' if dmap.valid[i, j] else 'false'])
    return buf.getvalue()


# -- parser -------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``escooter-stability``."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument('--preset', default='seat-exs-es2', choices=sorted(PRESETS),
                        help='parameter set to start from (default: seat-exs-es2)')
    common.add_argument('--set', action='append', metavar='NAME=VALUE',
                        help='change a parameter (dotted name, JSON value); repeatable')
    common.add_argument('--quiet', action='store_true', help='no progress on stderr')
    parser = argparse.ArgumentParser(
        prog=PROG, description='Linear stability of the e-scooter multibody model: '
        "eigenvalues, self-stable speed ranges, the paper's studies and design maps.")
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    speeds_help = 'speed range v_min:v_max[:step] in m/s (default 0:10:0.01)'

    p = sub.add_parser('sweep', parents=[common], help='tracked eigenvalues over speeds')
    p.add_argument('--speeds', default='0:10:0.01', help=speeds_help)
    p.add_argument('--plot', metavar='PNG', help='write Re/Im vs v to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write the tracked eigenvalues as CSV')
    p.add_argument('--json', metavar='FILE', help='write the tracked eigenvalues as JSON')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser('eigenvalues', parents=[common], help='eigenvalues at one speed')
    p.add_argument('--speed', type=float, required=True, help='forward speed in m/s')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_eigenvalues)

    p = sub.add_parser('jacobian', parents=[common], help='the Jacobian J(v)')
    p.add_argument('--speed', type=float, required=True, help='forward speed in m/s')
    p.add_argument('--format', choices=('text', 'json', 'csv'), default='text')
    p.set_defaults(func=cmd_jacobian)

    p = sub.add_parser('coefficients', parents=[common],
                       help="rho_k, gamma_p (Eqs. 60-68), Meijaard's M, C1, K0, K2 and "
                       'the reference motion')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_coefficients)

    p = sub.add_parser('boundaries', parents=[common],
                       help='exact self-stable speed ranges and their boundaries')
    p.add_argument('--speeds', default='0:10:0.01', help=speeds_help)
    p.add_argument('--plot', metavar='PNG', help='also plot the sweep to this PNG')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_boundaries)

    p = sub.add_parser('study', parents=[common], help="one of the paper's studies, or "
                       'rider-population')
    p.add_argument('name', metavar='NAME', help=f"one of: {', '.join(STUDIES)}")
    p.add_argument('--speeds', default='0:10:0.01', help=speeds_help)
    p.add_argument('--plot', metavar='PNG', help='write the figure to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write every curve as CSV')
    p.add_argument('--json', metavar='FILE', help='write the stable ranges as JSON')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_study)

    p = sub.add_parser('map', parents=[common],
                       help='self-stable interval over a grid of two parameters')
    p.add_argument('--x', required=True, metavar='NAME=START:STOP:COUNT',
                   help='first parameter and its values (or NAME=v1,v2,...)')
    p.add_argument('--y', required=True, metavar='NAME=START:STOP:COUNT',
                   help='second parameter and its values')
    p.add_argument('--speeds', default='0:10:0.01', help=speeds_help)
    p.add_argument('--plot', metavar='PNG', help='write heat maps to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write the map as CSV')
    p.add_argument('--json', metavar='FILE', help='write the map as JSON')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_map)

    from .commands import (draw, explore, modes, monitor, parameters, rider_population,
                           sensitivity, simulate, turning)
    for command in (modes, simulate, sensitivity, parameters, rider_population, explore,
                    draw, turning, monitor):
        command.register(sub, common)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``escooter-stability``; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)  # exits 2 on a usage error
    try:
        return args.func(args)
    except (_InputError, ParameterError, ModelError, AnalysisError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f'{PROG}: error: {message}', file=sys.stderr)
        return 2
    except _RunError as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 1
    except KeyboardInterrupt:
        print(f'{PROG}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
