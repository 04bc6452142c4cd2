"""
Independent oracle for the Meijaard et al. (2007) benchmark bicycle.

Implements the closed-form linearized lean and steer equations of the Whipple
bicycle from Appendix A of

    Meijaard J.P., Papadopoulos J.M., Ruina A. and Schwab A.L., 2007,
    Linearized dynamics equations for the balance and steer of a bicycle: a
    benchmark and review, Proc. R. Soc. A 463:1955-1982,
    doi:10.1098/rspa.2007.1857

The equations of motion are

    M q'' + v C1 q' + (g K0 + v**2 K2) q = f,  q = [phi, delta],

with phi the rear frame lean (roll) angle and delta the steer angle.  All
quantities use Meijaard's conventions: global frame with x forward, y to the
right and z DOWN, so points above the ground have negative z.

This module depends on numpy and scipy only, on purpose: it must not share
any code with the package under test.
"""

import math

import numpy as np
from scipy.optimize import brentq

# Table 1 of Meijaard et al. (2007): the benchmark parameters, in SI units.
# Transcribed values as given in moorepants/DynamicistToolKit dtk/bicycle.py
# (benchmark_parameters()) and moorepants/BicycleParameters
# bicycleparameters/tests/test_models.py (benchmark_parameters dict); the two
# sources agree on every value.
BENCHMARK_PARAMETERS = {
    'w': 1.02,  # wheel base [m]
    'c': 0.08,  # trail [m]
    'lam': math.pi / 10.0,  # steer axis tilt, pi/2 - head angle [rad]
    'g': 9.81,  # gravity [N/kg]
    # rear wheel R
    'rR': 0.3,
    'mR': 2.0,
    'IRxx': 0.0603,
    'IRyy': 0.12,
    # rear body and frame assembly B
    'xB': 0.3,
    'zB': -0.9,
    'mB': 85.0,
    'IBxx': 9.2,
    'IByy': 11.0,
    'IBzz': 2.8,
    'IBxz': 2.4,
    # front handlebar and fork assembly H
    'xH': 0.9,
    'zH': -0.7,
    'mH': 4.0,
    'IHxx': 0.05892,
    'IHyy': 0.06,
    'IHzz': 0.00708,
    'IHxz': -0.00756,
    # front wheel F
    'rF': 0.35,
    'mF': 3.0,
    'IFxx': 0.1405,
    'IFyy': 0.28,
}

# Published benchmark results, to the full printed precision of the paper.
#
# Matrices, eqs. (A 1)-(A 3) / section 6 of the paper (14 decimals; M11 and
# K0_11 are exact).  Source: moorepants/DynamicistToolKit dtk/bicycle.py,
# benchmark_matrices(); identical digits in the NLEVP "bicycle" problem file
# and in many independent re-implementations.  The matrices M and K0 are
# symmetric; the published K0 and M show the same off-diagonal value twice.
#
# Table 2 (a) and (b) eigenvalues and characteristic speeds: source
# hazelnusse/OBD whipple/tests/whipple-eigs-unittest.cpp (D. L. Peterson,
# "Every eigenvalue they published in Table 2 of that paper is hand coded as
# written in that paper").  The v = 5 m/s set is also given, with the same
# digits, in moorepants/dissertation src/eom/linear_comparison.py.
#
# Castering at v = 4, 5, 6 m/s: whipple-eigs-unittest.cpp prints these padded
# with zeros (-12.15861426576450, -14.07838969279820, -16.08537123098030),
# i.e. rounded to 15 significant digits as in the MATLAB dump in
# hazelnusse/OBD src/whippleeig.cpp (-12.1586142657645, -14.0783896927982,
# -16.0853712309803).  The 14-decimal value -14.07838969279822 is taken from
# moorepants/dissertation src/eom/linear_comparison.py; the 14-decimal values
# at 4 and 6 m/s (-12.15861426576447, -16.08537123098026) were found only in
# third-party code whose repository the search index did not name, and they
# agree with the OBD 15-significant-digit values.  They are kept because the
# test tolerance (1e-10) is far looser than the difference between the two
# roundings.
PUBLISHED = {
    'M': np.array([[80.81722, 2.31941332208709],
                   [2.31941332208709, 0.29784188199686]]),
    'C1': np.array([[0.0, 33.86641391492494],
                    [-0.85035641456978, 1.68540397397560]]),
    'K0': np.array([[-80.95, -2.59951685249872],
                    [-2.59951685249872, -0.80329488458618]]),
    'K2': np.array([[0.0, 76.59734589573222],
                    [0.0, 2.65431523794604]]),
    # Table 2 (a): characteristic speeds [m/s] and eigenvalues there [1/s].
    'v_d': 0.68428307889246,  # weave double root (real pair turns complex)
    'lambda_d': 3.78290405129320,  # the double real eigenvalue at v_d
    'v_w': 4.29238253634111,  # weave speed
    'omega_w': 3.43503384866144,  # weave eigenvalue at v_w is +/- i omega_w
    'v_c': 6.02426201538837,  # capsize speed
    # Table 2 (b): eigenvalues at v = 0 .. 10 m/s.
    # v = 0: two real pairs +/- 3.13164324790656 and +/- 5.53094371765393.
    'standstill': (3.13164324790656, 5.53094371765393),
    # weave (real part, imaginary part) at v = 1 .. 10 m/s
    'weave': {
        1: (3.52696170990070, 0.80774027519930),
        2: (2.68234517512745, 1.68066296590675),
        3: (1.70675605663975, 2.31582447384325),
        4: (0.41325331521125, 3.07910818603206),
        5: (-0.77534188219585, 4.46486771378823),
        6: (-1.52644486584142, 5.87673060598709),
        7: (-2.13875644258362, 7.19525913329805),
        8: (-2.69348683581097, 8.46037971396931),
        9: (-3.21675402252485, 9.69377351531791),
        10: (-3.72016840437287, 10.90681139476287),
    },
    # capsize (real) at v = 1 .. 10 m/s
    'capsize': {
        1: -3.13423125066578,
        2: -3.07158645641514,
        3: -2.63366137253667,
        4: -1.42944427361326,
        5: -0.32286642900409,
        6: -0.00406690076970,
        7: 0.10268170574766,
        8: 0.14327879765713,
        9: 0.15790184030917,
        10: 0.16105338653172,
    },
    # castering (real) at v = 1 .. 10 m/s
    'castering': {
        1: -7.11008014637442,
        2: -8.67387984831735,
        3: -10.35101467245920,
        4: -12.15861426576447,
        5: -14.07838969279822,
        6: -16.08537123098026,
        7: -18.15788466125262,
        8: -20.27940894394569,
        9: -22.43788559040858,
        10: -24.62459635017404,
    },
}


