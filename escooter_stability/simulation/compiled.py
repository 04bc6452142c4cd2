"""
The compiled simulator path: its set-up from Python, its compilation and numba's cache.

The path integrates the same generated equations as :mod:`.equations` with the same
coordinate partitioning as :mod:`.integrator`, in numba, in four modules of one job
each (and :class:`.CompiledSimulator`, the :class:`.Simulator` on top):

- :mod:`.compiled_model`: Eqs. (27)-(29) at a state, with the Newton solve of the
  dependent coordinates (the right-hand sides);
- :mod:`.compiled_outputs`: the outputs of a state (normal forces, energy, contacts);
- :mod:`.compiled_dop853`: the integrator DOP853 as scipy takes it, and the loops that
  step the vehicle with its checks and sample it;
- :mod:`.compiled_linalg`: the small dense solves, written out.

This module packs a :class:`.NonlinearEquations` and the inputs into the arrays the
compiled code reads (:func:`model_tuple`, :func:`partition`, :func:`tables`), and
compiles: numba caches every compiled function on disk, trusted while its sources have
the recorded hash (:mod:`.compiled_cache`).  The first compilation takes one and a half to
three minutes on one core (:data:`COMPILE_SECONDS`, ``docs/simulation.md``);
:func:`compile_all` does it ahead (``make compile``, and ``make install``, run
``python -m escooter_stability.simulation.compile``), :func:`is_cached` tells whether it
is needed and :func:`announce_compilation` says so.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from . import compiled_dop853, compiled_model, compiled_outputs
from .compiled_cache import sources_hash
from .compiled_dop853 import (FAILED_CONTACT, FELL, LIFTED, OK, REPARTITION, SAMPLES_DONE,
                              STEPS_DONE, STOPPED, TOO_SMALL)
from .compiled_model import generated_functions
from .inputs import InputTable, Sinusoid

__all__ = ['CACHED_MODULES', 'COMPILE_SECONDS', 'FAILED_CONTACT', 'FELL', 'InputTable',
           'LIFTED', 'OK', 'REPARTITION', 'SAMPLES_DONE', 'STEPS_DONE', 'STOPPED',
           'Sinusoid', 'TOO_SMALL', 'announce_compilation', 'compile_all',
           'generated_functions', 'is_cached', 'is_compiled', 'model_tuple', 'partition',
           'rhs_cost', 'sources_hash', 'tables']

#: The modules whose functions numba caches on disk, each with its own sources' hash.
CACHED_MODULES = (compiled_model, compiled_outputs, compiled_dop853)


def model_tuple(eq) -> tuple:
    """Return the arrays of a :class:`.NonlinearEquations` that the compiled code reads."""
    k = eq.index
    rot_rows = np.array([row for row, _ in eq.rotations], dtype=np.int64)
    rot_tensors = np.ascontiguousarray(np.array([t for _, t in eq.rotations], dtype=float))
    motor = eq.motor_index
    idx = np.array([k.get('s', -1), k.get('theta_SR', -1), motor, k['phi_b'], k['xi_R'],
                    k['theta_R'], k['xi_F'], k['theta_F'], k['psi_b']], dtype=np.int64)
    return (bool(eq.rigid), np.ascontiguousarray(eq.p, dtype=float),
            np.array(eq.sigma, dtype=float), np.ascontiguousarray(eq.free, dtype=np.int64),
            np.ascontiguousarray(eq.dependent, dtype=np.int64),
            np.ascontiguousarray(eq.body_mass), np.ascontiguousarray(eq.gravity_force),
            rot_rows, rot_tensors, idx, np.ascontiguousarray(eq.masses, dtype=float),
            float(eq.gravity))


def partition(eq, independent) -> tuple:
    """Return (independent, dependent) speed indices as the compiled code reads them."""
    ind = np.ascontiguousarray(independent, dtype=np.int64)
    return ind, np.ascontiguousarray(eq.dependent_speeds(ind), dtype=np.int64)


def tables(inputs) -> tuple:
    """
    Pack three inputs (lean, steer, motor) for the compiled code.

    Each an :class:`InputTable` or a :class:`.Sinusoid` (an empty table, which reads
    0, plus its amplitude, angular frequency and phase).
    """
    empty = InputTable.constant(0.0)
    found = [i if isinstance(i, InputTable) else empty for i in inputs]
    times = np.concatenate([i.times for i in found])
    values = np.concatenate([i.values for i in found])
    offsets = np.cumsum([0] + [i.times.size for i in found]).astype(np.int64)
    harmonic = np.array([[i.amplitude, i.omega, i.phase] if isinstance(i, Sinusoid)
                         else [0.0, 0.0, 0.0] for i in inputs], dtype=float)
    return times, values, offsets, harmonic


def rhs_cost(sim, count: int = 20000) -> float:
    """
    Return the seconds of one right-hand side of ``sim`` called from compiled code.

    What the integrator pays per stage: no Python call, no argument unboxing (a call
    from Python adds some 10-20 us of numba's dispatch for the model's arrays).
    """
    args = (sim._model, sim._part, sim._tables, sim._ctrl(), float(sim.t), sim.y,
            sim.warm_start)
    start = time.perf_counter()
    compiled_model._rhs_repeat(*args, count)
    return (time.perf_counter() - start) / count


#: Seconds of a cold compilation (:func:`compile_all` with numba's cache removed) on the
#: 2-core development machine: 92 s alone (load < 1), 133-163 s beside other jobs (load
#: 2.5-5; 87-112 s of CPU), 127-179 s in earlier sessions; docs/simulation.md.
COMPILE_SECONDS = 150
_announced = False


def is_compiled() -> bool:
    """Tell whether the compiled functions are in memory in this process."""
    return bool(compiled_dop853._advance.signatures)


def is_cached() -> bool:
    """
    Tell whether numba's on-disk caches hold the compiled path's code for these sources.

    Every module of :data:`CACHED_MODULES` trusts its cache, and numba's cache index of
    a function of each that :func:`compile_all` compiles (``_rhs``, ``_samples``,
    ``_advance``) is not empty: it is empty when the module's file changed since, or
    was never compiled.
    """
    if not all(module.CACHED for module in CACHED_MODULES):
        return False
    probes = (compiled_model._rhs, compiled_outputs._samples, compiled_dop853._advance)
    try:
        return all(bool(f._cache._cache_file._load_index()) for f in probes)
    except (AttributeError, OSError):  # numba's internals moved: assume cold
        return False


def announce_compilation(stream=None) -> bool:
    """
    Print once per process that a cold compilation starts, if it does; tell whether.

    So that a first-time user does not think the program hangs.
    """
    global _announced
    if _announced or is_compiled() or is_cached():
        return False
    _announced = True
    print(f'compiling the simulator, once, about {COMPILE_SECONDS} s (cached on disk '
          'for the next runs; `make compile` does it ahead)...',
          file=stream or sys.stderr, flush=True)
    return True


def compile_all(verbose: bool = False) -> float:
    """
    Compile (or load from the cache) every function of the compiled path; return seconds.

    Every function of :data:`CACHED_MODULES` and the generated functions (also those the
    scipy engine calls, ``NonlinearEquations(jit=True)``) are compiled and cached.  Runs
    a short simulation of the rigid and the suspended ES2 (free, PI and ideal
    speed holds are the same compiled code) and a short shooting flow with its
    variational equations.  With ``verbose``, a cold compilation is
    announced on standard error, with its time when done.
    """
    if is_compiled():
        return 0.0
    from .integrator import Simulator  # noqa: F401 (import cycle otherwise)
    from .compiled_simulator import CompiledSimulator
    from .periodic import Shooter
    from .trajectory import simulate_nonlinear
    from ..parameters import preset
    start = time.perf_counter()
    cold = announce_compilation() if verbose else False
    for changes in ({}, {'suspension.enabled': True}):
        p = preset('seat-exs-es2', **changes)
        sim = CompiledSimulator(p, 5.0)
        sim.step()
        sim.outputs(sim.t, sim.y)
        rhs_cost(sim, 1)
        simulate_nonlinear(p, 5.0, 0.05, dt=0.01, engine='compiled')
        tyres = p.updated({'tyres.model': 'linear'})  # the scipy engine's jitted terms
        simulate_nonlinear(tyres, 5.0, 0.02, dt=0.01, engine='scipy')
        # The shooting's flow with its variational equations (periodic.Shooter).
        shooter = Shooter(p, 5.0, inputs={'steer_torque': Sinusoid(0.1, 1.0)},
                          engine='compiled')
        shooter.flow(shooter.state(np.zeros(shooter.m)), 0.02, dense=True)
    elapsed = time.perf_counter() - start
    if cold:
        print(f'compiled in {elapsed:.0f} s', file=sys.stderr, flush=True)
    return elapsed
