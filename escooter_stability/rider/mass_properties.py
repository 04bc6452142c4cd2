"""
Mass, centre of mass and inertia of body B from its parts (deck and rider).

Frame and point conventions are the paper's (Sect. 2, Table 1): B's frame has x
forward, y to the left and z up, and at the reference (pitch theta_b = 0) its axes
are those of the ground frame; positions are measured from the rear contact point
P, so G_B = (x_B, 0, z_B).  An inertia tensor is the 3 x 3 matrix of Table 1, whose
off-diagonal entries include the minus sign, ``I_xz = -sum m x z``: a rider whose
upper body is ahead of G_B has ``I_xz < 0`` (Table 1: -0.22 kg m^2).  The model uses
``[I_xx, I_yy, I_zz, I_xz]`` and takes B symmetric about its xz plane (Table 1 has no
I_xy, I_yz): :func:`model_tensor` refuses a body that is not.

numpy only; no yeadon here.
"""

from dataclasses import dataclass
from typing import Iterable, Tuple

import numpy as np

__all__ = ['MassProperties', 'RiderError', 'combine', 'model_tensor']


class RiderError(ValueError):
    """A rider or deck that cannot form body B (bad file, unreachable posture, ...)."""


@dataclass(frozen=True)
class MassProperties:
    """
    One rigid part: mass m, centre of mass r and central inertia I.

    Attributes
    ----------
    mass : float
        m in kg.
    com : numpy.ndarray, shape (3,)
        r in m, from the rear contact point P, in B's axes.
    inertia : numpy.ndarray, shape (3, 3)
        I about the part's own centre of mass, in B's axes, kg m^2 (Table 1's
        sign convention: off-diagonal entries are ``-sum m x_i x_j``).

    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def combine(parts: Iterable[MassProperties]) -> MassProperties:
    r"""
    Return the mass properties of the rigid union of ``parts``.

    With parts i of mass m_i, centre of mass r_i and central inertia I_i, all in
    B's axes:

    1. mass: :math:`m_B = \sum_i m_i`;
    2. centre of mass: :math:`r_{G_B} = \sum_i m_i r_i / m_B`;
    3. offsets: :math:`d_i = r_i - r_{G_B}`;
    4. inertia about G_B (parallel-axis theorem, Huygens-Steiner):
       :math:`\bar I_B = \sum_i [I_i + m_i (d_i^T d_i E - d_i d_i^T)]`,
       E the 3 x 3 identity.

    Parameters
    ----------
    parts : iterable of MassProperties
        At least one part, total mass positive.

    Returns
    -------
    MassProperties
        m_B, r_{G_B} and the inertia about G_B.

    """
    parts = list(parts)
    mass = sum(p.mass for p in parts)
    if not parts or not mass > 0.0:
        raise RiderError('body B needs a positive total mass')
    com = sum(p.mass * np.asarray(p.com, float) for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = np.asarray(p.com, float) - com
        inertia += np.asarray(p.inertia, float) + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass=mass, com=com, inertia=inertia)


def model_tensor(body: MassProperties, tol: float = 1e-9) -> Tuple[
        float, Tuple[float, float], Tuple[float, float, float, float]]:
    """
    Return (m_B, (x_B, z_B), [I_xx, I_yy, I_zz, I_xz]) as the model's parameters take them.

    Raises
    ------
    RiderError
        If B is not symmetric about its xz plane (y_B, I_xy or I_yz larger than
        ``tol`` times the body's size or largest moment): the model has no
        parameters for them.

    """
    com, inertia = body.com, body.inertia
    scale = max(np.abs(inertia).max(), 1e-300)
    if (abs(com[1]) > tol * max(np.abs(com).max(), 1.0)
            or abs(inertia[0, 1]) > tol * scale or abs(inertia[1, 2]) > tol * scale):
        raise RiderError(
            'body B must be symmetric about its xz plane (the model has no y_B, I_xy, '
            f'I_yz): got y_B = {com[1]:.3g} m, I_xy = {inertia[0, 1]:.3g}, '
            f'I_yz = {inertia[1, 2]:.3g} kg m^2')
    return (float(body.mass), (float(com[0]), float(com[2])),
            (float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2]),
             float(inertia[0, 2])))
