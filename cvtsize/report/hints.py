"""What would pass (issue 24 item 7): a failed check's value, its limit and the spec inputs that
move it, as one sentence — ``needs ≤ 60.0 bar: raise `actuation.max_pressure` to ≥ 66.0 bar,
or the primary piston area by ≥ 10.0 % (to ≥ 128.6 cm²)``.

Each family's hint follows the physics of its check, read from the stage's result (never the
spec, which a cached run does not carry):

=========================  =======================================================================
clamping.pressure          p = (F − c_f ω² − F_k)/A (eq. 2.8–2.10): the pressure limit ≥ the
                           need, or each pulley's piston area scaled by need / limit (c_f and
                           the spring as they are: the forces do not depend on A)
clamping.safety, .no_slip  on the clamped pulley F = F_κ,d (eq. 2.27), s_f = 1 + c_s τ_max / τ_s:
                           c_s ≥ (s − 1) τ_s / τ_max, τ_max ≥ (s − 1) τ_s / c_s, or the load
                           case's torque ≤ c_s τ_max / (s − 1); on the other pulley the
                           speed-side floor (clamping.speed_side_floor: true)
clamping.rated_power       P = τ_s ω_s: the rating ≥ P, or the continuous load lower by 1 − P_r/P
kinematics.coverage        coverage = OD/UD = (R_max/R_min)²: the margin ≤ available/required − 1,
                           or R_max/R_min larger by √(needed/available)
kinematics.primary_speed   the rating ≥ the speed
kinematics.load_speed      the tolerance ≥ the deviation
hydraulics.axial_speed     ẋ = 2 tan β dR/dr ṙ, ṙ = −r ω̇_e/ω_e ∝ ω̇_e: the limit ≥ ẋ, or the
                           acceleration envelope lower by 1 − limit/ẋ
hydraulics.pump_flow       the displacement ≥ the least that covers the demand (or 'auto')
hydraulics.*_pressure      a regulated line: the pump and component ratings ≥ the need
anything else              the limit, and the input it depends on most (its spec_path)
=========================  =======================================================================

Numbers are rounded toward passing (a value to reach is rounded up, one to stay below is
rounded down) at the resolution they are printed with, so the hint as written passes and
one step less does not (tests/test_ux_hints.py applies both to the spec and runs it again).

Functions
---------
hint(check, run) → str | None    None for a passed check or one without value and limit
"""
from __future__ import annotations

import math

from ..results import slug
from ..units import pretty, to_unit


def _up(x: float, step: float) -> float:
    """``x`` rounded up to a multiple of ``step`` (a value to reach)."""
    return math.ceil(x / step - 1e-9) * step


def _down(x: float, step: float) -> float:
    """``x`` rounded down to a multiple of ``step`` (a value to stay below)."""
    return math.floor(x / step + 1e-9) * step


def _n(x: float, step: float) -> str:
    decimals = max(0, -int(math.floor(math.log10(step) + 1e-9)))
    return f"{x:.{decimals}f}"


def _result(run, stage):
    try:
        out = run.stage(stage)
    except Exception:  # noqa: BLE001 - a stage this run does not have
        return None
    return getattr(out, "result", None)


def _case_arrangement(res, cid):
    """The load case and arrangement a clamping check id names (``….<case>.<arr>``)."""
    for case in res.cases:
        for arr in case.arrangements:
            if cid.endswith(f".{slug(case.name)}.{arr.name}"):
                return case, arr
    return None, None


def _pressure(c, run):
    res = _result(run, "clamping")
    case, arr = _case_arrangement(res, c.id) if res is not None else (None, None)
    if arr is None or c.value is None:
        return None
    need = to_unit(arr.pressure_max, "bar")
    text = [f"raise `actuation.max_pressure` to ≥ {_n(_up(need, 0.1), 0.1)} bar"]
    limit = res.max_pressure
    for side, p in (("primary", arr.pressure_primary), ("secondary", arr.pressure_secondary)):
        p_max = float(max(p))
        if p_max > limit:
            a = res.actuator(side).piston_area
            area = _up(to_unit(a * p_max / limit, "cm^2"), 0.1)
            pct = _up((p_max / limit - 1) * 100, 0.1)
            text.append(f"the {side} piston area by ≥ {_n(pct, 0.1)} % (to ≥ {_n(area, 0.1)} "
                        f"cm², `actuation.{side}.piston_area`, c_f and spring as they are)")
    return f"needs ≤ {_n(to_unit(limit, 'bar'), 0.1)} bar: " + ", or ".join(text)


def _safety(c, run):
    res = _result(run, "clamping")
    case, arr = _case_arrangement(res, c.id) if res is not None else (None, None)
    if arr is None:
        return None
    s_req = 1.0 if ".no_slip." in c.id else res.required_safety_factor
    clamped = "secondary" if arr.name == "up" else "primary"
    sf = arr.safety_secondary if clamped == "secondary" else arr.safety_primary
    other = arr.safety_primary if clamped == "secondary" else arr.safety_secondary
    if not min(other) >= s_req:            # the pulley the κ equilibrium sets
        if not res.speed_side_floor:
            return (f"needs s_f ≥ {s_req:g} on the speed-controlled pulley: set "
                    "`clamping.speed_side_floor: true` (it holds that pulley at s_f,req F_min)")
        return None
    if min(sf) >= s_req:
        return None
    tau = float(max(abs(case.torque_secondary)))
    cs, tmax = res.c_s, res.tau_max
    need_cs = _up((s_req - 1) * tau / tmax, 0.001)
    out = [f"raise `clamping.c_s` to ≥ {_n(need_cs, 0.001)}"]
    if cs > 0:
        out.append(f"`clamping.tau_max` to ≥ {_n(_up((s_req - 1) * tau / cs, 0.1), 0.1)} N·m")
        if s_req > 1:
            out.append(f"lower the secondary torque of load case '{case.name}' to ≤ "
                       f"{_n(_down(cs * tmax / (s_req - 1), 0.1), 0.1)} N·m (now "
                       f"{_n(tau, 0.1)} N·m)")
    return f"needs s_f ≥ {s_req:g} on the {clamped} pulley (F_κ,d, eq. 2.27): " + ", or ".join(out)


