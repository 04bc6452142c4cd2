"""
The arms' steer impedance (issue 20): a torque -k_a delta - c_a delta' about the steer axis.

Against Meijaard et al.'s (2007) closed form (test/support/meijaard2007.py, which shares no
code with the package): with hoop wheels and no suspensions the arms add k_a to the
steer-steer entry of g K0 + v^2 K2 and c_a to that of v C1, in either sign convention
(the torque restores the steer angle whichever way it is counted), so the benchmark
bicycle's eigenvalues are those of

    M q'' + (v C1 + c_a e e^T) q' + (g K0 + v^2 K2 + k_a e e^T) q = 0,   e = (0, 1).

With k_a = c_a = 0 the model is the paper's: test/commands/test_recorded_outputs.py checks
every command's output bit for bit.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.model.batched import build_models
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest
from support import meijaard2007 as mj
from support.escooter_meijaard import to_meijaard

G = 9.81
ARMS = [(0.0, 0.0), (5.0, 0.0), (0.0, 1.5), (12.0, 0.8), (40.0, 3.0), (-0.0, 0.25)]


def meijaard_arms_eigenvalues(k, c, v):
    """Eigenvalues of the benchmark bicycle with the arms, from the closed form alone."""
    M, C1, K0, K2 = mj.benchmark_matrices(mj.BENCHMARK_PARAMETERS)
    e = np.array([[0.0, 0.0], [0.0, 1.0]])
    A = np.zeros((4, 4))
    A[:2, 2:] = np.eye(2)
    A[2:, :2] = -np.linalg.solve(M, G * K0 + v * v * K2 + k * e)
    A[2:, 2:] = -np.linalg.solve(M, v * C1 + c * e)
    return np.sort_complex(np.linalg.eigvals(A))


def bicycle(k, c):
    return preset('meijaard2007-bicycle', **{'arms.stiffness': k, 'arms.damping': c})


@pytest.mark.parametrize('k,c', ARMS)
def test_benchmark_bicycle_with_arms_has_meijaards_eigenvalues(k, c):
    model = LinearizedModel(bicycle(abs(k), c))
    i = model.lateral_indices
    for v in (2.0, 5.0, 8.0):
        ours = np.sort_complex(np.linalg.eigvals(model.jacobian(v)[np.ix_(i, i)]))
        theirs = meijaard_arms_eigenvalues(abs(k), c, v)
        scale = np.max(np.abs(theirs))
        assert np.max(np.abs(ours - theirs)) <= 1e-10 * scale, (v, ours, theirs)


@pytest.mark.parametrize('name', ['meijaard2007-bicycle', 'seat-exs-es2'])
def test_arms_add_k_to_the_steer_stiffness_and_c_to_the_steer_damping(name):
    k, c = 17.0, 2.5
    base = LinearizedModel(preset(name))
    arms = LinearizedModel(preset(name, **{'arms.stiffness': k, 'arms.damping': c}))
    steer = base.independent.index('delta')
    unit = np.zeros((len(base.independent),) * 2)
    unit[steer, steer] = 1.0
    # Projected second-order form: Kr(v) = K0 + v^2 K2 gains k, Cr(v) = C0 + v C1 gains c.
    np.testing.assert_allclose(arms.stiffness_matrices[0] - base.stiffness_matrices[0],
                               k * unit, rtol=0, atol=1e-10 * k)
    np.testing.assert_allclose(arms.damping_matrices[0] - base.damping_matrices[0],
                               c * unit, rtol=0, atol=1e-10 * c)
    for a, b in zip(arms.stiffness_matrices[1:] + arms.damping_matrices[1:] +
                    (arms.mass_matrix,),
                    base.stiffness_matrices[1:] + base.damping_matrices[1:] +
                    (base.mass_matrix,)):
        # The speed terms are J's differences over v = +-1 (rounding of c's entry only).
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(np.max(np.abs(b)), c))
    # Meijaard's form (lean_steer_matrices divides the stiffness at v = 0 by g).
    M, C1, K0, K2 = arms.lean_steer_matrices()
    M_, C1_, K0_, K2_ = base.lean_steer_matrices()
    np.testing.assert_allclose(K0 - K0_, np.diag([0.0, k / G]), rtol=0, atol=1e-10 * k)
    for a, b in ((M, M_), (C1, C1_), (K2, K2_)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(np.max(np.abs(b)), c))


def test_batched_path_has_the_arms():
    sets = [preset('seat-exs-es2', **{'arms.stiffness': k, 'arms.damping': c})
            for k, c in ARMS[1:]]
    sets += [preset('seat-exs-es2-full', **{'arms.stiffness': 9.0, 'arms.damping': 0.7})]
    batches, errors = build_models(sets)
    assert not errors
    for batch in batches:
        for row, index in enumerate(batch.indices):
            model = LinearizedModel(sets[index])
            for v in (0.0, 3.0):
                J = batch.J0[row] + v * batch.J1[row] + v * v * batch.J2[row]
                np.testing.assert_allclose(J, model.jacobian(v), rtol=0,
                                           atol=1e-12 * np.max(np.abs(J)))


@pytest.mark.parametrize('name', ['arms.stiffness', 'arms.damping'])
def test_negative_arms_impedance_is_refused_and_changes_nothing(name):
    p = preset('seat-exs-es2')
    with pytest.raises(ParameterError, match=name.replace('.', r'\.')):
        p.updated({name: -1.0})
    assert p.get(name) == 0.0


def test_no_arms_impedance_makes_the_es2_self_stable_at_alpha_1():
    """
    Measured, not tuned: ES2 (alpha = 1, hoop, rigid), 0.5-15 m/s, k_a, c_a on a grid.

    A stiffer steer turns the weave into a damped steer oscillation, but it stops the
    steer into the fall: the lean diverges.  Beyond ~0.3 N m/rad no damping saves both.
    """
    speeds = np.linspace(0.5, 15.0, 300)
    least = np.inf
    for k in (0.0, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0):
        for c in (0.0, 0.3, 1.0, 3.0, 8.5, 30.0):
            model = LinearizedModel(preset('seat-exs-es2', **{'arms.stiffness': k,
                                                              'arms.damping': c}))
            i = model.lateral_indices
            blocks = model.jacobians(speeds)[:, i][:, :, i]
            least = min(least, np.linalg.eigvals(blocks).real.max(axis=1).min())
    assert 0.0 < least < 0.1  # measured 0.051 1/s near k = 0.34, c = 8.5, v = 8.8 m/s


def test_a_locked_steer_leaves_the_inverted_pendulum_of_meijaards_lean_equation():
    # k_a -> inf locks the steer: M_pp phi'' + g K0_pp phi = 0 (C1_pp = K2_pp = 0).
    p = preset('seat-exs-es2')
    M, C1, K0, K2 = mj.benchmark_matrices(to_meijaard(p))
    pendulum = np.sqrt(-G * K0[0, 0] / M[0, 0])
    for k in (1e4, 1e5):
        model = LinearizedModel(p.updated({'arms.stiffness': k}))
        i = model.lateral_indices
        lean = np.linalg.eigvals(model.jacobian(5.0)[np.ix_(i, i)]).real.max()
        assert abs(lean - pendulum) < 200.0 / k * pendulum, (k, lean, pendulum)
