"""
Tyre force laws of issue 21: the linear tyre with relaxation and the magic formula.

Plain numpy functions, for the linear analysis, the simulator and the steady turns
alike; the definitions and the sources of the default values are in docs/tyres.md.
Per wheel, with the heading line (the wheel plane meets the ground) and the slip
velocity v_y of the wheel's material point at the contact across it (positive toward
the wheel's left):

* slip angle alpha = atan(v_y / |v_x|), linearised alpha = v_y / v;
* camber gamma, the wheel plane's angle from the ground normal (positive leaning left);
* steady lateral force F_ss = F_z (-C_alpha alpha + C_gamma gamma) in the ground plane,
  perpendicular to the heading line, with F_z the normal load of the reference motion;
* relaxation (sigma / v) dF_y/dt + F_y = F_ss (sigma = 0: F_y = F_ss);
* self-aligning moment about the ground normal M_z = -t_p F_y.

The magic formula (Pacejka) is used in a reduced set with the linear model's
coefficients: D = mu F_z (peak), shape factor C, curvature factor E, and the stiffness
factor B = C_alpha / (C mu) so that its slope at zero slip is the linear model's
cornering coefficient; camber enters as the horizontal shift of the slip,
alpha - (C_gamma / C_alpha) gamma, so its camber slope at zero is C_gamma F_z:

    F_y = -mu F_z sin(C atan(B x - E (B x - atan(B x)))),
    x = alpha - (C_gamma / C_alpha) gamma.

It saturates (|F_y| <= mu F_z, F_y -> mu F_z sin(C pi / 2) as |x| grows, keeping the
sign of -x) exactly when mu > 0, 0 < C < 2 and E <= 1; other values are refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import numbers
from typing import Dict

import numpy as np
from scipy.optimize import brentq

from ..parameters import (MAGIC_FORMULA_COEFFICIENTS, PRESET_TYRE_COEFFICIENTS,
                          TYRE_COEFFICIENTS)
from ..specs import ParameterError

__all__ = ['LinearTyre', 'MagicFormulaTyre', 'PRESET_TYRES', 'linear_lateral_force',
           'linear_tyres', 'magic_formula_lateral_force', 'relaxation_rate',
           'require_nonholonomic', 'self_aligning_moment', 'slip_angle', 'tyre_laws']


def slip_angle(lateral_velocity, rolling_speed):
    """
    Return alpha = atan(v_y / |v_x|) (rad), positive when the contact slips left.

    ``lateral_velocity`` v_y is the material contact point's velocity across the
    heading line, ``rolling_speed`` v_x the wheel's speed along it; the linear model
    uses alpha = v_y / v.
    """
    return np.arctan2(lateral_velocity, np.abs(rolling_speed))


def linear_lateral_force(alpha, gamma, normal_load, cornering_coefficient,
                         camber_coefficient):
    """Return F_ss = F_z (-C_alpha alpha + C_gamma gamma) (N), the linear tyre."""
    return normal_load * (camber_coefficient * gamma - cornering_coefficient * alpha)


def relaxation_rate(force, steady_force, speed, relaxation_length):
    """
    Return dF_y/dt = (v / sigma) (F_ss - F_y) (N/s) of the first-order relaxation.

    ``relaxation_length`` sigma must be > 0: with sigma = 0 the force is F_ss itself
    and has no state.
    """
    if not relaxation_length > 0.0:
        raise ParameterError(f'relaxation_length = {relaxation_length!r} has no force '
                             'state: F_y = F_ss when it is 0')
    return speed / relaxation_length * (steady_force - force)


def self_aligning_moment(force, pneumatic_trail):
    """Return M_z = -t_p F_y (N m) about the ground normal at the contact point."""
    return -pneumatic_trail * force


def magic_formula_lateral_force(alpha, gamma, normal_load, cornering_coefficient,
                                camber_coefficient, peak_friction, shape_factor,
                                curvature_factor):
    """
    Return the magic formula's F_y (N) in the reduced set of this module.

    B = C_alpha / (C mu) makes dF_y/dalpha = -F_z C_alpha at zero slip; the camber
    shift makes dF_y/dgamma = F_z C_gamma there.  Arguments are not checked here
    (:class:`MagicFormulaTyre` checks them once); the function takes arrays.
    """
    b = cornering_coefficient / (shape_factor * peak_friction)
    bx = b * (alpha - camber_coefficient / cornering_coefficient * gamma)
    argument = bx - curvature_factor * (bx - np.arctan(bx))
    return -peak_friction * normal_load * np.sin(shape_factor * np.arctan(argument))


def _require(tyre, name, ok, rule, why=''):
    """Refuse ``tyre.name`` unless it is a finite real number for which ``ok`` holds."""
    value = getattr(tyre, name)
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value) or not ok(value)):
        raise ParameterError(f'{tyre.name}.{name} = {value!r} must be {rule}{why}')


def _check_linear(tyre):
    _require(tyre, 'cornering_coefficient', lambda x: x > 0.0, 'a finite number > 0',
             ': the tyre needs a cornering stiffness')
    for name in ('camber_coefficient', 'relaxation_length', 'pneumatic_trail'):
        _require(tyre, name, lambda x: x >= 0.0, 'a finite number >= 0')


@dataclass(frozen=True)
class LinearTyre:
    """
    The linear tyre of one wheel: C_alpha, C_gamma (1/rad), sigma, t_p (m).

    ``cornering_coefficient`` C_alpha is the cornering stiffness divided by the normal
    load (> 0); ``camber_coefficient`` C_gamma, ``relaxation_length`` sigma (0: the
    force is instantaneous) and ``pneumatic_trail`` t_p are >= 0.  ``name`` prefixes
    the refusals (``rear_tyre``).
    """

    cornering_coefficient: float
    camber_coefficient: float = 0.0
    relaxation_length: float = 0.0
    pneumatic_trail: float = 0.0
    name: str = field(default='tyre', compare=False)

    def __post_init__(self):
        """Refuse a coefficient that is not a finite number in its range."""
        _check_linear(self)

    def steady_force(self, alpha, gamma, normal_load):
        """Return F_ss = F_z (-C_alpha alpha + C_gamma gamma) (N)."""
        return linear_lateral_force(alpha, gamma, normal_load, self.cornering_coefficient,
                                    self.camber_coefficient)

    def force_rate(self, force, steady_force, speed):
        """Return dF_y/dt = (v / sigma) (F_ss - F_y) (requires sigma > 0)."""
        return relaxation_rate(force, steady_force, speed, self.relaxation_length)

    def aligning_moment(self, force):
        """Return M_z = -t_p F_y (N m)."""
        return self_aligning_moment(force, self.pneumatic_trail)

    def cornering_stiffness(self, normal_load):
        """Return the cornering stiffness C_alpha F_z (N/rad) at the load F_z."""
        return self.cornering_coefficient * normal_load


@dataclass(frozen=True)
class MagicFormulaTyre:
    """
    A magic-formula tyre: the linear tyre's coefficients and mu, C, E.

    The first four are :class:`LinearTyre`'s, with the same ranges.
    ``peak_friction`` mu is the peak of F_y / F_z (D = mu F_z, > 0),
    ``shape_factor`` C is in (0, 2) and ``curvature_factor`` E <= 1: together they
    make the force saturate at large slip.  The linear analysis uses
    :meth:`linearized`, the tyre with its slope at zero slip.
    """

    cornering_coefficient: float
    camber_coefficient: float = 0.0
    relaxation_length: float = 0.0
    pneumatic_trail: float = 0.0
    peak_friction: float = 1.0
    shape_factor: float = 1.3
    curvature_factor: float = 0.0
    name: str = field(default='tyre', compare=False)

    def __post_init__(self):
        """Refuse coefficients for which the force does not saturate."""
        _check_linear(self)
        _require(self, 'peak_friction', lambda x: x > 0.0, 'a finite number > 0',
                 ': the peak D = mu F_z is what bounds the force (no saturation without it)')
        _require(self, 'shape_factor', lambda x: 0.0 < x < 2.0, 'a finite number in (0, 2)',
                 ': at C >= 2 the force vanishes or reverses at large slip instead of '
                 'saturating')
        _require(self, 'curvature_factor', lambda x: x <= 1.0, 'a finite number <= 1',
                 ': at E > 1 the force reverses at large slip instead of saturating')

    @property
    def stiffness_factor(self) -> float:
        """Return B = C_alpha / (C mu) (1/rad), the slope-matching stiffness factor."""
        return self.cornering_coefficient / (self.shape_factor * self.peak_friction)

    @property
    def peak_slip(self) -> float:
        """Return the (equivalent) slip angle of the peak force (rad), inf if C <= 1."""
        if self.shape_factor <= 1.0:
            return math.inf
        target = math.tan(math.pi / (2.0 * self.shape_factor))  # the argument at the peak
        e = self.curvature_factor

        def argument(bx):
            return bx - e * (bx - math.atan(bx)) - target

        high = 1.0
        while argument(high) < 0.0:
            high *= 2.0
        return brentq(argument, 0.0, high, xtol=1e-15) / self.stiffness_factor

    def aligning_moment(self, force):
        """Return M_z = -t_p F_y (N m), t_p constant in this reduced set."""
        return self_aligning_moment(force, self.pneumatic_trail)

    def lateral_force(self, alpha, gamma, normal_load):
        """Return the magic formula's F_y (N)."""
        return magic_formula_lateral_force(
            alpha, gamma, normal_load, self.cornering_coefficient, self.camber_coefficient,
            self.peak_friction, self.shape_factor, self.curvature_factor)

    def steady_force(self, alpha, gamma, normal_load):
        """Return the steady F_y (N): :meth:`lateral_force`, as :class:`LinearTyre` names it."""
        return self.lateral_force(alpha, gamma, normal_load)

    def force_rate(self, force, steady_force, speed):
        """Return dF_y/dt = (v / sigma) (F_ss - F_y) (requires sigma > 0)."""
        return relaxation_rate(force, steady_force, speed, self.relaxation_length)

    def linearized(self) -> LinearTyre:
        """Return the linear tyre with this one's slope at zero slip (the analysis's)."""
        return LinearTyre(self.cornering_coefficient, self.camber_coefficient,
                          self.relaxation_length, self.pneumatic_trail, name=self.name)


