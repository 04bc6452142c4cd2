"""
Benchmark the nonlinear simulation: real-time factor of 10 s of each preset.

A lean-rate kick of 0.3 rad/s at 5 m/s with the handlebar of the modified design
(alpha = 0.1) and, for the full model, tori of mu = 0.1, sigma = 0.8 (the preset's
mu = 0.3 capsizes within 2 s): every case stays upright for the 10 s.  Sampled every 0.01 s (the
outputs, energy and normal forces included).  Also the cost of one right-hand-side
evaluation beside the linear model's ``jacobian()`` in the same run, so the ratios
survive a noisy machine.  Targets: >= 5x real time for the rigid hoop ES2, >= 2x for
the full model (torus and suspensions) on the scipy path; on the compiled path (the same
equations and integrator in numba, issue 23) the rhs <= 10 us and <= 10x jacobian()
(measured inside compiled code, as the integrator calls it; from Python numba's dispatch
adds its own cost, printed too),
>= 200x real time rigid, >= 100x full; the compiled/scipy ratios are of the same run.
With tyres (issue 21: linear and magic-formula, scipy engine; target >= 2x real time for
the full model), beside the same run's nonholonomic scipy figure.
Run: ``make bench`` or
``.venv/bin/python benchmarks/bench_simulation.py [--duration 10]``.
"""

import argparse
import os
import statistics
import time
import timeit

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from escooter_stability.model import LinearizedModel  # noqa: E402
from escooter_stability.parameters import preset, PRESETS  # noqa: E402
from escooter_stability.simulation import CompiledSimulator  # noqa: E402
from escooter_stability.simulation import simulate_nonlinear, Simulator  # noqa: E402
from escooter_stability.simulation.compiled import compile_all, rhs_cost  # noqa: E402

TARGETS = {'seat-exs-es2': 5.0, 'seat-exs-es2-full': 2.0}
#: Issue 23's targets of the compiled path (x real time).
COMPILED_TARGETS = {'seat-exs-es2': 200.0, 'seat-exs-es2-full': 100.0}
SPEED, KICK = 5.0, {'omega_phi': 0.3}
ALPHA = {'handlebar.inertia_scale': 0.1}
CHANGES = {'seat-exs-es2-full': {
    'rear_wheel.torus_aspect_ratio': 0.1, 'rear_wheel.ellipse_aspect_ratio': 0.8,
    'front_wheel.torus_aspect_ratio': 0.1, 'front_wheel.ellipse_aspect_ratio': 0.8}}


def per_call(fn, number, repeat=5):
    """Return the median seconds per call of ``fn`` over ``repeat`` batches."""
    return statistics.median(t / number for t in timeit.repeat(fn, number=number,
                                                               repeat=repeat))


def main():
    """Print the simulation benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--duration', type=float, default=10.0, help='simulated seconds')
    args = parser.parse_args()
    print(f'{args.duration:g} s at {SPEED:g} m/s after a kick {KICK}, alpha = 0.1 '
          '(machine shared: ratios to the same-run yardstick matter)')
    full = preset('seat-exs-es2-full', **ALPHA, **CHANGES['seat-exs-es2-full'])
    model = LinearizedModel(full)
    jac = per_call(lambda: model.jacobian(SPEED), 20000)
    print(f'yardstick: LinearizedModel.jacobian(v), full model  {jac * 1e6:9.2f} us')
    print(f'compiled path: compile or load from the cache {compile_all():.1f} s')
    for name in PRESETS:
        p = preset(name, **ALPHA, **CHANGES.get(name, {}))
        rows = {}
        for engine, cls, targets in (('scipy', Simulator, TARGETS),
                                     ('compiled', CompiledSimulator, COMPILED_TARGETS)):
            sim = cls(p, SPEED, initial=KICK)
            y = sim.y
            rhs = per_call(lambda: sim.derivative(0.0, y), 500 if engine == 'scipy' else 5000)
            if engine == 'compiled':
                # What a stage costs inside the integrator (no call from Python).
                called = rhs
                rhs = statistics.median(rhs_cost(sim, 20000) for _ in range(5))
            # The median of 3 runs on the compiled path (50 ms each: a load spike of the
            # shared machine would otherwise decide the figure); the scipy path once.
            times = []
            for _ in range(3 if engine == 'compiled' else 1):
                start = time.perf_counter()
                r = simulate_nonlinear(p, SPEED, args.duration, dt=0.01, initial=KICK,
                                       engine=engine)
                times.append(time.perf_counter() - start)
            elapsed = statistics.median(times)
            factor = r.time[-1] / elapsed
            rows[engine] = (rhs, factor)
            target = targets.get(name)
            verdict = '' if target is None else (
                f'  target >= {target:g}x: {"met" if factor >= target else "NOT met"}')
            print(f'{name:22s} {engine:8s} rhs {rhs * 1e6:8.1f} us = {rhs / jac:7.1f} x '
                  f'jacobian(); {r.time[-1]:g} s in {elapsed:6.3f} s: {factor:7.1f}x real '
                  f'time{" (fell: " + r.fall + ")" if r.fall else ""}{verdict}')
            if engine == 'compiled':
                ok = rhs <= 10e-6 and rhs <= 10 * jac
                print(f'{"":22s} {"":8s} rhs target <= 10 us and <= 10x jacobian(): '
                      f'{"met" if ok else "NOT met"}; called from Python {called * 1e6:.1f} '
                      'us (numba dispatch)')
        print(f'{name:22s} compiled/scipy: rhs {rows["scipy"][0] / rows["compiled"][0]:6.1f}x '
              f'faster, simulation {rows["compiled"][1] / rows["scipy"][1]:6.1f}x faster')
        tyres(name, p, rows['scipy'], jac, args.duration)


#: The tyres of the bench: the defaults without pneumatic trail.  With the default 5 mm
#: the alpha = 0.1 ES2 is self-stable only near 3.7 m/s (docs/tyres.md, study tyres) and
#: the kick ends in a fall within 2 s; without, it stays upright the 10 s at 5 m/s.
TYRE_CHANGES = {'rear_tyre.pneumatic_trail': 0.0, 'front_tyre.pneumatic_trail': 0.0}


def tyres(name, p, nonholonomic, jac, duration):
    """Print the scipy engine with linear and magic-formula tyres beside rolling."""
    for model in ('linear', 'magic-formula'):
        q = p.updated({'tyres.model': model, **TYRE_CHANGES})
        sim = Simulator(q, SPEED, initial=KICK)
        y = sim.y
        rhs = per_call(lambda: sim.derivative(0.0, y), 500)
        start = time.perf_counter()
        r = simulate_nonlinear(q, SPEED, duration, dt=0.01, initial=KICK, engine='scipy')
        factor = r.time[-1] / (time.perf_counter() - start)
        verdict = ('' if name != 'seat-exs-es2-full' else
                   f'  target >= 2x: {"met" if factor >= 2.0 else "NOT met"}')
        fell = f' (fell: {r.fall})' if r.fall else ''
        print(f'{name:22s} {"tyres " + model:20s} rhs {rhs * 1e6:8.1f} us = '
              f'{rhs / nonholonomic[0]:5.2f} x rolling; {factor:6.2f}x real time = '
              f'{factor / nonholonomic[1]:5.2f} x rolling{fell}{verdict}')


if __name__ == '__main__':
    main()
