"""Shafai's shift model, eq. 4.14:  ẋ_p = (F_p − F_p*)/b_s with F_p* = κ F_s, so
ṙ = (dr/dx_p)(F_p − κ F_s)/b_s.  b_s [N·s/m] is a damping constant; valid in micro-slip.
"""
from __future__ import annotations

from typing import Optional

from ...fields import Q
from . import REGISTRY
from ...records import dataclass
from ._base import ShiftModel, TimeDomain


def kernel(c, s):
    """ṙ = (dr/dx_p)(F_p − κ F_s)/b_s [1/s] (eq. 4.14); c[0] = b_s [N·s/m]."""
    return s.dr_dxp * (s.F_p - s.kappa * s.F_s) / c[0]


def gain(c, s):
    """G = (dr/dx_p)/b_s [1/(s·N)] of eq. 4.14 written ṙ = G (F_p − κ F_s)."""
    return s.dr_dxp / c[0]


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

    time_domain = TimeDomain(kernel, gain)

    def constants(self, r):
        return (self.b_s,)
