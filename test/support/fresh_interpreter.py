"""What a fresh Python interpreter has imported after running some code (layering tests)."""

import subprocess
import sys

__all__ = ['imported', 'loaded_modules']


def loaded_modules(code):
    """
    Return the top-level names of every module loaded once ``code`` has run.

    ``code`` runs in a new interpreter (``sys.executable -c``), so nothing this test
    process imported counts; it may print, only the last line is the answer.
    """
    script = (code + '\nimport sys as _sys\n'
              "print(' '.join(sorted({m.split('.')[0] for m in _sys.modules})))\n")
    out = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    return set(out.strip().splitlines()[-1].split())


def imported(modules):
    """Return the top-level names of every module loaded by importing ``modules``."""
    return loaded_modules(''.join('import %s\n' % m for m in modules))
