"""Pulley thrust ratio κ = F_p* / F_s* (eq. 2.13; equations.md §4).

Three interchangeable sources, chosen by name (``clamping.kappa_model``):

``fit``    fitted map of the CS-PTO chain variator, eq. A.16/A.18 (the constants
           printed in eq. 2.15 are mislabelled; A.18's set matches fig. 2.11).
           Valid where it was measured: r_ω 0.5 … 2, Ψ_s 0.2 … 0.5 (fig. 2.11).
``cft``    Clamping Force Theory (Eytelwein; eq. 4.10–4.13).  Physical model,
           valid for 0 < Ψ ≤ the slip limit on the critical pulley; needs the
           wrap angles (geometry), μ and β.
``table``  a measured κ(r, Ψ_s) grid, bilinear interpolation; valid inside the
           grid (clamped to its edges outside, and flagged).

Classes / functions
-------------------
KappaInputs                       r [-], φ_p, φ_s [rad], μ [-], β [rad]
FitKappa / CftKappa / TableKappa  .kappa(inp, psi_s) → κ [-]
                                  .kappa_primary_clamped(inp, psi_p) → (κ, Ψ_s)
                                  .in_range(inp, psi_s) → bool
make_model(clamping_spec)         the model named in the spec
cft_forces(inp, alpha)            F_p*/T, F_s*/T [-·m⁻¹·m] per unit tension difference, eq. 4.12/4.13
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import bisect


@dataclass(frozen=True)
class KappaInputs:
    r: np.ndarray       # geometric ratio R_p/R_s [-]
    phi_p: np.ndarray   # wrapped angle, primary [rad]
    phi_s: np.ndarray   # wrapped angle, secondary [rad]
    mu: float           # traction coefficient [-]
    beta: float         # half sheave angle [rad]


class _Base:
    name = ""
    source = ""
    validity = ""

    def kappa(self, inp: KappaInputs, psi_s):  # pragma: no cover - interface
        raise NotImplementedError

    def in_range(self, inp: KappaInputs, psi_s):  # pragma: no cover - interface
        raise NotImplementedError

    def kappa_primary_clamped(self, inp: KappaInputs, psi_p):
        """κ and Ψ_s [-] when the primary's Ψ_p is known: κ = f(r, Ψ_p κ) (fixed point).

        Converges when |∂κ/∂Ψ_s| Ψ_p < 1, true for the fitted and tabulated maps
        (∂κ/∂Ψ_s ≈ 0.3 … 0.6).  Non-converged entries are returned as NaN.
        """
        psi_p = np.asarray(psi_p, dtype=float)
        k = np.ones(np.broadcast(inp.r, psi_p).shape)
        for _ in range(200):
            k_new = self.kappa(inp, psi_p * k)
            if np.all(np.abs(k_new - k) < 1e-13):
                k = k_new
                break
            k = k_new
        bad = np.abs(self.kappa(inp, psi_p * k) - k) > 1e-9
        k = np.where(bad, np.nan, k)
        return k, psi_p * k


@dataclass(frozen=True)
class FitKappa(_Base):
    """κ ≈ c_k ((r−1)/(r+1))^c_i + c_l Ψ_s^c_j + c_h (eq. A.18).

    For a non-integer c_i the first term is taken as an odd power
    (sign(x)|x|^c_i) so that r < 1 stays defined; with the thesis's c_i = 1 the
    two readings coincide.
    """

    c_k: float = 0.45
    c_i: float = 1.0
    c_l: float = 0.38
    c_j: float = 0.73
    c_h: float = 1.2
    name: str = "fit"
    source: str = "fitted map of the CS-PTO chain variator, eq. A.18 (fig. 2.11)"
    validity: str = "r_ω 0.5 … 2, Ψ_s 0.2 … 0.5 (the measured range of fig. 2.11)"
    r_range: tuple = (0.5, 2.0)
    psi_range: tuple = (0.2, 0.5)

    def kappa(self, inp, psi_s):
        x = (inp.r - 1.0) / (inp.r + 1.0)
        first = np.sign(x) * np.abs(x) ** self.c_i
        return self.c_k * first + self.c_l * np.abs(psi_s) ** self.c_j + self.c_h

    def in_range(self, inp, psi_s):
        r0, r1 = self.r_range
        p0, p1 = self.psi_range
        return (inp.r >= r0) & (inp.r <= r1) & (psi_s >= p0) & (psi_s <= p1)


def cft_forces(inp: KappaInputs, alpha):
    """Equilibrium forces per unit tension difference, F_p*/T and F_s*/T (eq. 4.12, 4.13).

    T = τ_p/R_p = W_T − W_L [N]; q = exp(μ α / sin β).  The active arc α carries
    the tension change; the rest of the wrap idles at the tight (primary) and
    slack (secondary) tension.  Driving primary.
    """
    c = np.cos(inp.beta) / (2 * inp.mu)
    qm1 = np.expm1(inp.mu * alpha / np.sin(inp.beta))   # q − 1, accurate as α → 0
    t2 = 2 * np.tan(inp.beta)
    fp = c + (1 + qm1) / qm1 * (inp.phi_p - alpha) / t2
    fs = c + 1 / qm1 * (inp.phi_s - alpha) / t2
    return fp, fs


@dataclass(frozen=True)
class CftKappa(_Base):
    """κ from the Clamping Force Theory: solve the active arc α for the given Ψ (eq. 4.12/4.13)."""

    name: str = "cft"
    source: str = "Clamping Force Theory (Eytelwein), eq. 4.10–4.13"
    validity: str = "0 < Ψ up to the slip limit of the critical pulley (α ≤ min(φ_p, φ_s))"

    def _solve(self, inp, psi, which):
        c = np.cos(inp.beta) / (2 * inp.mu)
        amax = np.minimum(inp.phi_p, inp.phi_s)
        psi = np.asarray(psi, dtype=float)
        shape = np.broadcast(inp.r, psi).shape

        def too_high(alpha):   # Ψ(α) is increasing in α on (0, φ_min]
            return c / cft_forces(inp, alpha)[0 if which == "p" else 1] >= psi

        alpha = bisect(too_high, np.full(shape, 1e-12), np.broadcast_to(amax, shape))
        fp, fs = cft_forces(inp, alpha)
        reach = c / (fp if which == "p" else fs)
        ok = (psi > 0) & (np.abs(reach - psi) <= 1e-9 * np.maximum(psi, 1e-12))
        return fp, fs, ok

    def kappa(self, inp, psi_s):
        fp, fs, ok = self._solve(inp, psi_s, "s")
        return np.where(ok, fp / fs, np.nan)

    def kappa_primary_clamped(self, inp, psi_p):
        fp, fs, ok = self._solve(inp, psi_p, "p")
        k = np.where(ok, fp / fs, np.nan)
        return k, np.asarray(psi_p) * k

    def in_range(self, inp, psi_s):
        return np.isfinite(self.kappa(inp, psi_s))

    @staticmethod
    def kappa0(inp):
        """No-load limit κ_0 = φ_p/φ_s [-] (Ψ → 0; independent of μ and β)."""
        return inp.phi_p / inp.phi_s


@dataclass(frozen=True)
class TableKappa(_Base):
    """Bilinear interpolation in a measured κ(r, Ψ_s) grid (figures 2.11, 4.7)."""

    ratio: tuple = ()
    psi: tuple = ()
    values: tuple = ()
    name: str = "table"
    source: str = "measured κ(r, Ψ_s) table from the spec, bilinear interpolation"

    @property
    def validity(self):
        return (f"r_ω {self.ratio[0]:g} … {self.ratio[-1]:g}, Ψ_s {self.psi[0]:g} … "
                f"{self.psi[-1]:g} (the table's grid)")

    def kappa(self, inp, psi_s):
        rg, pg, K = np.asarray(self.ratio), np.asarray(self.psi), np.asarray(self.values)
        r = np.clip(np.broadcast_to(inp.r, np.broadcast(inp.r, psi_s).shape), rg[0], rg[-1])
        p = np.clip(np.broadcast_to(psi_s, r.shape), pg[0], pg[-1])
        i = np.clip(np.searchsorted(rg, r, side="right") - 1, 0, len(rg) - 2)
        j = np.clip(np.searchsorted(pg, p, side="right") - 1, 0, len(pg) - 2)
        tr = (r - rg[i]) / (rg[i + 1] - rg[i])
        tp = (p - pg[j]) / (pg[j + 1] - pg[j])
        return ((1 - tr) * (1 - tp) * K[i, j] + tr * (1 - tp) * K[i + 1, j]
                + (1 - tr) * tp * K[i, j + 1] + tr * tp * K[i + 1, j + 1])

    def in_range(self, inp, psi_s):
        return ((inp.r >= self.ratio[0]) & (inp.r <= self.ratio[-1])
                & (psi_s >= self.psi[0]) & (psi_s <= self.psi[-1]))


def make_model(clamping) -> _Base:
    """The κ model named by ``clamping.kappa_model`` (a ClampingSpec)."""
    if clamping.kappa_model == "fit":
        f = clamping.kappa_fit
        return FitKappa(f.c_k, f.c_i, f.c_l, f.c_j, f.c_h)
    if clamping.kappa_model == "cft":
        return CftKappa()
    t = clamping.kappa_table
    return TableKappa(tuple(t.ratio), tuple(t.psi), tuple(tuple(row) for row in t.kappa))
