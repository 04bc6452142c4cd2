"""
The paper's stability studies (Sect. 4, Figs. 9-17), one callable each.

``STUDIES[name](v_min=0, v_max=10, step=0.01)`` returns a :class:`Study`: panels (the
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

from .core import stability, StabilityResult
from ..model import LinearizedModel
from ..parameters import ALTERNATIVE_RIDER_INERTIA, preset, ScooterParameters

__all__ = ['Curve', 'Panel', 'STUDIES', 'Study', 'run_study']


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


def _curve(label, name, changes, speeds):
    params = preset(name, **changes)
    result = stability(LinearizedModel(params), *speeds)
    return Curve(label=label, preset=name, changes=dict(changes), parameters=params,
                 result=result)


def _panel(title, specs, speeds):
    return Panel(title=title, curves=tuple(_curve(label, name, changes, speeds)
                                           for label, name, changes in specs))


def _torus(sigma=1.0):
    out = dict(_TORUS)
    out['rear_wheel.ellipse_aspect_ratio'] = out['front_wheel.ellipse_aspect_ratio'] = sigma
    return out


def bicycle_vs_escooter(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 9: the benchmark bicycle is self-stable for v_w < v < v_c, the ES2 nowhere."""
    s = (v_min, v_max, step)
    return Study('bicycle-vs-escooter', 'Bicycle and e-scooter benchmarks', 'Fig. 9', (
        _panel('(a) Meijaard et al. (2007) bicycle',
               [('bicycle', 'meijaard2007-bicycle', {})], s),
        _panel('(b) SEAT eXS ES2 e-scooter', [('e-scooter', _ES2, {})], s)))


def handlebar_inertia(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 10: scaling the handlebar inertia by alpha (Eq. 72)."""
    s = (v_min, v_max, step)
    return Study('handlebar-inertia', 'Influence of the handlebar inertia (alpha)',
                 'Fig. 10', (
                     _panel("ES2, I'_H = alpha I_H", [
                         (f'alpha = {a:g}', _ES2, {'handlebar.inertia_scale': a})
                         for a in (1.0, 0.5, 0.1)], s),))


def rider_inertia(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 11: the benchmark rider (Bm) vs the standing rider of Eq. 73 (Alt)."""
    s = (v_min, v_max, step)
    panels = []
    for tag, alpha in (('(a)', 1.0), ('(b)', 0.1)):
        a = {'handlebar.inertia_scale': alpha}
        panels.append(_panel(f'{tag} alpha = {alpha:g}', [
            ('Bm', _ES2, a), ('Alt', _ES2, dict(a, **_ALT))], s))
    return Study('rider-inertia', 'Influence of the rider inertia tensor (body B)',
                 'Fig. 11', tuple(panels))


def torus_aspect_ratio(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Figs. 12-13: hoop wheels vs toroidal wheels mu = 0.3 (sigma = 1)."""
    s = (v_min, v_max, step)
    panels = []
    for title, base in (('Fig. 12: Bm rider, alpha = 1', {}),
                        ('Fig. 13 (a): Alt rider, alpha = 1', dict(_ALT)),
                        ('Fig. 13 (b): Alt rider, alpha = 0.1',
                         dict(_ALT, **{'handlebar.inertia_scale': 0.1}))):
        panels.append(_panel(title, [('hoop', _ES2, base),
                                     ('torus mu = 0.3', _ES2, dict(base, **_torus()))], s))
    return Study('torus-aspect-ratio', 'Influence of the tori aspect ratios mu',
                 'Figs. 12-13', tuple(panels))


def ellipse_aspect_ratio(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 14: elliptic tube cross-section sigma = 0.9, 1, 1.1 at mu = 0.3."""
    s = (v_min, v_max, step)
    return Study('ellipse-aspect-ratio', 'Influence of the ellipse aspect ratios sigma',
                 'Fig. 14', (_panel('mu = 0.3', [
                     (f'sigma = {sg:g}', _ES2, _torus(sg)) for sg in (0.9, 1.0, 1.1)], s),))


def steer_axis_tilt(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 16: steer axis tilt nu = 16, 18 (reference), 20 deg, with Appendix A."""
    s = (v_min, v_max, step)
    panels = []
    for title, base in (('(a) hoop wheels', {}), ('(b) toroidal wheels mu = 0.3', _torus())):
        panels.append(_panel(title, [
            (f'nu = {deg:g} deg', _ES2, dict(base, **{
                'geometry.steer_axis_tilt': math.radians(deg)}))
            for deg in (16.0, 18.0, 20.0)], s))
    return Study('steer-axis-tilt', 'Influence of the steer axis tilt nu', 'Fig. 16',
                 tuple(panels))


def suspension(v_min=0.0, v_max=10.0, step=0.01) -> Study:
    """Fig. 17: rear and front suspensions (Eqs. 25-26) vs the rigid case."""
    s = (v_min, v_max, step)
    panels = []
    for title, base in (('(a) hoop wheels', {}), ('(b) toroidal wheels mu = 0.3', _torus())):
        panels.append(_panel(title, [
            ('Rigid', _ES2, base),
            ('Susp', _ES2, dict(base, **{'suspension.enabled': True}))], s))
    return Study('suspension', 'Influence of the rear and front suspensions', 'Fig. 17',
                 tuple(panels))


#: Study name -> callable(v_min=0, v_max=10, step=0.01) returning a :class:`Study`.
STUDIES: Dict[str, Callable[..., Study]] = {
    'bicycle-vs-escooter': bicycle_vs_escooter,
    'handlebar-inertia': handlebar_inertia,
    'rider-inertia': rider_inertia,
    'torus-aspect-ratio': torus_aspect_ratio,
    'ellipse-aspect-ratio': ellipse_aspect_ratio,
    'steer-axis-tilt': steer_axis_tilt,
    'suspension': suspension,
}


def run_study(name: str, v_min: float = 0.0, v_max: float = 10.0,
              step: float = 0.01) -> Study:
    """Run the study ``name`` of :data:`STUDIES` over [v_min, v_max]."""
    try:
        func = STUDIES[name]
    except KeyError:
        raise KeyError(f"unknown study {name!r}; known: {', '.join(STUDIES)}") from None
    return func(v_min, v_max, step)
