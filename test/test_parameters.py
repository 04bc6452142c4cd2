"""Parameter set: Table 1 defaults, Appendix A geometry, wheels, validation, presets."""

import math

from escooter_stability.parameters import (ALTERNATIVE_RIDER_INERTIA, parameter_specs,
                                           ParameterError, preset, PRESETS,
                                           ScooterParameters)
import pytest

REQUIRED_NAMES = [
    'geometry.wheelbase', 'geometry.steer_axis_tilt', 'rear_body.mass', 'rear_body.inertia',
    'handlebar.mass', 'handlebar.inertia', 'handlebar.inertia_scale',
    'rear_wheel.radius', 'rear_wheel.mass', 'rear_wheel.torus_aspect_ratio',
    'rear_wheel.ellipse_aspect_ratio', 'front_wheel.radius', 'front_wheel.mass',
    'front_wheel.torus_aspect_ratio', 'front_wheel.ellipse_aspect_ratio',
    'rear_suspension.mass', 'rear_suspension.stiffness', 'rear_suspension.damping',
    'front_suspension.mass', 'front_suspension.stiffness', 'front_suspension.damping',
    'suspension.enabled', 'gravity']


def test_table_1_defaults_in_si_units():
    p = ScooterParameters()
    assert p.get('geometry.wheelbase') == 0.925
    assert p.get('geometry.steer_axis_tilt') == math.pi / 10
    assert p.get('rear_body.com') == (0.406, 0.912)
    assert p.get('rear_body.inertia') == (13.54, 13.39, 1.03, -0.22)
    assert p.get('handlebar.inertia') == (0.42, 0.63, 0.23, -0.3)
    assert p.get('front_suspension.stiffness') == 122050.0  # 122.05 N/mm
    assert p.get('rear_suspension.stiffness') == 1202.18
    assert p.get('front_suspension.damping') == 221.61
    assert p.get('rear_suspension.damping') == 12.28
    assert (p.rear_body_mass, p.handlebar_mass) == (77.0, 7.5)


def test_required_dotted_names_exist_and_round_trip():
    names = [spec.name for spec in parameter_specs()]
    assert set(REQUIRED_NAMES) <= set(names)
    p = ScooterParameters()
    assert ScooterParameters().updated(p.as_dict()) == p


def test_rigid_case_merges_suspension_masses_keeping_total_mass():
    rigid = ScooterParameters()
    suspended = rigid.updated({'suspension.enabled': True})
    assert rigid.body_masses() == {'B': 77.5, 'H': 8.0, 'SR': 0.0, 'SF': 0.0}
    assert suspended.body_masses() == {'B': 77.0, 'H': 7.5, 'SR': 0.5, 'SF': 0.5}
    assert rigid.total_mass == suspended.total_mass


def appendix_a(nu, w=0.925, r_f=0.105, x_b=0.406, z_b=0.912, x_h=0.733, z_h=0.696):
    """Eqs. (74)-(79) exactly as printed, with b*, l* at nu* = 18 deg."""
    def c(n):
        return r_f * math.tan(n)

    def b_of(n, xh, zh):
        return ((xh - w - c(n)) * math.sin(2 * n) - zh * math.cos(2 * n) + 2 * z_b - zh) / (
            2 * math.cos(n))

    def l_of(n):
        return (2 * z_b - r_f - c(n) * math.sin(2 * n) - r_f * math.cos(2 * n)) / (
            2 * math.cos(n))

    nu_ref = math.pi / 10
    b_ref, l_ref = b_of(nu_ref, x_h, z_h), l_of(nu_ref)
    xh = w - (l_ref - b_ref) * math.sin(nu)
    zh = r_f + (l_ref - b_ref) * math.cos(nu)
    return {'c': c(nu), 'x_I': w + c(nu) - x_b - z_b * math.tan(nu), 'x_H': xh, 'z_H': zh,
            'b': b_of(nu, xh, zh), 'l': l_of(nu), 's_star': l_of(nu) - b_of(nu, xh, zh)}


@pytest.mark.parametrize('degrees', [10, 16, 18, 20, 25])
def test_derived_geometry_follows_appendix_a(degrees):
    nu = math.radians(degrees)
    g = preset('seat-exs-es2', **{'geometry.steer_axis_tilt': nu}).geometry
    ref = appendix_a(nu)
    assert g.trail == pytest.approx(ref['c'], abs=1e-12)
    assert g.x_I == pytest.approx(ref['x_I'], abs=1e-12)
    assert g.l == pytest.approx(ref['l'], abs=1e-12)
    assert g.b == pytest.approx(ref['b'], abs=1e-12)
    assert g.spring_natural_length == pytest.approx(ref['s_star'], abs=1e-12)
    assert g.handlebar_com[0] == pytest.approx(ref['x_H'], abs=1e-12)
    assert g.handlebar_com[1] == pytest.approx(ref['z_H'], abs=1e-12)
    assert g.handlebar_axis_offset == pytest.approx(0.0, abs=1e-15)


def test_es2_handlebar_is_table_1_placed_on_the_steer_axis():
    x_h, z_h = ScooterParameters().handlebar_com
    assert (x_h, z_h) == pytest.approx((0.733, 0.696), abs=5e-4)  # Table 1, to the mm
    assert (x_h, z_h) != (0.733, 0.696)


