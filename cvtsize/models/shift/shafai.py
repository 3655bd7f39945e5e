"""Shafai's shift model, eq. 4.14:  ẋ_p = (F_p − F_p*)/b_s with F_p* = κ F_s, so
ṙ = (dr/dx_p)(F_p − κ F_s)/b_s.  b_s [N·s/m] is a damping constant; valid in micro-slip.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ...fields import Q
from . import REGISTRY
from ._base import ShiftModel


def kernel(b_s, F_p, F_s, kappa, dr_dxp):
    """ṙ = (dr/dx_p)(F_p − κ F_s)/b_s [1/s] (eq. 4.14)."""
    return dr_dxp * (F_p - kappa * F_s) / b_s


@REGISTRY.register
@dataclass(frozen=True)
class Shafai(ShiftModel):
    name = "shafai"
    label = "Shafai"
    equation = "eq. 4.14"
    basis = "ẋ_p = (F_p − κ F_s)/b_s"
    validity = "micro-slip; b_s identified"
    order = 1
    scvt_fields = {"shafai_damping": (Optional[Q("damping", "Shafai b_s: ẋ_p = (F_p − F_p*)/b_s",
                                                 gt=0)], None)}
    constant = "shafai_damping"

    b_s: float = 1.0

    @classmethod
    def from_scvt(cls, params, constant=None):
        return cls(params.shafai_damping if constant is None else constant)

    @classmethod
    def calibrated(cls, params, ide_rate, unit_rate):
        return unit_rate / ide_rate      # ṙ ∝ 1/b_s

    sim_id = 1

    def sim_coefficients(self, r, rate_scale=1.0):
        r = np.asarray(r, dtype=float)
        return np.stack([np.full_like(r, self.b_s / rate_scale), np.zeros_like(r), np.zeros_like(r)])

    def rate(self, s):
        return kernel(self.b_s, s.F_p, s.F_s, s.kappa, s.dr_dxp)

    def linear_gain(self, s):
        return s.dr_dxp / self.b_s
