"""
Periodic orbits (issue 22): timings, multipliers, weave branches, the slalom map.

Parts (all by default; or name them):

* ``presets``: one slalom orbit with its multipliers for every preset variant (hoop and
  torus wheels, rigid and suspended) on the compiled engine (the default) and on the
  scipy engine (the baseline, in the same run), with the times, their ratio, the ratio
  to one plain integration of the period, and how far apart the two engines' orbits
  and multipliers are (target: <= 10 s for the full suspended model);
* ``gaps``: the largest |mu_i - exp(lambda_i T)| at three steer-torque amplitudes, at
  2, 5 and 8 m/s, for the bicycle and the ES2 (alpha = 0.1): second order means the
  gap grows 4x per doubling;
* ``models``: one slalom orbit with its multipliers on tyres (linear, with relaxation)
  and with the upper body, on the scipy engine (the compiled one has neither), against
  the same vehicle rolling on the scipy engine (the baseline, in the same run);
* ``bicycle``, ``es2``, ``bicycle-tyres``: the weave branch (pseudo-arclength in speed)
  from the Hopf point, with the first Lyapunov coefficient's prediction of dv/d(A^2)
  and the fitted exponent of A ~ |v - v_H|^p;
* ``map``: one row of the slalom map (20 frequencies at 5 m/s) serially on the scipy
  engine (the baseline) and on the compiled one, then the 20 x 20 slalom map of the
  bicycle on a LocalCluster of 2 workers on 127.0.0.1 on the compiled engine (target:
  <= 10 min on 2 cores).

    PYTHONPATH=.. python bench_periodic.py [presets|gaps|models|bicycle|es2|
                                            bicycle-tyres|map ...]
"""

import math
import os
import sys
import time

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.simulation.compiled import compile_all
from escooter_stability.simulation.hopf import hopf_fit, limit_cycle_branch
from escooter_stability.simulation.periodic import Shooter, sine
import numpy as np

ALPHA = {'handlebar.inertia_scale': 0.1}
TYRES = {'tyres.model': 'linear'}
CASES = {'bicycle': ('meijaard2007-bicycle', {}), 'es2': ('seat-exs-es2', ALPHA),
         'bicycle-tyres': ('meijaard2007-bicycle', TYRES)}
MODELS = (
    ('meijaard2007-bicycle on tyres', 'meijaard2007-bicycle', {}, TYRES, 5.0),
    ('seat-exs-es2 (hoop, rigid) on tyres', 'seat-exs-es2', ALPHA, TYRES, 6.0),
    ('seat-exs-es2 with a 30 kg upper body', 'seat-exs-es2', ALPHA,
     {'upper_body.mass': 30.0}, 6.0),
)
TORUS = {'rear_wheel.torus_aspect_ratio': 0.3, 'front_wheel.torus_aspect_ratio': 0.3,
         'rear_wheel.ellipse_aspect_ratio': 1.0, 'front_wheel.ellipse_aspect_ratio': 1.0}
VARIANTS = (
    ('meijaard2007-bicycle', {}, 5.0),
    ('seat-exs-es2 (hoop, rigid)', ('seat-exs-es2', ALPHA), 6.0),
    ('seat-exs-es2 torus, rigid', ('seat-exs-es2', dict(ALPHA, **TORUS)), 6.0),
    ('seat-exs-es2 hoop, suspended', ('seat-exs-es2', dict(ALPHA, **{'suspension.enabled': True})),
     8.0),
    ('seat-exs-es2-full (torus, suspended)', ('seat-exs-es2-full', ALPHA), 8.0),
)


