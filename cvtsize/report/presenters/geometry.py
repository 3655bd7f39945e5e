"""Presenter of the geometry stage's result: its tables (radii, wrap angles, travel) and figures.

Registered for ``GeometryResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations



from ...stages.geometry import GeometryResult
from . import register
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def tables(res) -> list[Table]:
    key = Table("Variator geometry", ["quantity", "value", "unit", "note"], [
        ["centre distance a", shown(res.centre_distance, "mm", 1), "mm", ""],
        ["belt pitch length L", shown(res.belt_length, "mm", 2), "mm", res.belt_length_source],
        ["half sheave angle β", shown(res.half_sheave_angle, "deg", 2), "deg", ""],
        ["running radius limits", f"{shown(res.radius_min, 'mm', 1)} … {shown(res.radius_max, 'mm', 1)}",
         "mm", ""],
        ["UD … OD", f"{fmt(res.ud, 4)} … {fmt(res.od, 4)}", "-", ""],
        ["stroke primary / secondary",
         f"{shown(res.stroke_primary, 'mm', 2)} / {shown(res.stroke_secondary, 'mm', 2)}", "mm",
         "x = 2 tan β ΔR (eq. 3.7)"],
        ["belt length residual (max)", f"{to_unit(res.length_residual_max, 'mm'):.1e}", "mm",
         "solved, not fitted"],
    ])
    rows = Table(
        "Running radii, wrap angles and sheave travel (eq. 2.2–2.4)",
        ["point", header("r", "-"), header("R_p", "mm"), header("R_s", "mm"), header("φ_p", "deg"),
         header("φ_s", "deg"), header("x_p", "mm"), header("x_s", "mm")],
        [[g.label, fmt(g.ratio, 4), shown(g.radius_primary, "mm", 2), shown(g.radius_secondary, "mm", 2),
          shown(g.wrap_primary, "deg", 1), shown(g.wrap_secondary, "deg", 1),
          shown(g.travel_primary, "mm", 2), shown(g.travel_secondary, "mm", 2)] for g in res.rows],
        note="x_p from the primary's UD position, x_s from the secondary's OD position.")
    return [key, rows]


def plots(res) -> list[Plot]:
    return []


register(GeometryResult, tables=tables, plots=plots)