def published_eigenvalues(v):
    """
    Return the four published Table 2 eigenvalues at integer speed v.

    Parameters
    ----------
    v : int
        Forward speed in m/s, one of 0, 1, ..., 10.

    Returns
    -------
    numpy.ndarray
        Complex array of shape (4,), sorted by (real part, imaginary part).

    """
    if v == 0:
        a, b = PUBLISHED['standstill']
        evals = [-b, -a, a, b]
    else:
        re, im = PUBLISHED['weave'][v]
        evals = [complex(re, im), complex(re, -im),
                 PUBLISHED['capsize'][v], PUBLISHED['castering'][v]]
    return np.sort_complex(np.asarray(evals, dtype=complex))


def benchmark_matrices(p):
    """
    Return M, C1, K0, K2 from the 25 benchmark parameters (Appendix A).

    Parameters
    ----------
    p : dict
        Parameters with the keys of ``BENCHMARK_PARAMETERS`` (``g`` is not
        used), in Meijaard's conventions (z down).

    Returns
    -------
    tuple of numpy.ndarray
        ``(M, C1, K0, K2)``, each of shape (2, 2), for the coordinates
        ``[phi, delta]``.

    """
    w, c, lam = p['w'], p['c'], p['lam']
    rR, mR, IRxx, IRyy = p['rR'], p['mR'], p['IRxx'], p['IRyy']
    xB, zB, mB = p['xB'], p['zB'], p['mB']
    IBxx, IByy, IBzz, IBxz = p['IBxx'], p['IByy'], p['IBzz'], p['IBxz']
    xH, zH, mH = p['xH'], p['zH'], p['mH']
    IHxx, IHyy, IHzz, IHxz = p['IHxx'], p['IHyy'], p['IHzz'], p['IHxz']
    rF, mF, IFxx, IFyy = p['rF'], p['mF'], p['IFxx'], p['IFyy']
    del IByy, IHyy  # not needed for the lean and steer equations

    sl, cl = math.sin(lam), math.cos(lam)

    # (A 1)-(A 3): total mass and centre of mass with respect to the rear
    # contact point P.
    mT = mR + mB + mH + mF
    xT = (xB * mB + xH * mH + w * mF) / mT
    zT = (-rR * mR + zB * mB + zH * mH - rF * mF) / mT

    # (A 4)-(A 6): mass moments and products of inertia of the whole bicycle
    # about the rear contact point, along the global axes.  The wheels are
    # axisymmetric: IRzz = IRxx, IFzz = IFxx.
    IRzz = IRxx
    IFzz = IFxx
    ITxx = (IRxx + IBxx + IHxx + IFxx
            + mR * rR ** 2 + mB * zB ** 2 + mH * zH ** 2 + mF * rF ** 2)
    ITxz = IBxz + IHxz - mB * xB * zB - mH * xH * zH + mF * w * rF
    ITzz = IRzz + IBzz + IHzz + IFzz + mB * xB ** 2 + mH * xH ** 2 + mF * w ** 2

    # (A 7)-(A 9): front assembly A = H + F, its mass, centre of mass and
    # inertia about its own centre of mass.
    mA = mH + mF
    xA = (xH * mH + w * mF) / mA
    zA = (zH * mH - rF * mF) / mA
    IAxx = IHxx + IFxx + mH * (zH - zA) ** 2 + mF * (rF + zA) ** 2
    IAxz = IHxz - mH * (xH - xA) * (zH - zA) + mF * (w - xA) * (rF + zA)
    IAzz = IHzz + IFzz + mH * (xH - xA) ** 2 + mF * (w - xA) ** 2

    # (A 10): perpendicular distance of the front assembly centre of mass in
    # front of the steer axis.
    uA = (xA - w - c) * cl - zA * sl

    # (A 11): front assembly inertias about the steer axis (lambda-lambda)
    # and products with the global x and z axes.
    IAll = mA * uA ** 2 + IAxx * sl ** 2 + 2.0 * IAxz * sl * cl + IAzz * cl ** 2
    IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl
    IAlz = mA * uA * xA + IAxz * sl + IAzz * cl

    # (A 12): ratio of the trail to the wheel base, projected.
    mu = c / w * cl

    # (A 13)-(A 14): gyrostatic coefficients and the static moment term.
    SR = IRyy / rR
    SF = IFyy / rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT

    # (A 15)-(A 18): the matrices.
    M = np.array([
        [ITxx, IAlx + mu * ITxz],
        [IAlx + mu * ITxz, IAll + 2.0 * mu * IAlz + mu ** 2 * ITzz],
    ])
    K0 = np.array([
        [mT * zT, -SA],
        [-SA, -SA * sl],
    ])
    K2 = np.array([
        [0.0, (ST - mT * zT) / w * cl],
        [0.0, (SA + SF * sl) / w * cl],
    ])
    C1 = np.array([
        [0.0, mu * ST + SF * cl + ITxz / w * cl - mu * mT * zT],
        [-(mu * ST + SF * cl), IAlz / w * cl + mu * (SA + ITzz / w * cl)],
    ])
    return M, C1, K0, K2


