"""κ fit of the CS-PTO chain variator, eq. A.16/A.18 (the constants printed in eq. 2.15
are mislabelled: they would raise a negative number to a fractional power; A.18's set
matches fig. 2.11).

    κ ≈ c_k ((r − 1)/(r + 1))^c_i + c_l Ψ_s^c_j + c_h

Valid where it was measured: r_ω 0.5 … 2, Ψ_s 0.2 … 0.5 (fig. 2.11), on a chain variator.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import FittedOn
from typing import Optional

from ...fields import FittedOnSpec, Section
from . import REGISTRY
from ._base import KappaModel


class KappaFit(Section):
    """Constants of the fitted thrust-ratio map, eq. A.18 (defaults: the thesis's)."""

    c_k: float = 0.45
    c_i: float = 1.0
    c_l: float = 0.38
    c_j: float = 0.73
    c_h: float = 1.2
    fitted_on: Optional[FittedOnSpec] = None   # omit: A.18's (a chain, r 0.5 … 2, Ψ_s 0.2 … 0.5)


A18 = FittedOn("eq. A.18, fitted to fig. 2.11's measurements of the CS-PTO's chain variator "
               "(PIV RHVF 143)", "chain", (0.5, 2.0), (0.2, 0.5))


@REGISTRY.register
@dataclass(frozen=True)
class FitKappa(KappaModel):
    """κ ≈ c_k ((r−1)/(r+1))^c_i + c_l Ψ_s^c_j + c_h (eq. A.18).

    For a non-integer c_i the first term is taken as an odd power
    (sign(x)|x|^c_i) so that r < 1 stays defined; with the thesis's c_i = 1 the
    two readings coincide.
    """

    name = "fit"
    section = "kappa_fit"
    Params = KappaFit
    order = 0

    c_k: float = 0.45
    c_i: float = 1.0
    c_l: float = 0.38
    c_j: float = 0.73
    c_h: float = 1.2
    source: str = "fitted map of the CS-PTO chain variator, eq. A.18 (fig. 2.11)"
    fitted_on: FittedOn = A18

    @classmethod
    def from_spec(cls, params):
        fitted = params.fitted_on.as_fitted_on() if params.fitted_on else A18
        return cls(params.c_k, params.c_i, params.c_l, params.c_j, params.c_h,
                   fitted_on=fitted)

    @property
    def validity(self):
        f = self.fitted_on
        r = f"r_ω {f.ratio[0]:g} … {f.ratio[1]:g}" if f.ratio else "any r_ω"
        psi = f"Ψ_s {f.psi[0]:g} … {f.psi[1]:g}" if f.psi else "any Ψ_s"
        return f"{r}, {psi} ({f.source})"

    @property
    def r_range(self):
        return self.fitted_on.ratio

    @property
    def psi_range(self):
        return self.fitted_on.psi

    def kappa(self, inp, psi_s):
        x = (inp.r - 1.0) / (inp.r + 1.0)
        first = np.sign(x) * np.abs(x) ** self.c_i
        return self.c_k * first + self.c_l * np.abs(psi_s) ** self.c_j + self.c_h

    def in_range(self, inp, psi_s):
        r0, r1 = self.r_range or (0.0, np.inf)
        p0, p1 = self.psi_range or (0.0, np.inf)
        return (inp.r >= r0) & (inp.r <= r1) & (psi_s >= p0) & (psi_s <= p1)

    def derivatives(self, inp, psi_s):
        """(κ, ∂κ/∂r, ∂κ/∂Ψ_s) in closed form: d/dr of ((r−1)/(r+1)) is 2/(r+1)²."""
        r = np.asarray(inp.r, float)
        x = (r - 1) / (r + 1)
        k = self.kappa(inp, psi_s)
        k_r = self.c_k * self.c_i * np.abs(x) ** (self.c_i - 1) * 2 / (r + 1) ** 2
        k_psi = self.c_l * self.c_j * np.abs(psi_s) ** (self.c_j - 1)
        return k, k_r, k_psi
