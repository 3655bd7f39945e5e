"""Stage 2 — variator geometry: radii, wrap angles and sheave travel (eq. 2.2–2.4, 3.7).

Radii are solved from the belt-length constraint at every ratio (no fit), on a
grid from UD to OD and at each engine band of the kinematics stage.

Checks: geometry.length_conserved (the root finder's residual on eq. 2.2).
"""
from __future__ import annotations

from dataclasses import field

import numpy as np

from ..models.kappa import KappaInputs
from ..physics import geometry as geo
from ..records import dataclass
from ..results import NOJSON, StageOutput, StageResult, quantity
from .build import Verdict, bands, column, grid_max, one
from .kinematics import KinematicsResult

NAME = "geometry"

TITLE = "Variator geometry (eq. 2.2–2.4, 3.7)"

GRID_POINTS = 41


@dataclass
class GeometryRow:
    label: str
    ratio: float = quantity("-")
    radius_primary: float = quantity("mm")
    radius_secondary: float = quantity("mm")
    wrap_primary: float = quantity("deg")
    wrap_secondary: float = quantity("deg")
    travel_primary: float = quantity("mm", "primary sheave travel from UD")
    travel_secondary: float = quantity("mm", "secondary sheave travel from OD")


@dataclass
class GeometryGrid:
    ratio: np.ndarray = quantity("-")
    radius_primary: np.ndarray = quantity("mm")
    radius_secondary: np.ndarray = quantity("mm")
    wrap_primary: np.ndarray = quantity("deg")
    wrap_secondary: np.ndarray = quantity("deg")
    travel_primary: np.ndarray = quantity("mm")
    travel_secondary: np.ndarray = quantity("mm")
    dradius_primary_dratio: np.ndarray = quantity("mm", "dR_p/dr at constant belt length")
    dradius_secondary_dratio: np.ndarray = quantity("mm", "dR_s/dr at constant belt length")


@dataclass
class GeometryResult(StageResult):
    belt_length_source: str
    rows: list[GeometryRow]           # UD, the served bands, OD
    grid: GeometryGrid                # UD … OD
    centre_distance: float = quantity("mm")
    belt_length: float = quantity("mm")
    half_sheave_angle: float = quantity("deg")
    radius_min: float = quantity("mm")
    radius_max: float = quantity("mm")
    ud: float = quantity("-")
    od: float = quantity("-")
    stroke_primary: float = quantity("mm")
    stroke_secondary: float = quantity("mm")
    length_residual_max: float = quantity("mm", "largest |L(R_p, R_s) − L| over all solved points")
    solved: "Solved" = field(default=None, metadata=NOJSON)   # the solver, for later stages


class Solved:
    """Geometry solved at arbitrary ratios, referenced to the variator's UD/OD.

    Built from the spec's variator and the kinematics result (belt length, UD, OD),
    so the limits are found once.
    """

    def __init__(self, spec, kin):
        v = spec.variator
        self.a, self.beta = v.centre_distance, v.half_sheave_angle
        self.L, self.L_src, self.ud, self.od = kin.belt_length, kin.belt_length_source, kin.ud, kin.od
        self.Rp_ud, self.Rs_ud = geo.radii_at_ratio(self.a, self.L, self.ud)
        self.Rp_od, self.Rs_od = geo.radii_at_ratio(self.a, self.L, self.od)

    def at(self, r, radii=None):
        """dict of SI arrays at geometric ratios r (``radii``: their (R_p, R_s) if solved)."""
        Rp, Rs = geo.radii_at_ratio(self.a, self.L, r) if radii is None else radii
        _, php, phs = geo.wrap_angles(self.a, Rp, Rs)
        dp, ds = geo.radius_derivatives(self.a, Rp, Rs)
        return dict(ratio=np.asarray(r, dtype=float), radius_primary=Rp, radius_secondary=Rs,
                    wrap_primary=php, wrap_secondary=phs,
                    travel_primary=geo.axial_travel(Rp, self.Rp_ud, self.beta),
                    travel_secondary=geo.axial_travel(Rs, self.Rs_od, self.beta),
                    dradius_primary_dratio=dp, dradius_secondary_dratio=ds,
                    residual=np.abs(geo.belt_length(self.a, Rp, Rs) - self.L))

    def kappa_inputs(self, r, mu: float, radii=None) -> KappaInputs:
        """What a κ model reads at ratios r: wrap angles and their slopes along the belt-length
        constraint, dφ_p/dr = −dφ_s/dr = 2 (dR_p/dr − dR_s/dr)/(a cos φ) (eq. 2.3, 2.4).
        ``radii``: (R_p, R_s) [m] already solved at r (``at(r)``), else solved here."""
        r = np.asarray(r, dtype=float)
        Rp, Rs = geo.radii_at_ratio(self.a, self.L, r) if radii is None else radii
        phi, php, phs = geo.wrap_angles(self.a, Rp, Rs)
        dp, ds = geo.radius_derivatives(self.a, Rp, Rs)
        dphi = 2 * (dp - ds) / (self.a * np.cos(phi))
        return KappaInputs(r, php, phs, mu, self.beta, dphi, -dphi)


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult


