"""
The tyre study (analysis/tyre_study.py): the wobble speed and the stiff-tyre limit.

References: the tyre oracle (``support/tyre_oracle.py``, a second derivation of the
linear tyres), whose wobble eigenvalue must cross the imaginary axis at the study's
wobble speed; the nonholonomic model, which stiff tyres must approach like 1/C.
"""

from escooter_stability.analysis import AnalysisError
from escooter_stability.analysis.results import WOBBLE
from escooter_stability.analysis.tyre_study import SCENARIOS, tyre_study
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest
from scipy.optimize import brentq
from support import tyre_oracle as to

NO_TRAIL = {f'{w}_tyre.pneumatic_trail': 0.0 for w in ('rear', 'front')}
ALPHA_01 = SCENARIOS[2:]  # alpha = 0.1: hoop, torus


def wobble_branch(p, oracle):
    """Return Re of the oracle's eigenvalue nearest the package's wobble, as f(v)."""
    model = LinearizedModel(p)

    def real_part(v):
        from escooter_stability.analysis import eigenvalues
        ours = eigenvalues(model, v)
        wobble = [x for n, x in zip(ours.modes, ours.eigenvalues) if n == WOBBLE]
        theirs = oracle.lateral_eigenvalues(v)
        return float(theirs[np.argmin(np.abs(theirs - wobble[0]))].real)
    return real_part


def test_the_wobble_speed_is_where_the_oracles_wobble_crosses():
    """The wobble at sigma = 0.3 m, C_alpha = 15 /rad, t_p = 0: hoop and torus, alpha 0.1."""
    study = tyre_study(preset('seat-exs-es2', **NO_TRAIL), [15.0], [0.3], 0.0, 10.0, 0.05,
                       scenarios=ALPHA_01)
    tyre = to.Tyre(cornering=15.0, camber=0.6, relaxation=0.3)
    for s, (label, changes) in enumerate(ALPHA_01):
        speed = study.wobble_speed[s, 0, 0]
        assert 2.0 < speed < 9.0, label
        p = preset('seat-exs-es2', **NO_TRAIL, **changes, **{
            'tyres.model': 'linear', 'rear_tyre.relaxation_length': 0.3,
            'front_tyre.relaxation_length': 0.3})
        f = wobble_branch(p, to.TyreOracle(p, tyre, tyre))
        reference = brentq(f, speed - 0.2, speed + 0.2, xtol=1e-12)
        assert abs(speed - reference) < 1e-8, label
    # The hoop's range ends where the wobble sets in (the oracle's 7.7256 m/s).
    assert study.upper[0, 0, 0] == pytest.approx(study.wobble_speed[0, 0, 0], abs=1e-9)
    assert study.width[1, 0, 0] == 0.0 and study.nonholonomic[1] == ()


def test_a_wobble_unstable_from_rest_has_the_bottom_speed():
    """At C_alpha = 5 /rad, sigma = 0.3 m, torus, the oracle's wobble grows at every speed."""
    p = preset('seat-exs-es2', **{'tyres.model': 'linear'}, **ALPHA_01[1][1], **{
        f'{w}_tyre.{n}': x for w in ('rear', 'front')
        for n, x in (('cornering_coefficient', 5.0), ('relaxation_length', 0.3))})
    study = tyre_study(p, [5.0], [0.3], 0.0, 10.0, 0.05, scenarios=ALPHA_01[1:])
    assert study.wobble_speed[0, 0, 0] == 0.0
    tyre = to.Tyre(cornering=5.0, camber=0.6, relaxation=0.3, trail=0.005)
    f = wobble_branch(p, to.TyreOracle(p, tyre, tyre))
    assert all(f(v) > 0.0 for v in (0.05, 1.0, 5.0, 10.0))


def test_stiff_tyres_give_the_nonholonomic_range():
    """With sigma = C_gamma = t_p = 0 and C_alpha x 10 the ends' gap falls like 1/C."""
    base = preset('seat-exs-es2', **NO_TRAIL, **{
        f'{w}_tyre.camber_coefficient': 0.0 for w in ('rear', 'front')})
    study = tyre_study(base, [150.0, 1500.0, 15000.0], [0.0], 0.0, 10.0, 0.05,
                       scenarios=ALPHA_01[:1])
    (lo, hi), = study.nonholonomic[0]
    gaps = np.maximum(abs(study.lower[0, 0] - lo), abs(study.upper[0, 0] - hi))
    assert gaps[-1] < 1e-4 and np.all(gaps[1:] < 0.2 * gaps[:-1] + 1e-9)
    assert np.all(np.isnan(study.wobble_speed))  # sigma = 0: no force state, no wobble


def test_bad_axes_are_refused_before_any_work():
    base = preset('seat-exs-es2')
    with pytest.raises(ParameterError, match='rear_tyre.relaxation_length'):
        tyre_study(base, [15.0], [-0.1])
    with pytest.raises(ParameterError, match='cornering_coefficient'):
        tyre_study(base, [0.0], [0.1])
    with pytest.raises(AnalysisError, match='at least one value'):
        tyre_study(base, [], [0.1])
    with pytest.raises(AnalysisError, match='ScooterParameters'):
        tyre_study(object(), [15.0], [0.1])
