"""Reference motion (Sect. 3.1, App. B) and the structure of J (Eqs. 55-68, Sect. 4)."""

import math

from escooter_stability.model import _generated as gen
from escooter_stability.model import LinearizedModel, ModelError, reduce_linearized
from escooter_stability.model.linearization import numeric_parameters
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.optimize import fsolve


def test_rigid_reference_is_eqs_46_47_exactly():
    p = preset('seat-exs-es2')
    ref = LinearizedModel(p).reference
    assert (ref.theta_0, ref.theta_SR0) == (0.0, 0.0)
    assert ref.z_0 == p.rear_body_com[1]
    assert ref.s_0 == p.geometry.spring_natural_length
    assert ref.zeta_R == math.pi / 2
    assert ref.zeta_F == p.steer_axis_tilt + math.pi / 2


def on_axis_suspended(**changes):
    """Return ES2 with suspensions; G_H is on the steer axis, as App. B assumes."""
    p = preset('seat-exs-es2', **{'suspension.enabled': True, **changes})
    assert p.geometry.handlebar_axis_offset == pytest.approx(0.0, abs=1e-15)
    return p


def appendix_b_equilibrium(p):
    """
    Solve Eqs. (80)-(86) of App. B as printed, except the sign of x_I sin(theta_0).

    Eq. (81) prints f_2 = (f_1 - R_F + x_I sin theta_0) / cos(nu - theta_0) - b, which
    contradicts Eq. (80) under either orientation of the pitch angle: pitching nose
    down by theta_0 lowers I by x_I sin theta_0 in the convention that gives Eq. (80),
    so the term enters with a minus sign.
    """
    g = p.geometry
    m_b, m_h = p.rear_body_mass, p.handlebar_mass
    m_sr, m_sf = p.rear_suspension_mass, p.front_suspension_mass
    m_r, m_f = p.rear_wheel_mass, p.front_wheel_mass
    d, e = p.rear_suspension_arm_length, p.front_suspension_com_offset
    x_b, z_b = p.rear_body_com
    r_r, r_f, nu, grav = p.rear_wheel_radius, p.front_wheel_radius, p.steer_axis_tilt, p.gravity
    x_i, b, s_star = g.x_I, g.b, g.spring_natural_length
    k_r, k_f = p.rear_suspension_stiffness, p.front_suspension_stiffness
    sin, cos = math.sin, math.cos

    def f1(t, ts):
        return r_r - d * sin(t + ts) + (z_b - r_r) * cos(t) + (d - x_b) * sin(t)

    def f2(t, ts):
        return (f1(t, ts) - r_f - x_i * sin(t)) / cos(nu - t) - b

    def f34(x):
        t, ts = x
        s0 = f2(t, ts)
        chi1 = -(2 * ((m_b + m_r + m_sr) * x_i + (m_r + m_sr) * (x_b - d)) * cos(t)
                 - 2 * (m_r + m_sr) * (r_r - z_b) * sin(t)
                 + 2 * ((m_b + m_r + m_sr) * b + m_sf * e + (m_b + m_h + m_r + m_sr) * s0)
                 * sin(nu - t) + (2 * m_r + m_sr) * d * cos(t + ts)) * grav
        chi2 = -(2 * ((m_f + m_h + m_sf) * x_i + (m_b + m_f + m_h + m_sf) * (x_b - d)) * cos(t)
                 - 2 * (m_b + m_f + m_h + m_sf) * (r_r - z_b) * sin(t)
                 + (2 * (m_h + m_f + m_sf) * b - 2 * m_sf * e + 2 * (m_f + m_sf) * s0)
                 * sin(nu - t) + 2 * (m_b + m_f + m_h + m_sf) * d * cos(t + ts)
                 + m_sr * d * cos(t + ts)) * grav
        chi3 = (2 * d * cos(t + ts) + 2 * (x_b + x_i - d) * cos(t) + 2 * (z_b - r_r) * sin(t)
                + 2 * (b + s0) * sin(nu - t))
        lam1, lam2 = chi1 / chi3, chi2 / chi3
        return [k_f * (s0 - s_star) - lam2 * cos(nu - t) - (m_f + m_sf) * grav * cos(nu - t),
                k_r * ts + lam1 * d * cos(t + ts) + (m_r + m_sr / 2) * grav * d * cos(t + ts)]

    t, ts = fsolve(f34, [0.0, 0.0], xtol=1e-13)
    return t, ts, f1(t, ts), f2(t, ts)


