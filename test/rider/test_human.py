"""
A yeadon rider in B: yeadon's own totals plus the deck, placement, scaling, bad input.

The reference is yeadon itself: a plain ``yeadon.Human`` read from the same file by
yeadon's reader, scaled by its ``scale_human_by_mass``, posed with the configuration
angles the rider reports, and its 40 solids summed here by second moments about Y's
origin (:func:`reference_totals`; each solid's central inertia turned into Y as
R I R^T, not by yeadon's ``combine_inertia``, which turns it as R^T I R and so breaks
the rigid-rotation law, see ``test_a_rigidly_turned_rider_has_the_turned_inertia``),
then turned into B's frame (x_B = -y_Y, y_B = x_Y, z_B = z_Y, written out below); the
deck is added by moments about P, not by the parallel-axis sum of the code under test.
"""

import copy

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ParameterError, ScooterParameters
from escooter_stability.rider.human import (BUNDLED_MEASUREMENTS, DeckSurface, elbow_flexion,
                                            pose, Posture, scaled_human)
import numpy as np
import pytest
import yeadon

SEGMENTS = ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2', 'J1', 'J2', 'K1', 'K2')
POSTURES = {
    'default': {},
    'crouched': {'rider.trunk_lean': 0.45, 'rider.knee_flexion': 0.5, 'rider.feet_x': 0.3,
                 'rider.feet_width': 0.06, 'rider.grips': [0.6, 0.22, 0.95]},
}


@pytest.fixture
def plain_yeadon():
    """Restore yeadon's class densities, which its scale_human_by_mass scales."""
    saved = copy.deepcopy(yeadon.Human.segmental_densities)
    yield yeadon
    yeadon.Human.segmental_densities = saved


def yeadon_rider(changes):
    return ScooterParameters(rider_model='yeadon').updated(changes)


def to_b(hip, v):
    """B's frame from yeadon's: x_B = -y_Y, y_B = x_Y, z_B = z_Y, shifted to the hip."""
    v = np.asarray(v, float).reshape(3)
    return hip + np.array([-v[1], v[0], v[2]])


def _solids(human, part):
    """Return the solids of a segment name, or of (segment, *labels' prefixes)."""
    if isinstance(part, str):
        return list(getattr(human, part).solids)
    return [s for s in getattr(human, part[0]).solids if s.label.split(':')[0] in part[1:]]


def reference_totals(human, segments):
    """Return (mass, centre of mass, central inertia) in Y of the solids of ``segments``."""
    solids = [s for name in segments for s in _solids(human, name)]
    m = np.array([s.mass for s in solids])
    r = np.array([np.asarray(s.center_of_mass, float).reshape(3) for s in solids])
    second = sum(s._rot_mat @ s.rel_inertia @ s._rot_mat.T
                 + mi * (ri @ ri * np.eye(3) - np.outer(ri, ri))
                 for s, mi, ri in zip(solids, m, r))  # about Y's origin
    mass = m.sum()
    com = (m[:, None] * r).sum(axis=0) / mass
    return mass, com, second - mass * (com @ com * np.eye(3) - np.outer(com, com))


def reference_human(p, plain):
    human = plain.Human(BUNDLED_MEASUREMENTS)
    human.scale_human_by_mass(p.rider_mass)
    human.set_CFG_dict(dict(p.rear_body.rider.configuration))
    return human


