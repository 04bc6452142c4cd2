"""
Generate ``turning/_generated.py``: the simulator's nonlinear equations, complex-safe.

Run ``python -m escooter_stability.turning.codegen`` (part of ``make generate``, after
``simulation.codegen``); ``--check`` exits 1 if the committed file differs.  The file is
``simulation/_generated.py`` (one derivation, :mod:`escooter_stability.model.derivation`)
with ``cmath`` functions and complex arrays, so that the steady-turn equations can be
differentiated by the complex step, which is exact to rounding.  No sympy is needed.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

SOURCE = Path(__file__).parent.parent / 'simulation' / '_generated.py'
TARGET = Path(__file__).with_name('_generated.py')

_IMPORTS = ('from math import cos, pi, sin, sqrt\n',
            'from cmath import cos, pi, sin, sqrt\nfrom functools import partial\n')
_NUMPY = ('import numpy as np\n',
          'import numpy as np\n\n# Complex arrays, for complex-step differentiation.\n'
          '_zeros = partial(np.zeros, dtype=complex)\n')
_TITLE = ('Numeric nonlinear equations of the e-scooter model: GENERATED, do not edit.',
          'Complex-safe copy of ``simulation/_generated.py``: GENERATED, do not edit.\n\n'
          'Made by ``python -m escooter_stability.turning.codegen`` from the file below.')


def generate(source: str) -> str:
    """Return the complex-safe text of the generated simulation code ``source``."""
    for old, new in (_TITLE, _IMPORTS, _NUMPY):
        if source.count(old) != 1:
            raise ValueError(f'unexpected generated code: {old.strip()!r} not found once')
        source = source.replace(old, new)
    return source.replace('np.zeros((', '_zeros((')


def main(argv=None) -> int:
    """Regenerate (or ``--check``) the committed numeric code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--check', action='store_true',
                        help='compare with the committed file instead of writing it')
    parser.add_argument('--output', type=Path, default=TARGET)
    args = parser.parse_args(argv)
    text = generate(SOURCE.read_text())
    if args.check:
        same = args.output.exists() and args.output.read_text() == text
        print('up to date' if same else 'DIFFERS')
        return 0 if same else 1
    args.output.write_text(text)
    print(f'wrote {args.output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
