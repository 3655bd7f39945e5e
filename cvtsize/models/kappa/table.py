"""κ from a measured κ(r, Ψ_s) grid (figures 2.11, 4.7), bilinear interpolation.

Valid inside the grid; outside it the table's edge values are used and the run flags it.
"""
from __future__ import annotations

import numpy as np
from typing import Literal, Optional

from ...section import Field

from .. import FittedOn
from ...fields import Q, Section
from . import REGISTRY
from ...records import dataclass
from ._base import KappaModel


class KappaTable(Section):
    """Measured κ(r, Ψ_s) on a grid: kappa[i][j] at ratio[i], psi[j]."""

    ratio: list[Q("dimensionless", "Ratio r_ω grid", gt=0)] = Field(min_length=2, max_length=500)
    psi: list[Q("dimensionless", "Normalized torque Ψ_s grid", gt=0, le=1)] = Field(
        min_length=2, max_length=500)
    kappa: list[list[Q("dimensionless", "κ values", gt=0,
                        why="κ = F_p/F_s ≤ 0 is a pulley force ≤ 0, which cannot clamp the belt",
                        usual=(0.2, 5.0), source="measured κ of fig. 2.11 and 4.7: about "
                        "0.8 … 2")]] = Field(min_length=2, max_length=500)
    variator_type: Optional[Literal["chain", "pushbelt"]] = Field(
        None, description="The variator type the table was measured on (omit: unknown)")
    source: str = Field("measured κ(r, Ψ_s) table of the spec",
                        description="Where the table comes from")


@REGISTRY.register
@dataclass(frozen=True)
class TableKappa(KappaModel):
    """Bilinear interpolation in a measured κ(r, Ψ_s) grid (figures 2.11, 4.7)."""

    name = "table"
    section = "kappa_table"
    Params = KappaTable
    params_required = True
    order = 2

    ratio: tuple = ()
    psi: tuple = ()
    values: tuple = ()
    variator_type: str | None = None
    table_source: str = "measured κ(r, Ψ_s) table of the spec"
    source: str = "measured κ(r, Ψ_s) table from the spec, bilinear interpolation"

    @classmethod
    def from_spec(cls, t):
        return cls(tuple(t.ratio), tuple(t.psi), tuple(tuple(row) for row in t.kappa),
                   t.variator_type, t.source)

    @classmethod
    def check_params(cls, t):
        out = []
        if any(b <= a for a, b in zip(t.ratio, t.ratio[1:])):
            out.append((("ratio",), "must be strictly increasing"))
        if any(b <= a for a, b in zip(t.psi, t.psi[1:])):
            out.append((("psi",), "must be strictly increasing"))
        if len(t.kappa) != len(t.ratio) or any(len(row) != len(t.psi) for row in t.kappa):
            out.append((("kappa",), f"must be {len(t.ratio)} rows (one per ratio) of "
                                    f"{len(t.psi)} values (one per psi)"))
        return out

    @property
    def validity(self):
        return (f"r_ω {self.ratio[0]:g} … {self.ratio[-1]:g}, Ψ_s {self.psi[0]:g} … "
                f"{self.psi[-1]:g} (the table's grid)")

    @property
    def fitted_on(self):
        return FittedOn(self.table_source, self.variator_type,
                        (self.ratio[0], self.ratio[-1]), (self.psi[0], self.psi[-1]))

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