@pytest.mark.parametrize('posture', POSTURES)
def test_b_is_yeadons_total_plus_the_deck(posture, plain_yeadon):
    p = yeadon_rider(POSTURES[posture])
    hip = p.rear_body.rider.hip
    human = reference_human(p, plain_yeadon)
    m_h, c_y, i_y = reference_totals(human, SEGMENTS)
    c_h = to_b(hip, c_y)
    # I_B = Q I_Y Q^T with the rows of Q the B axes in Y: (0,-1,0), (1,0,0), (0,0,1).
    q = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    i_h = q @ i_y @ q.T
    ixx, iyy, izz, ixz = p.deck_inertia
    i_d = np.array([[ixx, 0, ixz], [0, iyy, 0], [ixz, 0, izz]])
    c_d = np.array([p.deck_com[0], 0.0, p.deck_com[1]])
    m = m_h + p.deck_mass
    c = (m_h * c_h + p.deck_mass * c_d) / m

    def about_p(inertia, mass, r):  # second moment about P plus the central tensor
        return inertia + mass * (np.dot(r, r) * np.eye(3) - np.outer(r, r))

    i_b = about_p(i_h, m_h, c_h) + about_p(i_d, p.deck_mass, c_d) - m * (
        np.dot(c, c) * np.eye(3) - np.outer(c, c))
    body = p.rear_body
    assert body.mass == pytest.approx(m, abs=1e-12)
    assert m == pytest.approx(p.rider_mass + p.deck_mass, abs=1e-12)
    assert body.com == pytest.approx((c[0], c[2]), abs=1e-12)
    assert abs(c[1]) < 1e-12
    assert body.inertia == pytest.approx((i_b[0, 0], i_b[1, 1], i_b[2, 2], i_b[0, 2]),
                                         abs=1e-12)
    assert np.abs(i_b[[0, 1], [1, 2]]).max() < 1e-12


@pytest.mark.parametrize('posture', POSTURES)
def test_posture_puts_hands_at_the_grips_and_ankles_on_the_deck(posture, plain_yeadon):
    p = yeadon_rider(POSTURES[posture])
    hip = p.rear_body.rider.hip
    human = reference_human(p, plain_yeadon)
    meas = human.meas
    palm = meas['La4L'] - meas['La2L'] + (meas['La5L'] + meas['La6L']) / 2
    shank = meas['Lj5L'] - meas['Lj3L']
    gx, gy, gz = p.rider_grips
    for seg, y in ((human.A2, gy), (human.B2, -gy)):
        hand = to_b(hip, seg.pos + seg.rot_mat @ np.array([[0], [0], [-palm]]))
        np.testing.assert_allclose(hand, [gx, y, gz], atol=1e-12)
    ankle_z = p.deck_top[2] + meas['Lj6L']
    for seg, y in ((human.J2, 0.5), (human.K2, -0.5)):
        ankle = to_b(hip, seg.pos + seg.rot_mat @ np.array([[0], [0], [-shank]]))
        np.testing.assert_allclose(ankle, [p.rider_feet_x, y * p.rider_feet_width, ankle_z],
                                   atol=1e-12)
    assert human.CFG['PTsagittalFlexion'] == p.rider_trunk_lean
    assert human.CFG['J1J2flexion'] == human.CFG['K1K2flexion'] == p.rider_knee_flexion
    assert human.CFG['somersault'] == 0.0
    assert 0.0 < -human.CFG['A1A2extension'] < np.pi


def test_scaling_to_mass_and_height(plain_yeadon):
    measured = plain_yeadon.Human(BUNDLED_MEASUREMENTS)
    m = measured.meas
    assert m['Ls5L'] + m['Ls8L'] + m['Lj5L'] + m['Lj6L'] == pytest.approx(1.781, abs=1e-12)
    p = yeadon_rider({'rider.mass': 0.0})
    assert p.rear_body.mass == pytest.approx(measured.mass + p.deck_mass, abs=1e-12)
    tall = yeadon_rider({'rider.mass': 95.0, 'rider.height': 1.9, 'rider.trunk_lean': 0.5})
    assert tall.rear_body.rider.height == pytest.approx(1.9, abs=1e-12)
    assert tall.rear_body.mass == pytest.approx(95.0 + tall.deck_mass, abs=1e-12)
    # Geometric similarity: every length scales by 1.9 / 1.781.
    assert tall.rear_body.rider.human.meas['La2L'] == pytest.approx(
        m['La2L'] * 1.9 / 1.781, abs=1e-15)


def test_default_posture_fits_riders_from_1_5_to_1_95_m():
    """The elbows take up the stature: bent more for short riders, never straight."""
    deck = DeckSurface(0.15, 0.65, 0.11, 0.15)
    posture = Posture(0.40, 0.10, 0.15, 0.15, (0.628, 0.19, 1.02))
    bends = [elbow_flexion(pose(scaled_human('', 75.0, h), posture, deck))
             for h in (1.5, 1.75, 1.95)]
    assert bends == sorted(bends, reverse=True) and bends[-1] > 0.3


