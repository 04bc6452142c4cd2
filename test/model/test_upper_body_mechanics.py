"""
The upper body U and the arms held by it in J(v), against the independent Kane oracle.

``support.mechanics_oracle`` (with ``upper_body``) builds U as a ``RigidBody`` on a
12th coordinate phi_U, its joint's spring and damper and the arms as loads of Kane's
method (the arms on H and U, in the twist of H relative to U), its J(v) by the complex
step; nothing of the package's derivation is used.  Compared entry by entry (row-scaled)
and in the eigenvalues, for the benchmark bicycle and the ES2 (hoop and torus, rigid and
suspended), with and without the arms, at 1, 4 and 7 m/s.
"""

import functools

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from support import mechanics_oracle as mo
from support.analysis_models import VEHICLES
from support.upper_body_cases import PACKAGE_NAMES, UPPER_BODIES, upper_body_changes

CASES = VEHICLES
ARMS = ((0.0, 0.0), (5.0, 0.7), (150.0, 9.0))
SPEEDS = (1.0, 4.0, 7.0)
REL = 1e-10


@functools.lru_cache(maxsize=None)
def pair(case, k, c):
    """Return (oracle, package model, the oracle's states in the package's order)."""
    name, changes = CASES[case]
    p = preset(name, **changes, **{'arms.stiffness': k, 'arms.damping': c})
    ub = UPPER_BODIES[name]
    o = mo.MechanicsOracle(p, upper_body=ub)
    m = LinearizedModel(p.updated(upper_body_changes(ub)))
    names = [PACKAGE_NAMES.get(s, s) for s in o.states]
    assert sorted(names) == sorted(m.states)
    return o, m, [names.index(s) for s in m.states]


def row_scaled_difference(ours, theirs):
    """Max |ours - theirs| relative to each row's largest entry (1e-12 of all for 0 rows)."""
    scale = np.max(np.abs(theirs), axis=1, keepdims=True)
    scale = np.maximum(scale, 1e-12 * np.max(np.abs(theirs)))
    return np.max(np.abs(ours - theirs) / scale)


def matched_relative_error(ours, theirs):
    rows, cols = linear_sum_assignment(np.abs(ours[:, None] - theirs[None, :]))
    return np.max(np.abs(ours[rows] - theirs[cols]) / np.abs(theirs[cols]))


@pytest.mark.parametrize('case', list(CASES))
@pytest.mark.parametrize('k, c', ARMS)
def test_state_matrix_with_the_upper_body_matches_the_oracle(case, k, c):
    o, m, order = pair(case, k, c)
    for v in SPEEDS:
        jo = o.jacobian(v)[np.ix_(order, order)]
        assert row_scaled_difference(m.jacobian(v), jo) < REL, (case, k, c, v)


@pytest.mark.parametrize('case', list(CASES))
def test_eigenvalues_with_the_upper_body_match_the_oracle(case):
    o, m, order = pair(case, 5.0, 0.7)
    for v in SPEEDS:
        jo = o.jacobian(v)[np.ix_(order, order)]
        for block in (m.lateral_indices, m.suspension_indices):
            if block:
                a = np.linalg.eigvals(m.jacobian(v)[np.ix_(block, block)])
                b = np.linalg.eigvals(jo[np.ix_(block, block)])
                assert matched_relative_error(a, b) < REL, (case, v, a, b)


@pytest.mark.parametrize('joint', ['hip', 'ankle'])
def test_the_yeadon_rider_split_matches_the_oracle(joint):
    # The posed yeadon rider split at the joint, as explicit B and U (the oracle reads
    # the upper_body.* and rear_body.* values); at the ankles B is the deck and the
    # feet, G_B below the front wheel centre, l < 0 (Eq. 75): the construction point I
    # lies below G_F, which the derivations must not mind.
    p = preset('seat-exs-es2', **{'rider.model': 'yeadon', 'rider.lean_joint': joint,
                                  'upper_body.stiffness': 900.0, 'upper_body.damping': 25.0,
                                  'handlebar.inertia_scale': 0.1})
    b, u = p.rear_body, p.upper_body
    explicit = p.updated({
        'rider.model': 'table', 'rider.lean_joint': 'none', 'rear_body.mass': b.mass,
        'rear_body.com': tuple(b.com), 'rear_body.inertia': tuple(b.inertia),
        'upper_body.mass': u.mass, 'upper_body.com': tuple(u.com),
        'upper_body.inertia': tuple(u.inertia), 'upper_body.joint': tuple(u.joint)})
    assert (p.geometry.l < 0) == (joint == 'ankle')
    m = LinearizedModel(p)
    o = mo.MechanicsOracle(explicit)
    names = [PACKAGE_NAMES.get(s, s) for s in o.states]
    order = [names.index(s) for s in m.states]
    for v in SPEEDS:
        jo = o.jacobian(v)[np.ix_(order, order)]
        assert row_scaled_difference(m.jacobian(v), jo) < REL, (joint, v)
