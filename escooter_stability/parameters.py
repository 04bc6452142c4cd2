"""
Typed, validated parameter set of the e-scooter multibody model.

Every number is in SI units (kg, m, rad, s, N); the paper's k_f = 122.05 N/mm
is 122 050 N/m here.  Each parameter has one dotted name (``rear_body.mass``),
shared by the Python API, the command line (``--set name=value``) and the ROS
node.  Symbols in the docstrings are those of Agúndez, García-Vallejo & Freire,
Multibody System Dynamics (2024), Table 1 and Appendix A.

Frames follow the paper: x forward, z up, y to the left; every inertia tensor
is about the body's centre of mass in that body's own frame, given as
``[Ixx, Iyy, Izz, Ixz]``.  The handlebar frame H is tilted with the steer axis,
so Ī_H is given in that tilted frame.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field
from functools import cached_property
import math
from typing import Any, Dict, Mapping, NamedTuple, Tuple

from .specs import format_value, ParameterError, Spec

__all__ = [
    'ALTERNATIVE_RIDER_INERTIA',
    'TABLE_1_HANDLEBAR_COM',
    'DerivedGeometry',
    'MODEL_SPECS',
    'ParameterError',
    'PRESETS',
    'MAGIC_FORMULA_COEFFICIENTS',
    'PRESET_TYRE_COEFFICIENTS',
    'TYRE_COEFFICIENTS',
    'RearBody',
    'UpperBody',
    'ScooterParameters',
    'WheelGeometry',
    'derive_geometry',
    'parameter_specs',
    'preset',
    'wheel_geometry',
]


def _field(default: Any, name: str, unit: str, meaning: str, **bounds: Any):
    """Return a dataclass field whose metadata is the parameter's :class:`Spec`."""
    kind = ('bool' if isinstance(default, bool) else 'string' if isinstance(default, str) else
            'double[]' if isinstance(default, tuple) else 'double')
    return field(default=default, metadata={'spec': Spec(
        name=name, kind=kind, default=default, unit=unit, meaning=meaning, **bounds)})


# Whole-set rules, stated once for the specs' constraints.
_CONTACT = 'the geometry must have a contact (checked with the whole set)'
_INERTIA = ('positive definite (Ixx Izz > Ixz^2, Iyy > 0) with principal moments that obey '
            'the triangle inequality')
_WHEEL_INERTIA = '[] (derived from the torus) or [Ixx, Iyy] with 0 < Iyy <= 2 Ixx'
_STIFFNESS = '> 0 when suspension.enabled is true'
_RIDER = 'with rider.model yeadon, the rider must build and reach the grips'
_ON_DECK = 'with rider.model yeadon, the feet must be on the standing surface'
_UPPER_BODY = ('with upper_body.mass > 0: lighter than rider.mass, the joint above the ground, '
               'below G_U and between the contact points')


#: Eq. (73): standing rider of Paudel & Yap, [Ixx, Iyy, Izz, Ixz] in kg m^2.  The paper
#: does not give I'_Byy (it does not affect the lateral modes); we take Ixx, which is what a
#: standing body roughly has and keeps the tensor physical.
ALTERNATIVE_RIDER_INERTIA = (19.21, 19.21, 1.78, -0.037)


#: Table 1's G_H, (x_H, z_H) in m, rounded to the mm in the paper.
TABLE_1_HANDLEBAR_COM = (0.733, 0.696)


def _on_steer_axis(point, nu=math.pi / 10, w=0.925, x_b=0.406, z_b=0.912, r_f=0.105):
    """
    Return ``point`` projected on the ES2 steer axis (Eqs. 5, 74-78).

    The paper's model puts G_H on the steer axis a distance b below I, with b from
    Eq. (78); Table 1 rounds that point to the mm, which leaves it 26 um off the axis.
    """
    l = (z_b - r_f) / math.cos(nu)  # noqa: E741 - Eq. (79)
    i_x = w - l * math.sin(nu)
    b = (point[0] - i_x) * math.sin(nu) - (point[1] - z_b) * math.cos(nu)
    return (i_x + b * math.sin(nu), z_b - b * math.cos(nu))


#: Tyre coefficients per preset (issue 21; docs/tyres.md gives each value's source, and
#: says where it is an estimate): the linear tyre's, then the magic formula's reduced set.
#: ``model.tyres.PRESET_TYRES`` builds its tyres from this table; the ES2's values are the
#: defaults of ``rear_tyre.*`` and ``front_tyre.*``.
PRESET_TYRE_COEFFICIENTS = {
    'seat-exs-es2': {'cornering_coefficient': 15.0, 'camber_coefficient': 0.6,
                     'relaxation_length': 0.02, 'pneumatic_trail': 0.005,
                     'peak_friction': 0.8, 'shape_factor': 1.3, 'curvature_factor': 0.0},
    'meijaard2007-bicycle': {'cornering_coefficient': 17.0, 'camber_coefficient': 0.6,
                             'relaxation_length': 0.2, 'pneumatic_trail': 0.01,
                             'peak_friction': 1.0, 'shape_factor': 1.3,
                             'curvature_factor': 0.0},
}
PRESET_TYRE_COEFFICIENTS['seat-exs-es2-full'] = PRESET_TYRE_COEFFICIENTS['seat-exs-es2']
_ES2_TYRE = PRESET_TYRE_COEFFICIENTS['seat-exs-es2']
#: The linear tyre's coefficients, the names of ``rear_tyre.*`` and ``front_tyre.*``.
TYRE_COEFFICIENTS = ('cornering_coefficient', 'camber_coefficient', 'relaxation_length',
                     'pneumatic_trail')
#: The magic formula's reduced set (``model.tyres.MagicFormulaTyre``) beyond the linear
#: tyre's: ``rear_tyre.*`` and ``front_tyre.*`` too.
MAGIC_FORMULA_COEFFICIENTS = ('peak_friction', 'shape_factor', 'curvature_factor')


