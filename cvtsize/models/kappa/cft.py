"""κ from the Clamping Force Theory (Eytelwein; eq. 4.10–4.13).

Tension grows as W(θ) = W_0 exp(μθ/sin β) over an active arc α (equal on both pulleys);
the rest of the wrap idles at constant tension.  With q = exp(μα/sin β) and
T = τ_p/R_p = W_T − W_L, driving primary:

    F_p*/T = cos β/(2μ) + q/(q − 1) · (φ_p − α)/(2 tan β)
    F_s*/T = cos β/(2μ) + 1/(q − 1) · (φ_s − α)/(2 tan β)

Given Ψ on the critical pulley, α ∈ (0, min(φ_p, φ_s)] is solved for.  Limits: Ψ → 0
gives κ_0 = φ_p/φ_s (independent of μ and β, 1 at r = 1); at the slip limit Ψ = 1,
α = φ_min and κ(1, 1) = 1.  A physical model: valid for 0 < Ψ up to the slip limit.
"""
from __future__ import annotations

import numpy as np

from .. import FittedOn
from ...physics.geometry import bisect
from . import REGISTRY
from ...records import dataclass
from ._base import KappaInputs, KappaModel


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


@REGISTRY.register
@dataclass(frozen=True)
class CftKappa(KappaModel):
    """κ from the Clamping Force Theory: solve the active arc α for the given Ψ (eq. 4.12/4.13)."""

    name = "cft"
    order = 1
    source: str = "Clamping Force Theory (Eytelwein), eq. 4.10–4.13"
    validity: str = "0 < Ψ up to the slip limit of the critical pulley (α ≤ min(φ_p, φ_s))"
    fitted_on: FittedOn = FittedOn("Clamping Force Theory (Eytelwein), eq. 4.10–4.13: a "
                                   "physical model, no fitted constants")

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
