"""
The ``escooter-stability`` command line: the parser, :func:`main` and the exit codes.

One module per subcommand lives in :mod:`.commands`; this module only assembles
them. Nothing in the package imports it.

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
import re
import sys
from typing import Optional, Sequence

from . import __version__
from .analysis import AnalysisError
from .commands import (boundaries, coefficients, dashboard, design_map, draw, eigenvalues,
                       explore, fall_risk, jacobian, modes, monitor, parameters, periodic,
                       replay, rider_population, sensitivity, simulate, slalom_map, study,
                       study_arms, study_tyres, sweep, turning)
from .commands.common import check_output_paths, check_speed_options, InputError, PROG
from .commands.common import RunError
from .model import ModelError
from .parameters import ParameterError, PRESETS

__all__ = ['build_parser', 'main']

#: The subcommand modules in the order of ``--help``.
COMMANDS = (sweep, eigenvalues, jacobian, coefficients, boundaries, study, design_map, modes,
            simulate, fall_risk, sensitivity, parameters, rider_population, study_arms,
            study_tyres, explore, draw, turning, periodic, slalom_map, monitor, replay, dashboard)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``escooter-stability``."""
    shared = argparse.ArgumentParser(add_help=False)
    shared.add_argument('--preset', default='seat-exs-es2', choices=sorted(PRESETS),
                        help='parameter set to start from (default: seat-exs-es2)')
    shared.add_argument('--set', action='append', metavar='NAME=VALUE',
                        help='change a parameter (dotted name, JSON value); repeatable')
    shared.add_argument('--quiet', action='store_true', help='no progress on stderr')
    parser = argparse.ArgumentParser(
        prog=PROG, description='Linear stability of the e-scooter multibody model: '
        "eigenvalues, self-stable speed ranges, the paper's studies and design maps.")
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for command in COMMANDS:
        command.register(sub, shared)
    return parser


#: An option value that argparse would take for an option: ``-5:5``, ``-60``, ``-.5``.
NEGATIVE_VALUE = re.compile(r'^-(\d|\.\d)')


def join_negative_values(argv: Sequence[str]) -> list:
    """
    Return ``argv`` with ``--option -5:5`` written as ``--option=-5:5``.

    argparse reads a value that starts with ``-`` as an option unless it is a plain
    negative number, so ``--speeds -5:5`` or ``--radii -60:-3:5`` would fail with
    "expected one argument"; the ``=`` form is what argparse reads as a value.
    """
    out = []
    for arg in argv:
        if out and NEGATIVE_VALUE.match(arg) and out[-1].startswith('--') and \
                '=' not in out[-1]:
            out[-1] = f'{out[-1]}={arg}'
        else:
            out.append(arg)
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``escooter-stability``; return the exit code."""
    parser = build_parser()
    argv = join_negative_values(sys.argv[1:] if argv is None else list(argv))
    args = parser.parse_args(argv)  # exits 2 on a usage error
    try:
        check_output_paths(args)
        check_speed_options(args)
        return args.func(args)
    except (InputError, ParameterError, ModelError, AnalysisError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f'{PROG}: error: {message}', file=sys.stderr)
        return 2
    except RunError as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 1
    except KeyboardInterrupt:
        print(f'{PROG}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
