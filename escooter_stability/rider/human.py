"""
A standing rider from yeadon body measurements, posed on the deck, in B's frame.

The Yeadon (1990) human model, as the ``yeadon`` package implements it, builds 11
segments of stadium solids from 95 body measurements.  This module reads the
measurements, scales them to a stature and a mass, poses the human on the deck
(feet, knees, trunk lean, hands at the grips) through yeadon's configuration
angles, and returns its mass properties in B's frame.  ``yeadon`` is imported only
here, and only when a rider is built.

Frames.  yeadon's global frame Y has its origin at the hip centre (the centre of
the Ls0 stadium), x_Y to the rider's left, y_Y backwards and z_Y up (its
``somersault`` turns the head forward, its elbow and shoulder flexions move the
hands to -y_Y).  B's frame (Sect. 2) has x forward, y left, z up, with positions
from the rear contact point P.  So a point is ``r_B = r_0 + R r_Y`` and a tensor
``I_B = R I_Y R^T`` with

    R = [[0, -1, 0],       x_B = -y_Y
         [1,  0, 0],       y_B =  x_Y
         [0,  0, 1]]       z_B =  z_Y

and r_0 = (x_feet, 0, z_hip) the hip centre.

Standing.  yeadon's shank-foot segment is straight (the foot continues the shank),
so a foot cannot lie flat; we put each ankle joint centre (level Lj5) the
ankle-to-heel length Lj6L above the deck top, where it is when the foot is flat,
and take the stature as Ls5L + Ls8L + Lj5L + Lj6L (head top to heel, straight legs,
the legs' mean).
B must be symmetric about its xz plane (the model has no I_xy, I_yz), so both feet
stand side by side, and the arms are mirror images.
"""

import contextlib
import copy
from dataclasses import dataclass
import functools
import io
import math
import os
from typing import Dict, List, Optional, Tuple
import warnings

import numpy as np

from .mass_properties import combine, MassProperties, RiderError

__all__ = ['BUNDLED_MEASUREMENTS', 'DeckSurface', 'Posture', 'Rider', 'build_rider',
           'elbow_flexion', 'pose', 'read_measurements', 'scaled_human', 'stature']

#: yeadon's sample rider "male3" (80.1 kg as measured, 1.781 m), BSD-licensed
#: (data/LICENSE-yeadon.txt); also installed in share/escooter_stability/riders/.
BUNDLED_MEASUREMENTS = os.path.join(os.path.dirname(__file__), 'data', 'yeadon_male3.txt')

#: Rotation R from yeadon's global frame Y to B's axes (module docstring).
R_BY = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Posture:
    """
    How the rider stands on the deck (all in B's frame, from the rear contact point).

    Attributes
    ----------
    feet_x : float
        x of both ankle joint centres, m (the hip centre is above it).
    feet_width : float
        Lateral distance between the two ankle joint centres, m.
    knee_flexion : float
        yeadon's J1J2flexion = K1K2flexion, rad (0: straight legs); sets the hip height.
    trunk_lean : float
        yeadon's PTsagittalFlexion, rad, forward positive: the trunk (thorax, chest,
        head, arms) leans about the pelvis-thorax joint.
    grips : tuple of 3 floats
        Left grip (x, y, z), m; the right one is (x, -y, z).  The hands (the middle of
        the palm, between the base of the thumb La5 and the knuckles La6) are put
        there by the shoulder extension, adduction and elbow flexion angles.

    """

    feet_x: float
    feet_width: float
    knee_flexion: float
    trunk_lean: float
    grips: Tuple[float, float, float]


@dataclass(frozen=True)
class DeckSurface:
    """Standing surface of the deck: x from ``x_rear`` to ``x_front`` at height ``z``, width."""

    x_rear: float
    x_front: float
    z: float
    width: float


