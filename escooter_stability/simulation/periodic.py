"""
Periodic motion of the nonlinear model: shooting, monodromy and Floquet multipliers.

The forward speed is held by the ideal motor (``speed_hold='ideal'``: the rear wheel's
rate theta_R' = v / r_R, the motor supplying whatever torque that takes), so that a
forcing that does net work every period does not make the speed drift.  The equations
of motion (27)-(29) do not depend on the ignorable coordinates x_b, y_b, psi_b, theta_R
and theta_F, so a periodic orbit is a periodic solution of the *reduced* states

    r = (phi_b, delta[, s, theta_SR][, phi_U], phi_b', delta'[, s', theta_SR'][, phi_U']
         [, w_yb, psi_b', F_yR, F_yF])

(deviations from the reference motion of Eq. 33) while the ignorable coordinates drift:
x_b grows by about v T per period, and the heading psi_b comes back when the forcing
has the half-period symmetry of a sine (then x(t + T/2) = -x(t) for the lateral states).
The upper body adds its lean phi_U (issue 20).  Tyres (issue 21) free y_b' and psi_b':
the yaw rate psi_b' is a reduced state, and so is the lateral velocity across the
heading, w_yb = -sin(psi_b) x_b' + cos(psi_b) y_b' (y_b' itself turns with psi_b, which
the equations do not depend on), with the relaxed tyres' forces F_y.  A period starts
at psi_b = 0, where w_yb = y_b'; at its end w_yb is read across psi_b(T), so that the
monodromy matrix is G Phi_y with Phi_y = dy(T)/dy(0) over the reduced rows and psi_b's,
and G = dr/dy at y(T) (the identity but w_yb's row, by central differences).
Linearized, w_yb is the linear model's y_b' - v psi_b, and the straight motion's
monodromy is exp(J T) of J(v) with tyres.

Shooting: Newton on F(r_0) = r(T; r_0) - r_0 = 0.

* forced orbits (a T-periodic input): T fixed, dF/dr_0 = Phi - I;
* autonomous orbits (limit cycles): T and the speed v unknown; phi_b'(0) = 0 is the
  phase condition (the orbit starts at a lean extremum), so the unknowns are
  z = (r_0 without phi_b', v, T), with dF/dv = Phi[:, v] and dF/dT = r'(T), and one
  linear condition a . z = b picks the member of the branch: the lean amplitude
  phi_b(0) = A, or a pseudo-arclength step (:mod:`.hopf`).

The monodromy matrix Phi = dr(T)/dr_0 comes from the variational equations
Phi' = A(t) Phi integrated with the orbit (same steps, same tolerances), A = df/dy by
central differences of the vector field with step h = 1e-5: the truncation error is
O(h^2) ~ 1e-10 and the round-off ~ 1e-16 |f| / h ~ 1e-11.  Smaller steps are worse on
the suspended models: each difference solves x_d by Newton's method from the centre's
configuration, and from an offset of 1e-6 one iteration often lands inside the Newton
tolerance (1e-13 on C) without converging to round-off, an error that the stiff
suspensions (entries of A up to ~4e3 1/s^2) and 1/h amplify to ~1e-6 in Phi; from
1e-5 the second iteration makes it round-off.  Phi is accurate to about 1e-9 on the
rigid models (its eigenvalues match exp(lambda T) of the linear eigenvalues on the
straight motion) and 1e-7 on the suspended ones (against differences of the flow).

The flow and its variational equations run on the compiled engine
(:meth:`.CompiledSimulator.flow`, numba) where it has the vehicle and reads the
forcing (numbers, tables, :class:`.Sinusoid`), else on scipy's ``solve_ivp``
(:meth:`.Simulator.flow`) with the same DOP853 and the same Jacobian (the upper body,
tyres, other functions of time).

The Floquet multipliers of the monodromy matrix and the orbit found are those of
:mod:`.floquet`.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

import numpy as np
from scipy.integrate import solve_ivp

from .equations import NonlinearEquations
from .floquet import first_harmonic, floquet, IGNORABLE, PeriodicError, PeriodicOrbit
from .inputs import InputTable, Sinusoid
from .integrator import FallError, Simulator
from ..model import FALL_LEAN
from ..model.linear_tyres import HEADING_VELOCITY
from ..model.linearization import AI_COORDINATES, SPEED_NAMES
from ..parameters import ScooterParameters

__all__ = ['ENGINES', 'IGNORABLE', 'PeriodicError', 'PeriodicOrbit', 'Shooter',
           'first_harmonic', 'floquet', 'sine']

#: The coordinates of the reduced states (those of Eq. 50's x_ai that the model has,
#: but x_b, whose rate the ideal motor holds), with their speeds.
_COORDS = tuple(c for c in AI_COORDINATES if c != 'x_b')
#: Central-difference step of the vector field's Jacobian (variational equations).
FD_STEP = 1e-5
#: Absolute tolerance of the monodromy matrix's entries in the integration: about the
#: accuracy of its finite-difference field, so that Phi does not make the steps smaller
#: than the state needs.
PHI_ATOL = 1e-9
#: Samples of one period in the reported time histories.
SAMPLES = 201
#: Where the flow is integrated: the compiled engine (numba, :mod:`.compiled`) when it
#: has the vehicle and the inputs are numbers, tables or sinusoids, else scipy.
ENGINES = ('compiled', 'scipy')


def sine(amplitude: float, frequency: float) -> Sinusoid:
    """Return t -> amplitude sin(2 pi frequency t) (N m, Hz), which both engines read."""
    return Sinusoid(amplitude, frequency)


def _compiled_reads(inputs) -> bool:
    """Tell whether the compiled engine reads every input (a number, table or sinusoid)."""
    return all(isinstance(v, (InputTable, Sinusoid)) or not callable(v)
               for v in (inputs or {}).values())


class Shooter:
    """
    Shooting on the reduced states of one vehicle with the speed held by the ideal motor.

    Parameters
    ----------
    parameters : ScooterParameters
        Any preset (hoop or torus, rigid or suspended), with an upper body or tyres.
    speed : float
        Forward speed v (m/s) of forced orbits (autonomous orbits solve for it).
    inputs : mapping, optional
        {'lean_torque' | 'steer_torque': float or callable of t} (N m).
    rtol, atol : float
        Tolerances of the integration (DOP853, also with tyres).
    fall_lean : float
        |phi_b| (rad) that counts as a fall.
    engine : str, optional
        One of :data:`ENGINES`; by default 'compiled' when it has the vehicle
        (:meth:`.CompiledSimulator.supports`) and reads the inputs, else 'scipy'.  Both
        integrate the same equations with the same DOP853 and the same variational
        equations (:meth:`.Simulator.flow`, :meth:`.CompiledSimulator.flow`).

    """

    def __init__(self, parameters: ScooterParameters, speed: float,
                 inputs: Optional[Mapping[str, object]] = None, rtol: float = 1e-11,
                 atol: float = 1e-11, fall_lean: float = FALL_LEAN,
                 equations: Optional[NonlinearEquations] = None,
                 engine: Optional[str] = None):
        if inputs and 'motor_torque' in inputs:
            raise ValueError('motor_torque is set by the ideal motor')
        simulator = Simulator
        if engine is None or engine == 'compiled':
            from .compiled_simulator import CompiledSimulator
            if engine is None:
                takes = CompiledSimulator.supports(parameters) and _compiled_reads(inputs)
                engine = 'compiled' if takes else 'scipy'
            if engine == 'compiled':
                simulator = CompiledSimulator
        if engine not in ENGINES:
            raise ValueError(f'engine must be one of {", ".join(ENGINES)}, not {engine!r}')
        self.engine = engine
        # DOP853 with tyres too: LSODA's error control has a floor above the closure
        # the orbits need, and its stiff Jacobians would difference Phi as well.
        self.sim = simulator(parameters, speed, inputs=inputs, speed_hold='ideal',
                             method='DOP853', rtol=rtol, atol=atol, fall_lean=fall_lean,
                             equations=equations)
        self.forcing = dict(inputs or {})
        self.forced_by = sorted(self.forcing)
        self.parameters, self.speed = parameters, float(speed)
        self.rtol, self.atol, self.fall_lean = rtol, atol, fall_lean
        eq, sim = self.sim.eq, self.sim
        coords = [c for c in _COORDS if c in eq.index]
        names = coords + [SPEED_NAMES[c] for c in coords]
        rows = ([sim.state_index(c) for c in coords]
                + [sim.state_index(c, rate=True) for c in coords])
        self.tyres = eq.tyres is not None
        if self.tyres:  # the heading-frame lateral velocity, the yaw rate, the forces
            forces = eq.tyres.force_names
            names += [HEADING_VELOCITY, 'omega_psi', *forces]
            rows += ([sim.state_index('y_b', rate=True), sim.state_index('psi_b', rate=True)]
                     + [sim.force_index(n) for n in forces])
        self.names, self.rows = tuple(names), np.array(rows)
        self.speed_row = sim.state_index('theta_R', rate=True)
        self.m = len(self.rows)
        self.base = sim.y.copy()
        self._qbase = sim.warm_start
        self._rate = sim.reference_state(1.0)[1][eq.index['theta_R']]  # per m/s
        self._lean = sim.state_index('phi_b')
        self._psi = sim.state_index('psi_b')
        self._xy = (sim.state_index('x_b'), sim.state_index('y_b'))
        # With tyres the reduced states turn with the heading (w_yb), so psi_b's row
        # joins the variational equations and the end map (see :meth:`reduced`).
        self._w = names.index(HEADING_VELOCITY) if self.tyres else None
        self.columns = self.rows if not self.tyres else np.append(self.rows, self._psi)

    def set_inputs(self, inputs):
        """
        Change the forcing {name: float or callable of t}.

        On the compiled engine a number, an :class:`.InputTable` or a :class:`.Sinusoid`
        (another function of time is refused with a ValueError: ``engine='scipy'``).
        """
        self.sim.set_inputs(inputs)
        self.forcing = dict(inputs or {})
        self.forced_by = sorted(self.forcing)

    # -- the flow -------------------------------------------------------------------
    def state(self, r, speed=None) -> np.ndarray:
        """
        Return the integrated state y of reduced states r at speed v.

        The heading psi_b is 0, where w_yb is y_b'.
        """
        y = self.base.copy()
        y[self.rows] += np.asarray(r, dtype=float)
        y[self.speed_row] = self._rate * (self.speed if speed is None else speed)
        return y

    def reduced(self, y) -> np.ndarray:
        """Return r of an integrated state y (w_yb across its heading psi_b)."""
        r = y[self.rows] - self.base[self.rows]
        if self.tyres:
            r[self._w] = self.heading_velocity(y)
        return r

    def heading_velocity(self, y) -> float:
        """
        Return w_yb = -sin(psi_b) x_b' + cos(psi_b) y_b' of an integrated state y.

        The velocity of the body frame's origin across the heading: the equations do
        not depend on psi_b, so (unlike y_b') it is a state of the reduced motion.
        Linearized on the straight motion it is the linear model's y_b' - v psi_b.
        """
        return _across_heading(*self.sim.configuration(y), self.sim.eq.index)

    def _end_map(self, y, cols) -> np.ndarray:
        """
        Return G = d(r, theta_R')/dy_cols of the reduced states at y.

        ``cols`` are the rows of y of the variational equations: the reduced rows,
        psi_b's (with tyres) and theta_R''s (the speed, last, if it is a column).  G is
        the identity on the reduced rows but w_yb, whose row (psi_b and x_b' turn it)
        comes from central differences of :meth:`heading_velocity` with step FD_STEP.
        """
        m, k = self.m, len(cols)
        speed = int(cols[-1] == self.speed_row)
        G = np.zeros((m + speed, k))
        G[:m, :m] = np.eye(m)
        if speed:
            G[m, -1] = 1.0
        if self.tyres:
            centre = self.sim.warm_start
            for j, c in enumerate(cols):
                yp, ym = y.copy(), y.copy()
                yp[c] += FD_STEP
                ym[c] -= FD_STEP
                G[self._w, j] = (self.heading_velocity(yp)
                                 - self.heading_velocity(ym)) / (2 * FD_STEP)
                self.sim.warm_start = centre
        return G

    def reduced_rate(self, t: float, y) -> np.ndarray:
        """Return r' at an integrated state y (any heading) and time t."""
        f = self._f(float(t), np.asarray(y, dtype=float))
        if not self.tyres:
            return f[self.rows]
        return self._end_map(y, self.columns) @ f[self.columns]

    def _f(self, t, y):
        return self.sim.derivative(t, y)

    def derivative(self, t: float, y) -> np.ndarray:
        """Return y' of an integrated state y at time t (the forcing's inputs)."""
        return self._f(float(t), np.asarray(y, dtype=float))

    def reduced_field(self, r, speed: Optional[float] = None, t: float = 0.0) -> np.ndarray:
        """
        Return r' = g(r) of the reduced states r at speed v and time t.

        The reduced part of Eqs. (27)-(29) with the speed held by the ideal motor, the
        dependent coordinates solved from the straight motion's configuration on.
        """
        self.reset_warm_start()
        y = self.state(r, speed)
        g = self._f(float(t), y)[self.rows]
        if self.tyres:  # w_yb' = y_b'' - psi_b' x_b' at psi_b = 0
            q, u = self.sim.configuration(y)
            g[self._w] -= u[self.sim.eq.index['x_b']] * y[self.rows[self.names.index('omega_psi')]]
        return g

    def flow(self, y0, period, variational=True, dense=False, with_speed=False):
        """
        Integrate y from t = 0 to ``period``; return (y(T), Phi or None, samples).

        Phi = dr(T)/dr(0) of the reduced states (and with ``with_speed`` theta_R' last:
        the sensitivity to the speed), from the variational equations with the
        central-difference Jacobian of the field on the rows :attr:`columns` (with
        tyres psi_b's row too, mapped by :meth:`_end_map` at y(T)).  With ``dense``,
        ``samples`` = (t, y(t)) at :data:`SAMPLES` times over the period (y(t) one
        column per time), else None.
        """
        sim = self.sim
        self.reset_warm_start()
        cols = np.append(self.columns, self.speed_row) if with_speed else self.columns
        lean = self._lean
        if not abs(y0[lean]) < self.fall_lean:
            raise PeriodicError(f'the vehicle fell: the period starts at |phi_b| = '
                                f'{abs(y0[lean]):.4g} rad, past the fall limit '
                                f'{self.fall_lean:.4g} rad')
        times = np.linspace(0.0, float(period), SAMPLES) if dense else np.zeros(0)
        try:
            yT, phi, ys = sim.flow(y0, float(period), cols if variational else (), FD_STEP,
                                   PHI_ATOL, times)
        except FallError as err:
            text = str(err)
            raise PeriodicError(f'the vehicle {text}' if text.startswith('fell') else
                                f'the vehicle fell within the period: {text}') from None
        if phi is not None and self.tyres:
            keep = list(range(self.m)) + ([len(cols) - 1] if with_speed else [])
            phi = self._end_map(yT, cols) @ phi[:, keep]
        return yT, phi, (times, ys.T) if dense else None

    # -- the linear model on the reduced states ---------------------------------------
    def reset_warm_start(self) -> None:
        """Start the next Newton solve of x_d from the straight motion's configuration."""
        self.sim.warm_start = self._qbase

    def _torques(self, torques) -> None:
        """Set constant lean and steer torques (N m) in place of the forcing, or restore."""
        self.sim.set_inputs(self.forcing if torques is None else
                            dict(zip(('lean_torque', 'steer_torque'), torques)))

    def reduced_jacobian(self, speed=None) -> np.ndarray:
        """Return A = dr'/dr of the straight motion (central differences of the field)."""
        key = self.speed if speed is None else float(speed)
        if getattr(self, '_jacobian', (None,))[0] != key:
            def g(r):
                return self.reduced_field(r, key)
            self._torques((0.0, 0.0))  # the straight motion: no forcing
            try:
                g0 = g(np.zeros(self.m))
                h = FD_STEP
                A = np.column_stack([(g(h * e) - g(-h * e)) / (2 * h)
                                     for e in np.eye(self.m)])
            finally:
                self._torques(None)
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
        columns = []
        try:
            for unit in ((1.0, 0.0), (0.0, 1.0)):
                self._torques(unit)
                columns.append(self.reduced_field(np.zeros(self.m)) - g0)
        finally:
            self._torques(None)
        B = np.column_stack(columns)
        inputs = [Simulator._as_function(self.forcing.get(name, 0.0), name)
                  for name in ('lean_torque', 'steer_torque')]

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
            return self._cycle_matrix(phi, self.reduced_rate(T, yT), a)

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
        t, ys = sol
        yT = ys[:, -1]
        monodromy = phi[:self.m, :self.m]
        mu, trivial, exponents, stable = floquet(monodromy, period, phase=autonomous)
        traj = {n: ys[row] - self.base[row] for n, row in zip(self.names, self.rows)}
        psi = ys[self._psi]
        heading = float(np.mean(psi[:-1]))
        x, y = ys[self._xy[0]], ys[self._xy[1]]
        along = math.cos(heading) * x + math.sin(heading) * y
        across = -math.sin(heading) * x + math.cos(heading) * y
        torque, heading_velocity = [], []
        sim = self.sim
        self.reset_warm_start()
        for tk, yk in zip(t, ys.T):
            out = sim.outputs(tk, yk)
            sim.warm_start = out['q']
            torque.append(out['inputs'][2])
            if self.tyres:
                heading_velocity.append(_across_heading(out['q'], out['u'], sim.eq.index))
        if self.tyres:
            traj[HEADING_VELOCITY] = np.array(heading_velocity)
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
            end_rate=self.reduced_rate(period, yT) if autonomous else None)

    def newton_matrix(self, orbit: PeriodicOrbit, condition) -> np.ndarray:
        """Return the Newton matrix of :meth:`cycle` at a limit cycle, for a condition."""
        return self._cycle_matrix(orbit.sensitivity, orbit.end_rate,
                                  np.asarray(condition[0], dtype=float))


def _across_heading(q, u, index) -> float:
    """Return w_yb = -sin(psi_b) x_b' + cos(psi_b) y_b' of coordinates q and rates u."""
    psi = q[index['psi_b']]
    return -math.sin(psi) * u[index['x_b']] + math.cos(psi) * u[index['y_b']]
