"""
The package's linearized model against an independent Kane's-method derivation.

``mechanics_oracle`` derives the e-scooter equations again with
``sympy.physics.mechanics`` (11 coordinates, closed-form torus contact point,
numeric elimination of the constraints, complex-step linearization) without
using ``escooter_stability.model``.  Here its eigenvalues, equilibrium and state
matrix are compared with ``LinearizedModel`` for hoop and torus wheels, rigid
and suspended, and for a lighter handlebar on a steeper steer axis.  The oracle
itself is first checked against Meijaard et al. (2007) and the paper.
"""

import functools

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.optimize import brentq, linear_sum_assignment
from support import mechanics_oracle as mo
from support import meijaard2007 as mj

TORUS = {'rear_wheel.torus_aspect_ratio': 0.3, 'rear_wheel.ellipse_aspect_ratio': 1.0,
         'front_wheel.torus_aspect_ratio': 0.3, 'front_wheel.ellipse_aspect_ratio': 1.0}
SUSPENDED = {'suspension.enabled': True}

#: name: (preset, {dotted name: value}).
CASES = {
    'rigid-hoop': ('seat-exs-es2', {}),
    'rigid-torus': ('seat-exs-es2', TORUS),
    'suspended-hoop': ('seat-exs-es2', SUSPENDED),
    'suspended-torus': ('seat-exs-es2-full', {}),
    'light-handlebar-steep-axis': ('seat-exs-es2-full', {
        'handlebar.inertia_scale': 0.1, 'geometry.steer_axis_tilt': 0.35}),
}
SUSPENDED_CASES = [name for name in CASES if name.startswith(('suspended', 'light'))]
SPEEDS = (1.0, 4.0, 7.0)
REL = 1e-6


@functools.lru_cache(maxsize=None)
def parameters(case):
    """Return the parameter set of ``case``."""
    name, changes = CASES[case]
    return preset(name, **changes)


@functools.lru_cache(maxsize=None)
def oracle(case):
    """Return the (cached) independent oracle of ``case``."""
    return mo.MechanicsOracle(parameters(case))


@functools.lru_cache(maxsize=None)
def model(case):
    """Return the package's model of ``case``."""
    return LinearizedModel(parameters(case))


def block_eigenvalues(jacobian, indices):
    """Return the eigenvalues of the square block ``indices`` of ``jacobian``."""
    idx = list(indices)
    return np.linalg.eigvals(jacobian[np.ix_(idx, idx)])


def matched(ours, theirs):
    """
    Pair two eigenvalue sets one to one, minimizing the total distance.

    Returns the two arrays reordered so that ``ours[k]`` pairs with ``theirs[k]``.
    """
    cost = np.abs(ours[:, None] - theirs[None, :])
    rows, cols = linear_sum_assignment(cost)
    return ours[rows], theirs[cols]


def assert_same_eigenvalues(package, reference, rel=REL, what=''):
    """Assert that every eigenvalue agrees within ``rel`` relative to the oracle's."""
    assert len(package) == len(reference), (what, package, reference)
    a, b = matched(np.asarray(package), np.asarray(reference))
    err = np.abs(a - b) / np.abs(b)
    assert np.all(err <= rel), (f'{what}: max relative difference {err.max():.3g}\n'
                                f'package {np.sort_complex(a)}\n'
                                f'oracle  {np.sort_complex(b)}')


# -- the oracle on its own ----------------------------------------------------------
@pytest.mark.parametrize('v', range(11))
def test_oracle_reproduces_meijaard_benchmark(v):
    """The oracle gives the published benchmark bicycle eigenvalues (Table 2)."""
    o = mo.MechanicsOracle(preset('meijaard2007-bicycle'))
    ours = block_eigenvalues(o.jacobian(float(v)), o.lateral_indices)
    assert_same_eigenvalues(ours, mj.published_eigenvalues(v), rel=1e-11,
                            what=f'benchmark bicycle v={v}')


def test_oracle_reproduces_paper_stable_range():
    """With alpha = 0.1 the oracle's hoop e-scooter is stable for 4.56 < v < 9.18 (paper)."""
    o = mo.MechanicsOracle(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))

    def abscissa(v):
        return block_eigenvalues(o.jacobian(v), o.lateral_indices).real.max()

    grid = np.linspace(1.0, 12.0, 23)
    values = [abscissa(v) for v in grid]
    edges = [brentq(abscissa, grid[k], grid[k + 1], xtol=1e-10)
             for k in range(len(grid) - 1) if np.sign(values[k]) != np.sign(values[k + 1])]
    assert edges == pytest.approx([4.56, 9.18], abs=0.005)
    assert abscissa(7.0) < 0.0