def read_measurements(path: str) -> Tuple[Dict[str, float], Optional[float]]:
    """
    Read a yeadon measurement file: ({name: value in m}, total mass in kg or None).

    The format is yeadon's (YAML: the 95 measurements of ``yeadon.Human.measnames``,
    ``measurementconversionfactor`` and optionally ``totalmass``), checked here so that
    a bad file gets one clear :class:`RiderError`.
    """
    import yaml  # a yeadon dependency: only a yeadon rider reads files
    names = _yeadon().Human.measnames
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise RiderError(f'rider.measurements {path!r} cannot be read: {e.strerror}') from None
    except yaml.YAMLError as e:
        raise RiderError(f'rider.measurements {path!r} is not a yeadon measurement file '
                         f'(YAML): {str(e).splitlines()[0]}') from None
    if not isinstance(data, dict):
        raise RiderError(f'rider.measurements {path!r} is not a yeadon measurement file: '
                         'expected "name: value" lines')
    factor = data.pop('measurementconversionfactor', None)
    total = data.pop('totalmass', None)
    if not _positive_number(factor):
        raise RiderError(f'rider.measurements {path!r}: measurementconversionfactor must be '
                         f'a positive number (1 for m, 0.01 for cm), got {factor!r}')
    unknown = sorted(set(map(str, data)) - set(names))
    missing = [n for n in names if n not in data]
    if unknown or missing:
        raise RiderError(f'rider.measurements {path!r}: ' + '; '.join(
            ([f"unknown names {', '.join(unknown)}"] if unknown else [])
            + ([f"missing {len(missing)} of the 95 measurements ({', '.join(missing[:5])}"
                f"{', ...' if len(missing) > 5 else ''})"] if missing else [])))
    bad = [n for n in names if not _positive_number(data[n])]
    if bad:
        raise RiderError(f'rider.measurements {path!r}: measurements must be positive '
                         f"numbers: {', '.join(f'{n} = {data[n]!r}' for n in bad[:5])}")
    if total is not None and not isinstance(total, bool) and isinstance(total, (int, float)) \
            and total <= 0:
        total = None  # yeadon's files write -1 for "not measured"
    if total is not None and not _positive_number(total):
        raise RiderError(f'rider.measurements {path!r}: totalmass must be a number, got '
                         f'{total!r}')
    return {n: float(data[n]) * float(factor) for n in names}, (
        None if total is None else float(total))


def _positive_number(value) -> bool:
    return (not isinstance(value, bool) and isinstance(value, (int, float))
            and math.isfinite(value) and value > 0)


def stature(meas: Dict[str, float]) -> float:
    """
    Return the standing height Ls5L + Ls8L + Lj5L + Lj6L (m): head top to heel.

    The legs' lengths are the mean of the left (j) and right (k) ones, as yeadon
    averages the limbs of a symmetric human.
    """
    return (meas['Ls5L'] + meas['Ls8L'] + (meas['Lj5L'] + meas['Lk5L']) / 2
            + (meas['Lj6L'] + meas['Lk6L']) / 2)


@functools.lru_cache(maxsize=None)
def _yeadon():
    import yeadon  # lazy: the node and CLI import it only for a yeadon rider
    return yeadon


@functools.lru_cache(maxsize=None)
def _human_class():
    yeadon = _yeadon()
    densities = copy.deepcopy(yeadon.Human.segmental_densities)

    class ScaledHuman(yeadon.Human):
        """yeadon.Human with densities of its own, scaled by ``density_scale``."""

        def __init__(self, meas, density_scale):
            # scale_human_by_mass would scale the class's shared densities instead.
            self.segmental_densities = {
                k: {s: d * density_scale for s, d in v.items()} for k, v in densities.items()}
            super().__init__(dict(meas))

    return ScaledHuman


@contextlib.contextmanager
def _quiet():
    """Keep yeadon's prints and stadium warnings off stdout (JSON output, ROS logs)."""
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter('ignore')
        yield


