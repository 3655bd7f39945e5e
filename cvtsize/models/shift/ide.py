"""Ide's shift model, eq. 2.14:  ṙ = ω_p σ_Ide(r) (F_p − κ F_s).

σ_Ide [1/(rad·N)] is a function of the ratio: piecewise linear c_m r + c_n (table 2.1's form)
or a table; a series-CVT variator gives one constant.  Valid in micro-slip (no gross slip);
a non-positive σ is not physical (table 2.1's first segment is ≤ 0 below r ≈ 0.474).
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from typing import Optional

from .. import FittedOn
from ...section import Field

from ...fields import FittedOnSpec, Q, Section
from . import REGISTRY
from ...records import dataclass
from ._base import Partials, ShiftModel, TimeDomain


def kernel(c, s):
    """ṙ = ω_p σ (F_p − κ F_s) [1/s] (eq. 2.14); c[0] = σ_Ide(r) [1/(rad·N)]."""
    return s.w_p * c[0] * (s.F_p - s.kappa * s.F_s)


def gain(c, s):
    """G = ω_p σ [1/(s·N)] of eq. 2.14 written ṙ = G (F_p − κ F_s)."""
    return s.w_p * c[0]


def _increasing(xs) -> bool:
    return all(b > a for a, b in zip(xs, xs[1:]))


# σ_Ide's usual magnitude: table 2.1's constants are all within 2e-6 1/(rad·N).
_SIGMA_USUAL = (-1e-4, 1e-4)
_SIGMA_SOURCE = "table 2.1 (CS-PTO chain): |c_m|, |c_n| ≤ 2e-6 1/(rad·N); 50× that"


class SigmaIdeSpec(Section):
    """σ_Ide(r) of the Ide shift model ṙ = ω_p σ (F_p − κ F_s) (eq. 2.14, table 2.1).

    ``piecewise``: σ = c_m r + c_n on the segments split at ``breaks`` (n breaks,
    n + 1 segments, UD … OD); ``table``: linear interpolation in (ratio, sigma).
    """

    kind: Literal["piecewise", "table"] = "piecewise"
    breaks: list[Q("dimensionless", "Ratios r_ω where the segments meet (increasing)",
                   gt=0)] = Field([], max_length=200)
    c_m: list[Q("shift_constant", "Slope c_m of each segment", usual=_SIGMA_USUAL,
                 source=_SIGMA_SOURCE)] = Field([], max_length=200)
    c_n: list[Q("shift_constant", "Offset c_n of each segment", usual=_SIGMA_USUAL,
                 source=_SIGMA_SOURCE)] = Field([], max_length=200)
    ratio: list[Q("dimensionless", "Table ratios (increasing)", gt=0)] = Field([], max_length=200)
    sigma: list[Q("shift_constant", "σ_Ide at each table ratio", usual=_SIGMA_USUAL,
                  source=_SIGMA_SOURCE)] = Field([], max_length=200)
    fitted_on: Optional[FittedOnSpec] = None   # omit: unknown (a model-validity warning)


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

    @classmethod
    def constant(cls, sigma: float) -> "SigmaIde":
        return cls("piecewise", (), (0.0,), (sigma,))

    @classmethod
    def from_spec(cls, s: SigmaIdeSpec) -> "SigmaIde":
        if s.kind == "piecewise":
            return cls("piecewise", tuple(s.breaks), tuple(s.c_m), tuple(s.c_n))
        return cls("table", ratio=tuple(s.ratio), sigma=tuple(s.sigma))

    @property
    def description(self) -> str:
        if self.kind == "piecewise":
            return (f"piecewise linear σ = c_m r + c_n, {len(self.c_m)} segments "
                    "(table 2.1 form)")
        return f"table of {len(self.ratio)} points, linear interpolation"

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


@REGISTRY.register
@dataclass(frozen=True)
class Ide(ShiftModel):
    name = "ide"
    label = "Ide"
    equation = "eq. 2.14"
    basis = "ṙ = ω_p σ (F_p − κ F_s)"
    validity = "micro-slip; σ identified per variator"
    order = 0
    scvt_fields = {"sigma_ide": (Q("shift_constant", "Ide constant σ_Ide (eq. 2.14)", gt=0), ...)}
    constant = None               # given: the reference the others are identified from
    section = "sigma_ide"
    Params = SigmaIdeSpec

    sigma: SigmaIde = SigmaIde.constant(0.0)
    fitted_on: FittedOn = FittedOn("")           # "" : not declared

    @classmethod
    def from_scvt(cls, params, constant=None):
        return cls(SigmaIde.constant(params.sigma_ide))

    @classmethod
    def from_control(cls, params: SigmaIdeSpec):
        fitted = params.fitted_on.as_fitted_on() if params.fitted_on else FittedOn("")
        return cls(SigmaIde.from_spec(params), fitted)

    @classmethod
    def check_params(cls, s: SigmaIdeSpec):
        out = []
        if s.kind == "piecewise":
            n = len(s.breaks) + 1
            if not s.c_m or len(s.c_m) != n or len(s.c_n) != n:
                out.append((("c_m",), f"piecewise σ needs {n} c_m and {n} c_n values "
                                      f"({len(s.breaks)} breaks → {n} segments)"))
            if not _increasing(s.breaks):
                out.append((("breaks",), "must be strictly increasing"))
            if s.ratio or s.sigma:
                out.append((("ratio",), "'ratio'/'sigma' are for kind 'table'"))
            return out
        if len(s.ratio) < 2 or len(s.ratio) != len(s.sigma):
            out.append((("sigma",), "a σ table needs ≥ 2 ratios and one sigma per ratio"))
        elif not _increasing(s.ratio):
            out.append((("ratio",), "must be strictly increasing"))
        if s.breaks or s.c_m or s.c_n:
            out.append((("breaks",), "'breaks'/'c_m'/'c_n' are for kind 'piecewise'"))
        return out

    @property
    def description(self):
        return self.sigma.description

    def shift_constant(self, r):
        return self.sigma.value(r)

    def not_physical(self, r):
        return self.sigma.value(r) <= 0

    def not_physical_reason(self, r):
        return f"σ_Ide = {float(self.sigma.value(r)):.3g} 1/(rad·N) ≤ 0"

    def sign_changes(self, lo, hi):
        return self.sigma.zero_crossings(lo, hi)

    time_domain = TimeDomain(kernel, gain)

    def constants(self, r):
        return (self.sigma.value(r),)

    def partials(self, s):
        sig, dsig = self.sigma.value(s.r), self.sigma.slope(s.r)
        D = s.F_p - s.kappa * s.F_s
        g = s.w_p * sig
        zero = np.zeros_like(D)
        return Partials(g, -g * s.kappa, -g * s.F_s, s.w_p * dsig * D, sig * D, zero)