#: Documented defaults of docs/tyres.md (sources and estimates there), per preset: the
#: values of ``parameters.PRESET_TYRE_COEFFICIENTS``, stated there once.
PRESET_TYRES: Dict[str, Dict[str, MagicFormulaTyre]] = {
    preset: {wheel: MagicFormulaTyre(**values, name=f'{wheel}_tyre')
             for wheel in ('rear', 'front')}
    for preset, values in PRESET_TYRE_COEFFICIENTS.items()}


def require_nonholonomic(p, where: str,
                         why: str = 'it has no tyre forces (it rolls without slip)') -> None:
    """
    Refuse a parameter set with tyres where there are none (``where``).

    What rolls without slip (the compiled simulator, Meijaard's matrices) must not
    answer for a set with tyres as if it were nonholonomic.
    """
    if p.tyres_model != 'nonholonomic':
        raise ParameterError(
            f'tyres.model = {p.tyres_model!r} is refused by {where}: {why}; use tyres.model '
            'nonholonomic')


def linear_tyres(p) -> Dict[str, LinearTyre]:
    """
    Return {'rear': LinearTyre, 'front': LinearTyre} of the parameter set ``p``.

    With ``tyres.model: magic-formula`` these are its slopes at zero slip
    (:meth:`MagicFormulaTyre.linearized`): the tyres of the linear analysis.
    """
    return {wheel: LinearTyre(*(p.get(f'{wheel}_tyre.{name}') for name in TYRE_COEFFICIENTS),
                              name=f'{wheel}_tyre')
            for wheel in ('rear', 'front')}


def tyre_laws(p) -> Dict[str, object]:
    """
    Return {'rear': law, 'front': law}: the force laws of the nonlinear model of ``p``.

    :class:`LinearTyre` for ``tyres.model: linear``, :class:`MagicFormulaTyre` for
    ``magic-formula`` (the simulator and the steady turns); both have ``steady_force``,
    ``force_rate`` and ``aligning_moment``.  Refuses ``nonholonomic`` (no tyre forces).
    """
    if p.tyres_model == 'linear':
        return linear_tyres(p)
    if p.tyres_model != 'magic-formula':
        raise ParameterError(f'tyres.model = {p.tyres_model!r} has no tyre forces')
    names = TYRE_COEFFICIENTS + MAGIC_FORMULA_COEFFICIENTS
    return {wheel: MagicFormulaTyre(**{name: p.get(f'{wheel}_tyre.{name}') for name in names},
                                    name=f'{wheel}_tyre')
            for wheel in ('rear', 'front')}
