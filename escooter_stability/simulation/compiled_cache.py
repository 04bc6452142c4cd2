"""
When the compiled simulator may trust numba's on-disk cache: the sources' hash.

numba caches a compiled function on disk (``cache=True``: next to the sources, or in
numba's user-wide cache directory, or ``NUMBA_CACHE_DIR``) and reuses it while the file
of the function is unchanged.  It does not notice a change of a function it calls in
another file, although that function's code is compiled into it.  So every module of
the compiled path that caches its functions names the modules compiled into them
(``SOURCES``), records their :func:`sources_hash` (``SOURCES_SHA256``) and caches only
while the two agree (``CACHED``):

- :mod:`.compiled_model` on ``_generated.py`` and :mod:`.compiled_linalg`;
- :mod:`.compiled_outputs` on :mod:`.compiled_linalg` and :mod:`.compiled_model`;
- :mod:`.compiled_dop853` on :mod:`.compiled_model` and :mod:`.compiled_outputs`.

Updating a module's hash changes its own file, which invalidates numba's cache of that
module and, in turn, changes the hash of the modules compiled on top of it (a test
checks every one, ``test/simulation/test_compiled.py``).  The generated functions are
cached against their own file (they call nothing of another file); those of
:mod:`.compiled_linalg` are not cached on their own, only inside their callers.
"""

from __future__ import annotations

import hashlib

__all__ = ['sources_hash']


def sources_hash(modules) -> str:
    """Return the sha256 of the files of ``modules``, in that order."""
    digest = hashlib.sha256()
    for module in modules:
        with open(module.__file__, 'rb') as handle:
            digest.update(hashlib.sha256(handle.read()).digest())
    return digest.hexdigest()