@dataclass(frozen=True)
class ScooterParameters:
    """
    Parameters p of the e-scooter model (Table 1); defaults are the SEAT eXS ES2.

    The suspended masses are stored (m_B = 77, m_H = 7.5, m_SR = m_SF = 0.5 kg); the
    rigid case (``suspension.enabled`` false, k_r, k_f -> inf) merges m_SR into B and
    m_SF into H as the paper does, so the total mass is the same in both cases.
    """

    wheelbase: float = _field(
        0.925, 'geometry.wheelbase', 'm', 'Wheelbase w: rear to front contact point.',
        minimum=0.0, minimum_exclusive=True)
    steer_axis_tilt: float = _field(
        math.pi / 10, 'geometry.steer_axis_tilt', 'rad', 'Steer axis tilt nu from the '
        'vertical, top leaning back (Appendix A moves trail and handlebar with it).',
        minimum=-math.pi / 2, maximum=math.pi / 2, minimum_exclusive=True,
        maximum_exclusive=True)
    reference_steer_axis_tilt: float = _field(
        math.pi / 10, 'geometry.reference_steer_axis_tilt', 'rad', 'Steer axis tilt nu* '
        'at which handlebar.com is given (Appendix A reference value).',
        minimum=-math.pi / 2, maximum=math.pi / 2, minimum_exclusive=True,
        maximum_exclusive=True)
    fork_offset: float = _field(
        0.0, 'geometry.fork_offset', 'm', 'Perpendicular distance from the steer axis to '
        'the front wheel centre, forward positive (0 for the e-scooter, whose trail is then '
        'c = R_F tan(nu), Eq. 74).', constraints=_CONTACT)
    rear_body_mass: float = _field(
        77.0, 'rear_body.mass', 'kg', 'Mass m_B of the rear body (deck and rigid rider), '
        'without the rear suspension body.', minimum=0.0, minimum_exclusive=True)
    rear_body_com: Tuple[float, float] = _field(
        (0.406, 0.912), 'rear_body.com', 'm', 'Centre of mass G_B as [x_B, z_B]: ahead of '
        'and above the rear contact point.', lengths=(2,),
        constraints='z_B > 0; ' + _CONTACT)
    rear_body_inertia: Tuple[float, float, float, float] = _field(
        (13.54, 13.39, 1.03, -0.22), 'rear_body.inertia', 'kg m^2', 'Inertia tensor of '
        'body B about G_B in frame B as [Ixx, Iyy, Izz, Ixz].', lengths=(4,),
        constraints=_INERTIA)
    handlebar_mass: float = _field(
        7.5, 'handlebar.mass', 'kg', 'Mass m_H of the handlebar (front frame), without the '
        'front suspension body.', minimum=0.0, minimum_exclusive=True)
    handlebar_com: Tuple[float, float] = _field(
        _on_steer_axis(TABLE_1_HANDLEBAR_COM), 'handlebar.com', 'm', 'Centre of mass G_H '
        'as [x_H, z_H] from the rear contact point, at the reference steer axis tilt (ES2: '
        'Table 1 (0.733, 0.696) placed on the steer axis, as Eqs. 5 and 78 do).',
        lengths=(2,), constraints=_CONTACT)
    handlebar_inertia: Tuple[float, float, float, float] = _field(
        (0.42, 0.63, 0.23, -0.3), 'handlebar.inertia', 'kg m^2', 'Inertia tensor of body H '
        'about G_H in the frame tilted with the steer axis, as [Ixx, Iyy, Izz, Ixz].',
        lengths=(4,), constraints=_INERTIA)
    handlebar_inertia_scale: float = _field(
        1.0, 'handlebar.inertia_scale', '1', 'Scale alpha of the handlebar inertia tensor, '
        "I'_H = alpha I_H (Eq. 72), with G_H kept in place.", minimum=0.0,
        minimum_exclusive=True)
    arms_stiffness: float = _field(
        0.0, 'arms.stiffness', 'N m/rad', "Steer stiffness k_a of the rider's arms: a torque "
        "-k_a delta - c_a delta' about the steer axis on the handlebar H, reacted by the "
        'body that holds it (B; with an upper body U, delta is the twist of H relative to '
        'U, delta + sin(nu) phi_U); 0: hands off the steer dynamics (the paper).',
        minimum=0.0)
    arms_damping: float = _field(
        0.0, 'arms.damping', 'N m s/rad', "Steer damping c_a of the rider's arms (see "
        'arms.stiffness).', minimum=0.0)
    upper_body_mass: float = _field(
        0.0, 'upper_body.mass', 'kg', "Mass m_U of the rider's upper body U, a sixth body "
        "hinged to B by a lean joint about an axis parallel to B's x axis; with it "
        'rear_body.* describes the rest (frame, deck, lower body) and the arms act between '
        'H and U. 0: no upper body (the paper).', minimum=0.0, constraints=_UPPER_BODY)
    upper_body_com: Tuple[float, float] = _field(
        (0.40, 1.33), 'upper_body.com', 'm', 'Centre of mass G_U as [x_U, z_U], in frame B '
        'from the rear contact point like rear_body.com (default: an estimate for a 75 kg '
        'standing rider split at the hip).', lengths=(2,), constraints=_UPPER_BODY)
    upper_body_inertia: Tuple[float, float, float, float] = _field(
        (2.6, 2.4, 0.45, 0.0), 'upper_body.inertia', 'kg m^2', 'Inertia tensor of U about '
        "G_U in B's axes (at zero lean) as [Ixx, Iyy, Izz, Ixz] (default: an estimate, see "
        'upper_body.com).', lengths=(4,), constraints=_INERTIA)
    upper_body_joint: Tuple[float, float] = _field(
        (0.40, 1.00), 'upper_body.joint', 'm', 'A point [x_J, z_J] of the lean axis (parallel '
        "to B's x axis), in frame B from the rear contact point: the hip or the ankles.",
        lengths=(2,), constraints=_UPPER_BODY)
    upper_body_stiffness: float = _field(
        0.0, 'upper_body.stiffness', 'N m/rad', 'Stiffness k_U of the lean joint: a torque '
        "-k_U phi_U - c_U phi_U' on U, reacted by B, phi_U the lean of U relative to B "
        '(positive like the lean phi).', minimum=0.0)
    upper_body_damping: float = _field(
        0.0, 'upper_body.damping', 'N m s/rad', 'Damping c_U of the lean joint (see '
        'upper_body.stiffness).', minimum=0.0)
    tyres_model: str = _field(
        'nonholonomic', 'tyres.model', '-', 'Lateral contact of both wheels: nonholonomic = '
        "rolling without lateral slip (the paper's Eq. 14); linear = tyre forces F_ss = F_z "
        '(-C_alpha alpha + C_gamma gamma) with relaxation and M_z = -t_p F_y; magic-formula '
        "= Pacejka's saturating F_y with the same slope at zero slip, in the simulator and the "
        'steady turns (the linear analysis uses its slope). See docs/tyres.md.',
        choices=('nonholonomic', 'linear', 'magic-formula'))
    rear_tyre_cornering_coefficient: float = _field(
        _ES2_TYRE['cornering_coefficient'], 'rear_tyre.cornering_coefficient', '1/rad',
        'Cornering coefficient C_alpha of the rear tyre: its cornering stiffness divided by '
        'the normal load F_z (used with tyres.model linear).', minimum=0.0,
        minimum_exclusive=True)
    rear_tyre_camber_coefficient: float = _field(
        _ES2_TYRE['camber_coefficient'], 'rear_tyre.camber_coefficient', '1/rad',
        'Camber coefficient C_gamma of the rear tyre: camber stiffness divided by F_z.',
        minimum=0.0)
    rear_tyre_relaxation_length: float = _field(
        _ES2_TYRE['relaxation_length'], 'rear_tyre.relaxation_length', 'm',
        "Relaxation length sigma of the rear tyre, (sigma / v) F_y' + F_y = F_ss; 0 = the "
        'force follows the slip at once (no force state).', minimum=0.0)
    rear_tyre_pneumatic_trail: float = _field(
        _ES2_TYRE['pneumatic_trail'], 'rear_tyre.pneumatic_trail', 'm',
        'Pneumatic trail t_p of the rear tyre: the self-aligning moment M_z = -t_p F_y about '
        'the ground normal.', minimum=0.0)
    rear_tyre_peak_friction: float = _field(
        _ES2_TYRE['peak_friction'], 'rear_tyre.peak_friction', '-',
        "Peak friction mu of the rear tyre: the magic formula's peak D = mu F_z of |F_y| "
        '(tyres.model magic-formula).', minimum=0.0, minimum_exclusive=True)
    rear_tyre_shape_factor: float = _field(
        _ES2_TYRE['shape_factor'], 'rear_tyre.shape_factor', '-',
        "Shape factor C of the rear tyre's magic formula, in (0, 2): the force saturates "
        'at mu F_z sin(C pi / 2) at large slip.', minimum=0.0, minimum_exclusive=True,
        maximum=2.0, maximum_exclusive=True)
    rear_tyre_curvature_factor: float = _field(
        _ES2_TYRE['curvature_factor'], 'rear_tyre.curvature_factor', '-',
        "Curvature factor E of the rear tyre's magic formula, <= 1 (E > 1 makes the force "
        'reverse at large slip).', maximum=1.0)
    front_tyre_cornering_coefficient: float = _field(
        _ES2_TYRE['cornering_coefficient'], 'front_tyre.cornering_coefficient', '1/rad',
        'Cornering coefficient C_alpha of the front tyre: its cornering stiffness divided by '
        'the normal load F_z (used with tyres.model linear).', minimum=0.0,
        minimum_exclusive=True)
    front_tyre_camber_coefficient: float = _field(
        _ES2_TYRE['camber_coefficient'], 'front_tyre.camber_coefficient', '1/rad',
        'Camber coefficient C_gamma of the front tyre: camber stiffness divided by F_z.',
        minimum=0.0)
    front_tyre_relaxation_length: float = _field(
        _ES2_TYRE['relaxation_length'], 'front_tyre.relaxation_length', 'm',
        "Relaxation length sigma of the front tyre, (sigma / v) F_y' + F_y = F_ss; 0 = the "
        'force follows the slip at once (no force state).', minimum=0.0)
    front_tyre_pneumatic_trail: float = _field(
        _ES2_TYRE['pneumatic_trail'], 'front_tyre.pneumatic_trail', 'm',
        'Pneumatic trail t_p of the front tyre: the self-aligning moment M_z = -t_p F_y '
        'about the ground normal.', minimum=0.0)
    front_tyre_peak_friction: float = _field(
        _ES2_TYRE['peak_friction'], 'front_tyre.peak_friction', '-',
        "Peak friction mu of the front tyre: the magic formula's peak D = mu F_z of |F_y| "
        '(tyres.model magic-formula).', minimum=0.0, minimum_exclusive=True)
    front_tyre_shape_factor: float = _field(
        _ES2_TYRE['shape_factor'], 'front_tyre.shape_factor', '-',
        "Shape factor C of the front tyre's magic formula, in (0, 2): the force saturates "
        'at mu F_z sin(C pi / 2) at large slip.', minimum=0.0, minimum_exclusive=True,
        maximum=2.0, maximum_exclusive=True)
    front_tyre_curvature_factor: float = _field(
        _ES2_TYRE['curvature_factor'], 'front_tyre.curvature_factor', '-',
        "Curvature factor E of the front tyre's magic formula, <= 1 (E > 1 makes the force "
        'reverse at large slip).', maximum=1.0)
    rear_wheel_radius: float = _field(
        0.096, 'rear_wheel.radius', 'm', 'Rear wheel radius R_R = rho_R + a_R (Eq. 6).',
        minimum=0.0, minimum_exclusive=True)
    rear_wheel_mass: float = _field(
        0.65, 'rear_wheel.mass', 'kg', 'Rear wheel mass m_R.', minimum=0.0,
        minimum_exclusive=True)
    rear_wheel_torus_aspect_ratio: float = _field(
        0.0, 'rear_wheel.torus_aspect_ratio', '1', 'Torus aspect ratio mu_R = a_R / rho_R '
        '(Eq. 8); 0 is the hoop (knife-edge) wheel.', minimum=0.0, maximum=1.0,
        maximum_exclusive=True)
    rear_wheel_ellipse_aspect_ratio: float = _field(
        0.0, 'rear_wheel.ellipse_aspect_ratio', '1', 'Cross-section aspect ratio sigma_R = '
        'b_R / a_R (Eq. 8); 1 is a circular tube.', minimum=0.0,
        constraints='> 0 when rear_wheel.torus_aspect_ratio > 0 (0 only for the hoop)')
    rear_wheel_inertia: Tuple[float, ...] = _field(
        (), 'rear_wheel.inertia', 'kg m^2', 'Explicit rear wheel inertia [Ixx, Iyy] (Izz = '
        'Ixx); empty uses the elliptic torus of Eqs. 9-10.', lengths=(0, 2),
        constraints=_WHEEL_INERTIA)
    front_wheel_radius: float = _field(
        0.105, 'front_wheel.radius', 'm', 'Front wheel radius R_F = rho_F + a_F (Eq. 6).',
        minimum=0.0, minimum_exclusive=True, constraints=_CONTACT)
    front_wheel_mass: float = _field(
        1.5, 'front_wheel.mass', 'kg', 'Front wheel mass m_F.', minimum=0.0,
        minimum_exclusive=True)
    front_wheel_torus_aspect_ratio: float = _field(
        0.0, 'front_wheel.torus_aspect_ratio', '1', 'Torus aspect ratio mu_F = a_F / rho_F '
        '(Eq. 8); 0 is the hoop (knife-edge) wheel.', minimum=0.0, maximum=1.0,
        maximum_exclusive=True)
    front_wheel_ellipse_aspect_ratio: float = _field(
        0.0, 'front_wheel.ellipse_aspect_ratio', '1', 'Cross-section aspect ratio sigma_F '
        '= b_F / a_F (Eq. 8); 1 is a circular tube.', minimum=0.0,
        constraints='> 0 when front_wheel.torus_aspect_ratio > 0 (0 only for the hoop)')
    front_wheel_inertia: Tuple[float, ...] = _field(
        (), 'front_wheel.inertia', 'kg m^2', 'Explicit front wheel inertia [Ixx, Iyy] (Izz '
        '= Ixx); empty uses the elliptic torus of Eqs. 9-10.', lengths=(0, 2),
        constraints=_WHEEL_INERTIA)
    rear_suspension_mass: float = _field(
        0.5, 'rear_suspension.mass', 'kg', 'Mass m_SR of the rear suspension arm S_R, at '
        'the middle of the arm (merged into B when rigid).', minimum=0.0)
    rear_suspension_stiffness: float = _field(
        1202.18, 'rear_suspension.stiffness', 'N m/rad', 'Rear torsion spring stiffness '
        'k_r (Eq. 26).', minimum=0.0, constraints=_STIFFNESS)
    rear_suspension_damping: float = _field(
        12.28, 'rear_suspension.damping', 'N m s/rad', 'Rear torsion damper coefficient '
        'd_r (Eq. 26).', minimum=0.0)
    rear_suspension_arm_length: float = _field(
        0.15, 'rear_suspension.arm_length', 'm', 'Distance d from the pivot A to the rear '
        'wheel centre G_R.', minimum=0.0)
    front_suspension_mass: float = _field(
        0.5, 'front_suspension.mass', 'kg', 'Mass m_SF of the front suspension body S_F '
        '(merged into H when rigid).', minimum=0.0)
    front_suspension_stiffness: float = _field(
        122050.0, 'front_suspension.stiffness', 'N/m', 'Front spring stiffness k_f (Eq. '
        '25; 122.05 N/mm).', minimum=0.0, constraints=_STIFFNESS)
    front_suspension_damping: float = _field(
        221.61, 'front_suspension.damping', 'N s/m', 'Front damper coefficient d_f (Eq. '
        '25).', minimum=0.0)
    front_suspension_com_offset: float = _field(
        0.1, 'front_suspension.com_offset', 'm', 'Distance e from the front wheel centre '
        'G_F up the steer axis to G_SF.')
    suspension_enabled: bool = _field(
        False, 'suspension.enabled', '-', 'True: rear and front suspensions with k_r, k_f, '
        'd_r, d_f (15 coordinates, 14 states); false: the rigid case k_r, k_f -> inf.')
    gravity: float = _field(
        9.81, 'gravity', 'm/s^2', 'Gravitational acceleration g.', minimum=0.0)
    rider_model: str = _field(
        'table', 'rider.model', '-', "Source of B's mass, centre of mass and inertia: table "
        '= rear_body.mass, rear_body.com, rear_body.inertia as given (Table 1); yeadon = '
        'the deck (deck.*) and a yeadon rider (rider.*) combined by the parallel-axis '
        'theorem.', choices=('table', 'yeadon'))
    rider_measurements: str = _field(
        '', 'rider.measurements', '-', 'Path of a yeadon measurement file (rider.model '
        "yeadon); empty: the bundled rider, yeadon's sample male3 (80.1 kg, 1.781 m).",
        constraints=_RIDER)
    rider_mass: float = _field(
        75.0, 'rider.mass', 'kg', 'Rider mass m_h (Table 1: 75 kg), by scaling all '
        "densities; 0 keeps the measured mass (the file's totalmass, or yeadon's "
        'densities).', minimum=0.0)
    rider_height: float = _field(
        0.0, 'rider.height', 'm', 'Rider stature, head top to heel, by scaling all '
        'measurements; 0 keeps the measured one.', minimum=0.0, constraints=_RIDER)
    rider_feet_x: float = _field(
        0.40, 'rider.feet_x', 'm', 'Distance of both ankle joint centres ahead of the rear '
        'contact point; the hips are above them.', constraints=_ON_DECK)
    rider_feet_width: float = _field(
        0.10, 'rider.feet_width', 'm', 'Lateral distance between the ankle joint centres '
        '(the feet stand side by side: B is symmetric about its xz plane).', minimum=0.0,
        constraints=_ON_DECK)
    rider_knee_flexion: float = _field(
        0.15, 'rider.knee_flexion', 'rad', "Knee flexion of both legs (yeadon's J1J2flexion, "
        'K1K2flexion); sets the hip height.', minimum=0.0, maximum=math.pi,
        maximum_exclusive=True)
    rider_trunk_lean: float = _field(
        0.15, 'rider.trunk_lean', 'rad', "Forward lean of the trunk on the pelvis (yeadon's "
        'PTsagittalFlexion); the arms then reach the grips.', minimum=-math.pi / 2,
        maximum=math.pi, constraints=_RIDER)
    rider_grips: Tuple[float, float, float] = _field(
        (0.628, 0.19, 1.02), 'rider.grips', 'm', 'Left grip [x, y, z] from the rear contact '
        'point, the right one mirrored: where the palms hold the handlebar (ES2: 1.02 m '
        'high, on the steer axis, 0.38 m apart; estimates, not in the paper).', lengths=(3,),
        constraints=_RIDER)
    rider_lean_joint: str = _field(
        'none', 'rider.lean_joint', '-', 'With rider.model yeadon: none = the whole rider in '
        'B; hip = the posed rider split at the hips, its pelvis, trunk, head and arms the '
        'upper body U (replacing upper_body.mass, com, inertia; the hip centre replaces '
        'upper_body.joint), its legs in B with the deck; ankle = split at the ankles, all '
        'but the feet in U, the joint midway between the ankle joint centres.',
        choices=('none', 'hip', 'ankle'),
        constraints=_RIDER)
    deck_mass: float = _field(
        2.0, 'deck.mass', 'kg', 'Deck mass in B (Table 1 m_d = 2.5 kg less the rear '
        'suspension arm, 0.5 kg, which the rigid case merges back).', minimum=0.0)
    deck_com: Tuple[float, float] = _field(
        (0.40, 0.085), 'deck.com', 'm', 'Centre of mass of the deck as [x, z] from the rear '
        'contact point.', lengths=(2,))
    deck_inertia: Tuple[float, float, float, float] = _field(
        (0.0042, 0.042, 0.045, 0.0), 'deck.inertia', 'kg m^2', 'Inertia of the deck about '
        'its centre of mass in frame B as [Ixx, Iyy, Izz, Ixz] (ES2 estimate: a uniform '
        '0.50 x 0.15 x 0.05 m box).', lengths=(4,), constraints=_INERTIA)
    deck_top: Tuple[float, float, float] = _field(
        (0.15, 0.65, 0.11), 'deck.top', 'm', 'Standing surface as [x_rear, x_front, z]: '
        'where the feet may stand, and its height above the ground.', lengths=(3,),
        constraints=_ON_DECK)
    deck_width: float = _field(
        0.15, 'deck.width', 'm', 'Width of the standing surface.', minimum=0.0,
        constraints=_ON_DECK)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, f.metadata['spec'].check(getattr(self, f.name)))
        _validate(self)

    # -- dotted names -------------------------------------------------------------------
    def get(self, name: str) -> Any:
        """Return the value of the parameter with dotted name ``name``."""
        return getattr(self, _attribute(name))

    def updated(self, changes: Mapping[str, Any]) -> 'ScooterParameters':
        """
        Return a validated copy with ``changes`` ({dotted name: value}) applied.

        All changes are applied at once: either the new set is valid or
        :class:`ParameterError` is raised and nothing changes.  The changed fields are
        checked by their specs (in field order, as a new set would check them) and the
        whole set by its rules; the other fields are this valid set's.
        """
        attributes = {_attribute(k): v for k, v in changes.items()}
        new = copy.copy(self)
        for name in _CACHED_PROPERTIES:  # derived from the old values
            new.__dict__.pop(name, None)
        for f in _FIELDS:
            if f.name in attributes:
                object.__setattr__(new, f.name, f.metadata['spec'].check(attributes[f.name]))
        _validate(new)
        return new

    def as_dict(self) -> Dict[str, Any]:
        """Return {dotted name: value} for every parameter, lists for arrays."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            out[f.metadata['spec'].name] = list(value) if isinstance(value, tuple) else value
        return out

    @cached_property
    def rear_body(self) -> 'RearBody':
        """Body B as the model uses it: Table 1's values or deck plus yeadon rider."""
        if self.rider_model == 'table':
            return RearBody(self.rear_body_mass, self.rear_body_com, self.rear_body_inertia)
        return self._yeadon_parts[0]

    @property
    def is_rigid(self) -> bool:
        """Tell whether this is the rigid case (suspensions locked)."""
        return not self.suspension_enabled

    # -- derived quantities (Appendix A, Eqs. 6-10) ------------------------------------
    @cached_property
    def geometry(self) -> 'DerivedGeometry':
        """Geometry derived from w, nu, R_F, G_B, G_H as in Appendix A."""
        return derive_geometry(self)

    @cached_property
    def rear_wheel(self) -> 'WheelGeometry':
        """Torus geometry and inertia of the rear wheel (Eqs. 6-10)."""
        return wheel_geometry(self.rear_wheel_radius, self.rear_wheel_mass,
                              self.rear_wheel_torus_aspect_ratio,
                              self.rear_wheel_ellipse_aspect_ratio, self.rear_wheel_inertia)

    @cached_property
    def front_wheel(self) -> 'WheelGeometry':
        """Torus geometry and inertia of the front wheel (Eqs. 6-10)."""
        return wheel_geometry(self.front_wheel_radius, self.front_wheel_mass,
                              self.front_wheel_torus_aspect_ratio,
                              self.front_wheel_ellipse_aspect_ratio, self.front_wheel_inertia)

    @property
    def total_mass(self) -> float:
        """Total mass of the vehicle and rider (kg), the same rigid or suspended."""
        return (self.rear_body.mass + self.handlebar_mass + self.rear_wheel_mass
                + self.front_wheel_mass + self.rear_suspension_mass
                + self.front_suspension_mass + self.upper_body.mass)

    @cached_property
    def upper_body(self) -> 'UpperBody':
        """Return the upper body U as the model uses it: upper_body.* or the split rider."""
        if self.rider_model == 'yeadon' and self.rider_lean_joint != 'none':
            return self._yeadon_parts[1]
        return UpperBody(self.upper_body_mass, self.upper_body_com, self.upper_body_inertia,
                         self.upper_body_joint)

    @cached_property
    def _yeadon_parts(self):
        return _yeadon_bodies(self)

    @property
    def has_upper_body(self) -> bool:
        """Tell whether the rider's upper body U is a body of its own (mass > 0)."""
        return self.upper_body.mass > 0.0

    def body_masses(self) -> Dict[str, float]:
        """Masses of B, H, S_R, S_F as the model uses them (merged when rigid)."""
        if self.suspension_enabled:
            return {'B': self.rear_body.mass, 'H': self.handlebar_mass,
                    'SR': self.rear_suspension_mass, 'SF': self.front_suspension_mass}
        return {'B': self.rear_body.mass + self.rear_suspension_mass,
                'H': self.handlebar_mass + self.front_suspension_mass,
                'SR': 0.0, 'SF': 0.0}

    def scaled_handlebar_inertia(self) -> Tuple[float, float, float, float]:
        """Return alpha * I_H (Eq. 72) as [Ixx, Iyy, Izz, Ixz]."""
        return tuple(self.handlebar_inertia_scale * x for x in self.handlebar_inertia)