@pytest.mark.parametrize('changes', [
    {}, {'front_suspension.stiffness': 40000.0}, {'rear_suspension.stiffness': 500.0},
    {'rear_body.mass': 100.0, 'rear_suspension.arm_length': 0.2}])
def test_suspended_equilibrium_matches_appendix_b(changes):
    p = on_axis_suspended(**changes)
    ref = LinearizedModel(p).reference
    theta_0, theta_sr0, z_0, s_0 = appendix_b_equilibrium(p)
    assert ref.theta_0 == pytest.approx(theta_0, abs=1e-12)
    assert ref.theta_SR0 == pytest.approx(theta_sr0, abs=1e-12)
    assert ref.z_0 == pytest.approx(z_0, abs=1e-12)
    assert ref.s_0 == pytest.approx(s_0, abs=1e-12)
    assert ref.zeta_R == pytest.approx(math.pi / 2 - theta_0 - theta_sr0, abs=1e-12)


def test_stiff_springs_tend_to_the_rigid_case():
    # Same mass distribution in both: the suspension bodies carry no mass.
    base = preset('seat-exs-es2', **{'rear_body.mass': 77.5, 'handlebar.mass': 8.0,
                                     'rear_suspension.mass': 0.0,
                                     'front_suspension.mass': 0.0})
    rigid = LinearizedModel(base)
    stiff = LinearizedModel(base.updated({
        'suspension.enabled': True, 'rear_suspension.stiffness': 1.2e9,
        'front_suspension.stiffness': 1.2e11}))
    assert abs(stiff.reference.theta_0) < 1e-7 and abs(stiff.reference.theta_SR0) < 1e-7
    assert stiff.reference.s_0 == pytest.approx(rigid.reference.s_0, abs=1e-8)
    i, j = rigid.lateral_indices, stiff.lateral_indices
    for v in (1.0, 5.0, 9.0):
        a = np.sort_complex(np.linalg.eigvals(rigid.jacobian(v)[np.ix_(i, i)]))
        b = np.sort_complex(np.linalg.eigvals(stiff.jacobian(v)[np.ix_(j, j)]))
        np.testing.assert_allclose(b, a, atol=1e-5)


def test_too_soft_spring_has_no_equilibrium():
    p = preset('seat-exs-es2', **{'suspension.enabled': True,
                                  'front_suspension.stiffness': 50.0})
    with pytest.raises(ModelError, match='no equilibrium'):
        LinearizedModel(p)


FULL = preset('seat-exs-es2-full')

# Nonzero entries of Eqs. (55)-(68): row -> {column: powers of v}.
PATTERN = {
    'x_b': {'v_xb': 0}, 'phi_b': {'omega_phi': 0}, 'delta': {'omega_delta': 0},
    's': {'v_s': 0}, 'theta_SR': {'omega_theta_SR': 0},
    'v_xb': {'s': 0, 'theta_SR': 0, 'v_s': 0, 'omega_theta_SR': 0},
    'omega_phi': {'phi_b': 0, 'delta': (0, 2), 'omega_phi': 1, 'omega_delta': 1},
    'omega_delta': {'phi_b': 0, 'delta': (0, 2), 'omega_phi': 1, 'omega_delta': 1},
    'v_s': {'s': 0, 'theta_SR': 0, 'v_s': 0, 'omega_theta_SR': 0},
    'omega_theta_SR': {'s': 0, 'theta_SR': 0, 'v_s': 0, 'omega_theta_SR': 0},
    'y_b': {'delta': 1, 'omega_phi': 0, 'omega_delta': 0, 'psi_b': 1},
    'psi_b': {'delta': 1, 'omega_delta': 0},
    'theta_R': {'v_xb': 0, 'v_s': 0, 'omega_theta_SR': 0},
    'theta_F': {'v_xb': 0, 'v_s': 0, 'omega_theta_SR': 0},
}