def test_table_model_keeps_table_1_exactly():
    """rider.model table: Table 1's B as given, and the rider and deck change nothing."""
    p = ScooterParameters()
    assert p.rider_model == 'table' and p.rear_body.rider is None
    assert (p.rear_body.mass, p.rear_body.com, p.rear_body.inertia) == (
        77.0, (0.406, 0.912), (13.54, 13.39, 1.03, -0.22))
    other = p.updated({'rider.mass': 50.0, 'rider.height': 1.6, 'deck.mass': 9.0,
                       'rider.measurements': '/no/such/file.txt'})
    assert np.array_equal(LinearizedModel(other).jacobian(5.0),
                          LinearizedModel(p).jacobian(5.0))


def write(tmp_path, text):
    path = tmp_path / 'rider.txt'
    path.write_text(text)
    return str(path)


def bundled_lines():
    with open(BUNDLED_MEASUREMENTS) as f:
        return f.read().splitlines()


@pytest.mark.parametrize('case, reason', [
    ('missing', 'cannot be read'),
    ('not yaml', 'not a yeadon measurement file'),
    ('a list', 'expected "name: value" lines'),
    ('one missing', 'missing 1 of the 95 measurements (La2L)'),
    ('unknown name', 'unknown names Lx9L'),
    ('negative', 'must be positive numbers: Ls1L = -4.9'),
    ('no factor', 'measurementconversionfactor must be a positive number'),
])
def test_bad_measurement_files_get_a_clear_error(tmp_path, case, reason):
    lines = bundled_lines()
    text = {
        'missing': None,
        'not yaml': 'Ls1L: [4.9\n',
        'a list': '- 1\n- 2\n',
        'one missing': '\n'.join(x for x in lines if not x.startswith('La2L')),
        'unknown name': '\n'.join(lines + ['Lx9L: 3']),
        'negative': '\n'.join(x if not x.startswith('Ls1L') else 'Ls1L: -4.9'
                              for x in lines),
        'no factor': '\n'.join(x for x in lines
                               if not x.startswith('measurementconversionfactor')),
    }[case]
    path = str(tmp_path / 'none.txt') if text is None else write(tmp_path, text)
    with pytest.raises(ParameterError, match='rider.measurements') as info:
        yeadon_rider({'rider.measurements': path})
    assert reason in str(info.value)


@pytest.mark.parametrize('changes, reason', [
    ({'rider.feet_x': 0.7}, 'puts the feet off the deck'),
    ({'rider.feet_width': 0.2}, 'puts the feet off the deck'),
    ({'rider.grips': [0.628, 0.19, 0.5]}, 'the grips are out of reach'),
    ({'rider.grips': [0.40, 0.19, 1.50]}, 'CA1extension = 2.858 rad, outside its range'),
    ({'rider.model': 'mannequin'}, 'rider.model must be one of table, yeadon'),
    ({'rider.measurements': 3}, 'rider.measurements must be a string'),
    ({'rider.grips': [0.6, 0.2]}, 'rider.grips must be a list of 3 finite numbers'),
])
def test_bad_posture_or_values_get_a_clear_error(changes, reason):
    base = ScooterParameters(rider_model='yeadon')
    with pytest.raises(ParameterError, match=reason):
        base.updated(changes)


#: yeadon's segments (and solids, by label) above the hips and the ankles, spelled out.
ABOVE = {'hip': ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2'),
         'ankle': ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2', 'J1', 'K1', ('J2', 'j3', 'j4'),
                   ('K2', 'k3', 'k4'))}
#: Where the lean axis' point is (midway between the two): the thighs' origins, the
#: bases of the feet's first solids.
JOINT_POINTS = {'hip': lambda h: (h.J1.pos, h.K1.pos),
                'ankle': lambda h: tuple(_solids(h, part)[0].pos
                                         for part in (('J2', 'j5'), ('K2', 'k5')))}


