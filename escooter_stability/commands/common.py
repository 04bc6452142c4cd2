"""
What the subcommands of ``escooter-stability`` share: input parsing, errors, progress, output.

Errors: :class:`InputError` is bad input (exit code 2, a one-line reason on stderr),
:class:`RunError` work that could not be done (exit code 1); :func:`..cli.main` turns
them, and the science layers' own errors, into exit codes.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

from ..analysis import AnalysisError, check_speed, MAX_SPEED, speed_grid
from ..model import LinearizedModel
from ..parameters import MODEL_SPECS, preset
from ..specs import closest_names, finite_number

__all__ = ['as_entered', 'branch_labels', 'check_long', 'check_name', 'check_output_paths',
           'COMPONENT',
           'finite', 'InputError', 'LONG_RUN',
           'linearized_model', 'pair', 'parameter_set', 'parse_assignments', 'parse_axis',
           'parse_speeds', 'parse_value', 'plot', 'PLOT_TYPES', 'PROG', 'Progress', 'ranges_text',
           'RunError', 'speed_arg', 'SPEED_HELP', 'speed_step', 'SPEEDS_HELP', 'sweep_csv',
           'sweep_json', 'title', 'to_json',
           'UNITS', 'with_components', 'write']

PROG = 'escooter-stability'
UNITS = {'speed': 'm/s', 'eigenvalues': '1/s', 'margin': '1/s'}
#: A component of a vector parameter: ``name[k]``.
COMPONENT = re.compile(r'^([A-Za-z_][\w.]*)\[(\d+)\]$')
SPEEDS_HELP = ('speed range v_min:v_max[:step] in m/s (default 0:10:0.01), within '
               f'+-{MAX_SPEED:g}')
SPEED_HELP = f'forward speed in m/s, |v| <= {MAX_SPEED:g} (the speed bound of the analysis)'


class InputError(Exception):
    """Bad input: exit code 2."""


class RunError(Exception):
    """The work could not be done: exit code 1."""


# -- parsing helpers ----------------------------------------------------------------------
def speed_arg(text: str) -> float:
    """
    Argparse type of ``--speed``: a number, m/s.

    Whether it is a finite speed within the analysis bound is checked by
    :func:`check_speed_options` after parsing, so that a refusal is the commands'
    one-line error (exit code 2), as for every other bad value.
    """
    return float(text)


speed_arg.__name__ = 'speed'  # argparse's "invalid speed value: 'fast'"


#: The options that hold one speed (m/s): each is checked against the analysis bound.
SPEED_OPTIONS = ('speed', 'speed_command', 'v_max')


def check_speed_options(args) -> None:
    """Refuse a speed option (:data:`SPEED_OPTIONS`) that is not finite or beyond the bound."""
    for option in SPEED_OPTIONS:
        value = getattr(args, option, None)
        if value is None:
            continue
        try:
            setattr(args, option, check_speed(value))
        except AnalysisError as e:
            prefix = '' if option == 'speed' else f'--{option.replace("_", "-")}: '
            raise InputError(prefix + str(e)) from None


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
        raise InputError(f'invalid value {text!r}: expected a number, true/false or a '
                         'JSON list such as [1.0, 2.0]') from None


def finite(what: str, text: str) -> float:
    """Return ``text`` as a finite float, else an :class:`InputError` naming ``what``."""
    return finite_number(what, text, InputError)


def parse_assignments(items: Optional[Sequence[str]]) -> Dict[str, Any]:
    """
    Turn ['name=value', ...] into {name: value}; string parameters take the text as is.

    A name may be one component of a vector parameter, ``rear_body.com[1]``, as in
    ``explore --vary``; :func:`parameter_set` applies such changes to the vector.
    """
    strings = {spec.name for spec in MODEL_SPECS if spec.kind == 'string'}
    out: Dict[str, Any] = {}
    for item in items or ():
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise InputError(f'--set expects name=value, got {item!r}')
        name = name.strip()
        text = value.strip()
        out[name] = text if name in strings and not text.startswith('"') else parse_value(value)
    return out


def check_name(name: str) -> None:
    """Refuse an unknown parameter name with the closest known names."""
    known = [spec.name for spec in MODEL_SPECS]
    if name not in known:
        close = closest_names(name, known)
        hint = f'; did you mean {close}?' if close else \
            " ('escooter-stability parameters' lists them all)"
        raise InputError(f'unknown parameter {name!r}{hint}')


def with_components(base, changes: Dict[str, Any]) -> Dict[str, Any]:
    """
    Return ``changes`` with each ``name[k]`` change folded into the whole vector ``name``.

    The vector's other components are those of ``changes[name]`` when it is given too,
    otherwise those of the parameter set ``base``.
    """
    whole = {}
    for name, value in changes.items():
        match = COMPONENT.match(name)
        if match is None:
            check_name(name)
            whole[name] = value
    for name, value in changes.items():
        match = COMPONENT.match(name)
        if match is None:
            continue
        parameter, k = match.group(1), int(match.group(2))
        check_name(parameter)
        current = whole.get(parameter, base.as_dict()[parameter])
        if not isinstance(current, (list, tuple)):
            raise InputError(f'{parameter} is not a vector: set it as {parameter}=VALUE')
        if k >= len(current):
            raise InputError(f'{parameter} has {len(current)} components, no [{k}]')
        vector = list(current)
        vector[k] = value
        whole[parameter] = vector
    return whole


def parse_speeds(text: str) -> np.ndarray:
    """Parse 'v_min:v_max[:step]' (step 0.01 by default) into a speed grid."""
    parts = text.split(':')
    if len(parts) not in (2, 3):
        raise InputError(f'--speeds expects v_min:v_max[:step], got {text!r}')
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(f'--speeds expects numbers, got {text!r}') from None
    if len(values) == 2:
        values.append(0.01)
    return speed_grid(*values)


def parse_axis(text: str):
    """Parse a map axis 'name=start:stop:count' or 'name=v1,v2,...'."""
    name, sep, spec = text.partition('=')
    if not sep or not name.strip() or not spec.strip():
        raise InputError(f'expected name=start:stop:count or name=v1,v2,..., got {text!r}')
    spec = spec.strip()
    if ':' in spec and not spec.startswith('['):
        parts = spec.split(':')
        if len(parts) != 3:
            raise InputError(f'expected start:stop:count, got {spec!r}')
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise InputError(f'expected start:stop:count with an integer count, got '
                             f'{spec!r}') from None
        if count < 1 or count > 1000:
            raise InputError(f'count must be between 1 and 1000, got {count}')
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise InputError(f'start and stop must be finite, got {spec!r}')
        return name.strip(), np.linspace(start, stop, count).tolist()
    value = parse_value(spec if spec.startswith('[') else f'[{spec}]')
    if not isinstance(value, list) or not value:
        raise InputError(f'expected a list of values, got {spec!r}')
    return name.strip(), value


def parameter_set(args):
    """Return the parameter set of ``--preset`` and ``--set`` (components included)."""
    changes = parse_assignments(args.set)
    base = preset(args.preset)
    return preset(args.preset, **with_components(base, changes)) if changes else base


def linearized_model(args):
    """
    Return the linearized model of ``--preset`` and ``--set``.

    A magic-formula set is analysed with the formula's slope at zero slip, and a note
    on standard error says so.
    """
    p = parameter_set(args)
    if p.tyres_model == 'magic-formula':
        print('escooter-stability: note: tyres.model magic-formula: the linear analysis '
              "uses the formula's slope at zero slip (the linear tyre with the same "
              'coefficients)', file=sys.stderr)
    return LinearizedModel(p)


# -- progress -----------------------------------------------------------------------------
def _count(x) -> str:
    return str(int(x)) if float(x).is_integer() else f'{x:.2f}'


class Progress:
    """
    Progress on stderr, by time: quiet for a run that ends within ``after`` seconds.

    On a terminal a live counter (redrawn at most every 0.1 s) from ``after`` s on;
    otherwise a line every ``every`` s (with the time left, estimated from the rate so
    far), and the final count once a line has been printed or when ``always`` is set.
    ``done`` and ``total`` count anything (cells, points, simulated seconds).
    """

    def __init__(self, label: str, quiet: bool, after: float = 2.0, every: float = 10.0,
                 unit: str = '', always: bool = True):
        self.label, self.quiet, self.unit, self.always = label, quiet, unit, always
        self.after, self.every = after, every
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()
        self.last = None

    def _line(self, done, total, now) -> str:
        elapsed = now - self.start
        text = f'{self.label}: {_count(done)}/{_count(total)}{self.unit} ({elapsed:.1f} s'
        if 0 < done < total:
            text += f', about {elapsed * (total - done) / done:.0f} s left'
        return text + ')'

    def __call__(self, done: float, total: float) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        final = done >= total
        if self.tty:
            due = now - self.start >= self.after and (
                self.last is None or now - self.last >= 0.1)
            if due or (final and (self.last is not None or self.always)):
                self.last = now
                print('\r' + self._line(done, total, now), end='\n' if final else '',
                      file=sys.stderr, flush=True)
            return
        if final:
            if self.last is not None or self.always:
                print(self._line(done, total, now), file=sys.stderr, flush=True)
            return
        if now - (self.start + self.after - self.every if self.last is None
                  else self.last) >= self.every:
            self.last = now
            print(self._line(done, total, now), file=sys.stderr, flush=True)


#: Longest estimated run (s) that starts without ``--allow-long``.
LONG_RUN = 300.0


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f'{seconds:.0f} s'
    if seconds < 7200:
        return f'{seconds / 60:.0f} min'
    return f'{seconds / 3600:.1f} h'


def check_long(args, what: str, cells: int, run_one: Callable[[int], Any]) -> None:
    """
    Estimate a grid's run time from one cell; refuse a long one without ``--allow-long``.

    ``run_one(n)`` computes an n x n corner of the grid: once with n = 1 (to warm the
    caches), then the time of 2 x 2 cells gives the cost per cell. Above
    :data:`LONG_RUN` seconds the run is refused with the estimate (bad input, exit 2)
    unless ``--allow-long`` is given; above 2 s the estimate is printed on stderr (not
    with ``--quiet``).
    """
    if cells <= 16:
        return
    run_one(1)
    one = time.monotonic()
    run_one(2)
    four = time.monotonic()
    estimate = (four - one) / 4 * cells  # the fixed cost shared by 4: on the safe side
    if estimate > LONG_RUN and not getattr(args, 'allow_long', False):
        raise InputError(f'{what}: {cells} cells would take about {_duration(estimate)} '
                         f'here; give --allow-long to run it, or fewer cells')
    if estimate > 2.0 and not args.quiet:
        print(f'{what}: {cells} cells, about {_duration(estimate)}', file=sys.stderr,
              flush=True)


# -- output helpers -----------------------------------------------------------------------
def write(path: str, text: str) -> None:
    """Write ``text`` to ``path`` (``-``: standard output); a failure is a :class:`RunError`."""
    if path == '-':
        sys.stdout.write(text)
        return
    try:
        with open(path, 'w', encoding='utf-8', newline='') as f:
            f.write(text)
    except OSError as exc:
        raise RunError(f'cannot write {path}: {exc.strerror or exc}') from None


def to_json(obj) -> str:
    """Return ``obj`` as indented JSON (no NaN), with a final newline."""
    return json.dumps(obj, indent=2, allow_nan=False) + '\n'


def as_entered(value):
    """
    Return ``value`` (a float, or lists/dicts of them) at 15 significant digits.

    For derived quantities that a report shows next to the decimal inputs they come
    from: a sum such as 50.05 + 10.65 kg is 60.699999999999996 in binary, and a
    yeadon rider scaled to 90 kg sums its segments to 89.99999999999999. 15 digits
    (DBL_DIG) is the precision at which every decimal survives a round trip through a
    double, so the report shows the total the user would write; the change is below
    1e-15 relative. Results (eigenvalues, speeds) keep every bit.
    """
    if isinstance(value, float):
        return float(f'{value:.15g}')
    if isinstance(value, (list, tuple)):
        return [as_entered(v) for v in value]
    if isinstance(value, dict):
        return {k: as_entered(v) for k, v in value.items()}
    return value


def pair(z) -> List[float]:
    """Return a complex number as [re, im]."""
    return [float(z.real), float(z.imag)]


def branch_labels(modes, trivial):
    """Return a label per column: the mode name, numbered when it repeats."""
    counts = {m: modes.count(m) for m in modes}
    seen: Dict[str, int] = {}
    labels = []
    for m, t in zip(modes, trivial):
        seen[m] = seen.get(m, 0) + 1
        labels.append(m if counts[m] == 1 else f'{m}_{seen[m]}')
    return labels


def sweep_csv(sw) -> str:
    """Return a tracked sweep as CSV: speed, Re and Im of each physical branch, margin."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    labels = branch_labels(list(sw.modes), list(sw.trivial))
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