def state_matrix(M, C1, K0, K2, v, g):
    """
    Return the 4x4 state matrix A of x' = A x for x = [phi, delta, phi', delta'].

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    v : float
        Forward speed [m/s].
    g : float
        Gravity [N/kg].

    Returns
    -------
    numpy.ndarray
        Shape (4, 4).

    """
    minv = np.linalg.inv(M)
    a = np.zeros((4, 4))
    a[0:2, 2:4] = np.eye(2)
    a[2:4, 0:2] = -minv @ (g * K0 + v ** 2 * K2)
    a[2:4, 2:4] = -minv @ (v * C1)
    return a


def eigenvalues(M, C1, K0, K2, v, g):
    """
    Return the 4 eigenvalues of the first-order lean and steer equations.

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    v : float
        Forward speed [m/s].
    g : float
        Gravity [N/kg].

    Returns
    -------
    numpy.ndarray
        Complex array of shape (4,), sorted by (real part, imaginary part).

    """
    evals = np.linalg.eigvals(state_matrix(M, C1, K0, K2, v, g))
    return np.sort_complex(evals.astype(complex))


def characteristic_polynomial(M, C1, K0, K2, v, g):
    """
    Return the coefficients of det(M s**2 + v C1 s + g K0 + v**2 K2).

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    v : float
        Forward speed [m/s].
    g : float
        Gravity [N/kg].

    Returns
    -------
    numpy.ndarray
        ``[a4, a3, a2, a1, a0]``, highest power first.

    """
    p2 = M
    p1 = v * C1
    p0 = g * K0 + v ** 2 * K2

    def cross(x, y):
        # coefficient of det(x + y) bilinear in x and y (2x2)
        return x[0, 0] * y[1, 1] + y[0, 0] * x[1, 1] - x[0, 1] * y[1, 0] - y[0, 1] * x[1, 0]

    a4 = np.linalg.det(p2)
    a3 = cross(p2, p1)
    a2 = cross(p2, p0) + np.linalg.det(p1)
    a1 = cross(p1, p0)
    a0 = np.linalg.det(p0)
    return np.array([a4, a3, a2, a1, a0])


