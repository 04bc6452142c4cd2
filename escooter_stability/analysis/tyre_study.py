"""
The tyre study (issue 21): the self-stable range and the wobble speed over the tyres.

Beyond the paper, whose wheels roll without lateral slip: the ES2 with linear tyres
(``tyres.model: linear``, docs/tyres.md) on a grid of the cornering coefficient C_alpha
and the relaxation length sigma, set on both tyres together (the presets give front and
rear the same values, and no e-scooter measurement tells them apart), in four
scenarios: alpha = ``handlebar.inertia_scale`` = 1 and 0.1 (Eq. 72), hoop wheels and
toroidal wheels (mu = 0.3, the paper's Figs. 12-13).  Each scenario's nonholonomic
model is computed too: the limit the cells approach as C_alpha grows with sigma,
C_gamma and t_p at 0.

Every cell is one :func:`~.boundaries.stability` call on its own
:class:`~escooter_stability.model.LinearizedModel` (sets with tyres are not batchable:
:func:`~escooter_stability.model.batched.batchable`).  Per cell: the widest stable
interval, all of them, and the *wobble speed*, the lowest speed where the mode the
analysis names ``wobble`` (the front tyre's mode, steer-led, :mod:`.blocks`)
becomes unstable; a wobble unstable from the bottom of the range on has v_min.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from .boundaries import stability
from .results import AnalysisError, grid_values, StabilityResult, WOBBLE
from .speeds import speed_grid
from .studies import torus_wheels
from ..model import LinearizedModel, ModelError
from ..parameters import MODEL_SPECS, ScooterParameters

__all__ = ['CORNERING', 'RELAXATION', 'SCENARIOS', 'TyreStudy', 'tyre_study',
           'wobble_speed']

#: The axes: ``*_tyre.cornering_coefficient`` and ``*_tyre.relaxation_length``.
X_NAME, Y_NAME = 'cornering_coefficient', 'relaxation_length'
#: Default C_alpha: 5-50 /rad, 10 log-spaced values (bicycle tyres 11-17 /rad, the ES2's
#: estimate 15 /rad: docs/tyres.md).
CORNERING = tuple(np.geomspace(5.0, 50.0, 10).tolist())
#: Default sigma: 0-0.3 m, 11 values (bicycle tyres 0.2-0.3 m, the ES2's estimate 0.02 m).
RELAXATION = tuple(np.linspace(0.0, 0.3, 11).tolist())
#: The scenarios: (label, changes), alpha = 1 and 0.1, hoop and torus mu = 0.3.
SCENARIOS = tuple(
    (f'alpha = {alpha:g}, {wheel}',
     dict({'handlebar.inertia_scale': alpha},
          **({'rear_wheel.torus_aspect_ratio': 0.0, 'front_wheel.torus_aspect_ratio': 0.0}
             if wheel == 'hoop' else torus_wheels())))
    for alpha in (1.0, 0.1) for wheel in ('hoop', 'torus'))
_UNITS = {spec.name: spec.unit for spec in MODEL_SPECS}


def wobble_speed(result: StabilityResult) -> Optional[float]:
    """
    Return the lowest speed where the wobble becomes unstable (m/s), or None.

    ``result.v_min`` when a ``wobble`` column is unstable at the bottom of the range,
    else its lowest destabilizing crossing.  At v = 0 the relaxed tyres' modes sit on
    the imaginary axis (their real parts are rounding noise), so from rest the bottom is
    the grid's second speed.
    """
    sw = result.sweep
    columns = sw.columns(WOBBLE)
    if not columns:
        return None
    bottom = 1 if sw.speeds[0] == 0.0 and len(sw.speeds) > 1 else 0
    if np.max(sw.eigenvalues[bottom, columns].real) > 0.0:
        return result.v_min
    speeds = [c.speed for c in result.crossings if c.mode == WOBBLE and
              c.direction == 'destabilizing' and c.speed >= sw.speeds[bottom]]
    return min(speeds) if speeds else None


@dataclass(frozen=True)
class TyreStudy:
    """
    The self-stable range and the wobble speed on a (C_alpha, sigma) grid per scenario.

    Arrays are (len(scenarios), len(relaxation), len(cornering)): [s, i, j] is scenario
    ``scenarios[s]`` at sigma = ``relaxation[i]`` and C_alpha = ``cornering[j]``.
    ``lower``, ``upper`` and ``width`` describe the widest stable interval (m/s; NaN,
    NaN, 0 when there is none), ``total_width`` all of them, ``n_ranges`` how many;
    ``wobble_speed``, ``weave_speed`` and ``capsize_speed`` are as
    :func:`wobble_speed` and :class:`~.results.StabilityResult` have them (NaN: none).
    ``nonholonomic`` holds each scenario's stable ranges without tyres (None where that
    set has no steady motion); ``base_tyre`` the base set's (C_alpha, sigma) of the rear
    tyre, the preset's values unless changed (the figure marks it).
    """

    scenarios: Tuple[str, ...]
    changes: Tuple[Dict[str, Any], ...]
    cornering: np.ndarray
    relaxation: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    width: np.ndarray
    total_width: np.ndarray
    n_ranges: np.ndarray
    wobble_speed: np.ndarray
    weave_speed: np.ndarray
    capsize_speed: np.ndarray
    valid: np.ndarray
    errors: Dict[tuple, str]
    nonholonomic: Tuple[Optional[Tuple[Tuple[float, float], ...]], ...]
    v_min: float
    v_max: float
    step: float
    base_tyre: Tuple[float, float] = (math.nan, math.nan)

    def as_dict(self) -> Dict[str, Any]:
        """Return a JSON-serializable dict (NaN as None), speeds in m/s."""
        def grid(a):
            return [[None if isinstance(x, float) and math.isnan(x) else x for x in row]
                    for row in np.asarray(a).tolist()]
        x, y = f'*_tyre.{X_NAME}', f'*_tyre.{Y_NAME}'
        fields = ('lower', 'upper', 'width', 'total_width', 'wobble_speed', 'weave_speed',
                  'capsize_speed')
        return {
            'x': {'name': x, 'values': self.cornering.tolist()},
            'y': {'name': y, 'values': self.relaxation.tolist()},
            'units': {x: _UNITS[f'rear_tyre.{X_NAME}'], y: _UNITS[f'rear_tyre.{Y_NAME}'],
                      **{name: 'm/s' for name in fields}},
            'v_min': self.v_min, 'v_max': self.v_max, 'step': self.step,
            'base_tyre': {x: self.base_tyre[0], y: self.base_tyre[1]},
            'scenarios': [{
                'label': label, 'changes': changes,
                'nonholonomic_stable_ranges': (None if ranges is None
                                               else [list(r) for r in ranges]),
                **{name: grid(getattr(self, name)[s]) for name in fields},
                'n_ranges': self.n_ranges[s].tolist(), 'valid': self.valid[s].tolist(),
                'errors': [{'row': i, 'column': j, 'reason': r}
                           for (t, i, j), r in sorted(self.errors.items()) if t == s]}
                for s, (label, changes, ranges) in enumerate(
                    zip(self.scenarios, self.changes, self.nonholonomic))],
        }


def _tyres(cornering: float, relaxation: float) -> Dict[str, float]:
    return {f'{wheel}_tyre.{name}': value for wheel in ('rear', 'front')
            for name, value in ((X_NAME, cornering), (Y_NAME, relaxation))}


def tyre_study(base: ScooterParameters, cornering: Sequence[float] = CORNERING,
               relaxation: Sequence[float] = RELAXATION, v_min: float = 0.0,
               v_max: float = 10.0, step: float = 0.01,
               progress: Optional[Callable[[int, int], None]] = None,
               scenarios=SCENARIOS) -> TyreStudy:
    """
    Map the self-stable range and the wobble speed over ``cornering`` x ``relaxation``.

    Parameters
    ----------
    base : ScooterParameters
        The set every cell starts from; each scenario sets its alpha and wheels, and
        ``tyres.model`` is ``linear`` unless the base has another tyre model.
    cornering : sequence of float
        C_alpha (1/rad) of both tyres; a value the parameters refuse (<= 0) raises
        :class:`~escooter_stability.parameters.ParameterError`, as does a negative sigma.
    relaxation : sequence of float
        sigma (m) of both tyres.
    v_min, v_max, step : float
        The speed range and grid step of :func:`~.boundaries.stability`, m/s.
    progress : callable, optional
        ``progress(done, total)`` after each scenario's row of cells.
    scenarios : sequence of (str, dict)
        (label, changes) of each scenario, default :data:`SCENARIOS`.

    Returns
    -------
    TyreStudy

    """
    if not isinstance(base, ScooterParameters):
        raise AnalysisError('base must be a ScooterParameters')
    cs, sigmas = grid_values(X_NAME, cornering), grid_values(Y_NAME, relaxation)
    grid = speed_grid(v_min, v_max, step)
    v_min, v_max = float(grid[0]), float(grid[-1])
    model = base.tyres_model if base.tyres_model != 'nonholonomic' else 'linear'
    bases = [base.updated(dict(changes, **{'tyres.model': model}))
             for _, changes in scenarios]
    # Every set before any work: a refused value is one error, and nothing has run.
    cells = [[[b.updated(_tyres(c, sigma)) for c in cs] for sigma in sigmas] for b in bases]
    shape = (len(bases), len(sigmas), len(cs))
    lower, upper = np.full(shape, np.nan), np.full(shape, np.nan)
    width, total = np.zeros(shape), np.zeros(shape)
    n_ranges = np.zeros(shape, dtype=int)
    speeds = {name: np.full(shape, np.nan) for name in ('wobble', 'weave', 'capsize')}
    valid = np.ones(shape, dtype=bool)
    errors, nonholonomic = {}, []
    total_rows, done = len(bases) * len(sigmas), 0
    for s, b in enumerate(bases):
        try:
            ranges = stability(LinearizedModel(b.updated({'tyres.model': 'nonholonomic'})),
                               v_min, v_max, step).stable_ranges
            nonholonomic.append(tuple(tuple(r) for r in ranges))
        except (ModelError, AnalysisError):
            nonholonomic.append(None)
        for i, row in enumerate(cells[s]):
            for j, p in enumerate(row):
                try:
                    result = stability(LinearizedModel(p), v_min, v_max, step)
                except (ModelError, AnalysisError) as exc:
                    valid[s, i, j] = False
                    errors[(s, i, j)] = str(exc)
                    continue
                for name, value in (('wobble', wobble_speed(result)),
                                    ('weave', result.weave_speed),
                                    ('capsize', result.capsize_speed)):
                    if value is not None:
                        speeds[name][s, i, j] = value
                if result.stable_ranges:
                    lo, hi = max(result.stable_ranges, key=lambda r: r[1] - r[0])
                    lower[s, i, j], upper[s, i, j], width[s, i, j] = lo, hi, hi - lo
                    total[s, i, j] = sum(b - a for a, b in result.stable_ranges)
                    n_ranges[s, i, j] = len(result.stable_ranges)
            done += 1
            if progress is not None:
                progress(done, total_rows)
    return TyreStudy(scenarios=tuple(label for label, _ in scenarios),
                     changes=tuple(dict(c) for _, c in scenarios), cornering=cs,
                     relaxation=sigmas, lower=lower, upper=upper, width=width,
                     total_width=total, n_ranges=n_ranges, wobble_speed=speeds['wobble'],
                     weave_speed=speeds['weave'], capsize_speed=speeds['capsize'],
                     valid=valid, errors=errors, nonholonomic=tuple(nonholonomic),
                     v_min=float(v_min), v_max=float(v_max), step=float(step),
                     base_tyre=(float(base.get(f'rear_tyre.{X_NAME}')),
                                float(base.get(f'rear_tyre.{Y_NAME}'))))