def ratio_grid(lo, hi, n=GRID_POINTS):
    """n ratios spaced geometrically from lo to hi [-]: (n,) for one design, (N, n) over a
    batch (lo, hi floats or (N, 1))."""
    if np.ndim(lo) == 0 and np.ndim(hi) == 0:
        return np.geomspace(lo, hi, n)
    lo, hi = np.broadcast_arrays(lo, hi)
    return np.geomspace(lo[:, 0], hi[:, 0], n, axis=-1)


def solve(spec, kin) -> GeometryResult:
    """The stage's numbers for one design or a batch (stages/build.py: over designs)."""
    v = spec.variator
    g = Solved(spec, kin)
    grid = g.at(ratio_grid(g.ud, g.od))
    served = [b for b in kin.bands if b.served]
    at_rows = g.at(bands([g.ud] + [b.ratio for b in served] + [g.od]))
    labels = ["UD"] + [b.band for b in served] + ["OD"]
    rows = [GeometryRow(lab, *(column(at_rows[k], i) for k in (
        "ratio", "radius_primary", "radius_secondary", "wrap_primary", "wrap_secondary",
        "travel_primary", "travel_secondary"))) for i, lab in enumerate(labels)]
    residual = np.maximum(grid_max(grid["residual"]), grid_max(at_rows["residual"]))
    return GeometryResult(
        belt_length_source=g.L_src, rows=rows,
        grid=GeometryGrid(**{k: val for k, val in grid.items() if k != "residual"}),
        centre_distance=g.a, belt_length=g.L, half_sheave_angle=g.beta,
        radius_min=v.radius_min, radius_max=v.radius_max, ud=g.ud, od=g.od,
        stroke_primary=one(geo.axial_travel(g.Rp_od, g.Rp_ud, g.beta)),
        stroke_secondary=one(geo.axial_travel(g.Rs_ud, g.Rs_od, g.beta)),
        length_residual_max=one(residual), solved=g)


def verdicts(spec, res) -> list[Verdict]:
    residual = res.length_residual_max
    return [Verdict("geometry.length_conserved", residual <= 1e-9, residual, 1e-9, "mm",
                    "variator.belt_length")]


def run(loaded, needs: Needs) -> StageOutput:
    result = solve(loaded.spec, needs.kinematics)
    (v,) = verdicts(loaded.spec, result)
    residual = result.length_residual_max
    checks = [v.check(NAME, "belt length conserved at every solved ratio (eq. 2.2)",
                      fail=f"belt length not conserved: off by up to {residual:.3g} mm at a "
                           "solved ratio (eq. 2.2); the radii cannot be trusted")]
    return StageOutput(NAME, TITLE, result, checks)