def presets():
    """One orbit with its multipliers per preset variant, compiled against scipy."""
    compile_all()  # load numba's cache (or compile) before the timings
    print('one slalom orbit with its multipliers (steer torque 0.2 N m at 1 Hz), compiled '
          'engine against the scipy engine (baseline):', flush=True)
    for label, spec, speed in VARIANTS:
        name, changes = spec if isinstance(spec, tuple) else (label, spec)
        runs = {}
        for engine in ('scipy', 'compiled'):
            shooter = Shooter(preset(name, **changes), speed, engine=engine,
                              inputs={'steer_torque': sine(0.2, 1.0)})
            start = time.perf_counter()
            shooter.flow(shooter.state(np.zeros(shooter.m)), 1.0, variational=False)
            plain = time.perf_counter() - start
            start = time.perf_counter()
            o = shooter.forced(1.0)
            runs[engine] = (time.perf_counter() - start, plain, o)
        (base, _, a), (took, plain, o) = runs['scipy'], runs['compiled']
        r_gap = max(abs(a.initial_state[k] - o.initial_state[k]) for k in o.initial_state)
        mu_gap = np.max(np.abs(np.sort_complex(a.multipliers)
                               - np.sort_complex(o.multipliers)))
        print(f'  {label} at {speed:g} m/s ({shooter.m} reduced states): compiled '
              f'{took:.2f} s, scipy {base:.1f} s (x{base / took:.0f}); compiled = '
              f'{took / plain:.0f} plain flows of the period; residual {o.residual:.1e}, '
              f'closure {o.closure:.1e}, lean {o.amplitudes["lean"]:.4g} rad, max |mu| '
              f'{max(abs(o.nontrivial())):.4f}, {"stable" if o.is_stable else "unstable"}; '
              f'engines apart by {r_gap:.1e} in r_0, {mu_gap:.1e} in mu', flush=True)


def models():
    """One orbit on tyres and with the upper body (scipy), against the rolling vehicle."""
    print('one slalom orbit with its multipliers (steer torque 0.2 N m at 1 Hz) on the '
          'scipy engine, against the rolling vehicle on the scipy engine (baseline):',
          flush=True)
    for label, name, changes, added, speed in MODELS:
        took = {}
        for key, extra in (('baseline', {}), ('model', added)):
            shooter = Shooter(preset(name, **changes, **extra), speed, engine='scipy',
                              inputs={'steer_torque': sine(0.2, 1.0)})
            start = time.perf_counter()
            o = shooter.forced(1.0)
            took[key] = (time.perf_counter() - start, o, shooter.m)
        (base, _, m0), (t, o, m) = took['baseline'], took['model']
        print(f'  {label} at {speed:g} m/s ({m} reduced states, rolling {m0}): {t:.1f} s, '
              f'rolling {base:.1f} s (x{t / base:.1f}); residual {o.residual:.1e}, closure '
              f'{o.closure:.1e}, lean {o.amplitudes["lean"]:.4g} rad, max |mu| '
              f'{max(abs(o.nontrivial())):.4f}, {"stable" if o.is_stable else "unstable"}',
              flush=True)


def gaps():
    """Max |mu - exp(lambda T)| at three amplitudes: ratios ~4 mean second order."""
    print('multipliers against exp(lambda T) (steer torque at 1 Hz):', flush=True)
    for name, (preset_name, changes) in CASES.items():
        p = preset(preset_name, **changes)
        for v in (2.0, 5.0, 8.0):
            lam = np.linalg.eigvals(LinearizedModel(p).jacobian(v))
            expected = np.sort_complex(np.exp(lam[np.abs(lam) > 1e-9]))
            shooter, row = Shooter(p, v), []
            for a in (0.05, 0.1, 0.2):
                shooter.set_inputs({'steer_torque': sine(a, 1.0)})
                try:
                    o = shooter.forced(1.0)
                except Exception as err:  # a fall: say so, go on
                    row.append(f'{a:g} N m: {err}')
                    break
                row.append(np.max(np.abs(np.sort_complex(o.nontrivial()) - expected)))
            numbers = [g for g in row if isinstance(g, float)]
            ratios = ', '.join(f'{b / a:.3f}' for a, b in zip(numbers, numbers[1:]))
            print(f'  {name} {v:g} m/s: gaps ' + ', '.join(
                f'{g:.3e}' if isinstance(g, float) else g for g in row)
                + f' at 0.05, 0.1, 0.2 N m; ratios {ratios}', flush=True)