def spectral_abscissa(M, C1, K0, K2, v, g):
    """
    Return the largest real part of the four eigenvalues at speed v.

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    v : float
        Forward speed [m/s].
    g : float
        Gravity [N/kg].

    Returns
    -------
    float
        max Re(eigenvalue).

    """
    return float(np.max(eigenvalues(M, C1, K0, K2, v, g).real))


def weave_capsize_speeds(M, C1, K0, K2, g, method='eigenvalues',
                         weave_bracket=(1.0, 5.0), capsize_bracket=(5.0, 8.0),
                         xtol=1e-15):
    """
    Return the weave and capsize speeds (v_w, v_c) by root finding.

    Two independent methods are offered.  ``'eigenvalues'`` finds the sign
    changes of the spectral abscissa (largest real part) with brentq.
    ``'determinant'`` uses only the characteristic polynomial
    ``a4 s**4 + a3 s**3 + a2 s**2 + a1 s + a0``: at the weave (Hopf) speed a
    pair of roots is purely imaginary, where the Hurwitz determinant
    ``a3 a2 a1 - a4 a1**2 - a0 a3**2`` vanishes; at the capsize speed a root
    passes through zero, where ``a0 = det(g K0 + v**2 K2)`` vanishes.

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    g : float
        Gravity [N/kg].
    method : str
        ``'eigenvalues'`` or ``'determinant'``.
    weave_bracket, capsize_bracket : tuple of float
        Speed intervals [m/s] holding exactly one sign change each.
    xtol : float
        Absolute tolerance passed to brentq.

    Returns
    -------
    tuple of float
        ``(v_w, v_c)`` in m/s.

    """
    if method == 'eigenvalues':
        def f_w(v):
            return spectral_abscissa(M, C1, K0, K2, v, g)
        f_c = f_w
    elif method == 'determinant':
        def f_w(v):
            a4, a3, a2, a1, a0 = characteristic_polynomial(M, C1, K0, K2, v, g)
            return a3 * a2 * a1 - a4 * a1 ** 2 - a0 * a3 ** 2

        def f_c(v):
            return characteristic_polynomial(M, C1, K0, K2, v, g)[4]
    else:
        raise ValueError('unknown method: {}'.format(method))
    v_w = brentq(f_w, *weave_bracket, xtol=xtol, rtol=4 * np.finfo(float).eps)
    v_c = brentq(f_c, *capsize_bracket, xtol=xtol, rtol=4 * np.finfo(float).eps)
    return v_w, v_c


def capsize_speed_closed_form(K0, K2, g):
    """
    Return the capsize speed from det(g K0 + v**2 K2) = 0 in closed form.

    With K2[0, 0] = K2[1, 0] = 0 the determinant is linear in v**2:
    ``g**2 det(K0) + g v**2 (K0[0, 0] K2[1, 1] - K0[1, 0] K2[0, 1])``.

    Parameters
    ----------
    K0, K2 : numpy.ndarray
        Benchmark stiffness matrices, shape (2, 2).
    g : float
        Gravity [N/kg].

    Returns
    -------
    float
        v_c in m/s.

    """
    if K2[0, 0] != 0.0 or K2[1, 0] != 0.0:
        raise ValueError('K2 must have a zero first column')
    b = K0[0, 0] * K2[1, 1] - K0[1, 0] * K2[0, 1]
    return math.sqrt(-g * np.linalg.det(K0) / b)


def weave_double_root(M, C1, K0, K2, g, bracket=(0.3, 1.0)):
    """
    Return (v_d, lambda_d): where the real weave pair merges into a complex pair.

    The speed is the root of the discriminant of the quartic characteristic
    polynomial (the resultant of p and p'), and the double eigenvalue is the
    root of p' at that speed where p also vanishes.

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Benchmark matrices, shape (2, 2).
    g : float
        Gravity [N/kg].
    bracket : tuple of float
        Speed interval [m/s] with one sign change of the discriminant.

    Returns
    -------
    tuple of float
        ``(v_d, lambda_d)``.

    """
    def discriminant(v):
        a = characteristic_polynomial(M, C1, K0, K2, v, g)
        a = a / a[0]
        da = np.polyder(a)
        # Sylvester matrix of p (degree 4) and p' (degree 3), 7x7.
        syl = np.zeros((7, 7))
        for i in range(3):
            syl[i, i:i + 5] = a
        for i in range(4):
            syl[3 + i, i:i + 4] = da
        return np.linalg.det(syl)

    v_d = brentq(discriminant, *bracket, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    a = characteristic_polynomial(M, C1, K0, K2, v_d, g)
    crit = np.roots(np.polyder(a))
    crit = crit[np.abs(crit.imag) < 1e-9].real
    lam_d = float(crit[np.argmin(np.abs(np.polyval(a, crit)))])
    return v_d, lam_d