@dataclass(frozen=True, eq=False)
class Rider:
    """
    A posed yeadon rider.

    Attributes
    ----------
    human : yeadon.Human
        The posed human (its ``CFG`` is ``configuration``).
    configuration : dict
        yeadon's 21 configuration angles, rad.
    hip : numpy.ndarray, shape (3,)
        r_0: the hip centre (yeadon's origin) in B's frame, m.
    mass_properties : MassProperties
        Mass, centre of mass and central inertia of the rider in B's frame.
    height : float
        Stature of the (scaled) measurements, m.

    """

    human: object
    configuration: Dict[str, float]
    hip: np.ndarray
    mass_properties: MassProperties
    height: float

    def to_b(self, point_y) -> np.ndarray:
        """Return ``r_B = r_0 + R r_Y`` for a point given in yeadon's frame."""
        return self.hip + R_BY @ np.asarray(point_y, float).reshape(3)

    def segments(self) -> List[Tuple[str, np.ndarray, np.ndarray]]:
        """Return [(label, start, end)] of yeadon's 11 segments in B's frame (for drawing)."""
        return [(s.label, self.to_b(s.pos), self.to_b(s.end_pos)) for s in self.human.segments]

    def hands(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the left and right palm points in B's frame (at the grips)."""
        m = self.human.meas
        reach = m['La4L'] - m['La2L'] + (m['La5L'] + m['La6L']) / 2
        return tuple(self.to_b(seg.pos + seg.rot_mat @ np.array([[0.0], [0.0], [-reach]]))
                     for seg in (self.human.A2, self.human.B2))

    def ankles(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the left and right ankle joint centres in B's frame."""
        m = self.human.meas
        shank = m['Lj5L'] - m['Lj3L']
        return tuple(self.to_b(seg.pos + seg.rot_mat @ np.array([[0.0], [0.0], [-shank]]))
                     for seg in (self.human.J2, self.human.K2))


def _two_link(target, upper, lower, bend, what):
    """
    Return angles (a, b) with R_x(a) R_y(b) v = target for a two-segment limb.

    v = (0, lower sin(bend), -upper - lower cos(bend)) is the end of the limb
    built down -z in its proximal frame, the distal segment turned by ``bend``
    about x (yeadon's knee flexion, or minus its elbow extension). R_y(b) turns
    v in the xz plane, so target_x = v_z sin(b); R_x(a) then turns
    (v_y, v_z cos(b)) onto (target_y, target_z).
    """
    v_y, v_z = lower * math.sin(bend), -upper - lower * math.cos(bend)
    if abs(target[0]) > abs(v_z):
        raise RiderError(f'{what} are out of reach sideways ({abs(target[0]):.3f} m '
                         f'> {abs(v_z):.3f} m)')
    b = math.asin(target[0] / v_z)
    a = math.atan2(target[2], target[1]) - math.atan2(v_z * math.cos(b), v_y)
    return math.remainder(a, 2 * math.pi), b


def _bend_for_distance(distance, upper, lower, what, remedy):
    """Return the joint angle (0: straight) that puts the limb's end ``distance`` away."""
    if distance > upper + lower:
        raise RiderError(f'{what} are out of reach: {distance:.3f} m away, the limb is '
                         f'{upper + lower:.3f} m long; {remedy}')
    if distance < abs(upper - lower):
        raise RiderError(f'{what} are too close: {distance:.3f} m away, less than '
                         f'{abs(upper - lower):.3f} m')
    c = (distance ** 2 - upper ** 2 - lower ** 2) / (2 * upper * lower)
    return math.acos(min(1.0, max(-1.0, c)))


def _arm_lengths(m):
    return m['La2L'], m['La4L'] - m['La2L'] + (m['La5L'] + m['La6L']) / 2


def _shoulder_targets(human, hip, grips):
    """Return [(shoulder-to-grip vector in the chest frame C)] for the left and right arm."""
    out = []
    for seg, sign in ((human.A1, 1.0), (human.B1, -1.0)):
        grip_b = np.array([grips[0], sign * grips[1], grips[2]])
        grip_y = R_BY.T @ (grip_b - hip)
        out.append(human.C.rot_mat.T @ (grip_y - seg.pos.reshape(3)))
    return out


def _check_bounds(cfg):
    human = _yeadon().Human
    for name, (lo, hi) in zip(human.CFGnames, human.CFGbounds):
        if not lo - 1e-12 <= cfg[name] <= hi + 1e-12:
            raise RiderError(f'posture needs yeadon {name} = {cfg[name]:.4g} rad, outside '
                             f'its range [{lo:.4g}, {hi:.4g}]')


def scaled_human(measurements: str, mass: float, height: float):
    """
    Return the unposed yeadon human of ``measurements``, scaled to ``height`` and ``mass``.

    Parameters
    ----------
    measurements : str
        Path of a yeadon measurement file; '' for :data:`BUNDLED_MEASUREMENTS`.
    mass : float
        Rider mass m_h, kg; 0 keeps the file's ``totalmass`` (or yeadon's mass from
        its densities).  All densities are scaled by one factor, as yeadon's
        ``scale_human_by_mass`` does, so the centre of mass does not move.
    height : float
        Stature, m; 0 keeps the measured one.  Every measurement is scaled by
        height / :func:`stature` (a geometrically similar person).

    """
    meas, file_mass = read_measurements(measurements or BUNDLED_MEASUREMENTS)
    if height > 0:
        meas = {k: v * height / stature(meas) for k, v in meas.items()}
    cls = _human_class()
    with _quiet():
        human = cls(meas, 1.0)
        target = mass if mass > 0 else (file_mass or human.mass)
        if target != human.mass:
            human = cls(meas, target / human.mass)
    return human


def _legs(human, posture: Posture, deck: DeckSurface):
    """Return (leg angles, hip centre r_0): ankles below the hips, Lj6L above the deck."""
    meas = human.meas
    if not deck.x_rear <= posture.feet_x <= deck.x_front:
        raise RiderError(f'rider.feet_x = {posture.feet_x:g} m puts the feet off the deck '
                         f'(standing surface x = {deck.x_rear:g} ... {deck.x_front:g} m)')
    if not 0.0 <= posture.feet_width <= deck.width:
        raise RiderError(f'rider.feet_width = {posture.feet_width:g} m puts the feet off the '
                         f'deck (deck width {deck.width:g} m)')
    knee = posture.knee_flexion
    if not 0.0 <= knee < math.pi:
        raise RiderError(f'rider.knee_flexion must be in [0, pi), got {knee:g}')
    thigh, shank = meas['Lj3L'], meas['Lj5L'] - meas['Lj3L']
    hip_width = float(human.J1.pos[0, 0] - human.K1.pos[0, 0])  # hip joint centres
    side = (posture.feet_width - hip_width) / 2
    reach = math.sqrt(thigh ** 2 + shank ** 2 + 2 * thigh * shank * math.cos(knee))
    drop = math.sqrt(max(reach ** 2 - side ** 2, 0.0))
    cfg = {}
    for leg, sign, adduction in (('J', 1.0, 'PJ1adduction'), ('K', -1.0, 'PK1abduction')):
        a, b = _two_link((sign * side, 0.0, -drop), thigh, shank, knee, 'the feet')
        cfg[f'P{leg}1extension'], cfg[adduction], cfg[f'{leg}1{leg}2flexion'] = a, b, knee
    return cfg, np.array([posture.feet_x, 0.0, deck.z + meas['Lj6L'] + drop])


def pose(human, posture: Posture, deck: DeckSurface) -> Rider:
    """
    Pose ``human`` (from :func:`scaled_human`) on the deck and return the :class:`Rider`.

    The legs are set first (ankles straight below the hip joints in side view, at
    ``feet_width``, knees flexed by ``knee_flexion``: this fixes the hip height), then
    the trunk lean, then each arm: the elbow flexion from the shoulder-grip distance
    (law of cosines) and the shoulder extension and adduction from its direction
    (yeadon's humeral rotation stays 0).

    Raises
    ------
    RiderError
        Feet off the deck, grips out of reach, a joint angle outside yeadon's range.

    """
    cfg = {name: 0.0 for name in human.CFGnames}
    legs, hip = _legs(human, posture, deck)
    cfg.update(legs)
    cfg['PTsagittalFlexion'] = posture.trunk_lean
    with _quiet():
        human.set_CFG_dict(dict(cfg))
    upper, lower = _arm_lengths(human.meas)
    arms = (('CA1extension', 'CA1adduction', 'A1A2extension'),
            ('CB1extension', 'CB1abduction', 'B1B2extension'))
    for names, t in zip(arms, _shoulder_targets(human, hip, posture.grips)):
        elbow = _bend_for_distance(float(np.linalg.norm(t)), upper, lower, 'the grips',
                                   'lean the trunk forward (rider.trunk_lean) or move '
                                   'rider.grips')
        a, b = _two_link(t, upper, lower, -elbow, 'the grips')
        cfg[names[0]], cfg[names[1]], cfg[names[2]] = a, b, -elbow
    _check_bounds(cfg)
    with _quiet():
        human.set_CFG_dict(dict(cfg))
    props = _to_b(segments_mass_properties(human, SEGMENTS), hip)
    return Rider(human=human, configuration=dict(cfg), hip=hip, mass_properties=props,
                 height=stature(human.meas))


def build_rider(measurements: str, mass: float, height: float, posture: Posture,
                deck: DeckSurface) -> Rider:
    """Return ``pose(scaled_human(measurements, mass, height), posture, deck)``."""
    return pose(scaled_human(measurements, mass, height), posture, deck)


def elbow_flexion(rider: Rider) -> float:
    """Return the rider's elbow flexion (rad, 0: straight arms)."""
    return -rider.configuration['A1A2extension']


#: yeadon's segments above and below each lean joint (rider.lean_joint); a tuple
#: (segment, first solid, last solid) is part of a segment.  The ankles lie inside the
#: shank-foot segments J2, K2: their solids j3, j4 (knee to ankle) are above, j5-j8
#: (ankle to the ball of the foot) below.
_ABOVE = {'hip': ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2'),
          'ankle': ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2', 'J1', 'K1', ('J2', 0, 1),
                    ('K2', 0, 1))}
_BELOW = {'hip': ('J1', 'J2', 'K1', 'K2'),
          'ankle': (('J2', 2, 5), ('K2', 2, 5))}


def split_rider(rider: Rider, joint: str) -> Tuple[MassProperties, MassProperties, np.ndarray]:
    """
    Return (above, below, J): the posed rider split at the ``joint`` ('hip', 'ankle').

    ``above`` and ``below`` are the mass properties, in B's frame, of yeadon's segments
    (and solids) above and below the joint (:func:`segments_mass_properties`); J is the
    point of the lean axis in B's frame: the hip centre r_0, midway between the hip
    joints, or midway between the ankle joint centres, where yeadon's foot solids
    (j5, k5) start.
    """
    if joint not in _ABOVE:
        raise RiderError(f"rider.lean_joint must be 'hip' or 'ankle', not {joint!r}")
    above, below = (_to_b(segments_mass_properties(rider.human, names), rider.hip)
                    for names in (_ABOVE[joint], _BELOW[joint]))
    if joint == 'hip':
        return above, below, rider.hip.copy()
    # Where the parts meet: the base of the foot's first solid (j5, k5: the ankle joint
    # centre of yeadon's solids), midway between the two feet.
    bases = [rider.to_b(getattr(rider.human, name).solids[2].pos) for name in ('J2', 'K2')]
    return above, below, np.mean(bases, axis=0).ravel()


#: yeadon's eleven segments, the whole human.
SEGMENTS = ('P', 'T', 'C', 'A1', 'A2', 'B1', 'B2', 'J1', 'J2', 'K1', 'K2')


def segments_mass_properties(human, names) -> MassProperties:
    r"""
    Return the mass properties of yeadon's segments ``names`` in yeadon's frame Y.

    A name is a segment ('J1') or a tuple (segment, first, last) of its solids
    (('J2', 0, 1): the knee-to-ankle solids j3, j4), whose axes are the segment's.
    Each part's central inertia, known in the segment's frame (``rel_inertia``), is
    turned into Y with the segment's rotation R (a vector v_Y = R v_seg, as yeadon's
    positions use it): :math:`I_Y = R I_{seg} R^T`, then the parts are combined by
    parallel axes (:func:`~.mass_properties.combine`). Not yeadon's ``inertia`` or
    ``combine_inertia``: yeadon 1.x turns the tensors the other way
    (``rotate_inertia(R, I)`` = :math:`R^T I R`), so a posed human's inertia breaks the
    law of a rigid rotation, I(R) = R I Rᵀ (1e-2 kg m^2 off for a body turned by
    0.4 rad); masses and centres of mass are yeadon's.
    """
    parts = []
    for name in names:
        if isinstance(name, tuple):
            segment = getattr(human, name[0])
            pieces = segment.solids[name[1]:name[2] + 1]
        else:
            segment = getattr(human, name)
            pieces = [segment]
        R = np.asarray(segment.rot_mat, float)
        for piece in pieces:
            parts.append(MassProperties(
                mass=float(piece.mass), com=np.asarray(piece.center_of_mass, float).reshape(3),
                inertia=R @ np.asarray(piece.rel_inertia, float) @ R.T))
    return combine(parts)


def _to_b(props: MassProperties, hip) -> MassProperties:
    """Return ``props`` (in yeadon's frame Y, origin at the hip centre) in B's frame."""
    return MassProperties(mass=props.mass, com=hip + R_BY @ np.asarray(props.com),
                          inertia=R_BY @ np.asarray(props.inertia) @ R_BY.T)