class WheelGeometry(NamedTuple):
    """
    Elliptic torus wheel: rho + a = R, mu = a / rho, sigma = b / a (Eqs. 6-10).

    ``profile_curvature_ratio`` is kappa = r''(0) / a = 1 - 1/sigma^2 of the polar profile
    r(eta) of Eq. (7); the hoop (a = 0) has no profile and takes kappa = 0.  (A named
    tuple: built for every parameter set, it costs a quarter of a frozen dataclass.)
    """

    radius: float
    major_radius: float
    tube_radius: float
    tube_minor_radius: float
    profile_curvature_ratio: float
    mass: float
    inertia_axial: float
    inertia_spin: float

    @property
    def is_hoop(self) -> bool:
        """Tell whether the wheel is the knife-edge hoop (mu = 0)."""
        return self.tube_radius == 0.0


@dataclass(frozen=True)
class RearBody:
    """
    Body B as the model takes it: m_B, G_B = (x_B, z_B), [Ixx, Iyy, Izz, Ixz] about G_B.

    ``rider`` is the posed :class:`escooter_stability.rider.human.Rider` when
    ``rider.model`` is ``yeadon`` (None for ``table``).
    """

    mass: float
    com: Tuple[float, float]
    inertia: Tuple[float, float, float, float]
    rider: Any = None


