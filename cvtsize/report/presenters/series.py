"""Presenter of the series stage's result: its tables (ratio map, coverage, four-pulley forces, servo pumps, shift models) and figures.

Registered for ``SeriesResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations


import numpy as np

from ...stages.series import SeriesResult
from . import register
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def tables(res) -> list[Table]:
    n = len(res.ratio)
    picks = sorted({0, n // 4, n // 2, 3 * n // 4, n - 1})
    rmap = Table(
        "Coupled ratio map (intermediate sheaves move together; eq. 2.2 per variator)",
        [header("travel x", "mm"), header("R_pA", "mm"), header("R_sA", "mm"), header("r_A", "-"),
         header("R_pB", "mm"), header("R_sB", "mm"), header("r_B", "-"), header("r = r_A r_B", "-"),
         header("x_pA", "mm"), header("x_sB", "mm")],
        [[shown(res.travel[i], "mm", 2), shown(res.radius_primary_a[i], "mm", 2),
          shown(res.radius_secondary_a[i], "mm", 2), fmt(res.ratio_a[i], 3),
          shown(res.radius_primary_b[i], "mm", 2), shown(res.radius_secondary_b[i], "mm", 2),
          fmt(res.ratio_b[i], 3), fmt(res.ratio[i], 3), shown(res.travel_primary_a[i], "mm", 2),
          shown(res.travel_secondary_b[i], "mm", 2)] for i in picks],
        note=f"Coupling '{res.coupling}'; the travel ends when the {res.travel_limit}. Belt "
             f"lengths A {shown(res.belt_length_a, 'mm', 1)} mm, B {shown(res.belt_length_b, 'mm', 1)} mm.")
    cov = Table("Coverage of the set", ["quantity", "value", "unit"], [
        ["UD … OD (overall)", f"{res.ud:.4f} … {res.od:.4f}", "-"],
        ["coverage of the set", fmt(res.coverage, 2), "-"],
        ["A over the coupled travel / A's own OD/UD", f"{res.coverage_a:.3f} / {res.coverage_a_full:.3f}", "-"],
        ["B over the coupled travel / B's own OD/UD", f"{res.coverage_b:.3f} / {res.coverage_b_full:.3f}", "-"],
        ["required (driveline)", fmt(res.coverage_required, 2), "-"],
    ])
    out = [rmap, cov]
    for c in res.cases:
        rows = []
        for i in picks:
            rows.append([fmt(res.ratio[i], 3), fmt(c.torque_intermediate[i], 0),
                         fmt(c.torque_secondary_b[i], 0), shown(c.force_min_a[i], "kN", 2),
                         shown(c.force_min_b[i], "kN", 2), shown(c.force_primary_a[i], "kN", 2),
                         shown(c.force_secondary_a[i], "kN", 2), shown(c.force_secondary_b[i], "kN", 2),
                         fmt(c.kappa_a[i], 3), fmt(c.kappa_b[i], 3),
                         " / ".join(fmt(s[i], 2) for s in (c.safety_primary_a, c.safety_secondary_a,
                                                           c.safety_primary_b, c.safety_secondary_b)),
                         c.critical[i], shown(c.pressure_primary_a[i], "bar", 1),
                         shown(c.pressure_secondary_b[i], "bar", 1)])
        out.append(Table(
            f"{c.name} — forces on all four pulleys (τ_pA = {c.torque_primary_a:.0f} N·m; {c.basis})",
            [header("r", "-"), header("τ_sA = τ_pB", "N*m"), header("τ_sB", "N*m"), header("F_min A", "kN"),
             header("F_min B", "kN"), header("F_pA", "kN"), header("F_sA = F_pB", "kN"), header("F_sB", "kN"),
             header("κ_A", "-"), header("κ_B", "-"), "s_f pA / sA / pB / sB", "critical",
             header("p_pA", "bar"), header("p_sB", "bar")], rows,
            note="Intermediate shaft balanced (F_sA = F_pB); F_pA = κ_A κ_B F_sB; F_sB is the least "
                 "force that keeps all four pulleys at the required safety factor."))
    i = int(np.argmax(res.shift_pump_power + res.pressure_pump_power))
    out.append(Table("Servo-pump actuation (section 4.2, fig. 4.2)", ["quantity", "value", "unit"], [
        ["sized shift rate |ṙ|", fmt(res.max_shift_rate, 3), "1/s"],
        ["axial speed A primary / B secondary (peak)",
         f"{shown(np.max(res.axial_speed_primary_a), 'mm/s', 2)} / {shown(np.max(res.axial_speed_secondary_b), 'mm/s', 2)}", "mm/s"],
        ["shift-pump flow (peak)", shown(np.max(res.shift_pump_flow), "L/min", 2), "L/min"],
        ["pressure-pump flow (peak)", shown(np.max(res.pressure_pump_flow), "L/min", 2), "L/min"],
        ["shift pump Δp / pressure pump Δp at the worst point",
         f"{shown(res.shift_pump_pressure[i], 'bar', 1)} / {shown(res.pressure_pump_pressure[i], 'bar', 1)}", "bar"],
        ["servo power while shifting (worst point)", fmt(res.servo_power_max, 0), "W"],
        ["servo power holding (leakage only)", fmt(res.servo_power_hold, 1), "W"],
        ["valve-based system: line pressure, flow", f"{shown(res.valve_line_pressure, 'bar', 1)} bar, "
                                                    f"{shown(res.valve_flow, 'L/min', 2)} L/min", ""],
        ["valve-based system: continuous power", fmt(res.valve_power, 0), "W"],
    ], note="Pump power Δp·Q/η. The valve-based system keeps its fixed line pressure and the peak "
            "flow all the time; the servo pumps draw power only while shifting."))
    if res.shift_models:
        out.append(Table(
            f"Shift models: overall ratio rate of the set (spread up to "
            f"{res.shift_model_spread * 100:.0f} %)",
            ["model", "equation", "basis", header("ω_e", "rpm"), header("r", "-"), header("ṙ", "1/s"),
             header("F_sA = F_pB", "kN"), header("ẋ", "mm/s"), "validity"],
            [[m.name, m.equation, m.basis, shown(m.engine_speed, "rpm", 0), fmt(m.ratio, 3),
              f"{m.ratio_rate:.4g}", shown(m.intermediate_force, "kN", 2),
              shown(m.axial_speed, "mm/s", 3), m.validity] for m in res.shift_models],
            note=f"{res.shift_point}. The intermediate force is where both variators move the "
                 "shared sheaves at the same speed. The spread is this layout's model uncertainty: "
                 "errors of a single-variator model compound across A and B (section 4.1)."))
    return out


def _plain_log_ticks(ax, axis="y"):
    """Log axes with plain numbers (0.6, 2, 10), not 6×10⁻¹."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    target = ax.yaxis if axis == "y" else ax.xaxis
    target.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0)))
    target.set_major_formatter(fmt)
    target.set_minor_formatter(FuncFormatter(lambda v, _: ""))