def branch(name):
    """Follow the weave branch from the Hopf point."""
    preset_name, changes = CASES[name]
    start = time.perf_counter()

    def show(o):
        print(f'  A = {o.initial_state["phi_b"]:.4f} rad: v = {o.speed:.6f} m/s, '
              f'T = {o.period:.6f} s, max |mu| = {max(abs(o.nontrivial())):.6f}, '
              f'{"stable" if o.is_stable else "unstable"}, residual {o.residual:.1e}, '
              f'{time.perf_counter() - start:.0f} s', flush=True)
    b = limit_cycle_branch(preset(preset_name, **changes), max_amplitude=0.2,
                           max_orbits=14, progress=show)
    h = b.hopf
    print(f'{name}: v_H = {h.speed:.6f} m/s, 2 pi / omega = {2 * math.pi / h.omega:.6f} s, '
          f"beta' = {h.growth:.4g} 1/m, l_1 = {b.lyapunov:.4g}: {b.criticality}", flush=True)
    near = [o for o in b.orbits if o.initial_state['phi_b'] <= 0.05]
    c, p = hopf_fit(near, h.speed)
    print(f'  dv/d(A^2) = {c:.5g} m/s/rad^2 (l_1 predicts {b.curvature:.5g}), exponent '
          f'{p:.4f} (A <= 0.05 rad); folds {b.folds or "none"}, stability changes '
          f'{b.stability_changes or "none"}; {b.end}; {time.perf_counter() - start:.0f} s',
          flush=True)


def slalom_map_run():
    """Compute a 20 x 20 slalom map of the bicycle on a LocalCluster of 2 workers."""
    from escooter_stability.exploration.slalom_map import slalom_map, slalom_row
    speeds = np.linspace(2.0, 8.0, 20)
    frequencies = np.linspace(0.3, 1.5, 20)
    row = {}
    for engine in ('scipy', 'compiled'):
        start = time.perf_counter()
        cells = slalom_row('meijaard2007-bicycle', (), 5.0, tuple(frequencies), 'frequency',
                           0.2, engine=engine)
        row[engine] = (time.perf_counter() - start, cells)
    gap = max(abs(a['max_modulus'] - b['max_modulus'])
              for a, b in zip(row['scipy'][1], row['compiled'][1]) if a['error'] is None)
    print(f'one row of the map (5 m/s, 20 frequencies), serial: scipy {row["scipy"][0]:.1f} '
          f's (baseline), compiled {row["compiled"][0]:.1f} s (x'
          f'{row["scipy"][0] / row["compiled"][0]:.1f}); max |mu| apart by {gap:.1e}',
          flush=True)
    start = time.perf_counter()
    result = slalom_map('meijaard2007-bicycle', (), speeds, frequencies, 'frequency', 0.2,
                        scheduler='local', workers=2)
    took = time.perf_counter() - start
    modulus = result.array('max_modulus')
    found = np.isfinite(modulus)
    print(f'slalom map 20 x 20 (bicycle, 2-8 m/s x 0.3-1.5 Hz, 0.2 N m), LocalCluster of 2 '
          f'workers on {os.cpu_count()} cores: {took:.0f} s ({took / 400:.2f} s per cell); '
          f'{found.sum()} orbits, {(modulus[found] < 1).sum()} stable', flush=True)
    return result


if __name__ == '__main__':
    which = sys.argv[1:] or ['presets', 'gaps', 'models', 'bicycle', 'es2', 'bicycle-tyres',
                             'map']
    for item in which:
        {'presets': presets, 'gaps': gaps, 'models': models, 'map': slalom_map_run}.get(
            item, lambda item=item: branch(item))()
