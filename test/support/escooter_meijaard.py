"""
Meijaard's 25 benchmark parameters of a rigid, hoop-wheeled e-scooter parameter set.

Shared by the tests that compare with the closed form of test/support/meijaard2007.py, with
the random rigid hoop-wheeled vehicles they compare on.
"""

import math

from escooter_stability.parameters import ParameterError, ScooterParameters
import numpy as np


def to_meijaard(p: ScooterParameters):
    """
    Meijaard's 25 parameters of a rigid, hoop-wheeled parameter set at nu = nu*.

    Written from the paper's definitions, not from the package's derived geometry:
    trail of a wheel centred f_o ahead of the steer axis, masses of S_R and S_F merged
    into B and H, inertias rotated to the global frame and flipped to z down.
    """
    assert p.steer_axis_tilt == p.reference_steer_axis_tilt
    nu, r_f = p.steer_axis_tilt, p.front_wheel_radius
    c, s = math.cos(nu), math.sin(nu)
    ixx, iyy, izz, ixz = (p.handlebar_inertia_scale * x for x in p.handlebar_inertia)
    r_nu = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])  # R_y(-nu)
    ih = r_nu @ np.array([[ixx, 0, ixz], [0, iyy, 0], [ixz, 0, izz]]) @ r_nu.T
    bxx, byy, bzz, bxz = p.rear_body_inertia

    def wheel(m, r, explicit):
        return explicit if explicit else (m * r ** 2 / 2, m * r ** 2)  # Eqs. 9-10, mu = 0

    irxx, iryy = wheel(p.rear_wheel_mass, p.rear_wheel_radius, p.rear_wheel_inertia)
    ifxx, ifyy = wheel(p.front_wheel_mass, r_f, p.front_wheel_inertia)
    return {
        'w': p.wheelbase, 'c': (r_f * s - p.fork_offset) / c, 'lam': nu, 'g': p.gravity,
        'rR': p.rear_wheel_radius, 'mR': p.rear_wheel_mass, 'IRxx': irxx, 'IRyy': iryy,
        'xB': p.rear_body_com[0], 'zB': -p.rear_body_com[1],
        'mB': p.rear_body_mass + p.rear_suspension_mass,
        'IBxx': bxx, 'IByy': byy, 'IBzz': bzz, 'IBxz': -bxz,
        'xH': p.handlebar_com[0], 'zH': -p.handlebar_com[1],
        'mH': p.handlebar_mass + p.front_suspension_mass,
        'IHxx': ih[0, 0], 'IHyy': ih[1, 1], 'IHzz': ih[2, 2], 'IHxz': -ih[0, 2],
        'rF': r_f, 'mF': p.front_wheel_mass, 'IFxx': ifxx, 'IFyy': ifyy,
    }


def random_inertia(rng, scale):
    """Return a random physical [Ixx, Iyy, Izz, Ixz] (positive definite, triangle inequality)."""
    while True:
        principal = rng.uniform(0.05, 1.0, 3) * scale
        if principal[0] + principal[1] >= principal[2] * 1.05:
            break
    angle = rng.uniform(-math.pi / 2, math.pi / 2)
    c, s = math.cos(angle), math.sin(angle)
    r = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    tensor = r @ np.diag(principal) @ r.T
    return [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 2]]


def random_parameters(rng):
    """Return a random, physically valid rigid hoop-wheeled vehicle (bicycle or scooter)."""
    while True:
        nu = rng.uniform(-0.2, 0.6)
        r_r, r_f = rng.uniform(0.08, 0.4, 2)
        w = rng.uniform(0.6, 1.4)
        x_b, z_b = rng.uniform(0.1, 0.8) * w, rng.uniform(0.5, 1.3)
        x_h, z_h = rng.uniform(0.6, 1.0) * w, rng.uniform(0.3, 1.0) * z_b
        try:
            return ScooterParameters(
                wheelbase=w, steer_axis_tilt=nu, reference_steer_axis_tilt=nu,
                fork_offset=rng.uniform(-0.05, 0.08),
                rear_body_mass=rng.uniform(20, 120), rear_body_com=(x_b, z_b),
                rear_body_inertia=random_inertia(rng, 15.0),
                handlebar_mass=rng.uniform(1, 12), handlebar_com=(x_h, z_h),
                handlebar_inertia=random_inertia(rng, 0.5),
                handlebar_inertia_scale=rng.uniform(0.1, 1.5),
                rear_wheel_radius=r_r, rear_wheel_mass=rng.uniform(0.3, 4),
                rear_wheel_inertia=(() if rng.random() < 0.5 else
                                    tuple(rng.uniform(0.01, 0.2) * np.array([1, 1.8]))),
                front_wheel_radius=r_f, front_wheel_mass=rng.uniform(0.3, 4),
                rear_suspension_mass=rng.uniform(0, 2), front_suspension_mass=rng.uniform(0, 2),
                rear_suspension_damping=0.0, front_suspension_damping=0.0,
                gravity=rng.uniform(1.0, 25.0))
        except ParameterError:
            continue
