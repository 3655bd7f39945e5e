"""κ models (eq. A.18, 4.12–4.13) and clamping (eq. 2.5–2.10, 2.27, A.17, C.1)."""
import numpy as np
import pytest

from cvtsize.physics import clamping as cl
from cvtsize.physics import geometry as geo
from cvtsize.models.kappa import KappaInputs
from cvtsize.models.kappa.cft import CftKappa
from cvtsize.models.kappa.fit import FitKappa
from cvtsize.models.kappa.table import TableKappa

A, L = 0.14, float(geo.belt_length(0.14, 0.0676, 0.0277))
BETA, MU = np.radians(11), 0.09


def inputs(r, mu=MU, beta=BETA):
    r = np.asarray(r, dtype=float)
    _, php, phs = geo.wrap_angles(A, *geo.radii_at_ratio(A, L, r))
    return KappaInputs(r, php, phs, mu, beta)


def test_fit_range_matches_fig_2_11():
    """docs/models.md §4: κ ≈ 1.17 … 1.58 over r_ω 0.5 … 2 and Ψ_s 0.2 … 0.5."""
    r, psi = np.meshgrid(np.linspace(0.5, 2, 31), np.linspace(0.2, 0.5, 31))
    k = FitKappa().kappa(KappaInputs(r, None, None, MU, BETA), psi)
    assert k.min() == pytest.approx(1.17, abs=0.01)
    assert k.max() == pytest.approx(1.58, abs=0.01)
    assert FitKappa().kappa(KappaInputs(np.array(1.0), None, None, MU, BETA), 0.2) == \
        pytest.approx(1.2 + 0.38 * 0.2 ** 0.73)


@pytest.mark.parametrize("mu,beta", [(0.09, 11), (0.05, 8), (0.12, 14)])
def test_cft_no_load_limit_is_wrap_ratio(mu, beta):
    """Ψ → 0: κ_0 = φ_p/φ_s for any μ, β; κ_0(1) = 1 (eq. 4.12/4.13 limit)."""
    inp = inputs([0.5, 1.0, 1.8], mu, np.radians(beta))
    k = CftKappa().kappa(inp, 1e-7)
    assert np.allclose(k, inp.phi_p / inp.phi_s, rtol=1e-5)
    assert k[1] == pytest.approx(1.0, abs=1e-5)


def test_cft_slip_limit_at_ratio_one():
    """Ψ = 1 at r = 1: α = π on both pulleys, κ(1, 1) = 1."""
    assert CftKappa().kappa(inputs([1.0]), 1.0)[0] == pytest.approx(1.0, abs=1e-6)


def test_cft_primary_slips_first_below_ratio_one():
    """r < 1: the primary has the smaller wrap; Ψ_s cannot reach 1 → no equilibrium (NaN)."""
    assert np.isnan(CftKappa().kappa(inputs([0.6]), 0.99)[0])


def test_cft_primary_clamped_is_the_inverse_route():
    inp = inputs([0.6, 1.0, 1.7])
    k, psi_s = CftKappa().kappa_primary_clamped(inp, 0.4)
    assert np.allclose(CftKappa().kappa(inp, psi_s), k, rtol=1e-8)
    assert np.allclose(psi_s / k, 0.4)


def test_fit_primary_clamped_fixed_point():
    inp = KappaInputs(np.array([0.45, 1.0, 1.86]), None, None, MU, BETA)
    k, psi_s = FitKappa().kappa_primary_clamped(inp, 0.5)
    assert np.allclose(FitKappa().kappa(inp, psi_s), k, atol=1e-12)


def test_table_reproduces_its_nodes_and_is_bilinear():
    t = TableKappa((0.5, 1.0, 2.0), (0.2, 0.5), ((1.1, 1.3), (1.2, 1.4), (1.5, 1.7)))
    inp = KappaInputs(np.array([0.5, 1.0, 2.0, 0.75]), None, None, MU, BETA)
    assert np.allclose(t.kappa(inp, np.array([0.2, 0.5, 0.2, 0.35])), [1.1, 1.4, 1.5, 1.25])
    assert not t.in_range(KappaInputs(np.array(3.0), None, None, MU, BETA), 0.3)


def test_f_min_equal_on_both_pulleys_when_lossless():
    """τ_p/R_p = τ_s/R_s for a lossless variator → F_min,p = F_min,s (eq. 2.5)."""
    r = np.linspace(0.41, 1.86, 9)
    Rp, Rs = geo.radii_at_ratio(A, L, r)
    tau_s = 116.5
    tau_p = tau_s * r             # lossless: τ_p ω_p = τ_s ω_s, ω_s = r ω_p
    assert np.allclose(tau_p / Rp, tau_s / Rs)
    assert np.allclose(cl.f_min(tau_p, Rp, MU, BETA), cl.f_min(tau_s, Rs, MU, BETA))


def test_psi_times_safety_is_one_and_eq_A17():
    tau_s, Rs = 80.0, 0.05
    F = cl.f_kappa(tau_s, Rs, 0.3, 120.0, MU, BETA)
    psi = cl.normalized_torque(tau_s, Rs, F, MU, BETA)
    s_f = F / cl.f_min(tau_s, Rs, MU, BETA)
    assert psi * s_f == pytest.approx(1.0)
    assert psi == pytest.approx(cl.psi_absolute(tau_s, 0.3, 120.0))
    assert psi == pytest.approx(80 / (80 + 36))


def test_centrifugal_coefficient_appendix_C1_by_integration():
    """c_f ω² = ∫ p_cf 2π ρ dρ over the piston, p_cf = ρ_oil ω² (ρ² − R_f²)/2 (C.1)."""
    rho, Rpo, Rpi, Rf = 870.0, 0.0642, 0.02, 0.015
    x = np.linspace(Rpi, Rpo, 200001)
    integrand = rho * (x**2 - Rf**2) / 2 * 2 * np.pi * x
    assert cl.centrifugal_coefficient(rho, Rpo, Rpi, Rf) == pytest.approx(np.trapezoid(integrand, x), rel=1e-8)
    Rc = 0.07   # compensation chamber at R_c cancels the oil head beyond it
    integrand_c = rho * (Rc**2 - Rf**2) / 2 * 2 * np.pi * x
    assert cl.centrifugal_coefficient(rho, Rpo, Rpi, Rf, Rc) == pytest.approx(np.trapezoid(integrand_c, x), rel=1e-8)


def test_pressure_inverts_the_force_balance_eq_2_9():
    F, A_s, cf, w, Fk = 30e3, 0.0117, 9.5e-3, 257.0, 2500.0
    p = cl.pressure(F, A_s, cf, w, Fk)
    assert A_s * p + cf * w**2 + Fk == pytest.approx(F)
