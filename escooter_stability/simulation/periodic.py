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
* autonomous orbits (limit cycles): T and the speed v unknown; phi_b'(0) = 0 is the
  phase condition (the orbit starts at a lean extremum), so the unknowns are
  z = (r_0 without phi_b', v, T), with dF/dv = Phi[:, v] and dF/dT = r'(T), and one
  linear condition a . z = b picks the member of the branch: the lean amplitude
  phi_b(0) = A, or a pseudo-arclength step (:mod:`.hopf`).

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
from typing import Callable, Dict, Mapping, Optional

import numpy as np
from scipy.integrate import solve_ivp

from .equations import ConstraintError, NonlinearEquations
from .integrator import Simulator
from ..model import FALL_LEAN
from ..model.tyres import require_nonholonomic
from ..parameters import ScooterParameters

__all__ = ['IGNORABLE', 'PeriodicError', 'PeriodicOrbit', 'Shooter', 'first_harmonic',
           'floquet', 'sine']

#: Ignorable coordinates: each adds a trivial multiplier 1.
IGNORABLE = ('x_b', 'y_b', 'psi_b', 'theta_R', 'theta_F')
_COORDS = ('phi_b', 'delta', 's', 'theta_SR')
_SPEEDS = {'phi_b': 'omega_phi', 'delta': 'omega_delta', 's': 'v_s',
           'theta_SR': 'omega_theta_SR'}
#: Central-difference step of the vector field's Jacobian (variational equations).
FD_STEP = 1e-6
#: Absolute tolerance of the monodromy matrix's entries in the integration: the
#: accuracy of its finite-difference field (~1e-8), so that Phi does not make the steps
#: smaller than the state needs.
PHI_ATOL = 1e-9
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
        max |r(T) - r_0| of the last Newton step, and of the re-integration from r_0
        that gives the monodromy matrix (its own steps).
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
    sensitivity, end_rate : ndarray or None
        Limit cycles: d(r(T), theta_R'(T))/d(r_0, theta_R'(0)) and r'(T), which make
        the Newton matrix of a neighbouring orbit (continuation).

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
    sensitivity: Optional[np.ndarray] = None
    end_rate: Optional[np.ndarray] = None

    def nontrivial(self) -> np.ndarray:
        """Return the multipliers that are not trivial."""
        return np.array([m for m, t in zip(self.multipliers, self.trivial) if t is None])

    def as_dict(self, samples: bool = False) -> dict:
        """Return the JSON document of the orbit (with ``samples`` one period sampled)."""
        pairs = (lambda z: [[float(c.real), float(c.imag)] for c in z])
        extra = {} if not samples else {
            'time': [float(x) for x in self.time],
            'trajectory': {k: [float(x) for x in v] for k, v in self.trajectory.items()}}
        return extra | {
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
                 atol: float = 1e-11, fall_lean: float = FALL_LEAN,
                 equations: Optional[NonlinearEquations] = None):
        if inputs and 'motor_torque' in inputs:
            raise ValueError('motor_torque is set by the ideal motor')
        require_nonholonomic(parameters, 'the periodic orbits',
                             'the shooting does not carry the tyre states yet')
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
        self._qbase = sim.warm_start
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

    def flow(self, y0, period, variational=True, dense=False, with_speed=False):
        """
        Integrate y from t = 0 to ``period``; return (y(T), Phi or None, solution).

        Phi = dy_P(T)/dy_P(0) over P = the reduced rows (and with ``with_speed`` the
        theta_R' row last: the sensitivity to the speed), from the variational
        equations with the central-difference Jacobian of the field.
        """
        sim = self.sim
        self.reset_warm_start()
        ny = len(y0)
        cols = np.concatenate([self.rows, [self.speed_row]]) if with_speed else self.rows
        k = len(cols)

        def rhs(t, Y):
            y = Y[:ny]
            f = self._f(t, y)
            if not variational:
                return f
            centre = sim.warm_start
            A = np.empty((k, k))
            for j, c in enumerate(cols):
                yp, ym = y.copy(), y.copy()
                yp[c] += FD_STEP
                ym[c] -= FD_STEP
                fp = self._f(t, yp)
                sim.warm_start = centre.copy()
                fm = self._f(t, ym)
                sim.warm_start = centre.copy()
                A[:, j] = (fp[cols] - fm[cols]) / (2 * FD_STEP)
            phi = Y[ny:].reshape(k, k)
            return np.concatenate([f, (A @ phi).ravel()])

        Y0 = np.concatenate([y0, np.eye(k).ravel()]) if variational else y0
        lean = list(self.sim.eq.free).index(self.sim.eq.index['phi_b'])
        if not abs(y0[lean]) < self.fall_lean:
            raise PeriodicError(f'the vehicle fell: the period starts at |phi_b| = '
                                f'{abs(y0[lean]):.4g} rad, past the fall limit '
                                f'{self.fall_lean:.4g} rad')

        def fall(t, Y):
            return self.fall_lean - abs(Y[lean])
        fall.terminal = True
        try:
            atol = (np.concatenate([np.full(ny, self.atol), np.full(k * k, PHI_ATOL)])
                    if variational else self.atol)
            sol = solve_ivp(rhs, (0.0, float(period)), Y0, method='DOP853', rtol=self.rtol,
                            atol=atol, dense_output=dense, events=fall)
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

    # -- the linear model on the reduced states ---------------------------------------
    def reset_warm_start(self) -> None:
        """Start the next Newton solve of x_d from the straight motion's configuration."""
        self.sim.warm_start = self._qbase

    def reduced_jacobian(self, speed=None) -> np.ndarray:
        """Return A = dr'/dr of the straight motion (central differences of the field)."""
        key = self.speed if speed is None else float(speed)
        if getattr(self, '_jacobian', (None,))[0] != key:
            def g(r):
                self.reset_warm_start()
                return self._f(0.0, self.state(r, key))[self.rows]
            g0 = g(np.zeros(self.m))
            h = FD_STEP
            A = np.column_stack([(g(h * e) - g(-h * e)) / (2 * h) for e in np.eye(self.m)])
            self._jacobian = (key, A, g0)
        return self._jacobian[1]

    def linear_orbit(self, period: float):
        """
        Return (r_0, Phi) of the linearized forced motion r' = A r + B u(t) over T.

        B = dr'/d(lean, steer torque) at the straight motion (the field is affine in
        the inputs), u(t) the inputs; r_0 = (I - e^{AT})^-1 r_p(T) with r_p the response
        from rest, Phi = e^{AT}.  The first guess and chord matrix of :meth:`forced`:
        small forcing makes them exact to second order in its amplitude.
        """
        from scipy.linalg import expm
        A = self.reduced_jacobian()
        g0 = self._jacobian[2]
        sim, start = self.sim, self.state(np.zeros(self.m))
        inputs = list(sim._inputs)
        columns = []
        try:
            for k in range(2):
                sim._inputs = [(lambda t: 1.0) if j == k else (lambda t: 0.0)
                               for j in range(2)] + inputs[2:]
                self.reset_warm_start()
                columns.append(self._f(0.0, start)[self.rows] - g0)
        finally:
            sim._inputs = inputs
        B = np.column_stack(columns)

        def rhs(t, r):
            return A @ r + B @ (inputs[0](t), inputs[1](t))
        sol = solve_ivp(rhs, (0.0, float(period)), np.zeros(self.m), method='DOP853',
                        rtol=1e-10, atol=1e-13)
        phi = expm(A * float(period))
        return np.linalg.solve(np.eye(self.m) - phi, sol.y[:, -1]), phi

    # -- orbits ---------------------------------------------------------------------
    def forced(self, period: float, guess=None, tol: float = 1e-10,
               max_iterations: int = 20, jacobian=None,
               multipliers: bool = True) -> PeriodicOrbit:
        """
        Return the forced orbit of period T (the inputs' period) by Newton shooting.

        ``guess``: r_0 to start from (default: the linearized motion's orbit, see
        :meth:`linear_orbit`).  The Newton matrix Phi - I is reused while the residual
        falls at least tenfold per iteration (a chord method; ``jacobian`` gives Phi to
        start with, by default e^{AT} of the linearized motion) and recomputed from the
        variational equations otherwise.  With ``multipliers`` the monodromy matrix is
        computed at the solution (else ``monodromy`` is the last one used, not at the
        orbit).
        """
        if not (math.isfinite(period) and period > 0):
            raise ValueError('the period must be finite and > 0')
        m = self.m
        if guess is None or jacobian is None:
            r_lin, phi_lin = self.linear_orbit(period)
            lean = abs(r_lin[self.names.index('phi_b')])
            if guess is None and not lean < self.fall_lean:
                raise PeriodicError(f'the vehicle fell: the linearized motion under this '
                                    f'forcing starts the period at |phi_b| = {lean:.4g} '
                                    f'rad, past the fall limit {self.fall_lean:.4g} rad')
            guess = r_lin if guess is None else guess
            jacobian = phi_lin if jacobian is None else jacobian
        r = np.array(guess, dtype=float)

        def residual_of(z, variational, dense=False):
            yT, phi, sol = self.flow(self.state(z), period, variational=variational,
                                     dense=dense)
            return self.reduced(yT) - z, phi, sol

        K0 = None if jacobian is None else np.asarray(jacobian)[:m, :m] - np.eye(m)
        return self._newton(r, residual_of, lambda phi, z: phi - np.eye(m), tol,
                            max_iterations, K0, multipliers,
                            lambda z, phi, res, it, sol, closure: self._orbit(
                                z, self.speed, period, phi, res, it, False, sol, closure),
                            'forced orbit', phi0=None if jacobian is None else
                            np.asarray(jacobian)[:m, :m])

    def cycle(self, guess, speed: float, period: float, condition, tol: float = 1e-10,
              max_iterations: int = 20, newton_matrix=None) -> PeriodicOrbit:
        """
        Return the limit cycle through one more (linear) condition on its unknowns.

        The unknowns are z = (r_0 without phi_b', v, T) (phi_b'(0) = 0 is the phase
        condition: the orbit starts at a lean extremum); the equations are
        r(T) - r_0 = 0 and ``condition`` = (a, b): a . z = b, which picks the member
        of the branch: the lean amplitude phi_b(0) = A (natural parameter) or the
        pseudo-arclength step t . (z - z_k) = ds along the tangent t.
        ``newton_matrix`` starts the chord iteration (e.g. a neighbour's, see
        :meth:`newton_matrix`).
        """
        if self.forced_by:
            raise ValueError('a limit cycle has no forcing')
        free = self.cycle_unknowns()
        a, b = np.asarray(condition[0], dtype=float), float(condition[1])
        r_template = np.array(guess, dtype=float)
        r_template[self.names.index('omega_phi')] = 0.0
        state = {}

        def unpack(z):
            r = r_template.copy()
            r[free] = z[:-2]
            return r, z[-2], z[-1]

        def residual_of(z, variational, dense=False):
            r, v, T = unpack(z)
            if not (T > 0 and v > 0):
                raise PeriodicError(f'the branch left the physical range (v = {v:.4g} '
                                    f'm/s, T = {T:.4g} s)')
            yT, phi, sol = self.flow(self.state(r, v), T, variational=variational,
                                     dense=dense, with_speed=True)
            state['end'] = (T, yT)
            return np.concatenate([self.reduced(yT) - r, [a @ z - b]]), phi, sol

        def matrix_of(phi, z):
            T, yT = state['end']
            return self._cycle_matrix(phi, self._f(T, yT)[self.rows], a)

        z = np.concatenate([r_template[free], [float(speed), float(period)]])
        return self._newton(z, residual_of, matrix_of, tol, max_iterations, newton_matrix,
                            True, lambda z, phi, res, it, sol, closure: self._orbit(
                                *unpack(z), phi, res, it, True, sol, closure),
                            'limit cycle')

    def autonomous(self, amplitude: float, speed: float, period: float, guess,
                   tol: float = 1e-10, max_iterations: int = 20) -> PeriodicOrbit:
        """Return the limit cycle of lean amplitude phi_b(0) = A (see :meth:`cycle`)."""
        a = np.zeros(self.m + 1)
        a[list(self.cycle_unknowns()).index(self.names.index('phi_b'))] = 1.0
        return self.cycle(guess, speed, period, (a, float(amplitude)), tol, max_iterations)

    def cycle_unknowns(self):
        """Return the indices of r_0 among a limit cycle's unknowns (all but phi_b')."""
        i_rate = self.names.index('omega_phi')
        return [i for i in range(self.m) if i != i_rate]

    def cycle_vector(self, orbit) -> np.ndarray:
        """Return z = (r_0 without phi_b', v, T) of a limit cycle."""
        r = np.array([orbit.initial_state[n] for n in self.names])
        return np.concatenate([r[self.cycle_unknowns()], [orbit.speed, orbit.period]])

    def _cycle_matrix(self, phi, r_dot_T, a):
        """Return d(r(T) - r_0, a . z)/dz: [Phi - I (free cols), dF/dv, r'(T); a]."""
        m, free = self.m, self.cycle_unknowns()
        top = np.column_stack([phi[:m, free] - np.eye(m)[:, free], phi[:m, m] * self._rate,
                               r_dot_T])
        return np.vstack([top, a])

    def _newton(self, z, residual_of, matrix_of, tol, max_iterations, K0, multipliers,
                build, what, phi0=None):
        """
        Chord-Newton iteration on z; see :meth:`forced`.

        The residual is max |r(T) - r_0| (the first m equations; a linear condition
        holds after the first step).  Messages say how far the iteration got.
        """
        m = self.m
        if K0 is not None:
            F, _, sol = residual_of(z, False, dense=True)
            K, phi = K0, phi0
        else:
            F, phi, sol = residual_of(z, True, dense=True)
            K = matrix_of(phi, z)
        residual = float(np.max(np.abs(F[:m])))
        first = residual
        for iteration in range(1, max_iterations + 1):
            if residual <= tol and (len(F) == m or abs(F[-1]) <= tol):
                # Phi at the orbit from a re-integration, which gives the closure; the
                # samples come from the last (dense) flow of the iteration.
                F_z, phi_z, _ = residual_of(z, multipliers)
                closure = float(np.max(np.abs(F_z[:m])))
                return build(z, phi_z if multipliers else phi, residual, iteration, sol,
                             closure)
            try:
                z = z - np.linalg.solve(K, F)
            except np.linalg.LinAlgError:
                raise PeriodicError(f'{what}: the shooting matrix is singular (a '
                                    'multiplier at 1: a resonance or a fold)') from None
            if not np.all(np.isfinite(z)):
                break
            try:
                F_new, _, sol = residual_of(z, False, dense=True)
            except PeriodicError as err:
                raise PeriodicError(f'{what}: Newton iteration {iteration} (residual '
                                    f'{residual:.3g} before it): {err}') from None
            new = float(np.max(np.abs(F_new[:m])))
            if new > 0.1 * residual and new > tol:
                F_new, phi, sol = residual_of(z, True, dense=True)  # a Newton step
                K = matrix_of(phi, z)
                new = float(np.max(np.abs(F_new[:m])))
            F, residual = F_new, new
        raise PeriodicError(f'{what}: the shooting did not converge in {max_iterations} '
                            f'Newton iterations (residual {first:.3g} at the start, '
                            f'{residual:.3g} at the end; tolerance {tol:g})')

    # -- the result -----------------------------------------------------------------
    def _orbit(self, r, speed, period, phi, residual, iterations, autonomous, sol,
               closure):
        ny = len(self.base)
        yT = sol.y[:ny, -1]
        monodromy = phi[:self.m, :self.m]
        mu, trivial, exponents, stable = floquet(monodromy, period, phase=autonomous)
        t = np.linspace(0.0, period, SAMPLES)
        ys = sol.sol(t)[:ny]
        traj = {n: ys[row] - self.base[row] for n, row in zip(self.names, self.rows)}
        psi = ys[self._psi]
        heading = float(np.mean(psi[:-1]))
        x, y = ys[self._xy[0]], ys[self._xy[1]]
        along = math.cos(heading) * x + math.sin(heading) * y
        across = -math.sin(heading) * x + math.cos(heading) * y
        torque = []
        sim = self.sim
        self.reset_warm_start()
        for tk, yk in zip(t, ys.T):
            q, u = sim._state(yk)[:2]
            sim.warm_start = q
            torque.append(sim._motor(tk, q, u, 0.0)[0])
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
            trajectory=traj, sensitivity=phi if autonomous else None,
            end_rate=self._f(period, yT)[self.rows] if autonomous else None)

    def newton_matrix(self, orbit: PeriodicOrbit, condition) -> np.ndarray:
        """Return the Newton matrix of :meth:`cycle` at a limit cycle, for a condition."""
        return self._cycle_matrix(orbit.sensitivity, orbit.end_rate,
                                  np.asarray(condition[0], dtype=float))


def first_harmonic(time: np.ndarray, values: np.ndarray, period: float) -> complex:
    """Return c_1 = (2/T) int_0^T x(t) e^{-i w t} dt over one sampled period."""
    w = 2 * math.pi / period
    z = values[:-1] * np.exp(-1j * w * time[:-1])
    return complex(2.0 * np.mean(z))