@dataclass(frozen=True)
class UpperBody:
    """
    The upper body U as the model takes it: m_U, G_U = (x_U, z_U), inertia, joint (x_J, z_J).

    All in B's frame from the rear contact point; m_U = 0: no upper body.
    """

    mass: float
    com: Tuple[float, float]
    inertia: Tuple[float, float, float, float]
    joint: Tuple[float, float]


def _yeadon_bodies(p: ScooterParameters):
    """
    Return (B, U): the deck and the posed yeadon rider, split at ``rider.lean_joint``.

    Unsplit (none), B is the deck and the whole rider and U the upper_body.* fields;
    split, U is the rider's segments above the joint (:func:`.rider.human.split_rider`)
    and B the deck and the segments below it.
    """
    import numpy as np
    from escooter_stability.rider import combine, MassProperties, model_tensor, RiderError
    from escooter_stability.rider.human import build_rider, DeckSurface, Posture, split_rider
    ixx, iyy, izz, ixz = p.deck_inertia
    deck = MassProperties(mass=p.deck_mass, com=np.array([p.deck_com[0], 0.0, p.deck_com[1]]),
                          inertia=np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0],
                                            [ixz, 0.0, izz]]))
    try:
        rider = build_rider(
            p.rider_measurements, p.rider_mass, p.rider_height,
            Posture(feet_x=p.rider_feet_x, feet_width=p.rider_feet_width,
                    knee_flexion=p.rider_knee_flexion, trunk_lean=p.rider_trunk_lean,
                    grips=p.rider_grips),
            DeckSurface(x_rear=p.deck_top[0], x_front=p.deck_top[1], z=p.deck_top[2],
                        width=p.deck_width))
        if p.rider_lean_joint == 'none':
            mass, com, inertia = model_tensor(combine([deck, rider.mass_properties]))
            upper = UpperBody(p.upper_body_mass, p.upper_body_com, p.upper_body_inertia,
                              p.upper_body_joint)
        else:
            above, below, joint = split_rider(rider, p.rider_lean_joint)
            mass, com, inertia = model_tensor(combine([deck, below]))
            upper = UpperBody(*model_tensor(above), (float(joint[0]), float(joint[2])))
    except RiderError as e:
        raise ParameterError(f'rider.model yeadon: {e}') from None
    return RearBody(mass, com, inertia, rider), upper