def test_torus_wheel_geometry_and_inertia():
    p = preset('seat-exs-es2', **{'rear_wheel.torus_aspect_ratio': 0.3,
                                  'rear_wheel.ellipse_aspect_ratio': 0.9})
    w = p.rear_wheel
    rho, a = 0.096 / 1.3, 0.096 * 0.3 / 1.3
    b = 0.9 * a
    assert w.major_radius + w.tube_radius == pytest.approx(0.096, rel=1e-15)
    assert (w.major_radius, w.tube_radius, w.tube_minor_radius) == pytest.approx((rho, a, b))
    assert w.inertia_axial == pytest.approx(0.65 * (4 * rho**2 + 3 * a**2 + 2 * b**2) / 8)
    assert w.inertia_spin == pytest.approx(0.65 * (4 * rho**2 + 3 * a**2) / 4)
    assert w.profile_curvature_ratio == pytest.approx(1 - 1 / 0.81)
    hoop = ScooterParameters().rear_wheel
    assert hoop.is_hoop and hoop.inertia_spin == pytest.approx(0.65 * 0.096**2)


def test_alpha_scales_the_handlebar_inertia():
    p = preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
    assert p.scaled_handlebar_inertia() == pytest.approx((0.042, 0.063, 0.023, -0.03))
    assert preset('seat-exs-es2', **{'rear_body.inertia': ALTERNATIVE_RIDER_INERTIA})


@pytest.mark.parametrize('changes, fragment', [
    ({'rear_body.mass': 0.0}, 'rear_body.mass = 0.0 kg is refused (out of range)'),
    ({'handlebar.mass': -1.0}, 'handlebar.mass must be a finite number > 0'),
    ({'front_wheel.radius': 0.0}, 'front_wheel.radius = 0.0 m is refused'),
    ({'rear_body.inertia': [1.0, 1.0, 1.0, 2.0]}, 'not positive definite'),
    ({'rear_body.inertia': [1.0, 5.0, 1.0, 0.0]}, 'triangle inequality'),
    ({'handlebar.inertia': [0.42, 0.63, 0.23]}, '(3 numbers)'),
    ({'rear_wheel.torus_aspect_ratio': 1.0}, 'in [0, 1)'),
    ({'rear_wheel.torus_aspect_ratio': -0.1}, 'rear_wheel.torus_aspect_ratio = -0.1 is'),
    ({'front_wheel.torus_aspect_ratio': 0.3}, 'ellipse_aspect_ratio = 0.0 is refused'),
    ({'gravity': float('nan')}, '(not finite)'),
    ({'geometry.wheelbase': float('inf')}, '(not finite)'),
    ({'rear_body.mass': 'heavy'}, "rear_body.mass = 'heavy' is refused (not a number)"),
    ({'suspension.enabled': 1}, 'true or false'),
    ({'handlebar.com': [0.95, 0.05]}, 'no contact'),
    ({'rear_body.com': [0.406, -0.2]}, 'above the ground'),
    ({'geometry.steer_axis_tilt': 2.0}, 'geometry.steer_axis_tilt = 2.0 rad is refused'),
    ({'rear_wheel.inertia': [0.01, 0.05]}, 'triangle inequality'),
    ({'suspension.enabled': True, 'front_suspension.stiffness': 0.0},
     'front_suspension.stiffness = 0.0 is refused with suspension.enabled true'),
    ({'no.such': 1.0}, 'unknown parameter'),
])
def test_invalid_parameters_are_rejected_with_a_reason(changes, fragment):
    p = ScooterParameters()
    with pytest.raises(ParameterError, match=None) as err:
        p.updated(changes)
    assert fragment in str(err.value)
    assert p == ScooterParameters()


def test_refused_handlebar_inertia_quotes_what_was_typed_not_alpha_times_it():
    """With alpha = 0.5 the reason quotes the typed tensor (issue 8), not 0.5 times it."""
    typed = [0.42, 0.63, 0.23, -0.9]
    with pytest.raises(ParameterError) as err:
        preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.5, 'handlebar.inertia': typed})
    reason = str(err.value)
    assert reason.startswith('handlebar.inertia = [0.42, 0.63, 0.23, -0.9] kg m^2'), reason
    assert '0.21' not in reason and '0.315' not in reason, reason
    # Smallest principal moment of the typed tensor: (Ixx + Izz)/2 - hypot((Ixx - Izz)/2, Ixz).
    assert '%.6g' % (0.325 - math.hypot(0.095, 0.9)) in reason, reason
    assert 'Ixx Izz > Ixz^2' in reason, reason


def test_presets():
    assert set(PRESETS) >= {'seat-exs-es2', 'meijaard2007-bicycle'}
    bike = preset('meijaard2007-bicycle')
    assert bike.geometry.trail == pytest.approx(0.08, abs=1e-15)
    assert bike.geometry.handlebar_com == pytest.approx((0.9, 0.7), abs=1e-15)
    with pytest.raises(ParameterError, match='unknown preset'):
        preset('penny-farthing')
