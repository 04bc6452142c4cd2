"""
Meijaard's 25 benchmark parameters of a rigid, hoop-wheeled e-scooter parameter set.

Shared by the tests that compare with the closed form of test/meijaard2007.py.
"""

import math

from escooter_stability.parameters import ScooterParameters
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
