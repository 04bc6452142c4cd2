"""
The paper's stability studies (Sect. 4, Figs. 9-17), one callable each.

``STUDIES[name](v_min=0, v_max=10, step=0.01, **options)`` returns a :class:`Study`: panels (the
paper's sub-figures) of curves (one parameter set each, with its tracked sweep and
exact stable ranges).  ``escooter-stability study NAME --plot FILE.png`` draws one.

The scenarios of the paper's Fig. 8 chart, all from the ``seat-exs-es2`` preset (Table 1,
hoop wheels, rigid) unless said otherwise:

=====================  ========  =====================================================
study                  figures   curves
=====================  ========  =====================================================
bicycle-vs-escooter    9         Meijaard benchmark bicycle; ES2
handlebar-inertia      10        alpha = 1, 0.5, 0.1 (Eq. 72)
rider-inertia          11        Bm (Table 1) vs Alt (Eq. 73) rider; alpha = 1 and 0.1
torus-aspect-ratio     12, 13    hoop vs torus mu = 0.3 (sigma = 1): Bm alpha = 1; Alt
                                 alpha = 1; Alt alpha = 0.1
ellipse-aspect-ratio   14        mu = 0.3, sigma = 0.9, 1, 1.1
steer-axis-tilt        16        nu = 16, 18, 20 deg; hoop and torus (mu = 0.3)
suspension             17        rigid vs suspensions; hoop and torus (mu = 0.3)
=====================  ========  =====================================================
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, List, Mapping, Tuple

from .boundaries import stability
from .results import StabilityResult
from ..model import LinearizedModel
from ..parameters import ALTERNATIVE_RIDER_INERTIA, preset, ScooterParameters

__all__ = ['Curve', 'Panel', 'STUDIES', 'Study', 'run_study', 'torus_wheels']


@dataclass(frozen=True)
class Curve:
    """One scenario: its label, parameter changes, parameters and stability result."""

    label: str
    preset: str
    changes: Mapping[str, Any]
    parameters: ScooterParameters
    result: StabilityResult

    @property
    def sweep(self):
        """Return the tracked eigenvalue sweep of this scenario."""
        return self.result.sweep


@dataclass(frozen=True)
class Panel:
    """One sub-figure: a title and the curves drawn together."""

    title: str
    curves: Tuple[Curve, ...]


@dataclass(frozen=True)
class Study:
    """A paper study: name, title, the paper figures it reproduces and its panels."""

    name: str
    title: str
    figures: str
    panels: Tuple[Panel, ...]

    def summary(self) -> List[Dict[str, Any]]:
        """Return one row per curve: panel, label, stable ranges, v_w, v_c (m/s)."""
        rows = []
        for panel in self.panels:
            for curve in panel.curves:
                r = curve.result
                rows.append({'panel': panel.title, 'label': curve.label,
                             'preset': curve.preset, 'changes': dict(curve.changes),
                             'stable_ranges': [[lo, hi] for lo, hi in r.stable_ranges],
                             'weave_speed': r.weave_speed,
                             'capsize_speed': r.capsize_speed})
        return rows


_TORUS = {'rear_wheel.torus_aspect_ratio': 0.3, 'rear_wheel.ellipse_aspect_ratio': 1.0,
          'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0}
_ALT = {'rear_body.inertia': list(ALTERNATIVE_RIDER_INERTIA)}
_ES2 = 'seat-exs-es2'


def torus_wheels(sigma=1.0):
    """Return the changes of the paper's toroidal wheels (mu = 0.3) of ellipse ratio sigma."""
    out = dict(_TORUS)
    out['rear_wheel.ellipse_aspect_ratio'] = out['front_wheel.ellipse_aspect_ratio'] = sigma
    return out


def _build(name, title, figures, panels, v_min, v_max, step, base_preset=_ES2,
           base_changes=None, progress=None) -> Study:
    """
    Run every curve of ``panels`` = [(title, [(label, preset, changes), ...]), ...].

    ``base_preset`` replaces the ES2 preset of the e-scooter curves and ``base_changes``
    ({dotted name: value}) is applied to every curve before the curve's own changes.
    ``progress(done, total)`` is called after each curve.
    """
    base_changes = dict(base_changes or {})
    total = sum(len(curves) for _, curves in panels)
    done = 0
    out = []
    for panel_title, curves in panels:
        built = []
        for label, preset_name, changes in curves:
            preset_name = base_preset if preset_name == _ES2 else preset_name
            merged = dict(base_changes, **changes)
            params = preset(preset_name, **merged)
            result = stability(LinearizedModel(params), v_min, v_max, step)
            built.append(Curve(label=label, preset=preset_name, changes=merged,
                               parameters=params, result=result))
            done += 1
            if progress is not None:
                progress(done, total)
        out.append(Panel(title=panel_title, curves=tuple(built)))
    return Study(name=name, title=title, figures=figures, panels=tuple(out))


