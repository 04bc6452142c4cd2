"""
Floquet multipliers, exponents and the verdict, against closed forms.

A constant system r' = A r seen as T-periodic has the monodromy matrix exp(A T), whose
multipliers are exp(lambda_i T) of A's eigenvalues (chosen here); a sampled sinusoid
has a known first harmonic.
"""

import math

from escooter_stability.simulation.floquet import (first_harmonic, floquet, IGNORABLE,
                                                   PeriodicOrbit)
import numpy as np
import pytest
from scipy.linalg import expm

T = 2.0


def constant_system(eigenvalues):
    """Return a real A with the given eigenvalues (pairs as 2 x 2 rotation blocks)."""
    blocks = []
    for lam in eigenvalues:
        if lam.imag > 0:
            blocks.append(np.array([[lam.real, lam.imag], [-lam.imag, lam.real]]))
        elif lam.imag == 0:
            blocks.append(np.array([[lam.real]]))
    size = sum(len(b) for b in blocks)
    A, k = np.zeros((size, size)), 0
    for b in blocks:
        A[k:k + len(b), k:k + len(b)] = b
        k += len(b)
    rng = np.random.default_rng(3)
    # The same system in other (orthonormal, so well-conditioned) coordinates.
    Q = np.linalg.qr(rng.normal(size=(size, size)))[0]
    return Q @ A @ Q.T


def test_multipliers_are_exp_lambda_T_with_the_ignorable_ones_set_apart():
    lam = np.array([-0.5 + 1.2j, -0.5 - 1.2j, -2.0, 0.25])
    mu, trivial, exponents, stable = floquet(expm(constant_system(lam) * T), T)
    assert trivial == [None] * 4 + list(IGNORABLE)
    np.testing.assert_allclose(np.sort_complex(mu[:4]), np.sort_complex(np.exp(lam * T)),
                               rtol=1e-12)
    np.testing.assert_array_equal(mu[4:], np.ones(len(IGNORABLE)))
    assert list(np.abs(mu[:4])) == sorted(np.abs(mu[:4]), reverse=True)
    # ln(mu) / T: the eigenvalues, imaginary parts modulo 2 pi / T (1.2 < pi / T here).
    np.testing.assert_allclose(np.sort_complex(exponents[:4]), np.sort_complex(lam),
                               rtol=1e-12)
    assert not stable  # 0.25 > 0: exp(0.5) is outside the unit circle


def test_stable_when_every_non_trivial_multiplier_is_inside_the_unit_circle():
    lam = np.array([-0.1 + 1.0j, -0.1 - 1.0j, -3.0])
    assert floquet(expm(constant_system(lam) * T), T)[3]


def test_an_autonomous_orbit_sets_the_multiplier_nearest_1_apart_as_the_phase():
    # The phase multiplier is exactly 1 (lambda = 0); a larger unstable one stays.
    lam = np.array([0.0, 0.3, -1.0 + 2.0j, -1.0 - 2.0j])
    mu, trivial, _, stable = floquet(expm(constant_system(lam) * T), T, phase=True)
    assert trivial.count('phase') == 1
    assert mu[trivial.index('phase')] == pytest.approx(1.0, abs=1e-12)
    assert not stable
    lam[1] = -0.3
    assert floquet(expm(constant_system(lam) * T), T, phase=True)[3]


def test_first_harmonic_of_a_sampled_sinusoid():
    t = np.linspace(0.0, T, 201)
    w = 2 * math.pi / T
    x = 0.3 + 2.0 * np.cos(w * t - 0.4) + 0.5 * np.sin(3 * w * t)
    # x = Re(c_1 e^{i w t}) + ... with c_1 = 2 e^{-0.4 i}; the mean and the third
    # harmonic do not leak into it on a uniform grid over one period.
    assert first_harmonic(t, x, T) == pytest.approx(2.0 * np.exp(-0.4j), abs=1e-12)


def test_the_orbit_reports_its_non_trivial_multipliers_and_its_json():
    lam = np.array([-0.5 + 3.0j, -0.5 - 3.0j])
    mu, trivial, exponents, stable = floquet(expm(constant_system(lam) * T), T)
    orbit = PeriodicOrbit(speed=5.0, period=T, autonomous=False,
                          initial_state={'phi_b': 0.0, 'omega_phi': 0.0}, residual=0.0,
                          closure=0.0, iterations=1, monodromy=np.eye(2), multipliers=mu,
                          trivial=trivial, exponents=exponents, is_stable=stable)
    np.testing.assert_allclose(np.sort_complex(orbit.nontrivial()),
                               np.sort_complex(np.exp(lam * T)), rtol=1e-12)
    doc = orbit.as_dict()
    assert doc['trivial'] == trivial and doc['is_stable'] is True
    assert doc['moduli'][:2] == pytest.approx([math.exp(-0.5 * T)] * 2)
    assert set(doc['units']) >= {'period', 'exponents', 'multipliers'}