def plots(res) -> list[Plot]:
    def ratios(fig):
        ax = fig.add_subplot()
        x = to_unit(res.travel, "mm")
        ax.semilogy(x, res.ratio_a, label="r_A")
        ax.semilogy(x, res.ratio_b, label="r_B")
        ax.semilogy(x, res.ratio, "k", lw=2, label=f"r = r_A r_B (coverage {res.coverage:.2f})")
        _plain_log_ticks(ax)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("intermediate sheave travel x [mm]")
        ax.set_ylabel("ratio [-]")
        ax.set_title("Coupled ratio map of the series CVT")
        ax.legend(fontsize=8)

    def safety(fig):
        axes = fig.subplots(1, len(res.cases), sharey=True, squeeze=False)[0]
        for ax, c in zip(axes, res.cases):
            for s, lab, ls in ((c.safety_primary_a, "A primary", "-"),
                               (c.safety_secondary_a, "A secondary", "--"),
                               (c.safety_primary_b, "B primary", "-."),
                               (c.safety_secondary_b, "B secondary", ":")):
                ax.semilogx(res.ratio, s, ls=ls, lw=1.4, label=lab)
            ax.axhline(res.required_safety_factor, color="k", lw=1, ls=(0, (6, 3)), zorder=0,
                       label=f"required {res.required_safety_factor:g}")
            ax.axhline(1.0, color="0.5", lw=1, ls=":", zorder=0, label="slip (s_f = 1)")
            _plain_log_ticks(ax, "x")
            ax.tick_params(axis="x", labelrotation=45, labelsize=8)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title(c.name, fontsize=9)
            ax.set_xlabel("overall ratio r [-]")
        axes[0].set_ylabel("safety factor s_f [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
        fig.suptitle("Safety factor of all four pulleys")

    return [Plot("Ratios of A, B and the set against the intermediate travel", "series-ratio",
                 ratios),
            Plot("Safety factor of all four pulleys against the overall ratio", "series-safety",
                 safety, size=(4.0 * max(2, len(res.cases)) + 1, 5.5))]


register(SeriesResult, tables=tables, plots=plots)
