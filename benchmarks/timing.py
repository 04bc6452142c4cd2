"""The wall and CPU time of one call, shared by the benchmarks (not one itself)."""

import time


def timed(fn):
    """Return (result, wall seconds, process CPU seconds) of ``fn()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return result, time.perf_counter() - wall, time.process_time() - cpu
