"""
The analytic linearization against a finite-difference one of the nonlinear model.

The nonlinear equations of motion (27)-(29) are evaluated numerically (with the exact
elliptic profile of Eq. 7); their Jacobians along the reference motion are taken by
central differences and reduced with the same coordinate partition, and the result
must match the analytic J to 1e-6.  The reference motion itself must satisfy the
nonlinear equations.
"""

from escooter_stability.model import LinearizedModel, reduce_linearized
from escooter_stability.model.linearization import numeric_parameters
from escooter_stability.parameters import preset
from escooter_stability.symbolic.derivation import nonlinear_functions
import numpy as np
import pytest

SPEED = 4.0


@pytest.fixture(scope='module')
def nonlinear():
    """Numeric nonlinear model, rigid and suspended (built once: lambdify is slow)."""
    return {rigid: nonlinear_functions(rigid) for rigid in (True, False)}


def torus(mu, sigma, **changes):
    """ES2 with toroidal wheels."""
    return preset('seat-exs-es2', **{
        'rear_wheel.torus_aspect_ratio': mu, 'rear_wheel.ellipse_aspect_ratio': sigma,
        'front_wheel.torus_aspect_ratio': mu, 'front_wheel.ellipse_aspect_ratio': sigma,
        **changes})


CASES = {
    'hoop-rigid': preset('seat-exs-es2'),
    'hoop-suspended': preset('seat-exs-es2', **{'suspension.enabled': True}),
    'bicycle': preset('meijaard2007-bicycle'),
    'torus-0.9-rigid': torus(0.3, 0.9),
    'torus-1.0-rigid': torus(0.3, 1.0),
    'torus-1.1-rigid': torus(0.3, 1.1),
    'torus-0.9-suspended': torus(0.3, 0.9, **{'suspension.enabled': True}),
    'torus-1.0-suspended': torus(0.3, 1.0, **{'suspension.enabled': True}),
    'torus-1.1-suspended': torus(0.3, 1.1, **{'suspension.enabled': True}),
    'tilted-alpha-0.1-suspended': torus(0.2, 0.8, **{
        'suspension.enabled': True, 'geometry.steer_axis_tilt': 0.4,
        'handlebar.inertia_scale': 0.1}),
}


def reference_point(model, v):
    """Return (q0, u0) of Eq. (33) at t = 0 in the model's coordinate order."""
    p, ref = model.parameters, model.reference
    r_r, r_f = p.rear_wheel_radius, p.front_wheel_radius
    q = {'z_b': ref.z_0, 'theta_b': ref.theta_0, 's': ref.s_0, 'theta_SR': ref.theta_SR0,
         'xi_R': ref.zeta_R, 'xi_F': ref.zeta_F}
    u = {'x_b': v, 'theta_R': v / r_r, 'theta_F': v / r_f, 'xi_R': -v / r_r,
         'xi_F': -v / r_f}
    names = model.coordinates
    return (np.array([q.get(n, 0.0) for n in names]),
            np.array([u.get(n, 0.0) for n in names]))


def central_jacobian(f, x, h):
    """Central-difference Jacobian of f at x."""
    cols = []
    for k in range(len(x)):
        dx = np.zeros_like(x)
        dx[k] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.column_stack(cols)


def sigmas(p):
    """Ellipse aspect ratios for the exact profile (any value for a hoop)."""
    return [p.rear_wheel_ellipse_aspect_ratio or 1.0, p.front_wheel_ellipse_aspect_ratio or 1.0]


def setup_case(nonlinear, case):
    """Return the model, nonlinear functions, inputs and reference point of ``case``."""
    model = LinearizedModel(CASES[case])
    fns = nonlinear[model.parameters.is_rigid]
    p, sig = numeric_parameters(model.parameters), sigmas(model.parameters)
    q0, u0 = reference_point(model, SPEED)
    return model, fns, p, sig, q0, u0, np.array(model.reference.multipliers)