class DerivedGeometry(NamedTuple):
    """
    Appendix A quantities at the current steer axis tilt nu (Eqs. 74-79).

    Attributes are, in the paper's symbols: ``trail`` c, ``x_I`` x_I, ``b`` b (axial
    distance from I down to G_H), ``l`` l (axial distance from I down to G_F),
    ``spring_natural_length`` s* = l - b (Eq. 22), ``handlebar_com`` (x_H, z_H),
    ``handlebar_axis_offset`` (perpendicular distance of G_H from the steer axis, 0 for
    the e-scooter), ``fork_offset``.
    """

    trail: float
    x_I: float
    b: float
    l: float  # noqa: E741 - the paper's symbol
    spring_natural_length: float
    handlebar_com: Tuple[float, float]
    handlebar_axis_offset: float
    fork_offset: float


def _steer_frame_coordinates(nu, x_I_abs, z_I, point, xp=math):
    """Return (perpendicular, axial-down) coordinates of ``point`` from I."""
    dx, dz = point[0] - x_I_abs, point[1] - z_I
    return dx * xp.cos(nu) + dz * xp.sin(nu), dx * xp.sin(nu) - dz * xp.cos(nu)


def _axis_distances(p: ScooterParameters, nu: float, xp=math):
    """Return (l, x_I) for tilt nu: the front wheel centre stays at (w, R_F)."""
    x_B, z_B = p.rear_body.com
    f_o, R_F = p.fork_offset, p.front_wheel_radius
    # G_F = I + R_y(-nu) (f_o, 0, -l) with I at the height of G_B (Eq. 5).
    l = (z_B - R_F + f_o * xp.sin(nu)) / xp.cos(nu)  # noqa: E741
    x_I = p.wheelbase - x_B - f_o * xp.cos(nu) - l * xp.sin(nu)
    return l, x_I


