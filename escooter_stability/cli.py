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
import sys
from typing import Optional, Sequence

from . import __version__
from .analysis import AnalysisError
from .commands import (boundaries, coefficients, design_map, draw, eigenvalues, explore,
                       jacobian, modes, monitor, parameters, rider_population, sensitivity,
                       simulate, study, sweep, turning)
from .commands.common import InputError, PROG, RunError
from .model import ModelError
from .parameters import ParameterError, PRESETS

__all__ = ['build_parser', 'main']

#: The subcommand modules in the order of ``--help``.
COMMANDS = (sweep, eigenvalues, jacobian, coefficients, boundaries, study, design_map, modes,
            simulate, sensitivity, parameters, rider_population, explore, draw, turning,
            monitor)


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


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``escooter-stability``; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)  # exits 2 on a usage error
    try:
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
