"""
Steady turns of the second derivation (``mechanics_oracle``), as a test oracle.

Nothing here comes from ``escooter_stability``: the steady-turn conditions are written
again on the Kane equations of :mod:`mechanics_oracle` (11 coordinates, contact point
in closed form, hoops and circular tori) in a different form:

* unknowns (phi, delta[, s, theta_SR], x_b', T_delta) at psi = 0, the other states of
  the minimal state at rest;
* conditions: the shape accelerations vanish, the rear contact point P (recomputed
  here from the model description) moves at the speed v along the heading, and the
  yaw rate over that speed is the curvature;
* the stability: the minimal state equations seen from the heading, the shape, the
  forward velocity w of G_B along the heading (w' = x_b'' + psi' y_b' at psi = 0)
  and the shape rates, linearized by the complex step.
"""

import numpy as np
from support.mechanics_oracle import MechanicsOracle

_H = 1e-30


def _jacobian(f, x):
    x = np.asarray(x, dtype=float)
    return np.array([f(x + 1j * _H * e).imag / _H for e in np.eye(x.size)]).T


def _rot(axis, t):
    c, s = np.cos(t), np.sin(t)
    if axis == 'x':
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == 'y':
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


class TurnOracle:
    """Steady turns and their eigenvalues from the second derivation."""

    def __init__(self, params):
        """Set up for the ``ScooterParameters`` ``params``."""
        self.o = MechanicsOracle(params)
        self.params = params
        self.k = self.o.n_i - 1           # shape coordinates after x_b
        self.ni = self.o.n_i

    def _x(self, shape, w, rates=None):
        o, ni = self.o, self.ni
        x = np.zeros(o.size, dtype=np.result_type(shape, w, complex if rates is not None
                                                  and np.iscomplexobj(rates) else float))
        x[1:ni] = shape
        x[ni] = w
        if rates is not None:
            x[ni + 1:2 * ni] = rates
        return x

    def rear_contact_velocity(self, x, dx):
        """Velocity of the rear contact point P in a steady turn (frame of B turns)."""
        p = self.params
        q = self.o.configuration(x)
        psi, phi, theta, theta_sr = q[3], q[4], q[5], q[8]
        R_B = _rot('z', psi) @ _rot('x', phi) @ _rot('y', theta)
        R_SR = R_B @ _rot('y', theta_sr)
        R_w = p.rear_wheel_radius
        x_B, z_B = p.rear_body_com
        d = p.rear_suspension_arm_length
        g_r = R_B @ np.array([d - x_B, 0, R_w - z_B]) + R_SR @ np.array([-d, 0, 0])
        axis = R_SR @ np.array([0.0, 1.0, 0.0])
        k = axis[2]
        up = (np.array([0, 0, 1.0]) - k * axis) / np.sqrt(1 - k ** 2)
        r_p = g_r - p.rear_wheel.major_radius * up - np.array(
            [0, 0, p.rear_wheel.tube_radius])
        yaw = dx[2 * self.ni + 1]
        v_gb = np.array([dx[0], dx[2 * self.ni], 0.0])
        return v_gb + np.cross(np.array([0, 0, yaw]), r_p), yaw

    def residual(self, y, speed, curvature):
        """Conditions at y = (shape, x_b', T_delta)."""
        k, ni = self.k, self.ni
        x = self._x(y[:k], y[k])
        dx = self.o.state_derivative(x, steer_torque=y[k + 1])
        v_p, yaw = self.rear_contact_velocity(x, dx)
        return np.concatenate([dx[ni + 1:2 * ni], [v_p[0] - speed, yaw - curvature * speed]])

    def solve(self, speed, curvature, guess):
        """Newton from ``guess`` = (shape, x_b', T_delta); returns the solution."""
        y = np.array(guess, dtype=float)
        for _ in range(40):
            r = self.residual(y, speed, curvature)
            step = np.linalg.solve(_jacobian(lambda z: self.residual(z, speed, curvature), y),
                                   r)
            y = y - step
            if np.max(np.abs(step)) < 1e-14:
                break
        else:
            raise RuntimeError('the oracle turn did not converge')
        return y

    def rates(self, Z, torque):
        """Reduced equations Z' of Z = (shape, w, shape rates) at psi = 0."""
        k, ni = self.k, self.ni
        x = self._x(Z[:k], Z[k], Z[k + 1:])
        dx = self.o.state_derivative(x, steer_torque=torque)
        dw = dx[ni] + dx[2 * ni + 1] * dx[2 * ni]
        return np.concatenate([Z[k + 1:], [dw], dx[ni + 1:2 * ni]])

    def eigenvalues(self, y):
        """Eigenvalues of the reduced equations linearized about the turn y."""
        k = self.k
        Z = np.concatenate([y[:k], [y[k]], np.zeros(k)])
        return np.linalg.eigvals(_jacobian(lambda z: self.rates(z, y[k + 1]), Z))