@pytest.mark.parametrize('joint', ['hip', 'ankle'])
@pytest.mark.parametrize('posture', POSTURES)
def test_the_split_rider_is_yeadons_totals_above_and_below_the_joint(
        posture, joint, plain_yeadon):
    whole = yeadon_rider(POSTURES[posture])
    p = whole.updated({'rider.lean_joint': joint})
    hip = p.rear_body.rider.hip
    human = reference_human(p, plain_yeadon)
    m_u, c_y, i_y = reference_totals(human, ABOVE[joint])
    c_u = to_b(hip, c_y)
    q = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    i_u = q @ i_y @ q.T
    u = p.upper_body
    assert u.mass == pytest.approx(m_u, abs=1e-12)
    assert u.com == pytest.approx((c_u[0], c_u[2]), abs=1e-12) and abs(c_u[1]) < 1e-12
    assert u.inertia == pytest.approx((i_u[0, 0], i_u[1, 1], i_u[2, 2], i_u[0, 2]), abs=1e-12)
    # The lean axis: midway between yeadon's two hip (or ankle) joint centres, where
    # the thigh's first solid (or the foot's) starts.
    left, right = JOINT_POINTS[joint](human)
    centre = to_b(hip, (left + right) / 2)
    assert u.joint == pytest.approx((centre[0], centre[2]), abs=1e-12)
    # B + U is the unsplit rider and deck (parallel axes about P, as above).
    b, a = p.rear_body, whole.rear_body

    def about_p(mass, com, inertia):
        xx, yy, zz, xz = inertia
        r = np.array([com[0], 0.0, com[1]])
        return np.array([[xx, 0, xz], [0, yy, 0], [xz, 0, zz]]) + mass * (
            r @ r * np.eye(3) - np.outer(r, r))
    m = b.mass + u.mass
    assert m == pytest.approx(a.mass, abs=1e-12)
    c = (b.mass * np.array(b.com) + u.mass * np.array(u.com)) / m
    assert c == pytest.approx(np.array(a.com), abs=1e-12)
    np.testing.assert_allclose(about_p(b.mass, b.com, b.inertia)
                               + about_p(u.mass, u.com, u.inertia),
                               about_p(a.mass, a.com, a.inertia), rtol=0, atol=1e-12)
    assert p.total_mass == pytest.approx(whole.total_mass, abs=1e-12)


def test_lean_joint_needs_a_yeadon_rider():
    with pytest.raises(ParameterError, match=r'rider\.lean_joint'):
        ScooterParameters().updated({'rider.lean_joint': 'hip'})
    with pytest.raises(ParameterError, match=r'rider\.lean_joint'):
        ScooterParameters(rider_model='yeadon').updated({'rider.lean_joint': 'knee'})


def test_a_rigidly_turned_rider_has_the_turned_inertia(plain_yeadon):
    # Turning the whole human by R (yeadon's somersault, tilt, twist) must turn its central
    # inertia to R I R^T. The package's totals obey it; yeadon's combine_inertia does not
    # (it turns each segment's tensor as R^T I R): the reason it is not the reference.
    from escooter_stability.rider.human import segments_mass_properties
    human = plain_yeadon.Human(BUNDLED_MEASUREMENTS)
    cfg = dict(yeadon_rider({}).rear_body.rider.configuration)
    human.set_CFG_dict(cfg)
    i_0 = segments_mass_properties(human, SEGMENTS).inertia
    y_0 = human.combine_inertia(SEGMENTS)[2]
    t = 0.4
    c, s = np.cos(t), np.sin(t)
    turns = {'somersault': [[1, 0, 0], [0, c, -s], [0, s, c]],
             'tilt': [[c, 0, s], [0, 1, 0], [-s, 0, c]]}
    for name, rot in turns.items():
        human.set_CFG_dict(dict(cfg, **{name: t}))
        rot = np.array(rot, float)
        props = segments_mass_properties(human, SEGMENTS)
        np.testing.assert_allclose(props.inertia, rot @ i_0 @ rot.T, rtol=0, atol=1e-12)
        np.testing.assert_allclose(reference_totals(human, SEGMENTS)[2], props.inertia,
                                   rtol=0, atol=1e-12)
        gap = np.abs(human.combine_inertia(SEGMENTS)[2] - rot @ y_0 @ rot.T).max()
        assert gap > 1e-3, (name, gap)
