"""
``python -m escooter_stability.simulation.compile``: build the simulator's numba cache.

What ``make compile`` (and ``make install``) runs, so that the first ``simulate``,
``fall-risk`` or simulator node does not wait for numba (two to three minutes once,
:data:`.compiled.COMPILE_SECONDS`); a no-op but for loading (~2 s) when the caches are
already valid (:mod:`.compiled_cache`).
"""

from .compiled import compile_all


def main() -> None:
    """Compile, or load from the cache, and say how long it took."""
    print(f'simulator compiled or loaded from the cache in {compile_all(verbose=True):.1f} s')


if __name__ == '__main__':
    main()
