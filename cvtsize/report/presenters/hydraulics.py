"""Presenter of the hydraulics stage's result: its tables (shift demand, pump, line pressure and power) and figures.

Registered for ``HydraulicsResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations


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
        note=f"Saving against the baseline's {fmt(res.baseline_power, 0)} W. Pressures are the "
             "clamping stage's steady needs (both arrangements) and the clutch's; shift force "
             "increments are not included.")
    out = [demand, pump, power]
    if res.shift_points:
        out.append(Table(
            f"Line pressure while shifting: every control design point ({res.shift_case})",
            ["dir", header("ω_e", "rpm"), header("ω̇_e", "rpm/s"), "arrangement",
             header("p_p", "bar"), header("p_s", "bar"), header("line needed", "bar"),
             header("available", "bar"), "verdict"],
            [[p.direction, shown(p.engine_speed, "rpm", 0), shown(p.engine_acceleration, "rpm/s", 0),
              p.arrangement, shown(p.pressure_primary, "bar", 1), shown(p.pressure_secondary, "bar", 1),
              shown(p.line_pressure_needed, "bar", 1), shown(p.line_pressure_available, "bar", 1),
              "pass" if p.passed else "FAIL"] for p in res.shift_points],
            highlight=[not p.passed for p in res.shift_points],
            note="The pulley pressures the control strategy commands at its design points (the "
                 "shift force included); a regulated line follows the highest (+ margin) up to "
                 "the pump and component ratings, a fixed line must be at least as high. The "
                 "actuation power above is for holding (steady needs); while shifting it rises "
                 "with the line pressure."))
    return out


def plots(res) -> list[Plot]:
    def flows(fig):
        ax = fig.add_subplot()
        ne = to_unit(res.engine_speed, "rpm")
        ax.plot(ne, to_unit(res.pump_flow, "L/min"), color="C0", lw=2,
                label="pump delivers (V_d n η_vol)")
        ax.plot(ne, to_unit(res.demand_flow, "L/min"), color="C3",
                label="demand (shift + clutch + lubrication + leakage)")
        ax.plot(ne, to_unit(res.shift_flow, "L/min"), color="C1", ls="--", label="shift flow")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("engine speed [rpm]")
        ax.set_ylabel("flow [L/min]")
        ax.set_title("Pump flow against demand (section 2.3.2)")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8, loc="best")
    return [Plot("Pump flow against demand", "hydraulics-flow", flows)]


register(HydraulicsResult, tables=tables, plots=plots)
