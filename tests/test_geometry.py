"""Variator geometry (eq. 2.2–2.4, 3.7): invariants and independent routes."""
import numpy as np
import pytest

from cvtsize.physics import geometry as geo

A, RMIN, RMAX = 0.14, 0.0277, 0.0676
L = float(geo.belt_length(A, RMAX, RMIN))


def test_belt_length_conserved_at_every_solved_ratio():
    r = np.geomspace(0.3, 3.0, 200)
    Rp, Rs = geo.radii_at_ratio(A, L, r)
    assert np.max(np.abs(geo.belt_length(A, Rp, Rs) - L)) < 1e-12
    assert np.allclose(Rp / Rs, r, rtol=1e-12)


def test_ratio_one_has_equal_radii_and_half_wraps():
    Rp, Rs = geo.radii_at_ratio(A, L, 1.0)
    assert Rp == pytest.approx(Rs) and Rp == pytest.approx((L - 2 * A) / (2 * np.pi))
    _, php, phs = geo.wrap_angles(A, Rp, Rs)
    assert php == pytest.approx(np.pi) and phs == pytest.approx(np.pi)


def test_wrap_angles_sum_to_two_pi():
    r = np.linspace(0.5, 2.0, 7)
    Rp, Rs = geo.radii_at_ratio(A, L, r)
    _, php, phs = geo.wrap_angles(A, Rp, Rs)
    assert np.allclose(php + phs, 2 * np.pi)


def test_limits_are_symmetric_and_reach_the_radius_limits():
    ud, od = geo.ratio_limits(A, L, RMIN, RMAX)
    assert ud == pytest.approx(RMIN / RMAX, rel=1e-9)
    assert od == pytest.approx(1 / ud, rel=1e-9)
    assert od / ud == pytest.approx((RMAX / RMIN) ** 2, rel=1e-9)   # coverage ≈ 6 (ch. 4)


def test_radius_derivative_matches_central_difference():
    r = np.array([0.45, 0.8, 1.0, 1.4, 2.2])
    dp, ds = geo.radius_derivatives(A, *geo.radii_at_ratio(A, L, r))
    h = 1e-6
    p1, s1 = geo.radii_at_ratio(A, L, r + h)
    p0, s0 = geo.radii_at_ratio(A, L, r - h)
    assert np.allclose(dp, (p1 - p0) / (2 * h), rtol=1e-6)
    assert np.allclose(ds, (s1 - s0) / (2 * h), rtol=1e-6)


def test_radii_close_to_the_thesis_secondary_map_A13():
    """A.13: R_s(x = ω_g/ω_e) cubic of the RHVF 143; docs/models.md §10 implies this geometry."""
    c3, c2, c1, c0 = -6.714e-5, 163.7e-5, -1622.8e-5, 8480.1e-5
    for we in (550, 1200, 1900, 2500):
        x = 3000 / we
        Rs_a13 = c3 * x**3 + c2 * x**2 + c1 * x + c0
        r = 3000 / (2.4 * 1.22 * we)
        _, Rs = geo.radii_at_ratio(A, L, r)
        assert Rs == pytest.approx(Rs_a13, rel=0.01)


def test_axial_travel_eq_3_7_from_the_sheave_construction():
    """Eq. 3.7 by construction: a belt element of pitch width b sits between a fixed sheave
    face z = −ρ tan β and a movable one z = s + ρ tan β; moving the sheave by Δs moves the
    element to the radius where the gap is b again (a root find on the cone faces).  The
    travel between two such radii is eq. 3.7's 2 tan β ΔR."""
    from scipy.optimize import brentq

    beta, b = np.radians(11), 0.024

    def radius(s):   # where the two faces are b apart
        return brentq(lambda rho: (s + rho * np.tan(beta)) - (-rho * np.tan(beta)) - b, 1e-6, 1.0)

    for s1, s2 in ((0.0, 0.004), (-0.002, 0.007), (0.003, 0.0031)):
        R1, R2 = radius(s1), radius(s2)
        assert float(geo.axial_travel(R1, R2, beta)) == pytest.approx(s2 - s1, rel=1e-9)
