"""
dJ/dp of model/derivatives.py against finite differences of re-built models.

Reference: Richardson-extrapolated central differences of J0, J1, J2 of models built
from parameter sets changed by +-h and +-2h through ``ScooterParameters.updated`` (the
full validation), with and without suspensions and with toroidal wheels.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.model.derivatives import (jacobian_derivatives, parameter_names,
                                                  parameter_value, with_value)
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest


def stacked(p):
    m = LinearizedModel(p)
    return np.stack([m.J0, m.J1, m.J2])


# Values on or within 2h of a bound of their spec, which the central difference crosses:
# rider.height 0 (no body model), arms.stiffness and arms.damping 0 (no arms), the
# upper body's lean joint stiffness and damping 0, an
# ellipse aspect ratio 0 (a hoop wheel), and the handlebar inertia [0.42, 0.63, 0.23,
# -0.3]: its principal moments 0.6397 and 0.0103 obey the triangle inequality 0.6397 <=
# 0.63 + 0.0103 by 6e-4, less than 2h = 1.3e-3 of Iyy or Ixz.
_ON_A_BOUND = {'rider.height', 'arms.stiffness', 'arms.damping', 'handlebar.inertia[1]',
               'handlebar.inertia[3]', 'upper_body.stiffness', 'upper_body.damping'}


@pytest.mark.parametrize('name, changes, refused', [
    ('seat-exs-es2-full', {}, _ON_A_BOUND),
    ('seat-exs-es2-full', {'rear_wheel.torus_aspect_ratio': 0.3,
                           'rear_wheel.ellipse_aspect_ratio': 0.8}, _ON_A_BOUND),
    ('seat-exs-es2', {'front_wheel.torus_aspect_ratio': 0.2,
                      'front_wheel.ellipse_aspect_ratio': 1.2},
     _ON_A_BOUND | {'rear_wheel.ellipse_aspect_ratio'}),
    # The upper body U (issue 20): its parameters too, through _generated_upper_body.
    ('seat-exs-es2-full', {'upper_body.mass': 38.0, 'upper_body.com': (0.42, 1.35),
                           'upper_body.inertia': (2.9, 2.5, 0.6, -0.15),
                           'upper_body.joint': (0.38, 1.02), 'upper_body.stiffness': 900.0,
                           'upper_body.damping': 25.0},
     _ON_A_BOUND - {'upper_body.stiffness', 'upper_body.damping'})])
def test_derivatives_of_J_equal_finite_differences(name, changes, refused):
    p = preset(name, **changes)
    d = jacobian_derivatives(LinearizedModel(p))
    assert set(d.names) | set(d.skipped) == set(parameter_names(p))
    ours = np.stack([d.dJ0, d.dJ1, d.dJ2], axis=1)
    checked, skipped = 0, set()
    for k, param in enumerate(d.names):
        q = parameter_value(p, param)
        h = 1e-3 * max(abs(q), 0.01)
        try:
            J = {i: stacked(with_value(p, param, q + i * h)) for i in (1, -1, 2, -2)}
        except ParameterError:
            skipped.add(param)
            continue
        fd = (4 * (J[1] - J[-1]) / (2 * h) - (J[2] - J[-2]) / (4 * h)) / 3
        scale = max(np.max(np.abs(fd)), np.max(np.abs(stacked(p))) * 1e-9 / h)
        assert np.max(np.abs(ours[k] - fd)) <= 1e-6 * scale, param
        checked += 1
    assert skipped == refused
    assert checked == len(d.names) - len(refused)


def stacked_with_tyres(p):
    m = LinearizedModel(p)
    inverse = np.zeros_like(m.J0) if m.J_inverse is None else m.J_inverse
    return np.stack([inverse, m.J0, m.J1, m.J2])


@pytest.mark.parametrize('changes, skipped', [
    ({}, set()),
    # A rear tyre without relaxation (J_{-1} / v), suspensions and a toroidal front wheel.
    ({'rear_tyre.relaxation_length': 0.0, 'suspension.enabled': True,
      'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0},
     {'rear_tyre.relaxation_length'})])
def test_derivatives_of_J_with_tyres_equal_finite_differences(changes, skipped):
    """With linear tyres: J_{-1} too, and the tyre coefficients among the parameters."""
    p = preset('seat-exs-es2', **{'tyres.model': 'linear'}, **changes)
    model = LinearizedModel(p)
    d = jacobian_derivatives(model)
    assert set(d.names) | set(d.skipped) == set(parameter_names(p))
    tyre = {n for n in parameter_names(p) if '_tyre.' in n}
    # C_alpha, C_gamma, sigma, t_p of both tyres; not the magic formula's mu, C, E.
    assert len(tyre) == 8 and tyre & set(d.skipped) == skipped
    assert (d.dJ_inverse is None) == (model.J_inverse is None)
    inverse = np.zeros_like(d.dJ0) if d.dJ_inverse is None else d.dJ_inverse
    ours = np.stack([inverse, d.dJ0, d.dJ1, d.dJ2], axis=1)
    checked = set()
    for k, param in enumerate(d.names):
        q = parameter_value(p, param)
        h = 1e-3 * max(abs(q), 0.01)
        try:
            J = {i: stacked_with_tyres(with_value(p, param, q + i * h)) for i in (1, -1, 2, -2)}
        except ParameterError:
            continue
        fd = (4 * (J[1] - J[-1]) / (2 * h) - (J[2] - J[-2]) / (4 * h)) / 3
        scale = max(np.max(np.abs(fd)), np.max(np.abs(stacked_with_tyres(p))) * 1e-9 / h)
        assert np.max(np.abs(ours[k] - fd)) <= 1e-6 * scale, param
        checked.add(param)
    assert tyre - skipped <= checked
    # at(v) is J_{-1} / v + J0 + v J1 + v^2 J2 of the derivatives.
    assert np.allclose(d.at(3.0), inverse / 3.0 + d.dJ0 + 3.0 * d.dJ1 + 9.0 * d.dJ2,
                       rtol=1e-14, atol=0.0)
    # A magic-formula set is analysed at its slope at zero slip: the same derivatives.
    magic = jacobian_derivatives(LinearizedModel(p.updated({'tyres.model': 'magic-formula'})))
    assert magic.names == d.names
    np.testing.assert_array_equal(magic.dJ0, d.dJ0)
