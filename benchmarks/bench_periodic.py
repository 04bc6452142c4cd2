"""
Periodic orbits: timings and the Hopf limit of the weave branch (issue 22).

Prints, for the benchmark bicycle and the ES2 (alpha = 0.1): the weave limit cycles at
small lean amplitudes A (their speed, period against 2 pi / omega at the Hopf point,
the fitted exponent of A ~ |v - v_H|^p, the curvature c = dv/d(A^2) and the largest
non-trivial multiplier), and the time of one slalom orbit with its multipliers.

    PYTHONPATH=.. python bench_periodic.py [bicycle|es2|es2-full|slalom]
"""

import math
import sys
import time

from escooter_stability.parameters import preset
from escooter_stability.simulation.periodic import (hopf_fit, hopf_point,
                                                    limit_cycle_branch, Shooter, sine)

CASES = {'bicycle': ('meijaard2007-bicycle', {}),
         'es2': ('seat-exs-es2', {'handlebar.inertia_scale': 0.1}),
         'es2-full': ('seat-exs-es2-full', {'handlebar.inertia_scale': 0.1})}
AMPLITUDES = (0.005, 0.01, 0.02, 0.04)


def branch(name):
    p = preset(CASES[name][0], **CASES[name][1])
    hopf = hopf_point(p)
    print(f'{name}: v_H = {hopf.speed:.6f} m/s, 2 pi / omega = '
          f'{2 * math.pi / hopf.omega:.6f} s', flush=True)
    start = time.perf_counter()

    def show(o):
        mu = max(abs(m) for m in o.nontrivial())
        print(f'  A = {o.initial_state["phi_b"]:.4f} rad: v = {o.speed:.6f} m/s, '
              f'v - v_H = {o.speed - hopf.speed:+.3e}, T = {o.period:.6f} s, '
              f'max |mu| = {mu:.6f}, stable {o.is_stable}, residual {o.residual:.1e}, '
              f'{time.perf_counter() - start:.0f} s', flush=True)
    orbits = limit_cycle_branch(p, AMPLITUDES, hopf, progress=show)
    c, exponent = hopf_fit(orbits, hopf.speed)
    kind = 'subcritical' if c > 0 else 'supercritical'
    print(f'  dv/d(A^2) = {c:.4g} m/s/rad^2, exponent {exponent:.4f}: {kind}', flush=True)


def slalom():
    for name in ('bicycle', 'es2-full'):
        p = preset(CASES[name][0], **CASES[name][1])
        start = time.perf_counter()
        o = Shooter(p, 6.0, inputs={'steer_torque': sine(0.2, 0.5)}).forced(2.0)
        print(f'slalom {name} 6 m/s, 0.2 N m at 0.5 Hz: {time.perf_counter() - start:.1f} s, '
              f'lean amplitude {o.amplitudes["lean"]:.4f} rad, stable {o.is_stable}',
              flush=True)


if __name__ == '__main__':
    which = sys.argv[1:] or ['bicycle', 'es2', 'slalom']
    for item in which:
        slalom() if item == 'slalom' else branch(item)
