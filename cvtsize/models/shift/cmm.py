"""The CMM shift model, eq. 4.16/4.17:  ṙ = ω_p Δ(F_s) σ_CMM ln(F_p/(κ F_s)),
Δ = (1 + 0.02 (F_s − 20)) · 10⁻³ with F_s in kN as printed.  Covers micro- and macro-slip.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ...fields import Q
from . import REGISTRY
from ._base import ShiftModel


def kernel(w_p, sigma, F_p, F_s, kappa):
    """ṙ = ω_p Δ(F_s) σ ln(F_p/(κ F_s)) [1/s], Δ = (1 + 0.02 (F_s/kN − 20)) 1e-3 (eq. 4.16/4.17)."""
    delta = (1 + 0.02 * (F_s / 1e3 - 20)) * 1e-3
    return w_p * delta * sigma * np.log(F_p / (kappa * F_s))


@REGISTRY.register
@dataclass(frozen=True)
class Cmm(ShiftModel):
    name = "cmm"
    label = "CMM"
    equation = "eq. 4.16/4.17"
    basis = "ṙ = ω_p Δ(F_s) σ ln(F_p/(κ F_s))"
    validity = "micro- and macro-slip"
    order = 2
    scvt_fields = {"sigma_cmm": (Optional[Q("dimensionless", "CMM constant σ_CMM", gt=0)], None)}
    constant = "sigma_cmm"

    sigma: float = 1.0

    @classmethod
    def from_scvt(cls, params, constant=None):
        return cls(params.sigma_cmm if constant is None else constant)

    sim_id = 2

    def sim_coefficients(self, r, rate_scale=1.0):
        r = np.asarray(r, dtype=float)
        return np.stack([np.full_like(r, rate_scale * self.sigma), np.zeros_like(r), np.zeros_like(r)])

    def rate(self, s):
        return kernel(s.w_p, self.sigma, s.F_p, s.F_s, s.kappa)
