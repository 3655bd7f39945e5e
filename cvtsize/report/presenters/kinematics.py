"""Presenter of the kinematics stage's result: its tables (speed map and ratio range) and figures.

Registered for ``KinematicsResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations


import numpy as np

from ...stages.kinematics import KinematicsResult
from . import register
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def tables(res) -> list[Table]:
    speed = Table(
        "Speed map (eq. 2.1, fig. 2.8)",
        ["band", header("engine speed", "rpm"), header("primary speed", "rpm"), header("ratio needed", "-"),
         header("variator ratio", "-"), header("generator speed", "rpm"), header("deviation", "%"), "served"],
        [[b.band, shown(b.engine_speed, "rpm", 0), shown(b.primary_speed, "rpm", 0),
          fmt(b.ratio_needed, 3), fmt(b.ratio, 3), shown(b.load_speed, "rpm", 0),
          shown(b.load_speed_deviation, "%", 1), "yes" if b.served else "no"] for b in res.bands],
        note="Bands outside idle … long-term over-speed are not served: the variator stays at "
             "its limit and the generator speed leaves the tolerance there.")
    rows = [
        ["initial belt ratio r_bi", fmt(res.initial_belt_ratio, 3), "-", res.initial_belt_source],
        ["final belt ratio r_bf", fmt(res.final_belt_ratio, 3), "-", res.final_belt_source],
        ["variator output speed ω_s", shown(res.secondary_speed, "rpm", 0), "rpm", "at the target"],
        ["ratio needed, min … max", f"{fmt(res.ratio_min_needed)} … {fmt(res.ratio_max_needed)}",
         "-", "over-speed … idle"],
        ["required coverage", fmt(res.coverage_required), "-", "ω_e,max / ω_e,min"],
        ["variator UD … OD", f"{fmt(res.ud, 4)} … {fmt(res.od, 4)}", "-", "from the radius limits"],
        ["available coverage", fmt(res.coverage_available), "-", "OD / UD"],
        ["coverage margin", shown(res.coverage_margin, "%", 1), "%", "available / required − 1"],
        ["engine speeds held in tolerance",
         f"{shown(res.engine_speed_held_min, 'rpm', 0)} … {shown(res.engine_speed_held_max, 'rpm', 0)}",
         "rpm", "generator within ± tolerance"],
    ]
    ratios = Table("Ratio range and belt drives", ["quantity", "value", "unit", "note"], rows,
                   note="Rule for 'auto' belt ratios: " + res.belt_rule)
    return [speed, ratios]


def plots(res) -> list[Plot]:
    def draw(fig):
        ax = fig.add_subplot()
        bands = [b for b in res.bands]
        ne = np.array([to_unit(b.engine_speed, "rpm") for b in bands])
        ax.plot(ne, [b.ratio for b in bands], "-", color="C0", lw=4, alpha=0.35,
                label="variator ratio (held at UD / OD outside the band)")
        ax.plot(ne, [b.ratio_needed for b in bands], "o--", color="C1", ms=5,
                label="ratio needed for the generator's speed")
        ax.axhline(res.ud, color="k", lw=0.9, ls=":", label=f"UD {res.ud:.3f}")
        ax.axhline(res.od, color="k", lw=0.9, ls="-.", label=f"OD {res.od:.3f}")
        m = res.ratio_margin
        if m:
            ax.axhline(res.ud * (1 + m), color="0.4", lw=0.8, ls="--",
                       label=f"UD·(1 + ratio margin {m:g})")
        served = [b for b in bands if b.served]
        ax.axvspan(to_unit(served[0].engine_speed, "rpm"), to_unit(served[-1].engine_speed, "rpm"),
                   color="0.93", zorder=0, label="served band (idle … long-term over-speed)")
        for b, x in zip(bands, ne):   # outside the band the labels go below the needed ratio
            ax.annotate(b.band, (x, b.ratio_needed), textcoords="offset points",
                        xytext=(5, 6) if b.served else (-10, -14), fontsize=8)
        ax.set_xlim(ne.min() - 0.05 * np.ptp(ne), ne.max() + 0.06 * np.ptp(ne))
        ax.set_ylim(0, res.od * 1.4)           # room above OD for the legend
        ax.set_xlabel("engine speed [rpm]")
        ax.set_ylabel("variator ratio r_ω [-]")
        ax.set_title("Speed map (eq. 2.1)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right", ncol=2)
    return [Plot("Variator ratio against engine speed", "kinematics-speed-map", draw)]


register(KinematicsResult, tables=tables, plots=plots)
