"""
The rider's upper body U of issue 20: a sixth body hinged to B by a lean joint.

References that share no code with the upper body's derivation:

* zero mass: ``upper_body.mass`` = 0 is the paper's model, bit for bit;
* rigid limit: with the lean joint locked (phi_U = 0 imposed on the reduced equations,
  its row and column deleted), U rides on B as one rigid body, so the physical
  eigenvalues must be those of the paper's model whose rear body is B and U combined
  here by the parallel-axis theorem; a stiff joint k_U tends to that limit as 1/k_U;
* Meijaard's closed form still holds for the lean and steer of the model without U.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest
from support import meijaard2007 as mj
from support.escooter_meijaard import to_meijaard

U = {'upper_body.mass': 38.0, 'upper_body.com': (0.42, 1.35),
     'upper_body.inertia': (2.9, 2.5, 0.6, -0.15), 'upper_body.joint': (0.38, 1.02),
     'upper_body.stiffness': 900.0, 'upper_body.damping': 25.0}
CASES = [('seat-exs-es2', {}),  # hoop, rigid
         ('seat-exs-es2', {'rear_wheel.torus_aspect_ratio': 0.3,
                           'rear_wheel.ellipse_aspect_ratio': 1.0,
                           'front_wheel.torus_aspect_ratio': 0.3,
                           'front_wheel.ellipse_aspect_ratio': 1.0}),  # torus, rigid
         ('seat-exs-es2', {'suspension.enabled': True}),  # hoop, suspended
         ('seat-exs-es2-full', {})]  # torus, suspended
SPEEDS = (1.0, 4.0, 7.0)


def combined_rear_body(p):
    """
    Return rear_body.* of B and U as one rigid body (parallel-axis theorem, frame B).

    The rigid case adds the rear suspension's mass m_SR to B's at G_B (the paper's
    merge), so B's part is m_B + m_SR there and the combined rear_body.mass excludes it.
    """
    merged = 0.0 if p.suspension_enabled else p.rear_suspension_mass
    m_B, m_U = p.rear_body.mass + merged, p.upper_body_mass
    c_B, c_U = np.array(p.rear_body.com), np.array(p.upper_body_com)
    m = m_B + m_U
    c = (m_B * c_B + m_U * c_U) / m
    tensor = np.zeros((3, 3))
    for mass, com, (xx, yy, zz, xz) in ((m_B, c_B, p.rear_body.inertia),
                                        (m_U, c_U, p.upper_body_inertia)):
        r = np.array([com[0] - c[0], 0.0, com[1] - c[1]])
        tensor += np.array([[xx, 0, xz], [0, yy, 0], [xz, 0, zz]])
        tensor += mass * (r @ r * np.eye(3) - np.outer(r, r))
    return {'rear_body.mass': m - merged, 'rear_body.com': tuple(c),
            'rear_body.inertia': (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 2])}


def physical_eigenvalues(model, v, locked=()):
    """
    Nonzero eigenvalues of Mr q'' + Cr(v) q' + Kr(v) q = 0 on x_ai without ``locked``.

    A locked coordinate is held at 0, its equation carrying the joint's reaction.  x_b
    stays (the pitch modes move G_B forward and back); being ignorable it gives the
    zero eigenvalues, which are dropped.
    """
    keep = [i for i, n in enumerate(model.independent) if n not in locked]
    sel = np.ix_(keep, keep)
    M = model.mass_matrix[sel]
    C = (model.damping_matrices[0] + v * model.damping_matrices[1])[sel]
    K = (model.stiffness_matrices[0] + v * v * model.stiffness_matrices[1])[sel]
    n = len(keep)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, C)
    values = np.linalg.eigvals(A)
    return np.sort_complex(values[np.abs(values) > 1e-9 * np.max(np.abs(values))])


def relative_error(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_zero_mass_gives_the_papers_jacobian_bit_for_bit():
    for name in ('seat-exs-es2', 'seat-exs-es2-full', 'meijaard2007-bicycle'):
        base = LinearizedModel(preset(name))
        zero = LinearizedModel(preset(name, **dict(U, **{'upper_body.mass': 0.0})))
        assert zero.states == base.states
        for a, b in zip((zero.J0, zero.J1, zero.J2), (base.J0, base.J1, base.J2)):
            assert np.array_equal(a, b)
        assert np.array_equal(zero.input_matrix(), base.input_matrix())


def test_upper_body_adds_its_lean_and_rate_to_the_states():
    model = LinearizedModel(preset('seat-exs-es2-full', **U))
    assert model.independent[-1] == 'phi_U'
    assert model.size == 16
    assert [model.states[i] for i in model.lateral_indices] == [
        'phi_b', 'delta', 'phi_U', 'omega_phi', 'omega_delta', 'omega_phi_U']


@pytest.mark.parametrize('name,changes', CASES)
def test_locked_joint_is_the_combined_rigid_rider(name, changes):
    p = preset(name, **changes, **U)
    locked = LinearizedModel(p)
    rigid = LinearizedModel(preset(name, **changes, **combined_rear_body(p)))
    for v in SPEEDS:
        ours = physical_eigenvalues(locked, v, locked=('phi_U',))
        theirs = physical_eigenvalues(rigid, v)
        assert relative_error(ours, theirs) <= 1e-8, (v, ours, theirs)
        # The combined model's own J(v) has the same physical eigenvalues.
        J = rigid.jacobian(v)
        values = np.linalg.eigvals(J)
        values = np.sort_complex(values[np.abs(values) > 1e-9])
        assert relative_error(values, theirs) <= 1e-8


@pytest.mark.parametrize('name,changes', [CASES[0], CASES[3]])
def test_stiff_joint_converges_to_the_rigid_rider_like_one_over_k(name, changes):
    p = preset(name, **changes, **U)
    rigid = physical_eigenvalues(LinearizedModel(preset(name, **changes,
                                                        **combined_rear_body(p))), 4.0)
    errors = []
    for k in (1e5, 1e6, 1e7):
        model = LinearizedModel(p.updated({'upper_body.stiffness': k,
                                           'upper_body.damping': 0.0}))
        values = physical_eigenvalues(model, 4.0)
        # The two fast joint eigenvalues (+-i sqrt(k / I)) are U's; the rest the rider's.
        slow = np.sort_complex(values[np.argsort(np.abs(values))[:len(rigid)]])
        errors.append(relative_error(slow, rigid))
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(8.0 < r < 12.5 for r in ratios), (errors, ratios)


def test_meijaard_closed_form_still_holds_without_upper_body():
    p = preset('seat-exs-es2', **dict(U, **{'upper_body.mass': 0.0}))
    ours = LinearizedModel(p).lean_steer_matrices()
    theirs = mj.benchmark_matrices(to_meijaard(p))
    for a, b in zip(ours, theirs):
        assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))


@pytest.mark.parametrize('changes,named', [
    ({'upper_body.joint': (0.4, 1.5)}, 'upper_body.joint'),   # above G_U
    ({'upper_body.joint': (0.4, -0.1)}, 'upper_body.joint'),  # below the ground
    ({'upper_body.joint': (1.5, 1.0)}, 'upper_body.joint'),   # ahead of the front contact
    ({'upper_body.stiffness': -1.0}, 'upper_body.stiffness'),
    ({'upper_body.damping': -1.0}, 'upper_body.damping'),
    ({'upper_body.mass': 80.0}, 'upper_body.mass'),           # rider.mass is 75 kg
    ({'upper_body.inertia': (1.0, 1.0, 3.0, 0.0)}, 'upper_body.inertia'),
])
def test_bad_upper_body_is_refused_naming_the_parameter(changes, named):
    p = preset('seat-exs-es2', **U)
    with pytest.raises(ParameterError, match=named.replace('.', r'\.')) as info:
        p.updated(changes)
    assert '\n' not in str(info.value)
    assert p.upper_body_mass == U['upper_body.mass']


@pytest.mark.parametrize('name', ['seat-exs-es2', 'seat-exs-es2-full',
                                  'meijaard2007-bicycle'])
def test_arms_react_on_the_upper_body_through_the_steer_axis_tilt(name):
    """
    The arms' pair on H and U: a spring and damper in the twist delta + sin(nu) phi_U.

    The relative angular velocity of H and U about the steer axis, whose component along
    U's lean axis is -sin(nu), is theta_a' = delta' + sin(nu) phi_U'; with T_a = -k_a
    theta_a - c_a theta_a' the virtual work is T_a delta theta_a, so the arms add k_a e
    e^T (c_a e e^T) to the reduced stiffness (damping), e = (1, sin(nu)) on (delta,
    phi_U), and nothing else.
    """
    k, c = 17.0, 2.5
    p = preset(name, **U)
    base = LinearizedModel(p)
    arms = LinearizedModel(p.updated({'arms.stiffness': k, 'arms.damping': c}))
    d, lean = base.independent.index('delta'), base.independent.index('phi_U')
    unit = np.zeros((len(base.independent),) * 2)
    e = np.zeros(len(base.independent))
    e[d], e[lean] = 1.0, np.sin(p.steer_axis_tilt)
    unit = np.outer(e, e)
    for ours, theirs, scale in (
            (arms.stiffness_matrices[0] - base.stiffness_matrices[0], k * unit, k),
            (arms.damping_matrices[0] - base.damping_matrices[0], c * unit, c),
            (arms.stiffness_matrices[1] - base.stiffness_matrices[1], 0 * unit, k),
            (arms.damping_matrices[1] - base.damping_matrices[1], 0 * unit, c)):
        assert np.max(np.abs(ours - theirs)) <= 1e-12 * max(scale, np.max(np.abs(
            base.stiffness_matrices[0]))), ours
    assert np.array_equal(arms.mass_matrix, base.mass_matrix)


@pytest.mark.parametrize('joint', ['hip', 'ankle'])
@pytest.mark.parametrize('name', ['seat-exs-es2', 'seat-exs-es2-full'])
def test_locked_yeadon_split_is_the_unsplit_yeadon_rider(name, joint):
    """
    The rider split at the hips (ankles), its lean joint locked, is the whole rider on B.

    Without the rear suspension's mass, which the rigid case adds at G_B, wherever that is.
    Split at the ankles, B is the deck and the feet: G_B lies below the front wheel
    centre and the geometry's l (Eq. 75) is negative.
    """
    whole = preset(name, **{'rider.model': 'yeadon', 'rear_suspension.mass': 0.0})
    p = whole.updated({'rider.lean_joint': joint, 'upper_body.stiffness': 3000.0})
    locked, rigid = LinearizedModel(p), LinearizedModel(whole)
    for v in SPEEDS:
        ours = physical_eigenvalues(locked, v, locked=('phi_U',))
        theirs = physical_eigenvalues(rigid, v)
        assert relative_error(ours, theirs) <= 1e-8, (v, ours, theirs)
