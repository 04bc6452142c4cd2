"""
Sensitivities of the boundaries (analysis/sensitivities.py) against finite differences.

Reference: central finite differences of the boundaries that stability() finds on
re-built models (Richardson-extrapolated, so their truncation error is far below the
tolerance; one-sided next to a bound of the parameter set), for every parameter.
"""

from escooter_stability.analysis import AnalysisError, sensitivities, stability
from escooter_stability.model import LinearizedModel
from escooter_stability.model.derivatives import parameter_names, parameter_value, with_value
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest
from scipy.linalg import eigvals
from scipy.optimize import brentq

from support.analysis_models import model_of

REL = 1e-6


def speeds_of(p):
    """Return the boundary speeds in the order sensitivities() lists them."""
    r = stability(LinearizedModel(p))
    return [b.speed for b in r.boundaries] + [x for x in (r.weave_speed, r.capsize_speed)
                                              if x is not None]


def finite_difference(p, name, h):
    """
    Return (difference, noise) of every boundary, Richardson-extrapolated.

    Central, or one-sided at a bound; noise is the sum of the stencil's |weights| times h.
    """
    q = parameter_value(p, name)

    def at(k):
        try:
            return np.array(speeds_of(with_value(p, name, q + k * h)))
        except ParameterError:
            return None

    plus, minus, plus2, minus2 = at(1), at(-1), at(2), at(-2)
    if minus is not None and minus2 is not None:
        d1, d2 = (plus - minus) / (2 * h), (plus2 - minus2) / (4 * h)
        return (4 * d1 - d2) / 3, 1.5
    base = np.array(speeds_of(p))
    # One-sided: second-order differences with steps h and 2h, extrapolated.
    d1 = (-3 * base + 4 * plus - plus2) / (2 * h)
    d2 = (-3 * base + 4 * plus2 - at(4)) / (4 * h)
    # Weights of (base, h, 2h, 4h): -7/4, 8/3, -1, 1/12 (over h): 5.5 in all.
    return (4 * d1 - d2) / 3, 5.5


@pytest.mark.parametrize('name, changes', [
    ('seat-exs-es2', {'handlebar.inertia_scale': 0.1}), ('meijaard2007-bicycle', {})])
def test_sensitivities_equal_finite_differences_of_stability(name, changes):
    p = preset(name, **changes)
    result = sensitivities(LinearizedModel(p))
    assert [b.kind for b in result.boundaries] == ['stable_range_end'] * 2 + [
        'weave_speed', 'capsize_speed']
    assert [b.speed for b in result.boundaries] == speeds_of(p)
    names = [n for n in parameter_names(p) if n not in result.skipped]
    # Both sets have hoop wheels (torus aspect ratio 0): those two are skipped, and the
    # upper body's mass 0 (a positive mass is another model, with U's states): nothing else.
    assert set(result.skipped) == {'rear_wheel.torus_aspect_ratio',
                                   'front_wheel.torus_aspect_ratio', 'upper_body.mass'}
    assert len(names) == len(parameter_names(p)) - 3
    for param in names:
        q = parameter_value(p, param)
        h = 2e-4 * max(abs(q), 0.01)
        fd, noise = finite_difference(p, param, h)
        for b, ref in zip(result.boundaries, fd):
            ours = b.sensitivities[param]['derivative']
            # stability() is exact to ~1e-12 m/s (its docstring); the extrapolated
            # difference amplifies that by its stencil's weights / h (1.5 central, 5.5
            # one-sided, at a bound such as arms.damping = 0): the difference's own noise.
            assert abs(ours - ref) <= REL * abs(ref) + 2 * noise * 1e-12 / h, (
                param, b.kind, ours, ref)
            if q != 0:
                assert b.sensitivities[param]['elasticity'] == pytest.approx(
                    q * ours / b.speed, rel=1e-12)


def test_ranking_is_the_width_change_per_percent():
    p = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
    result = sensitivities(LinearizedModel(p))
    lo, hi = result.stable_range
    ends = {b.speed: b for b in result.boundaries if b.kind == 'stable_range_end'}
    changes = [change for _, change in result.ranking]
    assert changes == sorted(changes, reverse=True)
    for param, change in result.ranking[:5]:
        d = ends[hi].sensitivities[param]['derivative'] - \
            ends[lo].sensitivities[param]['derivative']
        assert change == pytest.approx(d * parameter_value(p, param) / 100, rel=1e-12)


def test_no_boundary_no_sensitivity_and_bad_model():
    result = sensitivities(model_of())  # alpha = 1: never self-stable
    assert result.stable_range is None and result.ranking == ()
    assert all(b.kind in ('weave_speed', 'capsize_speed') for b in result.boundaries)
    with pytest.raises(AnalysisError, match='LinearizedModel'):
        sensitivities(object())


_TYRES = {'tyres.model': 'linear', 'handlebar.inertia_scale': 0.1}
_NO_TRAIL = {f'{w}_tyre.pneumatic_trail': 0.0 for w in ('rear', 'front')}
_RELAXED = {f'{w}_tyre.relaxation_length': 0.3 for w in ('rear', 'front')}
#: Parameters checked besides the tyres'.
_OTHERS = ('geometry.wheelbase', 'rear_body.mass', 'handlebar.com[0]', 'front_wheel.radius',
           'geometry.steer_axis_tilt')