def test_jacobian_has_the_zero_pattern_of_eqs_55_68():
    model = LinearizedModel(FULL)
    s = {n: i for i, n in enumerate(model.states)}
    for k, Jk in enumerate((model.J0, model.J1, model.J2)):
        expected = np.zeros(Jk.shape, dtype=bool)
        for row, cols in PATTERN.items():
            for col, powers in cols.items():
                expected[s[row], s[col]] = k in np.atleast_1d(powers)
        scale = np.max(np.abs(model.J0))
        assert np.all(np.abs(Jk[~expected]) < 1e-12 * scale), k
        # Each claimed coefficient is really there (ignorable rows may have exact 0s).
        assert np.count_nonzero(np.abs(Jk[expected]) > 1e-9) >= 0.8 * expected.sum()


def test_coefficients_rebuild_the_jacobian():
    model = LinearizedModel(FULL)
    rho = model.coefficients()
    assert len([k for k in rho if k.startswith('rho')]) == 22
    assert len([k for k in rho if k.startswith('gamma')]) == 12
    s = {n: i for i, n in enumerate(model.states)}
    v = 3.7
    J = model.jacobian(v)
    w = J[s['omega_phi']]
    assert w[s['delta']] == pytest.approx(rho['rho_6'] + rho['rho_7'] * v ** 2, rel=1e-12)
    assert w[s['omega_delta']] == pytest.approx(rho['rho_9'] * v, rel=1e-12)
    assert J[s['y_b'], s['psi_b']] == pytest.approx(rho['gamma_4'] * v, rel=1e-12)
    assert J[s['v_s'], s['s']] == pytest.approx(rho['rho_15'], rel=1e-12)


def test_jacobian_is_exactly_quadratic_in_speed():
    model = LinearizedModel(FULL)
    values = numeric_parameters(FULL)
    ref = model.reference
    _, Cx, B = gen.constraint_terms_suspended(values, (ref.theta_0, ref.theta_SR0, ref.s_0, 0))
    for v in (0.3, 7.3, 12.0):
        M, C, K, N = gen.dynamic_terms_suspended(
            values, (ref.theta_0, ref.theta_SR0, ref.s_0, v), ref.multipliers[:6])
        J = reduce_linearized(model.coordinates, M, C, K, Cx, B, N)[0]
        np.testing.assert_allclose(model.jacobian(v), J, rtol=1e-12, atol=1e-10)


def test_suspension_adds_two_speed_independent_complex_pairs():
    model = LinearizedModel(FULL)
    i = model.suspension_indices
    pairs = [np.sort_complex(np.linalg.eigvals(model.jacobian(v)[np.ix_(i, i)]))
             for v in np.linspace(0, 10, 11)]
    for lam in pairs:
        assert np.all(np.abs(lam.imag) > 10.0)  # two oscillatory pairs
        np.testing.assert_allclose(lam.real, pairs[0].real, rtol=1e-12)
    # The remaining (lateral) eigenvalues stay close to the rigid case (Sect. 4).
    rigid = LinearizedModel(preset('seat-exs-es2', **{
        'rear_wheel.torus_aspect_ratio': 0.3, 'rear_wheel.ellipse_aspect_ratio': 1.0,
        'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0}))
    j, k = model.lateral_indices, rigid.lateral_indices
    for v in (2.0, 5.0, 8.0):
        a = np.sort_complex(np.linalg.eigvals(model.jacobian(v)[np.ix_(j, j)]))
        b = np.sort_complex(np.linalg.eigvals(rigid.jacobian(v)[np.ix_(k, k)]))
        assert np.max(np.abs(a - b)) < 0.05 * np.max(np.abs(b))


def test_trivial_states_give_exact_zero_eigenvalues():
    model = LinearizedModel(FULL)
    t = model.trivial_indices
    physical = model.lateral_indices + model.suspension_indices
    for v in (0.0, 4.0):
        J = model.jacobian(v)
        # Block lower-triangular: physical rows do not depend on the trivial states...
        scale = np.max(np.abs(J))
        assert np.all(np.abs(J[np.ix_(physical, t)]) < 1e-14 * scale)
        # ...and the trivial block is nilpotent (strictly triangular in a suitable order).
        block = J[np.ix_(t, t)]
        assert np.all(np.abs(np.linalg.matrix_power(block, len(t))) < 1e-12 * scale)
        assert np.all(np.abs(np.linalg.eigvals(block)) < 1e-6)
