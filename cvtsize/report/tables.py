"""Tables: the one view of a RunResult that the terminal and markdown renderers share.

Functions
---------
stage_tables(stage_output) → list[Table]   per stage, every number with its unit
checks_table(run)          → Table
fmt(x, decimals)           fixed-point formatting, "–" for NaN / None
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..units import pretty, to_unit


@dataclass
class Table:
    title: str
    headers: list[str]
    rows: list[list[str]]
    note: str = ""
    highlight: list[bool] = field(default_factory=list)   # rows to highlight (failures)


def fmt(x, decimals: int = 3) -> str:
    if x is None:
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    x = float(x)
    if not math.isfinite(x):
        return "–"
    return f"{x:.{decimals}f}"


def _g(x) -> str:
    """Check values: 5 significant digits, '–' when there is none."""
    return "–" if x is None or not math.isfinite(x) else f"{x:.5g}"


def _h(label: str, unit: str) -> str:
    return f"{label} [{pretty(unit)}]"


def _u(x, unit, d):
    return fmt(to_unit(x, unit), d)


def _kinematics(res) -> list[Table]:
    speed = Table(
        "Speed map (eq. 2.1, fig. 2.8)",
        ["band", _h("engine speed", "rpm"), _h("primary speed", "rpm"), _h("ratio needed", "-"),
         _h("variator ratio", "-"), _h("generator speed", "rpm"), _h("deviation", "%"), "served"],
        [[b.band, _u(b.engine_speed, "rpm", 0), _u(b.primary_speed, "rpm", 0),
          fmt(b.ratio_needed, 3), fmt(b.ratio, 3), _u(b.load_speed, "rpm", 0),
          _u(b.load_speed_deviation, "%", 1), "yes" if b.served else "no"] for b in res.bands],
        note="Bands outside idle … long-term over-speed are not served: the variator stays at "
             "its limit and the generator speed leaves the tolerance there.")
    rows = [
        ["initial belt ratio r_bi", fmt(res.initial_belt_ratio, 3), "-", res.initial_belt_source],
        ["final belt ratio r_bf", fmt(res.final_belt_ratio, 3), "-", res.final_belt_source],
        ["variator output speed ω_s", _u(res.secondary_speed, "rpm", 0), "rpm", "at the target"],
        ["ratio needed, min … max", f"{fmt(res.ratio_min_needed)} … {fmt(res.ratio_max_needed)}",
         "-", "over-speed … idle"],
        ["required coverage", fmt(res.coverage_required), "-", "ω_e,max / ω_e,min"],
        ["variator UD … OD", f"{fmt(res.ud, 4)} … {fmt(res.od, 4)}", "-", "from the radius limits"],
        ["available coverage", fmt(res.coverage_available), "-", "OD / UD"],
        ["coverage margin", _u(res.coverage_margin, "%", 1), "%", "available / required − 1"],
        ["engine speeds held in tolerance",
         f"{_u(res.engine_speed_held_min, 'rpm', 0)} … {_u(res.engine_speed_held_max, 'rpm', 0)}",
         "rpm", "generator within ± tolerance"],
    ]
    ratios = Table("Ratio range and belt drives", ["quantity", "value", "unit", "note"], rows,
                   note="Rule for 'auto' belt ratios: " + res.belt_rule)
    return [speed, ratios]


def _geometry(res) -> list[Table]:
    key = Table("Variator geometry", ["quantity", "value", "unit", "note"], [
        ["centre distance a", _u(res.centre_distance, "mm", 1), "mm", ""],
        ["belt pitch length L", _u(res.belt_length, "mm", 2), "mm", res.belt_length_source],
        ["half sheave angle β", _u(res.half_sheave_angle, "deg", 2), "deg", ""],
        ["running radius limits", f"{_u(res.radius_min, 'mm', 1)} … {_u(res.radius_max, 'mm', 1)}",
         "mm", ""],
        ["UD … OD", f"{fmt(res.ud, 4)} … {fmt(res.od, 4)}", "-", ""],
        ["stroke primary / secondary",
         f"{_u(res.stroke_primary, 'mm', 2)} / {_u(res.stroke_secondary, 'mm', 2)}", "mm",
         "x = 2 tan β ΔR (eq. 3.7)"],
        ["belt length residual (max)", f"{to_unit(res.length_residual_max, 'mm'):.1e}", "mm",
         "solved, not fitted"],
    ])
    rows = Table(
        "Running radii, wrap angles and sheave travel (eq. 2.2–2.4)",
        ["point", _h("r", "-"), _h("R_p", "mm"), _h("R_s", "mm"), _h("φ_p", "deg"),
         _h("φ_s", "deg"), _h("x_p", "mm"), _h("x_s", "mm")],
        [[g.label, fmt(g.ratio, 4), _u(g.radius_primary, "mm", 2), _u(g.radius_secondary, "mm", 2),
          _u(g.wrap_primary, "deg", 1), _u(g.wrap_secondary, "deg", 1),
          _u(g.travel_primary, "mm", 2), _u(g.travel_secondary, "mm", 2)] for g in res.rows],
        note="x_p from the primary's UD position, x_s from the secondary's OD position.")
    return [key, rows]


def _clamping(res) -> list[Table]:
    act = Table("Pulley actuation (eq. 2.8–2.10, C.1)",
                ["pulley", _h("piston area", "cm^2"), _h("c_f", "N*s^2"),
                 _h("spring preload", "N"), _h("spring stiffness", "N/mm"), "source"],
                [[a.side, _u(a.piston_area, "cm^2", 1), f"{a.centrifugal_coefficient:.3e}",
                  fmt(a.spring_preload, 0), _u(a.spring_stiffness, "N/mm", 1),
                  f"area: {a.area_source}; c_f: {a.centrifugal_source}"] for a in res.actuators])
    out = [act]
    idx = [i for i, lab in enumerate(res.band_labels) if lab]
    for case in res.cases:
        for arr in case.arrangements:
            pick = list(idx)
            i_sf = int(np.nanargmin(arr.safety)) if np.any(np.isfinite(arr.safety)) else 0
            i_p = int(np.nanargmax(np.maximum(arr.pressure_primary, arr.pressure_secondary)))
            rows, hl = [], []
            for i, lab in [(i, res.band_labels[i]) for i in pick] + [(i_sf, "least s_f"),
                                                                     (i_p, "highest p")]:
                rows.append([
                    lab, _u(res.engine_speed[i], "rpm", 0), fmt(res.ratio[i], 3),
                    fmt(case.torque_secondary[i], 1), _u(case.force_min[i], "kN", 2),
                    _u(case.force_kappa[i], "kN", 2), fmt(arr.kappa[i], 3),
                    _u(arr.force_primary[i], "kN", 2), _u(arr.force_secondary[i], "kN", 2),
                    fmt(arr.psi_secondary[i], 3), fmt(arr.safety_primary[i], 2),
                    fmt(arr.safety_secondary[i], 2), _u(arr.pressure_primary[i], "bar", 1),
                    _u(arr.pressure_secondary[i], "bar", 1),
                    ("floor" if arr.floor_active[i] else "") +
                    ("" if arr.kappa_in_range[i] else (" " if arr.floor_active[i] else "") +
                     "κ out of range")])
                hl.append(bool(arr.safety[i] < res.required_safety_factor - 1e-9))
            out.append(Table(
                f"{case.name} — {arr.description}",
                ["point", _h("ω_e", "rpm"), _h("r", "-"), _h("τ_s", "N*m"), _h("F_min", "kN"),
                 _h("F_κ,d", "kN"), _h("κ", "-"), _h("F_p", "kN"), _h("F_s", "kN"),
                 _h("Ψ_s", "-"), _h("s_f,p", "-"), _h("s_f,s", "-"), _h("p_p", "bar"),
                 _h("p_s", "bar"), "note"],
                rows, highlight=hl,
                note=f"{case.kind} load: {case.basis}. Least s_f {fmt(arr.safety_min, 3)} "
                     f"(required {fmt(res.required_safety_factor, 2)}), highest pressure "
                     f"{_u(arr.pressure_max, 'bar', 1)} bar (max "
                     f"{_u(res.max_pressure, 'bar', 1)} bar)."))
    out[0].note = (f"κ model: {res.kappa_model} — {res.kappa_source}; valid for "
                   f"{res.kappa_validity}. Strategy: F_κ,d = cos β (τ_s + c_s τ_max)/(2 μ R_s), "
                   f"c_s = {fmt(res.c_s, 2)}, τ_max = {fmt(res.tau_max, 1)} N·m; speed-side floor "
                   f"{'on' if res.speed_side_floor else 'off'}.")
    return out


def _hydraulics(res) -> list[Table]:
    idx = [i for i, lab in enumerate(res.band_labels) if lab]
    i_q = int(np.argmax(res.demand_flow))
    i_w = int(np.argmin(res.pump_flow / res.demand_flow))
    picks = [(i, res.band_labels[i]) for i in idx] + [(i_q, "peak demand"), (i_w, "least pump reserve")]
    demand = Table(
        "Shift-speed demand and flows (ṙ = −r ω̇_e/ω_e, ẋ = 2 tan β dR/dr ṙ)",
        ["point", _h("ω_e", "rpm"), _h("r", "-"), _h("ω̇_e accel", "rpm/s"), _h("ω̇_e decel", "rpm/s"),
         _h("ṙ accel", "1/s"), _h("ẋ_s accel", "mm/s"), _h("ẋ_p decel", "mm/s"),
         _h("Q shift", "L/min"), _h("Q demand", "L/min"), _h("Q pump", "L/min")],
        [[lab, _u(res.engine_speed[i], "rpm", 0), fmt(res.ratio[i], 3),
          _u(res.acceleration[i], "rpm/s", 0), _u(res.deceleration[i], "rpm/s", 0),
          fmt(res.ratio_rate_accelerating[i], 3), _u(res.axial_speed_secondary_acc[i], "mm/s", 2),
          _u(res.axial_speed_primary_dec[i], "mm/s", 2), _u(res.shift_flow[i], "L/min", 2),
          _u(res.demand_flow[i], "L/min", 2), _u(res.pump_flow[i], "L/min", 2)] for i, lab in picks],
        note=f"Acceleration envelope: {res.acceleration_source}. Peak axial speed "
             f"{_u(res.axial_speed_peak, 'mm/s', 2)} mm/s ({res.axial_speed_peak_pulley}, at "
             f"{_u(res.axial_speed_peak_engine_speed, 'rpm', 0)} rpm; limit "
             f"{_u(res.max_axial_speed, 'mm/s', 1)} mm/s). An accelerating engine fills the "
             "secondary piston, a decelerating one the primary.")
    pump = Table("Pump", ["quantity", "value", "unit", "note"], [
        ["drive", res.pump_drive, "", ""],
        ["pump speed", f"{_u(res.pump_speed.min(), 'rpm', 0)} … {_u(res.pump_speed.max(), 'rpm', 0)}",
         "rpm", "over the band"],
        ["displacement", _u(res.displacement, "cm^3", 3), "cm³/rev", res.displacement_source],
        ["least displacement", _u(res.displacement_min, "cm^3", 3), "cm³/rev",
         f"covers the demand + {_u(res.flow_margin, '%', 0)} %"],
        ["clutch / lubrication / leakage flow",
         f"{_u(res.clutch_flow, 'L/min', 2)} / {_u(res.lubrication_flow, 'L/min', 2)} / "
         f"{_u(res.leakage_flow, 'L/min', 2)}", "L/min", ""],
        ["peak demand", _u(res.demand_flow_peak, "L/min", 2), "L/min",
         f"at {_u(res.demand_flow_peak_engine_speed, 'rpm', 0)} rpm"],
        ["baseline", f"{_u(res.baseline_flow, 'L/min', 1)} L/min at {_u(res.baseline_pressure, 'bar', 0)} bar",
         "", f"{res.baseline_name}: {fmt(res.baseline_power, 0)} W"],
    ])
    rows = []
    for c in res.cases:
        for i, lab in [(i, res.band_labels[i]) for i in idx]:
            rows.append([c.name, lab, _u(c.pressure_need[i], "bar", 1), _u(c.line_pressure[i], "bar", 1),
                         fmt(c.power[i], 0), _u(c.input_power[i], "kW", 1),
                         _u(c.efficiency_loss[i], "%", 2), fmt(c.saving[i], 0)])
    power = Table(
        "Line pressure, actuation power and saving (eq. 2.39–2.40)",
        ["load case", "point", _h("p need", "bar"), _h("p line", "bar"), _h("P_act", "W"),
         _h("P_in", "kW"), _h("η_v − η_t", "%"), _h("saving", "W")], rows,
        note=f"Saving against the baseline's {fmt(res.baseline_power, 0)} W. Pressures are the "
             "clamping stage's steady needs (both arrangements) and the clutch's; shift force "
             "increments are not included.")
    return [demand, pump, power]


def _gain(k, unit):
    return "–" if k is None or not np.isfinite(k) else f"{k:.4g} {pretty(unit)}"


def _control(res) -> list[Table]:
    deg = math.pi / 180
    rpm = 2 * math.pi / 60
    hz = 2 * math.pi
    bounds = {b["name"]: b for b in res.bounds}
    summary_rows = [
        ["shift model", res.model, ""],
        ["clamping strategy", res.strategy, ""],
        ["σ_Ide", res.sigma_source, "1/(rad·N)"],
        ["κ", res.kappa_model, "-"],
        ["operating point", f"ω_g = {res.load_speed / rpm:.0f} rpm, τ_s = {res.torque_secondary:.1f} "
                            f"N·m ({res.load_case})", ""],
        ["frequency grid", res.frequency_note, ""],
    ]
    for name, b in bounds.items():
        summary_rows.append([f"bound {name}", f"< {b['max_db']:g} dB below {b['below_hz']:.4g} Hz "
                             f"({b['below_rad_s']:.4g} rad/s)", "dB"])
    summary_rows.append(["least margins", f"gain {res.gain_margin_required:g} dB, phase "
                         f"{res.phase_margin_required / deg:g}°", ""])
    for d in (res.inner, res.outer):
        name = "C_h (pressure loop)" if d.loop == "inner" else "C_v (speed loop)"
        ti = "" if not np.isfinite(d.integral_time) else f", T_i = {d.integral_time:.4g} s"
        verdict = ("as built" if d.mode == "check" else
                   "recommended" if d.feasible else "best compromise (infeasible)")
        summary_rows.append([name, f"{d.structure}: {_gain(d.gain, d.gain_unit)}{ti} ({verdict})",
                             pretty(d.gain_unit)])
        if d.mode == "design":
            ivs = ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in d.intervals) or "none"
            summary_rows.append([f"{name} feasible set", ivs, pretty(d.gain_unit)])
            summary_rows.append([f"{name} why", d.reason + ("; " + "; ".join(d.limits) if d.limits
                                                           else ""), ""])
    summary = Table("Control design summary (eq. 2.19–2.38)", ["item", "value", "unit"], summary_rows,
                    note="Gains: C_h in valve command per N of force error, C_v in N of F_σ per "
                         "rad/s of generator-speed error (1 N/(rad/s) = 0.1047 N/rpm). The speed "
                         "controller acts with sign(M4), so a down-shift plant (M4 < 0) gets "
                         "negative feedback from a positive gain.")
    vrows = [[v.name, v.source, fmt(v.sensitivity, 1), fmt(v.sensitivity_frequency / hz, 3),
              fmt(v.margin, 1), fmt(v.gain_margin, 1),
              "–" if not np.isfinite(v.phase_margin) else f"{v.phase_margin / deg:.0f}",
              fmt(v.crossover / hz, 2), fmt(v.stable), fmt(v.passed)] for v in res.valves]
    valves = Table(
        f"Pressure loop S_h = 1/(1 + G_h C_h) per valve point (bound "
        f"{bounds['|S_h|']['max_db']:g} dB below {bounds['|S_h|']['below_hz']:.3g} Hz)",
        ["valve", "G_h", _h("worst |S_h|", "dB"), _h("at", "Hz"), _h("margin", "dB"),
         _h("GM", "dB"), _h("PM", "deg"), _h("crossover", "Hz"), "stable", "pass"], vrows,
        highlight=[v.passed is False for v in res.valves])
    prow, hl = [], []
    for p in res.points:
        if not p.valid:
            prow.append([p.direction, _u(p.engine_speed, "rpm", 0), _u(p.engine_acceleration, "rpm/s", 0),
                         fmt(p.ratio, 3), f"{p.sigma:.3g}", "–", "–", "–", "–", "–", "–", "–", "–",
                         "excluded: " + p.excluded])
            hl.append(False)
            continue
        prow.append([p.direction, _u(p.engine_speed, "rpm", 0), _u(p.engine_acceleration, "rpm/s", 0),
                     fmt(p.ratio, 3), f"{p.sigma:.3g}", _u(p.force_sigma, "kN", 2),
                     f"{p.m1:.3g}", f"{p.m4:.3g}", fmt(p.speed_sensitivity, 1),
                     fmt(p.disturbance_sensitivity, 1), fmt(p.gain_margin, 1),
                     "–" if not np.isfinite(p.phase_margin) else f"{p.phase_margin / deg:.0f}",
                     fmt(p.stable), "pass" if p.passed else "FAIL" if p.passed is False else "–"])
        hl.append(p.passed is False)
    points = Table(
        f"Speed loop per operating point (S_v bound {bounds['|S_v|']['max_db']:g} dB, S_d bound "
        f"{bounds['|S_d|']['max_db']:g} dB, below {bounds['|S_v|']['below_hz']:.3g} Hz)",
        ["dir", _h("ω_e", "rpm"), _h("ω̇_e", "rpm/s"), _h("r", "-"), _h("σ", "1/(rad*N)"),
         _h("F_σ", "kN"), _h("M1", "1/s"), _h("M4", "rad/s^2/N"), _h("worst |S_v|", "dB"),
         _h("worst |S_d|", "dB"), _h("GM", "dB"), _h("PM", "deg"), "stable", "verdict"], prow,
        highlight=hl,
        note="M1 > 0: the open loop is unstable there (the Nyquist count includes the pole). "
             "GM: the least of the upper and lower gain margins within the stable gain range.")
    return [summary, valves, points]


def _series(res) -> list[Table]:
    n = len(res.ratio)
    picks = sorted({0, n // 4, n // 2, 3 * n // 4, n - 1})
    rmap = Table(
        "Coupled ratio map (intermediate sheaves move together; eq. 2.2 per variator)",
        [_h("travel x", "mm"), _h("R_pA", "mm"), _h("R_sA", "mm"), _h("r_A", "-"),
         _h("R_pB", "mm"), _h("R_sB", "mm"), _h("r_B", "-"), _h("r = r_A r_B", "-"),
         _h("x_pA", "mm"), _h("x_sB", "mm")],
        [[_u(res.travel[i], "mm", 2), _u(res.radius_primary_a[i], "mm", 2),
          _u(res.radius_secondary_a[i], "mm", 2), fmt(res.ratio_a[i], 3),
          _u(res.radius_primary_b[i], "mm", 2), _u(res.radius_secondary_b[i], "mm", 2),
          fmt(res.ratio_b[i], 3), fmt(res.ratio[i], 3), _u(res.travel_primary_a[i], "mm", 2),
          _u(res.travel_secondary_b[i], "mm", 2)] for i in picks],
        note=f"Coupling '{res.coupling}'; the travel ends when the {res.travel_limit}. Belt "
             f"lengths A {_u(res.belt_length_a, 'mm', 1)} mm, B {_u(res.belt_length_b, 'mm', 1)} mm.")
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
                         fmt(c.torque_secondary_b[i], 0), _u(c.force_min_a[i], "kN", 2),
                         _u(c.force_min_b[i], "kN", 2), _u(c.force_primary_a[i], "kN", 2),
                         _u(c.force_secondary_a[i], "kN", 2), _u(c.force_secondary_b[i], "kN", 2),
                         fmt(c.kappa_a[i], 3), fmt(c.kappa_b[i], 3),
                         " / ".join(fmt(s[i], 2) for s in (c.safety_primary_a, c.safety_secondary_a,
                                                           c.safety_primary_b, c.safety_secondary_b)),
                         c.critical[i], _u(c.pressure_primary_a[i], "bar", 1),
                         _u(c.pressure_secondary_b[i], "bar", 1)])
        out.append(Table(
            f"{c.name} — forces on all four pulleys (τ_pA = {c.torque_primary_a:.0f} N·m; {c.basis})",
            [_h("r", "-"), _h("τ_sA = τ_pB", "N*m"), _h("τ_sB", "N*m"), _h("F_min A", "kN"),
             _h("F_min B", "kN"), _h("F_pA", "kN"), _h("F_sA = F_pB", "kN"), _h("F_sB", "kN"),
             _h("κ_A", "-"), _h("κ_B", "-"), "s_f pA / sA / pB / sB", "critical",
             _h("p_pA", "bar"), _h("p_sB", "bar")], rows,
            note="Intermediate shaft balanced (F_sA = F_pB); F_pA = κ_A κ_B F_sB; F_sB is the least "
                 "force that keeps all four pulleys at the required safety factor."))
    i = int(np.argmax(res.shift_pump_power + res.pressure_pump_power))
    out.append(Table("Servo-pump actuation (section 4.2, fig. 4.2)", ["quantity", "value", "unit"], [
        ["sized shift rate |ṙ|", fmt(res.max_shift_rate, 3), "1/s"],
        ["axial speed A primary / B secondary (peak)",
         f"{_u(np.max(res.axial_speed_primary_a), 'mm/s', 2)} / {_u(np.max(res.axial_speed_secondary_b), 'mm/s', 2)}", "mm/s"],
        ["shift-pump flow (peak)", _u(np.max(res.shift_pump_flow), "L/min", 2), "L/min"],
        ["pressure-pump flow (peak)", _u(np.max(res.pressure_pump_flow), "L/min", 2), "L/min"],
        ["shift pump Δp / pressure pump Δp at the worst point",
         f"{_u(res.shift_pump_pressure[i], 'bar', 1)} / {_u(res.pressure_pump_pressure[i], 'bar', 1)}", "bar"],
        ["servo power while shifting (worst point)", fmt(res.servo_power_max, 0), "W"],
        ["servo power holding (leakage only)", fmt(res.servo_power_hold, 1), "W"],
        ["valve-based system: line pressure, flow", f"{_u(res.valve_line_pressure, 'bar', 1)} bar, "
                                                    f"{_u(res.valve_flow, 'L/min', 2)} L/min", ""],
        ["valve-based system: continuous power", fmt(res.valve_power, 0), "W"],
    ], note="Pump power Δp·Q/η. The valve-based system keeps its fixed line pressure and the peak "
            "flow all the time; the servo pumps draw power only while shifting."))
    if res.shift_models:
        out.append(Table(
            f"Shift models: overall ratio rate of the set (spread up to "
            f"{res.shift_model_spread * 100:.0f} %)",
            ["model", "equation", "basis", _h("ω_e", "rpm"), _h("r", "-"), _h("ṙ", "1/s"),
             _h("F_sA = F_pB", "kN"), _h("ẋ", "mm/s"), "validity"],
            [[m.name, m.equation, m.basis, _u(m.engine_speed, "rpm", 0), fmt(m.ratio, 3),
              f"{m.ratio_rate:.4g}", _u(m.intermediate_force, "kN", 2),
              _u(m.axial_speed, "mm/s", 3), m.validity] for m in res.shift_models],
            note=f"{res.shift_point}. The intermediate force is where both variators move the "
                 "shared sheaves at the same speed. The spread is this layout's model uncertainty: "
                 "errors of a single-variator model compound across A and B (section 4.1)."))
    return out


def stage_tables(stage) -> list[Table]:
    """The tables of one StageOutput."""
    if stage.name == "kinematics":
        return _kinematics(stage.result)
    if stage.name == "geometry":
        return _geometry(stage.result)
    if stage.name == "clamping":
        return _clamping(stage.result)
    if stage.name == "hydraulics":
        return _hydraulics(stage.result)
    if stage.name == "control":
        return _control(stage.result)
    if stage.name == "series":
        return _series(stage.result)
    return []


def checks_table(run) -> Table:
    rows, hl = [], []
    for c in run.checks:
        status = "pass" if c.passed else ("FAIL" if c.severity == "error" else "warn")
        rows.append([status, c.id, _g(c.value), _g(c.limit), pretty(c.unit), c.message])
        hl.append(not c.passed and c.severity == "error")
    return Table("Checks", ["status", "check", "value", "limit", "unit", "message"], rows,
                 highlight=hl)


def summary_table(outcomes, strict: bool = False) -> Table:
    """One row per spec of a many-spec run: verdict, counts and exit code."""
    rows, hl = [], []
    for o in outcomes:
        if o.run is None:
            verdict = "SPEC ERROR" if o.code == 2 else "INTERNAL ERROR"
            rows.append([str(o.path), verdict, "–", "–", "–", str(len(o.errors)), str(o.code)])
        else:
            r = o.run
            warns = sum(1 for c in r.checks if not c.passed and c.severity == "warning")
            failed = r.failed(strict)
            rows.append([str(o.path), "FAILED" if failed else "PASSED", str(len(r.checks)),
                         str(len(failed)), str(warns), "0", str(o.code)])
        hl.append(o.code != 0)
    return Table("Summary", ["spec", "verdict", "checks", "failed", "warnings", "spec errors",
                             "exit code"], rows, highlight=hl)


def provenance_table(run) -> Table:
    """Every default the run filled in and every value the spec marks as an ASSUMPTION."""
    rows = [[p.kind, p.path, str(p.line) if p.line else "–", p.value, p.note]
            for p in run.provenance]
    return Table("Defaults and assumptions", ["kind", "spec path", "line", "value", "note"], rows,
                 note="`default`: not in the spec, filled in by cvtsize. `assumption`: in the "
                      "spec, marked `# ASSUMPTION` by its author (not from the source).")