def derive_geometry(p: ScooterParameters, xp=math) -> DerivedGeometry:
    """Eqs. (74)-(79) for ``p``; with ``xp`` numpy, for columns of many sets at once."""
    x_B, z_B = p.rear_body.com
    nu, nu_ref = p.steer_axis_tilt, p.reference_steer_axis_tilt
    f_o, R_F = p.fork_offset, p.front_wheel_radius
    # G_H relative to the steer axis at nu* (Eq. 78 is the axial part of this).
    l_ref, x_I_ref = _axis_distances(p, nu_ref, xp)
    offset_H, b_ref = _steer_frame_coordinates(nu_ref, x_B + x_I_ref, z_B, p.handlebar_com,
                                               xp)
    # Changing nu turns the front frame about G_F (Eqs. 76-77): G_H keeps its place
    # in the steer frame relative to G_F, so s* = l - b does not change.
    l, x_I = _axis_distances(p, nu, xp)  # noqa: E741
    b = l - (l_ref - b_ref)
    ax, az = x_B + x_I, z_B
    x_H = ax + offset_H * xp.cos(nu) + b * xp.sin(nu)
    z_H = az + offset_H * xp.sin(nu) - b * xp.cos(nu)
    trail = (R_F * xp.sin(nu) - f_o) / xp.cos(nu)
    return DerivedGeometry(trail=trail, x_I=x_I, b=b, l=l, spring_natural_length=l - b,
                           handlebar_com=(x_H, z_H), handlebar_axis_offset=offset_H,
                           fork_offset=f_o)


