"""Presenter of the hydraulics stage's result: its tables (shift demand, pump, line pressure and power) and figures.

Registered for ``HydraulicsResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations

import warnings

import numpy as np

from ...stages.hydraulics import HydraulicsResult
from . import register
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def tables(res) -> list[Table]:
    idx = [i for i, lab in enumerate(res.band_labels) if lab]
    i_q = int(np.argmax(res.demand_flow))
    i_w = int(np.argmin(res.pump_flow / res.demand_flow))
    picks = [(i, res.band_labels[i]) for i in idx] + [(i_q, "peak demand"), (i_w, "least pump reserve")]
    demand = Table(
        "Shift-speed demand and flows (ṙ = −r ω̇_e/ω_e, ẋ = 2 tan β dR/dr ṙ)",
        ["point", header("ω_e", "rpm"), header("r", "-"), header("ω̇_e accel", "rpm/s"), header("ω̇_e decel", "rpm/s"),
         header("ṙ accel", "1/s"), header("ẋ_s accel", "mm/s"), header("ẋ_p decel", "mm/s"),
         header("Q shift", "L/min"), header("Q demand", "L/min"), header("Q pump", "L/min")],
        [[lab, shown(res.engine_speed[i], "rpm", 0), fmt(res.ratio[i], 3),
          shown(res.acceleration[i], "rpm/s", 0), shown(res.deceleration[i], "rpm/s", 0),
          fmt(res.ratio_rate_accelerating[i], 3), shown(res.axial_speed_secondary_acc[i], "mm/s", 2),
          shown(res.axial_speed_primary_dec[i], "mm/s", 2), shown(res.shift_flow[i], "L/min", 2),
          shown(res.demand_flow[i], "L/min", 2), shown(res.pump_flow[i], "L/min", 2)] for i, lab in picks],
        note=f"Acceleration envelope: {res.acceleration_source}. Peak axial speed "
             f"{shown(res.axial_speed_peak, 'mm/s', 2)} mm/s ({res.axial_speed_peak_pulley}, at "
             f"{shown(res.axial_speed_peak_engine_speed, 'rpm', 0)} rpm; limit "
             f"{shown(res.max_axial_speed, 'mm/s', 1)} mm/s). An accelerating engine fills the "
             "secondary piston, a decelerating one the primary.")
    pump = Table("Pump", ["quantity", "value", "unit", "note"], [
        ["drive", res.pump_drive, "", ""],
        ["pump speed", f"{shown(res.pump_speed.min(), 'rpm', 0)} … {shown(res.pump_speed.max(), 'rpm', 0)}",
         "rpm", "over the band"],
        ["displacement", shown(res.displacement, "cm^3", 3), "cm³/rev", res.displacement_source],
        ["least displacement", shown(res.displacement_min, "cm^3", 3), "cm³/rev",
         f"covers the demand + {shown(res.flow_margin, '%', 0)} %"],
        ["clutch / lubrication / leakage flow",
         f"{shown(res.clutch_flow, 'L/min', 2)} / {shown(res.lubrication_flow, 'L/min', 2)} / "
         f"{shown(res.leakage_flow, 'L/min', 2)}", "L/min", ""],
        ["peak demand", shown(res.demand_flow_peak, "L/min", 2), "L/min",
         f"at {shown(res.demand_flow_peak_engine_speed, 'rpm', 0)} rpm"],
        ["baseline", f"{shown(res.baseline_flow, 'L/min', 1)} L/min at {shown(res.baseline_pressure, 'bar', 0)} bar",
         "", f"{res.baseline_name}: {fmt(res.baseline_power, 0)} W"],
    ])
    rows = []
    for c in res.cases:
        for i, lab in [(i, res.band_labels[i]) for i in idx]:
            rows.append([c.name, lab, shown(c.pressure_need[i], "bar", 1), shown(c.line_pressure[i], "bar", 1),
                         fmt(c.power[i], 0), shown(c.input_power[i], "kW", 1),
                         shown(c.efficiency_loss[i], "%", 2), fmt(c.saving[i], 0)])
    power = Table(
        "Line pressure, actuation power and saving (eq. 2.39–2.40)",
        ["load case", "point", header("p need", "bar"), header("p line", "bar"), header("P_act", "W"),
         header("P_in", "kW"), header("η_v − η_t", "%"), header("saving", "W")], rows,
        note=f"Saving against the baseline's {fmt(res.baseline_power, 0)} W, while holding (the "
             "clamping stage's steady needs in both arrangements and the clutch's); shifting "
             "raises a regulated line with the need (table below)."
             + ("" if res.line_served else " No saving is claimed (–): the line does not give "
                "every need of the design (hydraulics.hold_pressure / shift_pressure / "
                "clutch_pressure)."))
    return [demand, pump, power, needs_table(res)]


def needs_table(res) -> Table:
    """The worst point of each load case, kind and direction against what the line gives."""
    rows, bad = [], []
    kinds = {("hold", "up"): "hold, up-shift / hold arr.", ("hold", "down"): "hold, down-shift arr.",
             ("shift", "up"): "up-shifting", ("shift", "down"): "down-shifting"}
    for s in res.needs:
        need = np.where(s.judged, s.need, np.nan)
        if not np.isfinite(need).any():
            continue
        i = int(np.nanargmax(need))
        ok = bool(np.nanmax(need) <= res.line_available)
        rows.append([s.load_case, kinds[(s.kind, s.direction)], shown(res.engine_speed[i], "rpm", 0),
                     shown(s.engine_acceleration[i], "rpm/s", 0), s.binding[i],
                     shown(s.pressure_primary[i], "bar", 1), shown(s.pressure_secondary[i], "bar", 1),
                     shown(s.need[i], "bar", 1), "pass" if ok else "FAIL"])
        bad.append(not ok)
    if res.clutch_pressure > 0:
        ok = bool(res.clutch_pressure <= res.line_available)
        rows.append(["–", "clutch", "", "", "", "", "", shown(res.clutch_pressure, "bar", 1),
                     "pass" if ok else "FAIL"])
        bad.append(not ok)
    return Table(
        "Line pressure needs: the worst point of each",
        ["load case", "what", header("ω_e", "rpm"), header("ω̇_e", "rpm/s"), "forces set by",
         header("p_p", "bar"), header("p_s", "bar"), header("need", "bar"), "verdict"],
        rows, highlight=bad,
        note=f"Against {res.line_what}. Every band point of every load case: holding in both arrangements (ṙ → 0), "
             "shifting in both directions over the acceleration envelope the pump is sized on "
             f"(the shift force of A.5/A.6: {res.shift_basis.note}"
             + (f"; {res.shift_basis.excluded} band points not judged: "
                f"{res.shift_basis.excluded_reason}" if res.shift_basis.excluded else "")
             + "). A fixed line must be at least the need; a regulated line follows it up to "
               "the pump and component ratings.")


def plots(res) -> list[Plot]:
    def flows(fig):
        _flow_figure(fig, res)
    return [Plot("Pump flow against demand", "hydraulics-flow", flows),
            Plot("Line pressure against every need", "hydraulics-needs",
                 lambda fig: _needs_figure(fig, res))]


def _flow_figure(fig, res):
    """Pump delivery against the demand and the demand with the flow margin the pump is sized
    on ('auto': the least displacement that covers it); the peak demand and the least reserve
    marked."""
    ax = fig.add_subplot()
    ne = to_unit(res.engine_speed, "rpm")
    q_pump, q_dem = to_unit(res.pump_flow, "L/min"), to_unit(res.demand_flow, "L/min")
    m = res.flow_margin
    ax.plot(ne, q_pump, color="C0", lw=2, label="pump delivers (V_d n η_vol)")
    ax.plot(ne, q_dem * (1 + m), color="C3", lw=1.0, ls="--",
            label=f"demand + {m * 100:g} % flow margin (what `auto` sizes the pump on)")
    ax.plot(ne, q_dem, color="C3", lw=1.6, label="demand (shift + clutch + lubrication + leakage)")
    ax.plot(ne, to_unit(res.shift_flow, "L/min"), color="C1", ls=":", label="shift flow")
    i = int(np.argmax(q_dem))
    ax.plot([ne[i]], [q_dem[i]], "o", ms=8, mfc="none", mec="k", mew=1.5, zorder=5,
            label=f"peak demand {q_dem[i]:.2f} L/min at {ne[i]:.0f} rpm")
    j = int(np.argmin(q_pump / q_dem))
    ax.annotate("", (ne[j], q_pump[j]), (ne[j], q_dem[j]),
                arrowprops=dict(arrowstyle="<->", color="0.3", lw=1.0))
    ax.plot([], [], color="0.3", lw=1.0,
            label=f"least reserve: pump / demand = {q_pump[j] / q_dem[j]:.2f} at {ne[j]:.0f} rpm")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("flow [L/min]")
    ax.set_title("Pump flow against demand (section 2.3.2)")
    ax.set_ylim(0, 1.1 * max(q_pump.max(), (q_dem * (1 + m)).max()))
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8)


def _needs_figure(fig, res):
    """Per load case the highest hold and shift need over the band against the line."""
    ax = fig.add_subplot()
    ne = to_unit(res.engine_speed, "rpm")
    cases = list(dict.fromkeys(s.load_case for s in res.needs))
    worst = (-np.inf, None, None)
    for k, case in enumerate(cases):
        for kind, ls in (("hold", "-"), ("shift", "--")):
            mine = [s for s in res.needs if s.load_case == case and s.kind == kind]
            if not mine:
                continue
            with warnings.catch_warnings():        # a point no series judged: NaN, not drawn
                warnings.simplefilter("ignore", RuntimeWarning)
                need = np.nanmax(np.stack([np.where(s.judged, s.need, np.nan) for s in mine]),
                                 axis=0)
            need = to_unit(need, "bar")
            ax.plot(ne, need, color=f"C{k}", ls=ls, lw=1.6,
                    label=f"{case}: {'holding' if kind == 'hold' else 'shifting (envelope)'}")
            if np.isfinite(need).any() and np.nanmax(need) > worst[0]:
                i = int(np.nanargmax(need))
                worst = (float(need[i]), float(ne[i]), f"{case}, {kind}")
    judged = np.all([s.judged for s in res.needs], axis=0)
    if not judged.all():
        ax.fill_between(ne, 0, 1, where=~judged, transform=ax.get_xaxis_transform(),
                        color="0.85", zorder=0, label="shifting not judged here")
    line = to_unit(res.line_available, "bar")
    short = (f"fixed line {line:.1f} bar" if "fixed" in res.line_what
             else f"regulated line's limit {line:.1f} bar")
    ax.axhline(line, color="r", lw=1.4, label=short)
    if res.clutch_pressure > 0:
        ax.axhline(to_unit(res.clutch_pressure, "bar"), color="0.3", ls=":", lw=1.2,
                   label=f"clutch {to_unit(res.clutch_pressure, 'bar'):.1f} bar")
    if worst[1] is not None:
        ax.plot([worst[1]], [worst[0]], "o", ms=7, mfc="none", mec="k",
                label=f"highest {worst[0]:.1f} bar ({worst[2]}, {worst[1]:.0f} rpm)")
    ax.set_ylim(0, 1.15 * max(line, worst[0] if np.isfinite(worst[0]) else line))
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("pressure [bar]")
    ax.set_title("Line pressure against every need: holding, shifting (A.5/A.6), clutch")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=8)


register(HydraulicsResult, tables=tables, plots=plots)