def sweep_json(sw) -> Dict[str, Any]:
    """Return a tracked sweep as the JSON document of ``sweep --format json``."""
    return {'speeds': sw.speeds.tolist(), 'modes': list(sw.modes),
            'trivial': sw.trivial.tolist(),
            'eigenvalues': np.stack([sw.eigenvalues.real, sw.eigenvalues.imag],
                                    axis=-1).tolist(),
            'margin': sw.margin.tolist(), 'units': dict(UNITS)}


def ranges_text(ranges) -> str:
    """Return stable ranges as text ('none' when there are none)."""
    return ', '.join(f'{a:.6f} < v < {b:.6f}' for a, b in ranges) or 'none'


def speed_step(text: str) -> float:
    """Return the step of a ``v_min:v_max[:step]`` text (0.01 when not given)."""
    parts = text.split(':')
    return float(parts[2]) if len(parts) == 3 else 0.01


#: The file types every matplotlib backend writes (``FigureCanvasBase.get_supported_filetypes``).
PLOT_TYPES = ('eps', 'jpeg', 'jpg', 'pdf', 'pgf', 'png', 'ps', 'raw', 'rgba', 'svg', 'svgz',
              'tif', 'tiff', 'webp')


def check_output_paths(args) -> None:
    """
    Refuse output paths that cannot be what the user meant, before any work is done.

    An empty ``--plot``, ``--csv`` or ``--json``; a ``--plot`` without a file type or
    with one that matplotlib cannot write (it would otherwise write ``x.png`` for ``x``,
    or fail with a traceback after the computation).
    """
    for option in ('plot', 'csv', 'json', 'out', 'bag'):
        path = getattr(args, option, None)
        if path is not None and not str(path).strip():
            raise InputError(f'--{option} needs a file name, got an empty one')
    path = getattr(args, 'plot', None)
    if path:
        kind = os.path.splitext(path)[1].lstrip('.').lower()
        if kind not in PLOT_TYPES:
            raise InputError(f'--plot {path}: unknown image type {kind or "(none)"!r}; '
                             f'name the file with one of .{", .".join(PLOT_TYPES[:9])}')


def title(args) -> str:
    """Return a plot title from ``--preset`` and ``--set``."""
    return f'{args.preset} {" ".join(args.set or [])}'.strip()


def plot(function: Callable, *args, **kwargs):
    """
    Call the plotting ``function``; its failures become a :class:`RunError`.

    The caller imports ``function`` from :mod:`..plotting` when a plot is asked for,
    so that matplotlib is imported only then.
    """
    from ..plotting.figures import PlottingError
    try:
        return function(*args, **kwargs)
    except PlottingError as exc:
        raise RunError(str(exc)) from None
    except OSError as exc:
        path = getattr(exc, 'filename', None) or (args[1] if len(args) > 1 else '')
        raise RunError(f'cannot write the plot {path}: {exc.strerror or exc}') from None