def wheel_geometry(radius, mass, mu, sigma, explicit, xp=math) -> WheelGeometry:
    """Eqs. (6)-(10); ``xp`` numpy derives columns of many wheels at once."""
    rho = radius / (1.0 + mu)
    a = radius - rho
    b = sigma * a
    if xp is math:
        curvature = 0.0 if a == 0.0 else 1.0 - 1.0 / sigma ** 2
    else:  # sigma may be 0 for a hoop
        curvature = xp.where(a == 0.0, 0.0, 1.0 - 1.0 / xp.where(a == 0.0, 1.0, sigma) ** 2)
    if explicit:
        i_axial, i_spin = explicit
    else:
        i_axial = mass * (4 * rho ** 2 + 3 * a ** 2 + 2 * b ** 2) / 8  # Eq. (9)
        i_spin = mass * (4 * rho ** 2 + 3 * a ** 2) / 4  # Eq. (10)
    return WheelGeometry(radius=radius, major_radius=rho, tube_radius=a,
                         tube_minor_radius=b, profile_curvature_ratio=curvature, mass=mass,
                         inertia_axial=i_axial, inertia_spin=i_spin)


# -- validation of the whole set -----------------------------------------------------
def _check_inertia(name: str, tensor: Tuple[float, float, float, float]) -> None:
    ixx, iyy, izz, ixz = tensor
    # Principal moments of the symmetric tensor with only the xz product.
    mean, half = (ixx + izz) / 2, math.hypot((ixx - izz) / 2, ixz)
    principal = sorted((mean - half, mean + half, iyy))
    fix = f'; {name} must be [Ixx, Iyy, Izz, Ixz], ' + _INERTIA
    if principal[0] <= 0.0:
        raise ParameterError(
            f'{name} = {format_value(tensor)} kg m^2 is refused: not positive definite '
            f'(smallest principal moment {principal[0]:.6g} kg m^2){fix}')
    if principal[0] + principal[1] < principal[2] * (1 - 1e-12):
        raise ParameterError(
            f'{name} = {format_value(tensor)} kg m^2 is refused: it breaks the triangle '
            f'inequality of principal moments ({principal[0]:.6g} + {principal[1]:.6g} < '
            f'{principal[2]:.6g}): no rigid body has these moments{fix}')


def _validate(p: ScooterParameters) -> None:
    """Check the rules that involve more than one parameter (the specs check each one)."""
    for wheel in ('rear_wheel', 'front_wheel'):
        mu = getattr(p, f'{wheel}_torus_aspect_ratio')
        sigma = getattr(p, f'{wheel}_ellipse_aspect_ratio')
        if mu > 0.0 and sigma <= 0.0:
            raise ParameterError(
                f'{wheel}.ellipse_aspect_ratio = {sigma!r} is refused for a torus wheel '
                f'({wheel}.torus_aspect_ratio = {mu!r}): it must be > 0; set it > 0 (1 is a '
                f'circular tube) or set {wheel}.torus_aspect_ratio to 0 (hoop)')
        explicit = getattr(p, f'{wheel}_inertia')
        if explicit:
            i_axial, i_spin = explicit
            if i_axial <= 0.0 or i_spin <= 0.0 or i_spin > 2 * i_axial * (1 + 1e-12):
                raise ParameterError(
                    f'{wheel}.inertia = {format_value(explicit)} kg m^2 is refused: it must '
                    'be [Ixx, Iyy] with 0 < Iyy <= 2 Ixx (triangle inequality of a body '
                    f'symmetric about its axle); fix the numbers or set {wheel}.inertia to '
                    '[] to derive it from the torus')
    _check_inertia('rear_body.inertia', p.rear_body_inertia)
    # alpha > 0 does not change definiteness or the triangle inequality: check what
    # the user typed, not alpha I_H.
    _check_inertia('handlebar.inertia', p.handlebar_inertia)
    if p.rider_model == 'yeadon':
        _check_inertia('deck.inertia', p.deck_inertia)
        _check_inertia('rear_body.inertia of the deck and yeadon rider', p.rear_body.inertia)
    x_B, z_B = p.rear_body.com
    if z_B <= 0.0:
        raise ParameterError(f'rear_body.com = {format_value(p.rear_body.com)} m is refused: '
                             'z_B must be > 0 (above the ground); raise z_B')
    if p.rider_lean_joint != 'none' and p.rider_model != 'yeadon':
        raise ParameterError(f'rider.lean_joint = {p.rider_lean_joint!r} is refused with '
                             f'rider.model {p.rider_model!r}: it splits a yeadon rider; set '
                             'rider.model to yeadon or rider.lean_joint to none')
    if p.has_upper_body:
        _check_upper_body(p)
    if p.suspension_enabled:
        for name in ('rear_suspension.stiffness', 'front_suspension.stiffness'):
            if p.get(name) <= 0.0:
                raise ParameterError(
                    f'{name} = {p.get(name)!r} is refused with suspension.enabled true: it '
                    f'must be > 0; set {name} > 0 or suspension.enabled to false')
    # l (Eq. 75) may be <= 0: I is a construction point on the line through G_B, and
    # a low G_B (the deck and the feet of a rider split at the ankles) puts it below G_F.
    g = derive_geometry(p)
    if g.spring_natural_length <= 0.0:
        raise ParameterError('no contact: the front wheel centre is not below the handlebar '
                             f'centre of mass along the steer axis (s* = '
                             f'{g.spring_natural_length:.4g} m); check handlebar.com')
    if g.handlebar_com[1] <= 0.0:
        raise ParameterError('handlebar centre of mass below the ground at this steer axis '
                             f'tilt (z_H = {g.handlebar_com[1]:.4g} m)')