@pytest.mark.parametrize('case', sorted(CASES))
def test_reference_motion_satisfies_the_nonlinear_equations(nonlinear, case):
    model, fns, p, sig, q0, u0, lam = setup_case(nonlinear, case)
    zero = np.zeros_like(q0)
    holonomic = fns['holonomic'](q0, u0, zero, p, sig).ravel()
    contact = fns['contact_velocity'](q0, u0, zero, p, sig).ravel()
    residual = fns['residual'](q0, u0, zero, p, sig).ravel()
    Cx = fns['holonomic_jacobian'](q0, u0, zero, p, sig)
    B = central_jacobian(lambda u: fns['contact_velocity'](q0, u, zero, p, sig).ravel(),
                         u0, 1e-3)
    dynamic = residual + np.vstack([Cx, B]).T @ lam
    weight = model.parameters.total_mass * model.parameters.gravity
    assert np.max(np.abs(holonomic)) < 1e-13
    assert np.max(np.abs(contact)) < 1e-13
    assert np.max(np.abs(dynamic)) < 1e-11 * weight
    # The contact forces carry the weight (Eq. 41: only Lambda_1, Lambda_2 nonzero).
    assert -(lam[0] + lam[1]) == pytest.approx(weight, rel=1e-12)
    assert np.max(np.abs(lam[2:])) < 1e-9 * weight


@pytest.mark.parametrize('case', sorted(CASES))
def test_finite_difference_linearization_matches_analytic_jacobian(nonlinear, case):
    model, fns, p, sig, q0, u0, lam = setup_case(nonlinear, case)
    a0 = np.zeros_like(q0)
    h = 1e-6

    def dynamic(q, u, a):
        # F + C_x^T Lambda^0 (the nonholonomic part of D^T Lambda^0 is zero).
        return (fns['residual'](q, u, a, p, sig).ravel()
                + fns['holonomic_jacobian'](q, u, a, p, sig).T @ lam[:6])

    M = central_jacobian(lambda a: dynamic(q0, u0, a), a0, 1e-3)
    C = central_jacobian(lambda u: dynamic(q0, u, a0), u0, h)
    K = central_jacobian(lambda q: dynamic(q, u0, a0), q0, h)
    Cx = central_jacobian(lambda q: fns['holonomic'](q, u0, a0, p, sig).ravel(), q0, h)
    B = central_jacobian(lambda u: fns['contact_velocity'](q0, u, a0, p, sig).ravel(),
                         u0, 1e-3)
    N = central_jacobian(lambda q: fns['contact_velocity'](q, u0, a0, p, sig).ravel(),
                         q0, h)
    J_fd = reduce_linearized(model.coordinates, M, C, K, Cx, B, N)[0]
    J = model.jacobian(SPEED)
    scale = np.maximum(np.max(np.abs(J), axis=1, keepdims=True), 1.0)
    assert np.max(np.abs(J_fd - J) / scale) < 1e-6, np.max(np.abs(J_fd - J) / scale)


@pytest.mark.parametrize('rigid', [True, False])
def test_coordinates_constraints_and_degrees_of_freedom(nonlinear, rigid):
    fns = nonlinear[rigid]
    assert len(fns['coordinates']) == (13 if rigid else 15)
    model = LinearizedModel(CASES['hoop-rigid' if rigid else 'torus-1.0-suspended'])
    p, sig = numeric_parameters(model.parameters), sigmas(model.parameters)
    q0, u0 = reference_point(model, SPEED)
    zero = np.zeros_like(q0)
    Cx = fns['holonomic_jacobian'](q0, u0, zero, p, sig)
    B = central_jacobian(lambda u: fns['contact_velocity'](q0, u, zero, p, sig).ravel(),
                         u0, 1e-3)
    assert Cx.shape[0] == 6 and B.shape[0] == 4
    assert np.linalg.matrix_rank(np.vstack([Cx, B])) == 10
    assert len(q0) - 10 == (3 if rigid else 5)  # x_b, phi_b, delta (+ s, theta_SR)
    M = fns['mass_matrix'](q0, u0, zero, p, sig)
    np.testing.assert_allclose(M, M.T, atol=1e-12)


def test_suspension_forces_equal_eqs_16_24(nonlinear):
    """The springs and dampers enter as Eqs. (16)-(24) prescribe (G_H on the axis)."""
    fns = nonlinear[False]
    from .test_linearization_reference import on_axis_suspended
    params = on_axis_suspended()
    p, sig = numeric_parameters(params), [1.0, 1.0]
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, u = rng.normal(0, 0.3, 15), rng.normal(0, 2.0, 15)
        zero = np.zeros(15)
        printed = fns['suspension_forces_eqs_16_24'](q, u, zero, p, sig).ravel()
        q_s, q_t = q[7], q[8]
        expected = np.zeros(15)
        expected[7] = -params.front_suspension_stiffness * (
            q_s - params.geometry.spring_natural_length) - params.front_suspension_damping * u[7]
        expected[8] = (-params.rear_suspension_stiffness * q_t
                       - params.rear_suspension_damping * u[8])
        np.testing.assert_allclose(printed, expected, atol=1e-9 * np.max(np.abs(expected)))
