"""The CMM shift model, eq. 4.16/4.17:  ṙ = ω_p Δ(F_s) σ_CMM ln(F_p/(κ F_s)),
Δ = (1 + 0.02 (F_s − 20)) · 10⁻³ with F_s in kN as printed.  Covers micro- and macro-slip.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ...fields import Q
from . import REGISTRY
from ...records import dataclass
from ._base import ShiftModel, TimeDomain


def kernel(c, s):
    """ṙ = ω_p Δ(F_s) σ ln(F_p/(κ F_s)) [1/s], Δ = (1 + 0.02 (F_s/kN − 20)) 1e-3 (eq. 4.16/4.17);
    c[0] = σ_CMM [-]."""
    delta = (1 + 0.02 * (s.F_s / 1e3 - 20)) * 1e-3
    return s.w_p * delta * c[0] * np.log(s.F_p / (s.kappa * s.F_s))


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

    time_domain = TimeDomain(kernel)

    def constants(self, r):
        return (self.sigma,)