def eigenvalue_crossings(p, crossings):
    """
    Return the speed where each crossing eigenvalue of ``p``'s lateral block has Re = 0.

    ``crossings`` are (v_b, lambda_b) of the unchanged set; the eigenvalue followed is
    the one nearest lambda_b, its real part's root found by Brent's method to 1e-15.
    Independent of ``stability()``'s determinants: with tyres (|L| ~ 1e6) their roots
    are good to ~1e-9 m/s only, the eigenvalue's to ~1e-12.
    """
    model = LinearizedModel(p)
    lat = np.ix_(model.lateral_indices, model.lateral_indices)
    out = []
    for v_b, lam in crossings:
        def re(v, lam=lam):
            values = eigvals(model.jacobian(v)[lat])
            return float(values[np.argmin(np.abs(values - lam))].real)
        width = next(w for w in (2e-3, 2e-2, 1e-1) if re(v_b - w) * re(v_b + w) < 0)
        out.append(brentq(re, v_b - width, v_b + width, xtol=1e-15, rtol=1e-15))
    return np.array(out)


def eigenvalue_difference(p, name, h, crossings):
    """Return the Richardson-extrapolated difference of :func:`eigenvalue_crossings`."""
    q = parameter_value(p, name)

    def at(k):
        try:
            return eigenvalue_crossings(with_value(p, name, q + k * h), crossings)
        except ParameterError:
            return None
    plus, minus, plus2, minus2 = at(1), at(-1), at(2), at(-2)
    if minus is not None and minus2 is not None:
        return (4 * (plus - minus) / (2 * h) - (plus2 - minus2) / (4 * h)) / 3, 1.5
    base = eigenvalue_crossings(p, crossings)
    d1 = (-3 * base + 4 * plus - plus2) / (2 * h)
    d2 = (-3 * base + 4 * plus2 - at(4)) / (4 * h)
    return (4 * d1 - d2) / 3, 5.5


@pytest.mark.parametrize('name, changes, modes, skipped', [
    # ES2 defaults (both tyres relax, t_p = 5 mm): a 0.03 m/s window; its lower end is
    # the weave pair's crossing (named after the capsize branch the tracking follows).
    ('seat-exs-es2', _TYRES, {'capsize'}, set()),
    # sigma = 0.3 m, t_p = 0: the wobble closes the range (the tyre oracle's 7.7256 m/s).
    ('seat-exs-es2', dict(_TYRES, **_NO_TRAIL, **_RELAXED), {'weave', 'wobble'}, set()),
    # A rear tyre without relaxation: J has the J_{-1} / v term, its sigma = 0 no derivative.
    ('meijaard2007-bicycle', {'tyres.model': 'linear', **_NO_TRAIL,
                              'rear_tyre.relaxation_length': 0.0}, {'weave', 'capsize'},
     {'rear_tyre.relaxation_length'})])
def test_sensitivities_with_tyres_equal_finite_differences(name, changes, modes, skipped):
    """
    The tyre coefficients are ranked with the rest; every derivative is exact.

    Reference: differences of the speeds where the crossing eigenvalue's real part
    vanishes (:func:`eigenvalue_crossings`), for every tyre coefficient and five others.
    """
    p = preset(name, **changes)
    model = LinearizedModel(p)
    assert (model.J_inverse is not None) == bool(skipped)
    result = sensitivities(model)
    assert [b.speed for b in result.boundaries] == speeds_of(p)
    assert {b.mode for b in result.boundaries if b.kind == 'stable_range_end'} == modes
    tyre = [n for n in parameter_names(p) if '_tyre.' in n]
    assert len(tyre) == 8 and set(tyre) & set(result.skipped) == skipped
    assert set(tyre) - skipped <= {n for n, _ in result.ranking}
    lat = np.ix_(model.lateral_indices, model.lateral_indices)
    crossings = []
    for b in result.boundaries:
        values = eigvals(model.jacobian(b.speed)[lat])
        crossings.append((b.speed, values[np.argmin(np.abs(values.real))]))
    for param in [n for n in tyre if n not in skipped] + list(_OTHERS):
        q = parameter_value(p, param)
        # Small steps: the wobble speed moves by 964 m/s per m of wheelbase.
        h = 2e-5 * max(abs(q), 0.01)
        fd, noise = eigenvalue_difference(p, param, h, crossings)
        for b, ref in zip(result.boundaries, fd):
            ours = b.sensitivities[param]['derivative']
            assert abs(ours - ref) <= REL * abs(ref) + 2 * noise * 1e-12 / h, (
                param, b.kind, ours, ref)
    if name == 'seat-exs-es2' and 'rear_tyre.pneumatic_trail' not in changes:
        # A millimetre of trail moves the ES2's capsize speed by 2.6 m/s (docs/tyres.md):
        # of the tyre coefficients the front trail moves the window most.
        change = dict(result.ranking)
        assert max(tyre, key=lambda n: abs(change[n])) == 'front_tyre.pneumatic_trail'