@pytest.mark.parametrize('case', ['rigid-torus', 'light-handlebar-steep-axis'])
def test_oracle_contact_rows_are_height_gradients(case):
    """The z rows of the contact velocity matrix are the gradients of P_z and Q_z."""
    o = oracle(case)
    q = np.array([0.3, -0.2, 0.85, 0.4, 0.25, 0.05, 0.5, 0.6, 0.07, 1.1, -0.7])
    rows = np.asarray(o.eq['constraint'](q, o.p))[[2, 5]]
    h = 1e-30
    gradient = np.array([np.asarray(o.eq['heights'](q + 1j * h * e, o.p)).imag / h
                         for e in np.eye(11)]).T
    np.testing.assert_allclose(rows, gradient, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize('case', list(CASES))
@pytest.mark.parametrize('v', SPEEDS)
def test_oracle_reference_is_steady_motion(case, v):
    """At the oracle's reference every acceleration vanishes and the wheels roll at v / R."""
    o, p = oracle(case), parameters(case)
    rates = o.state_derivative(o.reference_state(v))
    n = o.n_i
    expected = np.zeros(o.size)
    expected[0] = v
    expected[-2:] = v / p.rear_wheel_radius, v / p.front_wheel_radius
    np.testing.assert_allclose(rates, expected, rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(rates[n:2 * n])) < 1e-9


# -- the package against the oracle ------------------------------------------------
@pytest.mark.parametrize('case', list(CASES))
def test_reference_configuration(case):
    """theta_0, theta_SR0, s_0 of the package equal the oracle's static equilibrium."""
    ours = oracle(case).reference
    ref = model(case).reference
    theirs = (ref.theta_0, ref.theta_SR0, ref.s_0)
    assert theirs == pytest.approx(ours, abs=1e-9, rel=1e-9)
    if parameters(case).is_rigid:
        assert ours == pytest.approx((0.0, 0.0, parameters(case).geometry.spring_natural_length),
                                     abs=1e-12)


@pytest.mark.parametrize('case', list(CASES))
@pytest.mark.parametrize('v', SPEEDS)
def test_lateral_eigenvalues(case, v):
    """The four weave/capsize/castering eigenvalues agree to 1e-6 relative."""
    o, m = oracle(case), model(case)
    assert_same_eigenvalues(block_eigenvalues(m.jacobian(v), m.lateral_indices),
                            block_eigenvalues(o.jacobian(v), o.lateral_indices),
                            what=f'{case} v={v} lateral')


@pytest.mark.parametrize('case', SUSPENDED_CASES)
@pytest.mark.parametrize('v', SPEEDS)
def test_suspension_eigenvalues(case, v):
    """The two complex suspension pairs agree to 1e-6 relative."""
    o, m = oracle(case), model(case)
    assert len(m.suspension_indices) == 4
    assert_same_eigenvalues(block_eigenvalues(m.jacobian(v), m.suspension_indices),
                            block_eigenvalues(o.jacobian(v), o.suspension_indices),
                            what=f'{case} v={v} suspension')


@pytest.mark.parametrize('case', list(CASES))
@pytest.mark.parametrize('v', SPEEDS)
def test_full_spectrum(case, v):
    """
    Both full state matrices have the oracle's block eigenvalues and zeros otherwise.

    This does not rely on the block structure: the full spectra are compared.
    """
    o, m = oracle(case), model(case)
    jo, jm = o.jacobian(v), m.jacobian(v)
    assert jo.shape == jm.shape
    nontrivial = block_eigenvalues(jo, o.lateral_indices)
    if o.suspension_indices:
        nontrivial = np.concatenate([nontrivial, block_eigenvalues(jo, o.suspension_indices)])
    for name, jacobian in (('oracle', jo), ('package', jm)):
        spectrum = np.linalg.eigvals(jacobian)
        rows, cols = linear_sum_assignment(np.abs(spectrum[:, None] - nontrivial[None, :]))
        assert_same_eigenvalues(spectrum[rows], nontrivial[cols],
                                what=f'{case} v={v} {name} full spectrum')
        rest = np.delete(spectrum, rows)
        assert len(rest) == len(spectrum) - len(nontrivial)
        assert np.max(np.abs(rest)) < 1e-6, (name, rest)


@pytest.mark.parametrize('case', list(CASES))
@pytest.mark.parametrize('v', SPEEDS)
def test_state_matrix_entries(case, v):
    """
    The state matrices agree entry by entry, not only in their eigenvalues.

    Both use the paper's state (Eqs. 55-68), so J itself is comparable; each entry
    is compared relative to the largest entry of its row.
    """
    o, m = oracle(case), model(case)
    assert len(m.states) == len(o.states)
    jo, jm = o.jacobian(v), m.jacobian(v)
    scale = np.max(np.abs(jo), axis=1, keepdims=True)
    scale[scale == 0.0] = 1.0
    assert np.max(np.abs(jm - jo) / scale) < 1e-9, np.abs(jm - jo) / scale
