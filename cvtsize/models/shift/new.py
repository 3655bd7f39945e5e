"""The thesis's new shift model, eq. 4.20:
ṙ = σ_n r (c_ω + ω_min + c_p F_def)(F_p − κ F_s), ω_min = min(ω_p, ω_s), F_def the force on
the slower side.  Fitted to unloaded LAS data (section 4.4): c_ω = 50 rad/s, c_p = 0.
"""
from __future__ import annotations

from typing import Optional

from ...fields import Q
from . import REGISTRY
from ...records import dataclass
from ._base import ShiftModel, TimeDomain


def kernel(c, s):
    """ṙ [1/s] of eq. 4.20; c = (σ_n [1/(rad·N)], c_ω [rad/s], c_p [rad/s per N])."""
    p = 1.0 * (s.w_p <= s.w_s)          # 1 where the primary is the slower pulley (no branches:
    w_min = p * s.w_p + (1 - p) * s.w_s  # numpy arrays here, compiled scalars in the simulation)
    F_def = p * s.F_p + (1 - p) * s.F_s
    return c[0] * s.r * (c[1] + w_min + c[2] * F_def) * (s.F_p - s.kappa * s.F_s)


@REGISTRY.register
@dataclass(frozen=True)
class New(ShiftModel):
    name = "new"
    label = "new"
    equation = "eq. 4.20"
    basis = "ṙ = σ_n r (c_ω + ω_min + c_p F_def)(F_p − κ F_s)"
    validity = "fitted to unloaded LAS data (section 4.4); not validated loaded"
    order = 3
    scvt_fields = {
        "sigma_new": (Optional[Q("shift_constant", "σ_n of eq. 4.20", gt=0)], None),
        "c_omega": (Q("angular_speed", "c_ω of eq. 4.20 (the thesis's fit: 50 rad/s)", ge=0), 50.0),
        "c_p": (Q("compliance_rate", "c_p of eq. 4.20 (per N of F_def; the thesis's fit: 0)",
                  ge=0), 0.0),
    }
    constant = "sigma_new"

    sigma: float = 1.0
    c_w: float = 50.0
    c_p: float = 0.0

    @classmethod
    def from_scvt(cls, params, constant=None):
        return cls(params.sigma_new if constant is None else constant, params.c_omega, params.c_p)

    time_domain = TimeDomain(kernel)

    def constants(self, r):
        return (self.sigma, self.c_w, self.c_p)
