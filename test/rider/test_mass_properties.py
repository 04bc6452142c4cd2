"""Body B from parts: the parallel-axis combination against hand and sympy derivations."""

from escooter_stability.rider import combine, MassProperties, model_tensor, RiderError
import numpy as np
import pytest
import sympy as sm
from sympy.physics import mechanics as me


def point(mass, x, z):
    return MassProperties(mass=mass, com=np.array([x, 0.0, z]), inertia=np.zeros((3, 3)))


def test_two_point_masses_match_the_reduced_mass_closed_form():
    """m1 = 30 kg at (0.4, 0, 0.5), m2 = 45 kg at (0.5, 0, 1.3), worked by hand."""
    body = combine([point(30.0, 0.4, 0.5), point(45.0, 0.5, 1.3)])
    # G = (30 * 0.4 + 45 * 0.5, 30 * 0.5 + 45 * 1.3) / 75 = (0.46, 0.98).
    # About G two points are the reduced mass mu = 30 * 45 / 75 = 18 kg at their
    # separation d = (0.1, 0, 0.8): Ixx = mu dz^2, Iyy = mu (dx^2 + dz^2),
    # Izz = mu dx^2, Ixz = -mu dx dz.
    mass, com, inertia = model_tensor(body)
    assert mass == 75.0
    assert com == pytest.approx((0.46, 0.98), abs=1e-15)
    assert inertia == pytest.approx((11.52, 11.7, 0.18, -1.44), abs=1e-13)
    assert np.allclose(body.inertia[[0, 1, 1], [1, 0, 2]], 0.0)


def test_point_mass_rider_and_a_box_deck_match_sympy_mechanics():
    """Deck box plus a two-point rider, summed as dyadics about G by sympy.physics.mechanics."""
    deck = MassProperties(mass=2.0, com=np.array([0.40, 0.0, 0.085]),
                          inertia=np.diag([0.0042, 0.042, 0.045]))
    feet, torso = point(12.0, 0.38, 0.3), point(63.0, 0.45, 1.25)
    body = combine([deck, feet, torso])

    N = me.ReferenceFrame('N')
    P = me.Point('P')
    parts = [(2.0, (0.40, 0.085), me.inertia(N, 0.0042, 0.042, 0.045)),
             (12.0, (0.38, 0.3), 0 * me.inertia(N, 1, 1, 1)),
             (63.0, (0.45, 1.25), 0 * me.inertia(N, 1, 1, 1))]
    total = sum(sm.nsimplify(m) for m, _, _ in parts)
    points = [P.locatenew('p%d' % i, sm.nsimplify(x) * N.x + sm.nsimplify(z) * N.z)
              for i, (_, (x, z), _) in enumerate(parts)]
    g = sum((sm.nsimplify(m) * pt.pos_from(P) for (m, _, _), pt in zip(parts, points)),
            me.Vector(0)) / total
    G = P.locatenew('G', g)
    dyadic = sum((c + me.inertia_of_point_mass(sm.nsimplify(m), pt.pos_from(G), N)
                  for (m, _, c), pt in zip(parts, points)), me.Dyadic(0))
    expected = np.array(dyadic.to_matrix(N), dtype=float)
    assert body.mass == pytest.approx(77.0, abs=1e-14)
    np.testing.assert_allclose(body.com, [float(g.dot(N.x)), 0.0, float(g.dot(N.z))],
                               atol=1e-15)
    np.testing.assert_allclose(body.inertia, expected, rtol=0, atol=1e-13)
    assert expected[0, 2] < 0  # the torso ahead of and above G: Table 1's sign of I_Bxz


def test_an_asymmetric_body_is_refused():
    side = MassProperties(mass=1.0, com=np.array([0.4, 0.2, 1.0]), inertia=np.zeros((3, 3)))
    with pytest.raises(RiderError, match='symmetric about its xz plane'):
        model_tensor(combine([point(70.0, 0.4, 1.0), side]))
    with pytest.raises(RiderError, match='positive total mass'):
        combine([])