def _rated_power(c, run):
    if c.value is None or c.limit is None or c.value <= 0:
        return None
    cut = _up((1 - c.limit / c.value) * 100, 0.1)
    res = _result(run, "clamping")
    cases = [k for k in (res.cases if res is not None else []) if k.kind == "continuous"]
    name = (f"load case '{max(cases, key=lambda k: float(max(k.power_secondary))).name}'"
            if cases else "the continuous load")
    return (f"needs ≤ {c.limit:g} kW through the variator (now {c.value:.4g} kW): raise "
            f"`variator.rated_power` to ≥ {_n(_up(c.value, 0.1), 0.1)} kW, or lower the power "
            f"of {name} by ≥ {_n(cut, 0.1)} % (P = τ_s ω_s)")


def _coverage(c, run):
    res = _result(run, "kinematics")
    if res is None or c.value is None or c.limit is None:
        return None
    margin = _down(res.coverage_available / res.coverage_required - 1, 0.001)
    ratio = _up(math.sqrt(c.limit / c.value), 0.0001)
    out = [f"lower `requirements.coverage_margin` to ≤ {_n(margin, 0.001)}"] if margin >= 0 else []
    out.append(f"widen the radius range R_max/R_min by a factor ≥ {_n(ratio, 0.0001)} "
               "(`variator.radius_min` divided by it, or `radius_max` times it where the "
               "centre distance leaves room; coverage = (R_max/R_min)²)")
    return f"needs coverage ≥ {c.limit:.4g} (now {c.value:.4g}): " + ", or ".join(out)


def _at_least(path, step, what):
    def h(c, run):
        if c.value is None:
            return None
        u = pretty(c.unit)
        return (f"needs {what} ≥ {_n(_up(c.value, step), step)} {u}: raise `{path}` to ≥ "
                f"{_n(_up(c.value, step), step)} {u}")
    return h


def _axial_speed(c, run):
    if c.value is None or c.limit is None or c.value <= 0:
        return None
    cut = _up((1 - c.limit / c.value) * 100, 0.1)
    return (f"needs ≤ {c.limit:g} mm/s (now {c.value:.4g} mm/s): raise "
            f"`hydraulics.max_axial_speed` to ≥ {_n(_up(c.value, 0.01), 0.01)} mm/s, or lower "
            f"the acceleration envelope (`hydraulics.acceleration`, both directions) by ≥ "
            f"{_n(cut, 0.1)} % (ẋ ∝ ω̇_e)")


def _pump_flow(c, run):
    res = _result(run, "hydraulics")
    if res is None:
        return None
    m = res.flow_margin
    v = _up(to_unit(res.displacement_min / (1 + m), "cm^3"), 0.001)    # the demand alone
    keep = _up(to_unit(res.displacement_min, "cm^3"), 0.001)            # with the margin
    return (f"needs a displacement ≥ {_n(v, 0.001)} cm³/rev to cover the demand ({_n(keep, 0.001)}"
            f" with the {m * 100:g} % flow margin `auto` keeps): raise "
            f"`hydraulics.pump.displacement` to ≥ {_n(keep, 0.001)} cm³/rev, or write `auto`")


def _line(c, run):
    res = _result(run, "hydraulics")
    if c.value is None or res is None or "fixed" in getattr(res, "line_what", ""):
        return _generic(c, run)
    p = _n(_up(c.value, 0.1), 0.1)
    return (f"needs the line to give ≥ {p} bar: raise the ratings `hydraulics.pump.max_pressure` "
            f"and `hydraulics.component_max_pressure` to ≥ {p} bar (both), or lower the need "
            "(larger pistons, a lower clamping need)")


def _generic(c, run):
    if c.value is None or c.limit is None:
        return None
    op = "≤" if c.value > c.limit else "≥"
    u = "" if c.unit in ("-", "") else f" {pretty(c.unit)}"
    where = f" (line {c.spec_line})" if c.spec_line else ""
    path = f": the input it depends on most is `{c.spec_path}`{where}" if c.spec_path else ""
    return f"needs {op} {c.limit:.5g}{u} (now {c.value:.5g}{u}){path}"


_FAMILY = {
    "clamping.pressure": _pressure, "clamping.safety": _safety, "clamping.no_slip": _safety,
    "clamping.rated_power": _rated_power, "kinematics.coverage": _coverage,
    "kinematics.primary_speed": _at_least("variator.max_input_speed", 1.0, "a rating"),
    "kinematics.load_speed": _at_least("load.tolerance", 0.01, "a tolerance"),
    "hydraulics.axial_speed": _axial_speed, "hydraulics.pump_flow": _pump_flow,
    "hydraulics.line_pressure": _line, "hydraulics.hold_pressure": _line,
    "hydraulics.shift_pressure": _line, "hydraulics.clutch_pressure": _line,
}


def hint(check, run=None) -> str | None:
    """What would make ``check`` pass (None for a passed one, or one with nothing to say)."""
    if check.passed:
        return None
    fn = _FAMILY.get(".".join(check.id.split(".")[:2]))
    text = None
    if fn is not None and run is not None:
        try:
            text = fn(check, run)
        except Exception:  # noqa: BLE001 - a hint never fails a report
            text = None
    return text or _generic(check, run)
