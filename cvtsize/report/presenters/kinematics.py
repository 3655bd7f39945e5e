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


#: points of the drawn curves (the ratio needed goes as 1/ω_e: six straight pieces would kink)
CURVE_POINTS = 400


def curves(res):
    """(ω_e [rpm], ratio needed, the variator's ratio, tolerance) on a dense grid: the ratio
    needed K/ω_e with K = ω_g/(r_bi r_bf) (eq. 2.1), the variator's clipped to UD … OD, and
    the load's relative tolerance read back from the highest engine speed it holds
    (ω_held,max = ω_g (1 + tol)/(r_bi r_bf UD))."""
    k = res.load_speed / (res.initial_belt_ratio * res.final_belt_ratio)     # [rad/s]
    w = np.array([b.engine_speed for b in res.bands])
    grid = np.geomspace(w.min(), w.max(), CURVE_POINTS)
    need = k / grid
    tol = res.engine_speed_held_max * res.ud / k - 1
    return to_unit(grid, "rpm"), need, np.clip(need, res.ud, res.od), tol


def _log_ratio_axis(ax, lo, hi) -> None:
    """A logarithmic ratio axis in plain numbers: a ±5 % band is one width everywhere."""
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    ax.set_yscale("log")
    ax.set_ylim(lo, hi)
    ticks = [t for t in (0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0) if lo <= t <= hi]
    ax.yaxis.set_major_locator(FixedLocator(ticks))
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())


def plots(res) -> list[Plot]:
    def draw(fig):
        ax = fig.add_subplot()
        bands = list(res.bands)
        ne = np.array([to_unit(b.engine_speed, "rpm") for b in bands])
        grid, need, ran, tol = curves(res)
        served = [b for b in bands if b.served]
        ax.axvspan(to_unit(served[0].engine_speed, "rpm"), to_unit(served[-1].engine_speed, "rpm"),
                   color="0.94", zorder=0, label="served band (idle … long-term over-speed)")
        ax.fill_between(grid, need * (1 - tol), need * (1 + tol), color="C1", alpha=0.22, lw=0,
                        label=f"generator within ±{tol * 100:.3g} % (ratio needed ±{tol * 100:.3g} %)")
        for edge in (1 - tol, 1 + tol):
            ax.plot(grid, need * edge, color="C1", lw=0.6, ls="--", alpha=0.8)
        ax.plot(grid, ran, "-", color="C0", lw=3.5, alpha=0.45, solid_capstyle="butt",
                label="variator ratio (held at UD / OD outside its range)")
        ax.plot(grid, need, "-", color="C1", lw=1.4,
                label="ratio needed for the generator's speed (∝ 1/ω_e, eq. 2.1)")
        ax.plot(ne, [b.ratio_needed for b in bands], "o", color="C1", ms=5)
        ax.axhline(res.ud, color="k", lw=0.9, ls=":", label=f"UD {res.ud:.3f}")
        ax.axhline(res.od, color="k", lw=0.9, ls="-.", label=f"OD {res.od:.3f}")
        m = res.ratio_margin
        if m:
            ax.axhline(res.ud * (1 + m), color="0.4", lw=0.8, ls="--",
                       label=f"UD·(1 + ratio margin {m:g})")
        held = to_unit(res.engine_speed_held_max, "rpm")
        if grid.min() < held < grid.max():
            ax.axvline(held, color="C3", lw=1.0, ls="--",
                       label=f"generator leaves ±{tol * 100:.3g} % above {held:.0f} rpm")
        for b, x in zip(bands, ne):   # outside the band the labels go below the needed ratio
            ax.annotate(b.band, (x, b.ratio_needed), textcoords="offset points",
                        xytext=(5, 6) if b.served else (-10, -14), fontsize=8)
        ax.set_xlim(ne.min() - 0.05 * np.ptp(ne), ne.max() + 0.06 * np.ptp(ne))
        _log_ratio_axis(ax, min(need.min(), res.ud) * 0.8, res.od * 1.15)
        ax.set_xlabel("engine speed [rpm]")
        ax.set_ylabel("variator ratio r_ω [-] (log scale)")
        ax.set_title("Speed map (eq. 2.1)")
        ax.grid(True, alpha=0.3)
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2,
                   fontsize=8)
    return [Plot("Variator ratio against engine speed", "kinematics-speed-map", draw,
                 size=(8.5, 5.8))]


register(KinematicsResult, tables=tables, plots=plots)