def bicycle_vs_escooter(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 9: the benchmark bicycle is self-stable for v_w < v < v_c, the ES2 nowhere."""
    return _build('bicycle-vs-escooter', 'Bicycle and e-scooter benchmarks', 'Fig. 9', [
        ('(a) Meijaard et al. (2007) bicycle', [('bicycle', 'meijaard2007-bicycle', {})]),
        ('(b) SEAT eXS ES2 e-scooter', [('e-scooter', _ES2, {})]),
    ], v_min, v_max, step, **options)


def handlebar_inertia(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 10: scaling the handlebar inertia by alpha (Eq. 72)."""
    return _build('handlebar-inertia', 'Influence of the handlebar inertia (alpha)',
                  'Fig. 10', [
                      ("ES2, I'_H = alpha I_H", [
                          (f'alpha = {a:g}', _ES2, {'handlebar.inertia_scale': a})
                          for a in (1.0, 0.5, 0.1)]),
                  ], v_min, v_max, step, **options)


def rider_inertia(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 11: the benchmark rider (Bm) vs the standing rider of Eq. 73 (Alt)."""
    panels = []
    for tag, alpha in (('(a)', 1.0), ('(b)', 0.1)):
        a = {'handlebar.inertia_scale': alpha}
        curves = [('Bm', _ES2, a), ('Alt', _ES2, dict(a, **_ALT))]
        panels.append((f'{tag} alpha = {alpha:g}', curves))
    return _build('rider-inertia', 'Influence of the rider inertia tensor (body B)',
                  'Fig. 11', panels, v_min, v_max, step, **options)


def torus_aspect_ratio(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Figs. 12-13: hoop wheels vs toroidal wheels mu = 0.3 (sigma = 1)."""
    panels = []
    for title, base in (('Fig. 12: Bm rider, alpha = 1', {}),
                        ('Fig. 13 (a): Alt rider, alpha = 1', dict(_ALT)),
                        ('Fig. 13 (b): Alt rider, alpha = 0.1',
                         dict(_ALT, **{'handlebar.inertia_scale': 0.1}))):
        panels.append((title, [('hoop', _ES2, base),
                               ('torus mu = 0.3', _ES2, dict(base, **torus_wheels()))]))
    return _build('torus-aspect-ratio', 'Influence of the tori aspect ratios mu',
                  'Figs. 12-13', panels, v_min, v_max, step, **options)


def ellipse_aspect_ratio(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 14: elliptic tube cross-section sigma = 0.9, 1, 1.1 at mu = 0.3."""
    return _build('ellipse-aspect-ratio', 'Influence of the ellipse aspect ratios sigma',
                  'Fig. 14', [('mu = 0.3', [(f'sigma = {sg:g}', _ES2, torus_wheels(sg))
                                            for sg in (0.9, 1.0, 1.1)])],
                  v_min, v_max, step, **options)


def steer_axis_tilt(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 16: steer axis tilt nu = 16, 18 (reference), 20 deg, with Appendix A."""
    panels = []
    for title, base in (('(a) hoop wheels', {}), ('(b) toroidal wheels mu = 0.3', torus_wheels())):
        panels.append((title, [
            (f'nu = {deg:g} deg', _ES2, dict(base, **{
                'geometry.steer_axis_tilt': math.radians(deg)}))
            for deg in (16.0, 18.0, 20.0)]))
    return _build('steer-axis-tilt', 'Influence of the steer axis tilt nu', 'Fig. 16',
                  panels, v_min, v_max, step, **options)


def suspension(v_min=0.0, v_max=10.0, step=0.01, **options) -> Study:
    """Fig. 17: rear and front suspensions (Eqs. 25-26) vs the rigid case."""
    panels = []
    for title, base in (('(a) hoop wheels', {}), ('(b) toroidal wheels mu = 0.3', torus_wheels())):
        panels.append((title, [('Rigid', _ES2, base),
                               ('Susp', _ES2, dict(base, **{'suspension.enabled': True}))]))
    return _build('suspension', 'Influence of the rear and front suspensions', 'Fig. 17',
                  panels, v_min, v_max, step, **options)


#: Study name -> callable(v_min=0, v_max=10, step=0.01, **options) returning a :class:`Study`.
STUDIES: Dict[str, Callable[..., Study]] = {
    'bicycle-vs-escooter': bicycle_vs_escooter,
    'handlebar-inertia': handlebar_inertia,
    'rider-inertia': rider_inertia,
    'torus-aspect-ratio': torus_aspect_ratio,
    'ellipse-aspect-ratio': ellipse_aspect_ratio,
    'steer-axis-tilt': steer_axis_tilt,
    'suspension': suspension,
}


def run_study(name: str, v_min: float = 0.0, v_max: float = 10.0, step: float = 0.01,
              **options) -> Study:
    """
    Run the study ``name`` of :data:`STUDIES` over [v_min, v_max].

    ``options``: ``base_preset``, ``base_changes``, ``progress`` (see ``_build``).
    """
    try:
        func = STUDIES[name]
    except KeyError:
        raise KeyError(f"unknown study {name!r}; known: {', '.join(STUDIES)}") from None
    return func(v_min, v_max, step, **options)
