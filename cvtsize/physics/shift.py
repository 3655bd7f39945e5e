"""Shift dynamics: the Ide model and the generator-speed loop it gives (eq. 2.14, 2.17–2.22, A.1–A.2).

Units: speeds [rad/s], accelerations [rad/s²], forces [N], torques [N·m], radii [m].

Classes / functions
-------------------
SigmaIde                 σ_Ide(r) [1/(rad·N)]: piecewise linear c_m r + c_n (table 2.1) or a table
ide_rate(w_p, sigma, F_p, F_s, kappa)      ṙ = ω_p σ (F_p − κ F_s) [1/s]          eq. 2.14
SpeedLoop                the generator-speed function g of eq. 2.17/A.11 under the clamping
                         strategy of appendix A.1, with exact geometry and any κ model:
  .g(x, arr)             ω̇_g [rad/s²] at x = (ω_g, ω_e, ω̇_e, F_σ, τ_s)
  .steady_force(...)     F_σ that makes ω̇_g = 0 (A.25/A.26)
  .jacobian(x, arr)      M1 … M5 of eq. 2.19 in closed form (own derivation, below)

Arrangements (appendix A.1):  ``up``  (ṙ > 0): F_s = F_κ, F_p = F_σ, D = F_σ − κ F_κ;
``down`` (ṙ < 0): F_p = F_κ, F_s = F_σ, D = F_κ − κ F_σ.  F_κ = cos β (τ_s + c_s τ_max)/(2μR_s)
(eq. 2.27).  κ = κ(r, Ψ_s) with Ψ_s = F_min/F_s on the secondary, F_min = τ_s cos β/(2μR_s)
(eq. 2.5): up-shifting Ψ_s = τ_s/(τ_s + c_s τ_max) (A.17); down-shifting Ψ_s = F_min/F_σ,
so κ then depends on F_σ (the thesis's A.26 keeps A.17's Ψ there — an approximation).

g = ω̇_e ω_g/ω_e + K ω_e² σ(r) D,  K = r_bi² r_bf,  r = ω_g/(r_bi r_bf ω_e)   (eq. 2.17)

Closed-form partials (r_g = ∂r/∂ω_g = r/ω_g, r_e = ∂r/∂ω_e = −r/ω_e, R_s' = dR_s/dr):
    M1 = ω̇_e/ω_e + K ω_e² (σ' D + σ D_r) r_g
    M2 = −ω̇_e ω_g/ω_e² + 2 K ω_e σ D + K ω_e² (σ' D + σ D_r) r_e
    M3 = ω_g/ω_e                                                         (A.32)
    M4 = K ω_e² σ D_F,        M5 = K ω_e² σ D_τ
with ∂F_κ/∂r = −F_κ R_s'/R_s, ∂F_κ/∂τ_s = cos β/(2μR_s) and
    up:   D_r = −κ_r F_κ − κ ∂F_κ/∂r,  D_F = 1,  D_τ = −κ_Ψ Ψ_τ F_κ − κ ∂F_κ/∂τ_s,
          Ψ_τ = c_s τ_max/(τ_s + c_s τ_max)²
    down: D_r = ∂F_κ/∂r − (κ_r + κ_Ψ Ψ_r) F_σ,  D_F = −(κ − κ_Ψ Ψ),
          D_τ = ∂F_κ/∂τ_s − κ_Ψ Ψ_τ F_σ,  Ψ_r = −Ψ R_s'/R_s,  Ψ_τ = Ψ/τ_s.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .geometry import bisect


@dataclass(frozen=True)
class SigmaIde:
    """σ_Ide(r) [1/(rad·N)].  ``piecewise``: σ = c_m r + c_n on segments split at ``breaks``
    (table 2.1); ``table``: linear interpolation in (ratio, sigma), constant outside."""

    kind: str
    breaks: tuple = ()
    c_m: tuple = ()
    c_n: tuple = ()
    ratio: tuple = ()
    sigma: tuple = ()

    def _segment(self, r):
        return np.searchsorted(np.asarray(self.breaks), r, side="right")

    def value(self, r):
        r = np.asarray(r, dtype=float)
        if self.kind == "piecewise":
            i = self._segment(r)
            return np.asarray(self.c_m)[i] * r + np.asarray(self.c_n)[i]
        return np.interp(r, self.ratio, self.sigma)

    def slope(self, r):
        """dσ/dr [1/(rad·N)] (one-sided at a break or table node: the segment to the right)."""
        r = np.asarray(r, dtype=float)
        if self.kind == "piecewise":
            return np.asarray(self.c_m)[self._segment(r)]
        x, y = np.asarray(self.ratio), np.asarray(self.sigma)
        j = np.clip(np.searchsorted(x, r, side="right") - 1, 0, len(x) - 2)
        inside = (r >= x[0]) & (r <= x[-1])
        return np.where(inside, (y[j + 1] - y[j]) / (x[j + 1] - x[j]), 0.0)

    def zero_crossings(self, lo: float, hi: float) -> list[float]:
        """Ratios in [lo, hi] where σ changes sign or touches zero (for the validity report)."""
        r = np.linspace(lo, hi, 20001)
        s = self.value(r)
        idx = np.nonzero(np.diff(np.sign(s)) != 0)[0]
        return [float(r[i] - s[i] * (r[i + 1] - r[i]) / (s[i + 1] - s[i])) for i in idx]


def ide_rate(w_p, sigma, F_p, F_s, kappa):
    """Ide shift model ṙ = ω_p σ (F_p − κ F_s) [1/s] (eq. 2.14)."""
    return np.asarray(w_p) * sigma * (np.asarray(F_p) - kappa * np.asarray(F_s))


@dataclass(frozen=True)
class SpeedLoop:
    """The generator-speed function g and its linearization (module docstring).

    ``radius(r)`` → (R_s [m], dR_s/dr [m]) at constant belt length;
    ``kappa(r, psi)`` → (κ, ∂κ/∂r, ∂κ/∂Ψ_s), all [-].
    """

    r_bi: float
    r_bf: float
    beta: float
    mu: float
    c_s: float
    tau_max: float
    sigma: SigmaIde
    radius: Callable
    kappa: Callable

    @property
    def K(self) -> float:
        return self.r_bi ** 2 * self.r_bf

    def ratio(self, w_g, w_e):
        return np.asarray(w_g) / (self.r_bi * self.r_bf * np.asarray(w_e))

    def _parts(self, w_g, w_e, F_sigma, tau_s, arr):
        r = self.ratio(w_g, w_e)
        Rs, dRs = self.radius(r)
        cb = np.cos(self.beta) / (2 * self.mu)
        F_k = cb * (tau_s + self.c_s * self.tau_max) / Rs
        F_min = cb * tau_s / Rs
        if arr == "up":
            psi = tau_s / (tau_s + self.c_s * self.tau_max) * np.ones_like(r)
        else:
            psi = F_min / F_sigma
        k, k_r, k_psi = self.kappa(r, psi)
        D = (F_sigma - k * F_k) if arr == "up" else (F_k - k * F_sigma)
        return dict(r=r, Rs=Rs, dRs=dRs, F_k=F_k, F_min=F_min, psi=psi, k=k, k_r=k_r,
                    k_psi=k_psi, D=D, cb=cb)

    def g(self, w_g, w_e, dw_e, F_sigma, tau_s, arr):
        """ω̇_g [rad/s²] (eq. 2.17 / A.11)."""
        p = self._parts(w_g, w_e, F_sigma, tau_s, arr)
        return dw_e * w_g / w_e + self.K * w_e ** 2 * self.sigma.value(p["r"]) * p["D"]

    def steady_force(self, w_g, w_e, dw_e, tau_s, arr):
        """F_σ [N] with ω̇_g = 0 (A.25 up; down solved for κ(Ψ_s(F_σ)) F_σ, bisection).

        NaN where no positive force holds the point (σ ≤ 0, or the demand needs F_σ ≤ 0).
        """
        w_g, w_e, dw_e, tau_s = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                      for v in (w_g, w_e, dw_e, tau_s)))
        r = self.ratio(w_g, w_e)
        sig = self.sigma.value(r)
        with np.errstate(divide="ignore", invalid="ignore"):
            D_star = np.where(sig > 0, -dw_e * w_g / w_e / (self.K * w_e ** 2 * sig), np.nan)
        base = self._parts(w_g, w_e, np.ones_like(r), tau_s, "up")
        if arr == "up":
            F = base["k"] * base["F_k"] + D_star
        else:
            target = base["F_k"] - D_star       # κ(r, F_min/F) F = F_k − D*
            F_min = base["F_min"]

            ok = np.isfinite(target) & (target > 0)
            tgt = np.where(ok, target, 1.0)
            F = tgt / self.kappa(r, np.minimum(F_min / tgt, 1.0))[0]
            for _ in range(50):   # Newton: d(κF)/dF = κ − κ_Ψ Ψ (> 0 for the maps used)
                k, _, k_psi = self.kappa(r, F_min / F)
                step = (k * F - tgt) / (k - k_psi * F_min / F)
                F = np.maximum(F - step, 0.5 * F)
                if np.all(np.abs(step) <= 1e-13 * F):
                    break
            res = np.abs(self.kappa(r, F_min / F)[0] * F - tgt)
            slow = ok & ~(res <= 1e-9 * tgt)
            if np.any(slow):   # no Newton convergence: bisection on κ(Ψ(F)) F = target

                def too_high(F):
                    return self.kappa(r, F_min / F)[0] * F >= tgt

                hi = 10 * tgt + 10 * F_min + 1.0
                F = np.where(slow, bisect(too_high, np.full(r.shape, 1e-9), hi, iters=100), F)
            F = np.where(ok, F, np.nan)
        return np.where(F > 0, F, np.nan)

    def jacobian(self, w_g, w_e, dw_e, F_sigma, tau_s, arr):
        """(M1, M2, M3, M4, M5) of eq. 2.19 at the point, closed form (module docstring).

        Units: M1, M2 [1/s]; M3 [-]; M4 [rad/s² per N]; M5 [rad/s² per N·m].
        """
        p = self._parts(w_g, w_e, F_sigma, tau_s, arr)
        r, Rs, dRs, F_k, k, k_r, k_psi, psi, D = (p[n] for n in (
            "r", "Rs", "dRs", "F_k", "k", "k_r", "k_psi", "psi", "D"))
        Fk_r = -F_k * dRs / Rs
        Fk_tau = p["cb"] / Rs
        if arr == "up":
            D_r = -k_r * F_k - k * Fk_r
            D_F = np.ones_like(r)
            psi_tau = self.c_s * self.tau_max / (tau_s + self.c_s * self.tau_max) ** 2
            D_tau = -k_psi * psi_tau * F_k - k * Fk_tau
        else:
            psi_r = -psi * dRs / Rs
            D_r = Fk_r - (k_r + k_psi * psi_r) * F_sigma
            D_F = -(k - k_psi * psi)
            psi_tau = p["cb"] / (Rs * F_sigma)
            D_tau = Fk_tau - k_psi * psi_tau * F_sigma
        sig, dsig = self.sigma.value(r), self.sigma.slope(r)
        Kw2 = self.K * w_e ** 2
        inner = Kw2 * (dsig * D + sig * D_r)
        M1 = dw_e / w_e + inner * r / w_g
        M2 = -dw_e * w_g / w_e ** 2 + 2 * self.K * w_e * sig * D - inner * r / w_e
        M3 = w_g / w_e * np.ones_like(r)
        M4 = Kw2 * sig * D_F
        M5 = Kw2 * sig * D_tau
        return M1, M2, M3, M4, M5