def _check_upper_body(p: ScooterParameters) -> None:
    """Check the rules of an upper body U (``upper_body.mass`` > 0)."""
    u = p.upper_body
    if p.rider_mass > 0.0 and u.mass >= p.rider_mass:
        raise ParameterError(
            f'upper_body.mass = {u.mass!r} kg is refused: the upper body must be '
            f'lighter than the rider (rider.mass = {p.rider_mass!r} kg); lower upper_body.mass')
    _check_inertia('upper_body.inertia', u.inertia)
    (x_J, z_J), (_, z_U) = u.joint, u.com
    if not (0.0 < z_J < z_U and 0.0 <= x_J <= p.wheelbase):
        raise ParameterError(
            f'upper_body.joint = {format_value(u.joint)} m is refused: the lean '
            f'joint must be in the rider, above the ground and below G_U (0 < z_J < z_U = '
            f'{z_U:g} m), between the contact points (0 <= x_J <= w = {p.wheelbase:g} m); '
            'move upper_body.joint or upper_body.com')


def _attribute(name: str) -> str:
    try:
        return _NAME_TO_ATTRIBUTE[name]
    except KeyError:
        raise ParameterError(f'unknown parameter {name!r}; known: '
                             f"{', '.join(sorted(_NAME_TO_ATTRIBUTE))}") from None


_FIELDS = dataclasses.fields(ScooterParameters)
_NAME_TO_ATTRIBUTE = {f.metadata['spec'].name: f.name for f in _FIELDS}
_CACHED_PROPERTIES = tuple(name for name, attr in vars(ScooterParameters).items()
                           if isinstance(attr, cached_property))

#: The specs of the model parameters, in the model's order (Table 1 and Appendix A).
MODEL_SPECS = tuple(f.metadata['spec'] for f in dataclasses.fields(ScooterParameters))


def parameter_specs():
    """Return the :class:`~escooter_stability.specs.Spec` of every model parameter."""
    return list(MODEL_SPECS)


# -- presets ------------------------------------------------------------------------------
def _meijaard2007_bicycle() -> ScooterParameters:
    """Meijaard et al. (2007) benchmark bicycle in this model's frames (z up, y left)."""
    lam, c, r_f = math.pi / 10, 0.08, 0.35
    # Front frame inertia: Meijaard gives it in the global frame with z down; flipping
    # y and z changes the sign of Ixz, then we rotate into the tilted frame H.
    ixx, iyy, izz, ixz = 0.05892, 0.06, 0.00708, 0.00756
    cs, sn = math.cos(lam), math.sin(lam)
    # I_H = R_nu^T I R_nu with R_nu = R_y(-nu).
    h_xx = cs * cs * ixx + 2 * cs * sn * ixz + sn * sn * izz
    h_zz = sn * sn * ixx - 2 * cs * sn * ixz + cs * cs * izz
    h_xz = cs * sn * (izz - ixx) + (cs * cs - sn * sn) * ixz
    return ScooterParameters(
        wheelbase=1.02, steer_axis_tilt=lam, reference_steer_axis_tilt=lam,
        fork_offset=r_f * sn - c * cs,
        rear_body_mass=85.0, rear_body_com=(0.3, 0.9),
        rear_body_inertia=(9.2, 11.0, 2.8, -2.4),
        handlebar_mass=4.0, handlebar_com=(0.9, 0.7), handlebar_inertia=(h_xx, iyy, h_zz, h_xz),
        rear_wheel_radius=0.3, rear_wheel_mass=2.0, rear_wheel_inertia=(0.0603, 0.12),
        front_wheel_radius=r_f, front_wheel_mass=3.0, front_wheel_inertia=(0.1405, 0.28),
        rear_suspension_mass=0.0, front_suspension_mass=0.0, suspension_enabled=False,
        gravity=9.81, **{f'{wheel}_tyre_{name}': PRESET_TYRE_COEFFICIENTS[
            'meijaard2007-bicycle'][name] for wheel in ('rear', 'front')
            for name in TYRE_COEFFICIENTS + MAGIC_FORMULA_COEFFICIENTS})


PRESETS = {
    'seat-exs-es2': ScooterParameters,
    'seat-exs-es2-full': lambda: ScooterParameters(
        rear_wheel_torus_aspect_ratio=0.3, rear_wheel_ellipse_aspect_ratio=1.0,
        front_wheel_torus_aspect_ratio=0.3, front_wheel_ellipse_aspect_ratio=1.0,
        suspension_enabled=True),
    'meijaard2007-bicycle': _meijaard2007_bicycle,
}
"""Named parameter sets: ``seat-exs-es2`` (Table 1, hoop wheels, rigid: the paper's
baseline), ``seat-exs-es2-full`` (toroidal wheels mu = 0.3, sigma = 1 and suspensions:
the scenario of Fig. 17b and Appendix C) and ``meijaard2007-bicycle``."""


def preset(name: str, **changes: Any) -> ScooterParameters:
    """Return the named preset, with optional {dotted name: value} ``changes``."""
    try:
        base = PRESETS[name]()
    except KeyError:
        raise ParameterError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
    return base.updated(changes) if changes else base
