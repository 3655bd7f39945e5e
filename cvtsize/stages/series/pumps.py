"""Servo pumps of the set (fig. 4.2): shift and pressure pump flows, Δp and power at the
largest shift rate, against a valve-based system; the pump-pressure checks."""
from __future__ import annotations

import numpy as np

from ...results import make_check
from ...units import fmt
from .ratio_map import NAME, RatioMap


def servo_pumps(spec, m: RatioMap, cases, actA, actB):
    """Servo pumps (fig. 4.2) at the largest shift rate, sized over every load case at every
    position (the binding case named); the valve-based system compared against; the
    pump-pressure checks."""
    sp, at = spec.servo_pumps, m.at
    tA, tB = 2 * np.tan(m.A.beta), 2 * np.tan(m.B.beta)
    rate = sp.max_shift_rate if sp else 0.0
    xdot = rate / np.abs(at["dr"])
    v_pA = tA * np.abs(at["dR_pA"]) * xdot
    v_sB = tB * np.abs(at["dR_sB"]) * xdot
    Q_sp = actA.piston_area * v_pA
    leak = sp.leakage_flow if sp else 0.0
    Q_pp = leak + actB.piston_area * v_sB
    p_sB_c = np.stack([c.pressure_secondary_b for c in cases])          # (cases, positions)
    dp_c = np.abs(np.stack([c.pressure_primary_a for c in cases]) - p_sB_c)
    p_sB, dp_sp = p_sB_c.max(axis=0), dp_c.max(axis=0)
    case_pp = cases[int(np.unravel_index(np.argmax(p_sB_c), p_sB_c.shape)[0])].name
    case_sp = cases[int(np.unravel_index(np.argmax(dp_c), dp_c.shape)[0])].name
    eta_pp = sp.pressure_pump.efficiency if sp else 1.0
    eta_sp = sp.shift_pump.efficiency if sp else 1.0
    P_pp = p_sB * Q_pp / eta_pp
    P_sp = dp_sp * Q_sp / eta_sp
    p_line = (sp.valve_line_pressure if sp and sp.valve_line_pressure else
              max(c.pressure_max for c in cases))
    Q_valve = float(np.max(Q_sp + Q_pp))
    out = dict(max_shift_rate=rate, axial_speed_primary_a=v_pA, axial_speed_secondary_b=v_sB,
               shift_pump_flow=Q_sp, pressure_pump_flow=Q_pp, shift_pump_pressure=dp_sp,
               pressure_pump_pressure=p_sB, shift_pump_power=P_sp, pressure_pump_power=P_pp,
               servo_power_max=float(np.max(P_sp + P_pp)), pressure_pump_case=case_pp,
               shift_pump_case=case_sp,
               servo_power_hold=float(np.max(p_sB * leak / eta_pp)), valve_line_pressure=p_line,
               valve_flow=Q_valve,
               valve_power=p_line * Q_valve / (sp.valve_pump_efficiency if sp else 1.0))
    checks = []
    for name, p, pump, case in ((("pressure", p_sB, sp.pressure_pump, case_pp),
                                 ("shift", dp_sp, sp.shift_pump, case_sp)) if sp else ()):
        if pump.max_pressure is not None:
            i = int(np.argmax(p))
            checks.append(make_check(
                f"series.pump_pressure.{name}", NAME, passed=float(p[i]) <= pump.max_pressure,
                value=float(p[i]), limit=pump.max_pressure, unit="bar",
                spec_path=f"servo_pumps.{name}_pump.max_pressure",
                message=f"{name} pump Δp up to {fmt(float(p[i]), 'bar', '.1f')} at r = "
                        f"{m.r[i]:.3f} ({case}, the binding load case over every position)"))
    return out, checks
