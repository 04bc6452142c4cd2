"""
Limit cycles from the weave's Hopf point: its Lyapunov coefficient, the branch.

The point, its first Lyapunov coefficient and the branch of cycles by
pseudo-arclength continuation in speed.

At the weave speed v_H the weave pair lambda = beta(v) +- i omega of J(v) crosses the
imaginary axis (beta(v_H) = 0, beta' = d beta / dv != 0) and the straight motion changes
stability: a Hopf bifurcation of the reduced states r of :mod:`.periodic` (the speed
held by the ideal motor).  Near it the normal form on the centre manifold,
x = w q + conj(w q), reads

    w' = (beta(v) + i omega) w + c_1 w |w|^2,   Re c_1 = omega l_1,

so the cycles have |w|^2 = -beta' (v - v_H) / (omega l_1): with the lean amplitude
A = 2 |w| |q_phi|,

    v - v_H = c A^2,   c = -omega l_1 / (4 |q_phi|^2 beta').

The first Lyapunov coefficient l_1 (Kuznetsov, Elements of Applied Bifurcation Theory,
Eq. 3.20) is computed from the multilinear forms B, C of the reduced vector field at the
straight motion (finite differences of the field, not the shooting):

    l_1 = Re[<p, C(q, q, q^*)> - 2 <p, B(q, A^-1 B(q, q^*))>
             + <p, B(q^*, (2 i omega I - A)^-1 B(q, q))>] / (2 omega),

with A q = i omega q, A^T p = -i omega p, <p, q> = 1.  l_1 < 0: supercritical (stable
cycles on the side where the straight motion is unstable); l_1 > 0: subcritical
(unstable cycles around the stable straight motion, whose amplitude is the disturbance
it survives).

The branch: two cycles at small lean amplitudes A (natural parameter, from the linear
mode at v_H), then pseudo-arclength continuation of z = (r_0 without phi_b', v, T):
predictor z_k + ds t along the secant t, corrector :meth:`.Shooter.cycle` with the
condition t . (z - z_k) = ds, so that the branch passes folds in v (reported, with the
changes of stability).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .periodic import PeriodicError, PeriodicOrbit, Shooter
from ..parameters import ScooterParameters

__all__ = ['Branch', 'HopfPoint', 'hopf_fit', 'hopf_guess', 'hopf_point',
           'limit_cycle_branch', 'lyapunov_coefficient']

#: Steps of the finite differences of the field for B (second) and C (third
#: derivatives, Richardson-extrapolated from h and h/2), on vectors of unit max-norm.
B_STEP, C_STEP = 1e-3, 2e-2


@dataclass
class HopfPoint:
    """
    The weave crossing of the linear model.

    Attributes
    ----------
    speed, omega : float
        v_H (m/s) and the pair's frequency omega there (rad/s).
    eigenvector : dict
        The pair's eigenvector (states of the linear model), phi_b = 1.
    growth : float
        beta' = d Re(lambda) / dv at v_H (1/m): < 0 when the weave stabilizes with speed.

    """

    speed: float
    omega: float
    eigenvector: Dict[str, complex]
    growth: float = math.nan


def hopf_point(parameters: ScooterParameters, mode: str = 'weave') -> HopfPoint:
    """
    Return the Hopf point of the straight motion: the weave speed and its pair.

    The weave speed of :func:`~..analysis.stability` (the lowest speed where the weave
    pair crosses into the left half-plane), the pair's frequency omega, its eigenvector
    normalised to phi_b = 1, and beta' by central differences over +-1e-4 m/s.
    """
    from ..analysis import mode_shapes, stability
    from ..analysis.results import WEAVE
    from ..model import LinearizedModel
    if mode != 'weave':
        raise ValueError(f'no Hopf point for {mode!r}: the capsize mode crosses zero as '
                         'a real eigenvalue (a pitchfork of the steady turns, not a Hopf '
                         'bifurcation); only weave has periodic orbits')
    model = LinearizedModel(parameters)
    v = stability(model).weave_speed
    if v is None:
        raise ValueError('the weave mode does not cross the imaginary axis in 0-10 m/s')
    # The pair the analysis names weave: suspensions and tyres have faster pairs.
    weave = next(m for m in mode_shapes(model, v).modes if m.name == WEAVE)
    w = weave.shape / weave.component('phi_b')
    w[list(model.states).index('phi_b')] = 1.0  # exactly, not to round-off

    def pair(speed):
        values = np.linalg.eigvals(model.jacobian(speed))
        return values[np.argmin(np.abs(values - weave.eigenvalue))]
    dv = 1e-4
    growth = float((pair(v + dv).real - pair(v - dv).real) / (2 * dv))
    return HopfPoint(speed=float(v), omega=float(weave.eigenvalue.imag),
                     eigenvector={n: complex(x) for n, x in zip(model.states, w)},
                     growth=growth)


def hopf_guess(eigenvector: Mapping[str, complex], names: Sequence[str],
               amplitude: float) -> np.ndarray:
    """Return r_0 of the linear mode x = Re(c w e^{i w t}) with phi_b(0) = A real."""
    c = amplitude / eigenvector['phi_b']
    return np.array([(c * eigenvector[n]).real for n in names])


def lyapunov_coefficient(shooter: Shooter, hopf: HopfPoint) -> Tuple[float, float]:
    """
    Return (l_1, c): the first Lyapunov coefficient and the predicted dv/d(A^2).

    From the reduced field g(r) = r' of the straight motion at v_H (no forcing) and
    its multilinear forms by finite differences (see the module docstring).
    """
    v = hopf.speed

    def g(r):
        return shooter.reduced_field(r, v)

    m = shooter.m
    zero = g(np.zeros(m))
    h = 1e-6
    A = np.column_stack([(g(h * e) - g(-h * e)) / (2 * h) for e in np.eye(m)])
    lam, vec = np.linalg.eig(A)
    k = int(np.argmin(np.abs(lam - 1j * hopf.omega)))
    omega = lam[k].imag
    q = vec[:, k] / vec[shooter.names.index('phi_b'), k]
    lam_t, vec_t = np.linalg.eig(A.T)
    p = vec_t[:, int(np.argmin(np.abs(lam_t + 1j * omega)))]
    p = p / np.conj(np.vdot(p, q))  # <p, q> = conj(p) . q = 1

    def d2(u):
        if not np.any(u):
            return np.zeros(m)
        s = B_STEP / np.max(np.abs(u))
        return (g(s * u) - 2 * zero + g(-s * u)) / s ** 2

    def d3(u):
        def at(s):
            return (g(2 * s * u) - 2 * g(s * u) + 2 * g(-s * u) - g(-2 * s * u)) / (2 * s ** 3)
        if not np.any(u):
            return np.zeros(m)
        s = C_STEP / np.max(np.abs(u))
        return (4 * at(s / 2) - at(s)) / 3

    def B(x, y):  # bilinear, real parts by polarization
        def real(a, b):
            return (d2(a + b) - d2(a - b)) / 4
        xr, xi, yr, yi = x.real, x.imag, y.real, y.imag
        return (real(xr, yr) - real(xi, yi)) + 1j * (real(xr, yi) + real(xi, yr))

    a, b = q.real, q.imag
    ca, cb, cp, cm = d3(a), d3(b), d3(a + b), d3(a - b)
    aab, abb = (cp - cm - 2 * cb) / 6, (cp + cm - 2 * ca) / 6
    C = (ca + abb) + 1j * (aab + cb)  # C(q, q, conj q)
    bqq, bqc = B(q, q), B(q, np.conj(q))
    terms = (np.vdot(p, C) - 2 * np.vdot(p, B(q, np.linalg.solve(A, bqc)))
             + np.vdot(p, B(np.conj(q), np.linalg.solve(2j * omega * np.eye(m) - A, bqq))))
    l1 = float(terms.real / (2 * omega))
    curvature = -omega * l1 / (4 * abs(q[shooter.names.index('phi_b')]) ** 2 * hopf.growth)
    shooter.reset_warm_start()
    return l1, float(curvature)


@dataclass
class Branch:
    """
    A branch of limit cycles from the Hopf point.

    Attributes
    ----------
    hopf : HopfPoint
    lyapunov, curvature : float
        l_1 and its prediction of dv/d(A^2) (see the module docstring).
    orbits : list of PeriodicOrbit
        In order along the branch.
    folds : list of float
        Speeds where v turns back along the branch (the orbit of extreme v).
    stability_changes : list of float
        Speeds between two orbits of which one is stable and the other not.
    end : str
        Why the continuation stopped (a limit reached, a fall, no convergence).
    complete : bool
        False when it stopped before its limits (a fall, no convergence).

    """

    hopf: HopfPoint
    lyapunov: float
    curvature: float
    orbits: List[PeriodicOrbit] = field(default_factory=list)
    folds: List[float] = field(default_factory=list)
    stability_changes: List[float] = field(default_factory=list)
    end: str = ''
    complete: bool = True

    @property
    def criticality(self) -> str:
        """Return 'subcritical' (l_1 > 0) or 'supercritical' (l_1 < 0)."""
        return 'subcritical' if self.lyapunov > 0 else 'supercritical'


def _reached(orbits) -> str:
    o = orbits[-1]
    return (f'the branch reached lean amplitude {o.initial_state["phi_b"]:.4g} rad at '
            f'v = {o.speed:.6g} m/s after {len(orbits)} orbits')


def limit_cycle_branch(parameters: ScooterParameters, start: Sequence[float] = (0.005, 0.01),
                       max_amplitude: float = 0.3, speeds: Tuple[float, float] = (0.0, 10.0),
                       step: Optional[float] = None, max_step: float = 0.25,
                       max_orbits: int = 40, hopf: Optional[HopfPoint] = None,
                       progress: Optional[Callable[[PeriodicOrbit], None]] = None,
                       raise_on_end: bool = False) -> Branch:
    """
    Follow the weave limit cycles from the Hopf point; return the :class:`Branch`.

    ``start``: lean amplitudes (rad) of the cycles found in the natural parameter from
    the linear mode (the first) and a quadratic extrapolation (v, T linear in A^2);
    then pseudo-arclength steps of length ``step`` (default: the distance of the last
    two start cycles) in z, grown 1.5x after an easy step (<= 4 Newton iterations) up to
    ``max_step`` and halved, up to three times, when the corrector fails.  The branch
    stops at lean amplitude ``max_amplitude``, outside ``speeds`` or after
    ``max_orbits``; a fall or a corrector that fails at the smallest step ends it early
    (``complete`` False, ``end`` says how far it got), or raises :class:`PeriodicError`
    with ``raise_on_end`` (its ``branch`` attribute holds what was found).
    """
    hopf = hopf or hopf_point(parameters)
    shooter = Shooter(parameters, hopf.speed)
    l1, curvature = lyapunov_coefficient(shooter, hopf)
    branch = Branch(hopf=hopf, lyapunov=l1, curvature=curvature)
    orbits = branch.orbits

    def add(orbit):
        orbits.append(orbit)
        if len(orbits) >= 3:
            v = [o.speed for o in orbits[-3:]]
            if (v[1] - v[0]) * (v[2] - v[1]) < 0:
                branch.folds.append(v[1])
        if len(orbits) >= 2 and orbits[-1].is_stable != orbits[-2].is_stable:
            branch.stability_changes.append(0.5 * (orbits[-1].speed + orbits[-2].speed))
        if progress:
            progress(orbit)

    def stop(reason, complete):
        branch.end, branch.complete = reason, complete
        if not complete and raise_on_end:
            error = PeriodicError(reason)
            error.branch = branch
            raise error
        return branch

    i_phi = shooter.names.index('phi_b')
    unknowns = shooter.cycle_unknowns()
    phi_z = unknowns.index(i_phi)
    for A in start:
        if not orbits:
            r0 = hopf_guess(hopf.eigenvector, shooter.names, A)
            v, T = hopf.speed, 2 * math.pi / hopf.omega
        else:
            prev = orbits[-1]
            r0 = np.array([prev.initial_state[n] for n in shooter.names]) * (
                A / prev.initial_state['phi_b'])
            # v - v_H = c A^2 from l_1 predicts the second start.
            v, T = hopf.speed + curvature * A ** 2, prev.period
        a = np.zeros(len(unknowns) + 2)
        a[phi_z] = 1.0
        # The first cycle's Newton matrix from the variational equations (at the
        # straight motion dF/dv = 0), the next one's from its neighbour.
        matrix = shooter.newton_matrix(orbits[-1], (a, A)) if orbits else None
        try:
            add(shooter.cycle(r0, v, T, (a, A), newton_matrix=matrix))
        except PeriodicError as err:
            return stop(f'{err}' + (f'; {_reached(orbits)}' if orbits else ''), False)
    ds = step or float(np.linalg.norm(shooter.cycle_vector(orbits[-1])
                                      - shooter.cycle_vector(orbits[-2])))
    while True:
        last = orbits[-1]
        if abs(last.initial_state['phi_b']) >= max_amplitude:
            return stop(f'reached the lean amplitude limit {max_amplitude:g} rad; '
                        f'{_reached(orbits)}', True)
        if not speeds[0] <= last.speed <= speeds[1]:
            return stop(f'left the speed range {speeds[0]:g}-{speeds[1]:g} m/s; '
                        f'{_reached(orbits)}', True)
        if len(orbits) >= max_orbits:
            return stop(f'computed {max_orbits} orbits; {_reached(orbits)}', True)
        z1, z0 = shooter.cycle_vector(last), shooter.cycle_vector(orbits[-2])
        tangent = (z1 - z0) / np.linalg.norm(z1 - z0)
        for attempt in range(4):
            condition = (tangent, float(tangent @ z1) + ds)
            z = z1 + ds * tangent
            r0 = np.zeros(shooter.m)
            r0[unknowns] = z[:-2]
            try:
                orbit = shooter.cycle(r0, z[-2], z[-1], condition, max_iterations=8,
                                      newton_matrix=shooter.newton_matrix(last, condition))
                break
            except PeriodicError as err:
                message = str(err)
                ds *= 0.5
        else:
            return stop(f'{message} (step halved three times, to {2 * ds:.3g}); '
                        f'{_reached(orbits)}', False)
        add(orbit)
        if orbit.iterations <= 4:
            ds = min(1.5 * ds, max_step)


def hopf_fit(orbits: Sequence[PeriodicOrbit], v_hopf: float):
    """
    Return (c, exponent) of the branch near the Hopf point.

    c = d v / d(A^2) from the smallest two amplitudes (the branch's curvature: > 0
    means the orbits exist above v_H), and the exponent p of A ~ |v - v_H|^p fitted by
    least squares on log A against log |v - v_H| (0.5 for a Hopf bifurcation).
    """
    A = np.array([o.initial_state['phi_b'] for o in orbits])
    dv = np.array([o.speed - v_hopf for o in orbits])
    c = float((dv[1] - dv[0]) / (A[1] ** 2 - A[0] ** 2))
    p = float(np.polyfit(np.log(np.abs(dv)), np.log(A), 1)[0])
    return c, p
