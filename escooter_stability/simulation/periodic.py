"""
Periodic motion of the nonlinear model: shooting, monodromy and Floquet multipliers.

The forward speed is held by the ideal motor (``speed_hold='ideal'``: the rear wheel's
rate theta_R' = v / r_R, the motor supplying whatever torque that takes), so that a
forcing that does net work every period does not make the speed drift.  The equations
of motion (27)-(29) do not depend on the ignorable coordinates x_b, y_b, psi_b, theta_R
and theta_F, so a periodic orbit is a periodic solution of the *reduced* states

    r = (phi_b, delta[, s, theta_SR], phi_b', delta'[, s', theta_SR'])

(deviations from the reference motion of Eq. 33) while the ignorable coordinates drift:
x_b grows by about v T per period, and the heading psi_b comes back when the forcing
has the half-period symmetry of a sine (then x(t + T/2) = -x(t) for the lateral states).

Shooting: Newton on F(r_0) = r(T; r_0) - r_0 = 0.

* forced orbits (a T-periodic input): T fixed, dF/dr_0 = Phi - I;
* autonomous orbits (limit cycles): T and the speed v unknown; the lean amplitude
  phi_b(0) = A fixes the member of the branch and phi_b'(0) = 0 is the phase condition
  (the orbit starts at a lean extremum), so the unknowns are r_0 without (phi_b,
  phi_b'), v and T, with dF/dv = Phi[:, v] and dF/dT = r'(T).

The monodromy matrix Phi = dr(T)/dr_0 comes from the variational equations
Phi' = A(t) Phi integrated with the orbit (same steps, same tolerances), A = df/dy by
central differences of the vector field with step h = 1e-6: the truncation error is
O(h^2) ~ 1e-12 and the round-off ~ 1e-16 |f| / h ~ 1e-9, so Phi is accurate to about
1e-8 relative (checked against exp(lambda T) of the linear eigenvalues on the straight
motion, where it agrees to ~1e-8).

Floquet multipliers mu_i are the eigenvalues of Phi (of the reduced states).  Trivial
multipliers, set apart like the trivial eigenvalues: exactly 1 for each ignorable
coordinate (x_b, y_b, psi_b, theta_R, theta_F: the equations do not depend on them, so
the full monodromy is block triangular with identity blocks), and for an autonomous
orbit the phase multiplier (the eigenvalue closest to 1, eigenvector r'(0)).  The
orbit is stable when every other multiplier lies inside the unit circle; the Floquet
exponents ln(mu) / T compare with the eigenvalues (for the straight motion seen as
periodic, mu_i = exp(lambda_i T)).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Mapping, Optional, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from .equations import ConstraintError, NonlinearEquations
from .integrator import Simulator
from ..parameters import ScooterParameters

__all__ = ['IGNORABLE', 'PeriodicError', 'PeriodicOrbit', 'Shooter', 'floquet',
           'sine']

#: Ignorable coordinates: each adds a trivial multiplier 1.
IGNORABLE = ('x_b', 'y_b', 'psi_b', 'theta_R', 'theta_F')
_COORDS = ('phi_b', 'delta', 's', 'theta_SR')
_SPEEDS = {'phi_b': 'omega_phi', 'delta': 'omega_delta', 's': 'v_s',
           'theta_SR': 'omega_theta_SR'}
#: Central-difference step of the vector field's Jacobian (variational equations).
FD_STEP = 1e-6
#: Samples of one period in the reported time histories.
SAMPLES = 201


class PeriodicError(RuntimeError):
    """No periodic orbit: the shooting did not converge, or the vehicle fell."""


def sine(amplitude: float, frequency: float) -> Callable[[float], float]:
    """Return t -> amplitude sin(2 pi frequency t) (N m, Hz)."""
    omega = 2.0 * math.pi * float(frequency)
    a = float(amplitude)
    return lambda t: a * math.sin(omega * t)


@dataclass
class PeriodicOrbit:
    """
    A periodic orbit with its Floquet multipliers (SI units, angles in rad).

    Attributes
    ----------
    speed, period : float
        Forward speed v held by the ideal motor (m/s) and period T (s).
    autonomous : bool
        A limit cycle (no forcing; T and v solved for) or a forced orbit.
    initial_state : dict
        r_0: the reduced states at t = 0, deviations from the reference motion.
    residual, closure : float
        max |r(T) - r_0| of the last Newton step, and of a plain re-integration.
    iterations : int
        Newton iterations.
    monodromy : ndarray
        Phi = dr(T)/dr_0 (reduced states, in the order of ``initial_state``).
    multipliers : ndarray (complex)
        All multipliers: the reduced states' eigenvalues of Phi, then the ignorable
        coordinates' 1s.
    trivial : list of str or None
        Per multiplier: what makes it trivial ('x_b', ..., 'phase'), or None.
    exponents : ndarray (complex)
        ln(mu) / T (1/s).
    is_stable : bool
        Every non-trivial |mu| < 1.
    amplitudes : dict
        Half the peak-to-peak over a period of lean, steer, yaw (psi_b) and lateral
        position (y_b across the mean heading).
    drift : dict
        Change over one period of the heading psi_b (rad) and the position along and
        across the mean heading (m).
    time, trajectory : ndarray, dict
        One period sampled: the reduced states and psi_b, y_b, the motor torque.

    """

    speed: float
    period: float
    autonomous: bool
    initial_state: Dict[str, float]
    residual: float
    closure: float
    iterations: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    trivial: list
    exponents: np.ndarray
    is_stable: bool
    amplitudes: Dict[str, float] = field(default_factory=dict)
    drift: Dict[str, float] = field(default_factory=dict)
    time: np.ndarray = None
    trajectory: Dict[str, np.ndarray] = field(default_factory=dict)

    def nontrivial(self) -> np.ndarray:
        """Return the multipliers that are not trivial."""
        return np.array([m for m, t in zip(self.multipliers, self.trivial) if t is None])

    def as_dict(self) -> dict:
        """Return the JSON document of the orbit."""
        pairs = (lambda z: [[float(c.real), float(c.imag)] for c in z])
        return {
            'speed': self.speed, 'period': self.period, 'autonomous': self.autonomous,
            'initial_state': dict(self.initial_state), 'residual': self.residual,
            'closure': self.closure, 'iterations': self.iterations,
            'amplitudes': dict(self.amplitudes), 'drift': dict(self.drift),
            'multipliers': pairs(self.multipliers),
            'moduli': [float(abs(m)) for m in self.multipliers],
            'trivial': list(self.trivial), 'exponents': pairs(self.exponents),
            'is_stable': self.is_stable,
            'units': {'speed': 'm/s', 'period': 's', 'initial_state': 'SI (rad, m, rad/s)',
                      'amplitudes': 'rad (lean, steer, yaw), m (lateral)',
                      'drift': 'rad (heading), m', 'exponents': '1/s',
                      'multipliers': '1'}}


def floquet(monodromy: np.ndarray, period: float, phase: bool = False):
    """
    Return (multipliers, trivial, exponents, is_stable) of a reduced monodromy matrix.

    The ignorable coordinates' multipliers 1 are appended; with ``phase`` the
    eigenvalue closest to 1 is the trivial phase multiplier of an autonomous orbit.
    """
    mu = np.linalg.eigvals(monodromy)
    mu = mu[np.argsort(-np.abs(mu))]
    trivial = [None] * len(mu)
    if phase:
        trivial[int(np.argmin(np.abs(mu - 1.0)))] = 'phase'
    mu = np.concatenate([mu, np.ones(len(IGNORABLE), dtype=complex)])
    trivial += list(IGNORABLE)
    with np.errstate(divide='ignore'):
        exponents = np.log(mu.astype(complex)) / period
    stable = all(abs(m) < 1.0 for m, t in zip(mu, trivial) if t is None)
    return mu, trivial, exponents, bool(stable)


class Shooter:
    """
    Shooting on the reduced states of one vehicle with the speed held by the ideal motor.

    Parameters
    ----------
    parameters : ScooterParameters
        Any preset (hoop or torus, rigid or suspended).
    speed : float
        Forward speed v (m/s) of forced orbits (autonomous orbits solve for it).
    inputs : mapping, optional
        {'lean_torque' | 'steer_torque': float or callable of t} (N m).
    rtol, atol : float
        Tolerances of the integration (DOP853).
    fall_lean : float
        |phi_b| (rad) that counts as a fall.

    """

    def __init__(self, parameters: ScooterParameters, speed: float,
                 inputs: Optional[Mapping[str, object]] = None, rtol: float = 1e-11,
                 atol: float = 1e-11, fall_lean: float = math.pi / 3,
                 equations: Optional[NonlinearEquations] = None):
        if inputs and 'motor_torque' in inputs:
            raise ValueError('motor_torque is set by the ideal motor')
        self.sim = Simulator(parameters, speed, inputs=inputs, speed_hold='ideal',
                             rtol=rtol, atol=atol, fall_lean=fall_lean,
                             equations=equations)
        self.forced_by = sorted(inputs or ())
        self.parameters, self.speed = parameters, float(speed)
        self.rtol, self.atol, self.fall_lean = rtol, atol, fall_lean
        eq, sim = self.sim.eq, self.sim
        free, ind = list(eq.free), list(sim.independent)
        coords = [c for c in _COORDS if c in eq.index]
        self.names = tuple(coords) + tuple(_SPEEDS[c] for c in coords)
        nf = len(free)
        self.rows = np.array([free.index(eq.index[c]) for c in coords]
                             + [nf + ind.index(eq.index[c]) for c in coords])
        self.speed_row = nf + ind.index(eq.index['theta_R'])
        self.m = len(self.rows)
        self.base = sim.y.copy()
        self._qbase = sim._qdep.copy()
        self._rate = sim.reference_state(1.0)[1][eq.index['theta_R']]  # per m/s
        self._psi = free.index(eq.index['psi_b'])
        self._xy = (free.index(eq.index['x_b']), free.index(eq.index['y_b']))

    def set_inputs(self, inputs):
        """Change the forcing {name: float or callable of t}."""
        self.sim.set_inputs(inputs)
        self.forced_by = sorted(inputs or ())

    # -- the flow -------------------------------------------------------------------
    def state(self, r, speed=None) -> np.ndarray:
        """Return the integrated state y of reduced states r at speed v."""
        y = self.base.copy()
        y[self.rows] += np.asarray(r, dtype=float)
        y[self.speed_row] = self._rate * (self.speed if speed is None else speed)
        return y

    def reduced(self, y) -> np.ndarray:
        """Return r of an integrated state y."""
        return y[self.rows] - self.base[self.rows]

    def _f(self, t, y):
        return self.sim.derivative(t, y)

    def flow(self, y0, period, variational=True, dense=False):
        """
        Integrate y from t = 0 to ``period``; return (y(T), Phi or None, solution).

        Phi = dy_P(T)/dy_P(0) over P = (reduced rows, theta_R' row), from the
        variational equations with the central-difference Jacobian of the field.
        """
        sim = self.sim
        sim._qdep = self._qbase.copy()
        ny = len(y0)
        cols = np.concatenate([self.rows, [self.speed_row]])
        k = len(cols)

        def rhs(t, Y):
            y = Y[:ny]
            f = self._f(t, y)
            if not variational:
                return f
            centre = sim._qdep.copy()
            A = np.empty((k, k))
            for j, c in enumerate(cols):
                yp, ym = y.copy(), y.copy()
                yp[c] += FD_STEP
                ym[c] -= FD_STEP
                fp = self._f(t, yp)
                sim._qdep = centre.copy()
                fm = self._f(t, ym)
                sim._qdep = centre.copy()
                A[:, j] = (fp[cols] - fm[cols]) / (2 * FD_STEP)
            phi = Y[ny:].reshape(k, k)
            return np.concatenate([f, (A @ phi).ravel()])

        Y0 = np.concatenate([y0, np.eye(k).ravel()]) if variational else y0
        lean = list(self.sim.eq.free).index(self.sim.eq.index['phi_b'])

        def fall(t, Y):
            return self.fall_lean - abs(Y[lean])
        fall.terminal = True
        try:
            sol = solve_ivp(rhs, (0.0, float(period)), Y0, method='DOP853', rtol=self.rtol,
                            atol=self.atol, dense_output=dense, events=fall)
        except (ConstraintError, np.linalg.LinAlgError) as err:
            raise PeriodicError(f'the vehicle fell within the period: {err}') from None
        if sol.status == 1:
            raise PeriodicError(f'the vehicle fell at t = {sol.t_events[0][0]:.4g} s of '
                                f'the period (|phi_b| reached {self.fall_lean:.4g} rad)')
        if sol.status != 0:
            raise PeriodicError(f'integration failed: {sol.message}')
        yT = sol.y[:ny, -1]
        phi = sol.y[ny:, -1].reshape(k, k) if variational else None
        return yT, phi, sol

    # -- orbits ---------------------------------------------------------------------
    def forced(self, period: float, guess=None, tol: float = 1e-10,
               max_iterations: int = 20, jacobian=None,
               multipliers: bool = True) -> PeriodicOrbit:
        """
        Return the forced orbit of period T (the inputs' period) by Newton shooting.

        ``guess``: r_0 to start from (zeros: the straight motion).  The Newton matrix
        Phi - I is reused while the residual falls at least tenfold per iteration (a
        chord method; ``jacobian`` gives Phi to start with, e.g. that of the straight
        motion for small forcing) and recomputed from the variational equations
        otherwise.  With ``multipliers`` the monodromy matrix is computed at the
        solution (else ``monodromy`` is the last one used, not at the orbit).
        """
        if not (math.isfinite(period) and period > 0):
            raise ValueError('the period must be finite and > 0')
        m = self.m
        r = np.zeros(m) if guess is None else np.array(guess, dtype=float)

        def residual_of(z, variational):
            yT, phi, _ = self.flow(self.state(z), period, variational=variational)
            return self.reduced(yT) - z, phi

        return self._newton(r, residual_of, lambda phi, F, z: phi[:m, :m] - np.eye(m),
                            lambda z: z, tol, max_iterations, jacobian, multipliers,
                            lambda z, phi, res, it: self._orbit(
                                z, self.speed, period, phi[:m, :m], res, it,
                                autonomous=False), 'forced orbit')

    def autonomous(self, amplitude: float, speed: float, period: float, guess,
                   tol: float = 1e-10, max_iterations: int = 20) -> PeriodicOrbit:
        """
        Return the limit cycle of lean amplitude phi_b(0) = A (phase: phi_b'(0) = 0).

        ``speed``, ``period`` and ``guess`` (r_0) start the Newton iteration on the
        unknowns z = (r_0 without phi_b and phi_b', v, T).
        """
        if self.forced_by:
            raise ValueError('a limit cycle has no forcing')
        m = self.m
        i_phi, i_rate = self.names.index('phi_b'), self.names.index('omega_phi')
        free = [i for i in range(m) if i not in (i_phi, i_rate)]
        r0 = np.array(guess, dtype=float)
        r0[i_phi], r0[i_rate] = float(amplitude), 0.0

        def unpack(z):
            r = r0.copy()
            r[free] = z[:-2]
            return r, z[-2], z[-1]

        def residual_of(z, variational):
            r, v, T = unpack(z)
            if not (T > 0 and v > 0):
                raise PeriodicError(f'the branch left the physical range (v = {v:.4g} '
                                    f'm/s, T = {T:.4g} s)')
            yT, phi, _ = self.flow(self.state(r, v), T, variational=variational)
            self._last_end = (T, yT)
            return self.reduced(yT) - r, phi

        def newton_matrix(phi, F, z):
            T, yT = self._last_end
            dT = self._f(T, yT)[self.rows]
            return np.column_stack([phi[:m, free] - np.eye(m)[:, free],
                                    phi[:m, m] * self._rate, dT])

        z = np.concatenate([r0[free], [float(speed), float(period)]])
        return self._newton(z, residual_of, newton_matrix, lambda z: z, tol,
                            max_iterations, None, True,
                            lambda z, phi, res, it: self._orbit(
                                unpack(z)[0], unpack(z)[1], unpack(z)[2], phi[:m, :m],
                                res, it, autonomous=True),
                            f'limit cycle of lean amplitude {amplitude:g} rad')

    def _newton(self, z, residual_of, newton_matrix, _unused, tol, max_iterations, jacobian,
                multipliers, build, what):
        """Chord-Newton iteration on z; see :meth:`forced`."""
        K = None
        if jacobian is not None:
            F, _phi = residual_of(z, False)
            K, phi = newton_matrix(jacobian, F, z), jacobian
        else:
            F, phi = residual_of(z, True)
            K = newton_matrix(phi, F, z)
        residual = float(np.max(np.abs(F)))
        for iteration in range(1, max_iterations + 1):
            if residual <= tol:
                if multipliers:  # Phi at the orbit; the residual stays the plain flow's
                    phi = residual_of(z, True)[1]
                return build(z, phi, residual, iteration)
            try:
                z = z - np.linalg.solve(K, F)
            except np.linalg.LinAlgError:
                raise PeriodicError(f'{what}: the shooting matrix is singular (a '
                                    'multiplier at 1: a resonance or a fold)') from None
            if not np.all(np.isfinite(z)):
                break
            F_new, _phi = residual_of(z, False)
            new = float(np.max(np.abs(F_new)))
            if new > 0.1 * residual and new > tol:
                F_new, phi = residual_of(z, True)  # chord too slow: a Newton step
                K = newton_matrix(phi, F_new, z)
                new = float(np.max(np.abs(F_new)))
            F, residual = F_new, new
        raise PeriodicError(f'{what}: the shooting did not converge in {max_iterations} '
                            f'Newton iterations (residual {residual:.3g}, tolerance '
                            f'{tol:g})')

    # -- the result -----------------------------------------------------------------
    def _orbit(self, r, speed, period, monodromy, residual, iterations, autonomous):
        y0 = self.state(r, speed)
        yT, _, sol = self.flow(y0, period, variational=False, dense=True)
        closure = float(np.max(np.abs(self.reduced(yT) - r)))
        mu, trivial, exponents, stable = floquet(monodromy, period, phase=autonomous)
        t = np.linspace(0.0, period, SAMPLES)
        ys = sol.sol(t)
        traj = {n: ys[row] - self.base[row] for n, row in zip(self.names, self.rows)}
        psi = ys[self._psi]
        heading = float(np.mean(psi[:-1]))
        x, y = ys[self._xy[0]], ys[self._xy[1]]
        along = math.cos(heading) * x + math.sin(heading) * y
        across = -math.sin(heading) * x + math.cos(heading) * y
        torque = []
        sim = self.sim
        sim._qdep = self._qbase.copy()
        for tk, yk in zip(t, ys.T):
            out = sim.outputs(tk, yk)
            sim._qdep = out['q']
            torque.append(out['inputs'][2])
        traj.update({'psi_b': psi, 'y_b': across, 'motor_torque': np.array(torque)})
        half = (lambda z: 0.5 * float(np.max(z) - np.min(z)))
        amplitudes = {'lean': half(traj['phi_b']), 'steer': half(traj['delta']),
                      'yaw': half(psi), 'lateral': half(across)}
        drift = {'heading': float(psi[-1] - psi[0]), 'along': float(along[-1] - along[0]),
                 'across': float(across[-1] - across[0])}
        return PeriodicOrbit(
            speed=float(speed), period=float(period), autonomous=autonomous,
            initial_state={n: float(x) for n, x in zip(self.names, r)},
            residual=residual, closure=closure, iterations=iterations,
            monodromy=monodromy, multipliers=mu, trivial=trivial, exponents=exponents,
            is_stable=stable, amplitudes=amplitudes, drift=drift, time=t,
            trajectory=traj)


def first_harmonic(time: np.ndarray, values: np.ndarray, period: float) -> complex:
    """Return c_1 = (2/T) int_0^T x(t) e^{-i w t} dt over one sampled period."""
    w = 2 * math.pi / period
    z = values[:-1] * np.exp(-1j * w * time[:-1])
    return complex(2.0 * np.mean(z))


def hopf_guess(eigenvector: Mapping[str, complex], names: Sequence[str],
               amplitude: float) -> np.ndarray:
    """Return r_0 of the linear mode x = Re(c w e^{i w t}) with phi_b(0) = A real."""
    c = amplitude / eigenvector['phi_b']
    return np.array([(c * eigenvector[n]).real for n in names])


@dataclass
class HopfPoint:
    """The weave (or capsize) crossing of the linear model: v_H, omega, eigenvector."""

    speed: float
    omega: float
    eigenvector: Dict[str, complex]


def hopf_point(parameters: ScooterParameters, mode: str = 'weave') -> HopfPoint:
    """
    Return the Hopf point of the straight motion: the weave speed and its pair.

    The weave speed of :func:`~..analysis.stability` (the lowest speed where the weave
    pair crosses into the left half-plane), the pair's frequency omega there and its
    eigenvector (states of the linear model) normalised to phi_b = 1.
    """
    from ..analysis import stability
    from ..model import LinearizedModel
    if mode != 'weave':
        raise ValueError(f'no Hopf point for {mode!r}: the capsize mode crosses zero as '
                         'a real eigenvalue (a pitchfork of the steady turns, not a Hopf '
                         'bifurcation); only weave has periodic orbits')
    model = LinearizedModel(parameters)
    result = stability(model)
    v = result.weave_speed
    if v is None:
        raise ValueError('the weave mode does not cross the imaginary axis in 0-10 m/s')
    lam, vec = np.linalg.eig(model.jacobian(v))
    k = int(np.argmax(lam.imag))
    w = vec[:, k] / vec[list(model.states).index('phi_b'), k]
    return HopfPoint(speed=float(v), omega=float(lam[k].imag),
                     eigenvector={n: complex(x) for n, x in zip(model.states, w)})


def limit_cycle_branch(parameters: ScooterParameters, amplitudes: Sequence[float],
                       hopf: Optional[HopfPoint] = None, progress=None):
    """
    Return [PeriodicOrbit] of the weave limit cycles at lean amplitudes A (rad).

    The branch is followed from the Hopf point in the lean amplitude A = phi_b(0) (a
    natural parameter near a Hopf point, where v - v_H ~ c A^2 and T -> 2 pi / omega):
    the first orbit starts from the linear mode at v_H, each next from a quadratic (in
    A) extrapolation of the previous ones.  A branch that ends (a fall, no
    convergence) raises :class:`PeriodicError` saying how far it got; the orbits found
    so far are in its ``orbits`` attribute.
    """
    hopf = hopf or hopf_point(parameters)
    shooter = Shooter(parameters, hopf.speed)
    orbits = []
    for A in amplitudes:
        if not orbits:
            z = hopf_guess(hopf.eigenvector, shooter.names, A)
            v, T = hopf.speed, 2 * math.pi / hopf.omega
        else:
            prev = orbits[-1]
            scale = A / prev.initial_state['phi_b']
            z = np.array([prev.initial_state[n] for n in shooter.names]) * scale
            if len(orbits) >= 2:  # v and T linear in A^2
                a1, a2 = (o.initial_state['phi_b'] ** 2 for o in orbits[-2:])
                w = (A ** 2 - a2) / (a2 - a1)
                v = orbits[-1].speed + w * (orbits[-1].speed - orbits[-2].speed)
                T = orbits[-1].period + w * (orbits[-1].period - orbits[-2].period)
            else:
                v, T = prev.speed, prev.period
        try:
            orbit = shooter.autonomous(A, v, T, z)
        except PeriodicError as err:
            done = (f'; the branch reached A = {orbits[-1].initial_state["phi_b"]:g} rad '
                    f'at v = {orbits[-1].speed:.6g} m/s' if orbits else '')
            error = PeriodicError(f'{err}{done}')
            error.orbits = orbits
            raise error from None
        orbits.append(orbit)
        if progress:
            progress(orbit)
    return orbits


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
