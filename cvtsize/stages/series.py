"""Stage (layout scvt) — series CVT: coupled ratio map, four-pulley forces, servo pumps, shift models.

Thesis chapter 4 (section 4.2), docs/models.md §1, §5, §9; physics in physics/series.py.

1. Geometry: from the intermediate sheaves' travel x, both variators' radii (each belt
   length conserved, eq. 2.2), r_A, r_B, the overall r = r_A r_B, UD/OD and coverage of
   the set, the actuated sheaves' travel.  Check: coverage ≥ the driveline's need.
2. Forces per load case over the ratio range: the torque each variator carries, F_min per
   variator (eq. 2.5), the intermediate shaft's balance F_sA = F_pB, the thrust-ratio chain
   F_pA = κ_A κ_B F_sB, the safety factor of all four pulleys and the critical one, the
   actuated pressures (eq. 2.8–2.10).
3. Servo pumps (fig. 4.2): shift-pump flow A_pA ẋ_pA for the required shift rate, the
   pressure pump's leakage + the secondary chamber's volume change, each pump's Δp·Q/η,
   against a valve-based system at a fixed line pressure.
4. Shift models by name — Ide (eq. 2.14), Shafai (eq. 4.14), CMM (eq. 4.16/4.17), new
   (eq. 4.20) — the overall ṙ each predicts at the same forces and point, and their spread.

Checks: series.length_conserved, series.coverage, series.input_speed, series.rated_power,
series.safety.<case>, series.pressure.<case>, series.kappa_range.<case> (warning),
series.pump_pressure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..physics import clamping as cl
from ..physics import geometry as geo
from ..physics import series as ser
from ..models.kappa import KappaInputs, make_model
from ..models.shift import REGISTRY as SHIFT_MODELS
from ..models.shift import ShiftState
from ..models.strategy import hold_ratio
from ..units import fmt, num
from ..results import NOJSON, StageOutput, StageResult, least, make_check, most, quantity, slug
from .build import actuator, provenance_check

NAME = "series"
TITLE = "Series CVT: coupled ratio map, four-pulley forces, servo pumps, shift models (ch. 4)"
GRID = 61
#: relative tolerance of the safety floors: the forces of the four pulleys follow the κ chain
#: F_pA = κ_A κ_B F_sB from a fixed point (physics/series.py, converged to 1e-12), so a pulley
#: held exactly at s_f,req F_min reads s_f,req to float rounding; the checks say so
CHAIN_ROUNDING = 1e-9



@dataclass
class SeriesCase:
    name: str
    basis: str
    critical: list[str]                 # critical pulley at each grid point
    binding: list[str]                  # what sets the forces there: a safety factor, or an
                                        # actuated chamber at zero pressure (c_f ω² + spring)
    kappa_in_range: np.ndarray
    torque_primary_a: float = quantity("N*m")
    torque_intermediate: np.ndarray = quantity("N*m", "τ_sA = τ_pB")
    torque_secondary_b: np.ndarray = quantity("N*m")
    engine_speed: float = quantity("rpm", "speed the pressures are taken at")
    force_min_a: np.ndarray = quantity("kN")
    force_min_b: np.ndarray = quantity("kN")
    force_primary_a: np.ndarray = quantity("kN", "actuated")
    force_secondary_a: np.ndarray = quantity("kN", "= force_primary_b (intermediate shaft)")
    force_primary_b: np.ndarray = quantity("kN")
    force_secondary_b: np.ndarray = quantity("kN", "actuated")
    kappa_a: np.ndarray = quantity("-")
    kappa_b: np.ndarray = quantity("-")
    safety_primary_a: np.ndarray = quantity("-")
    safety_secondary_a: np.ndarray = quantity("-")
    safety_primary_b: np.ndarray = quantity("-")
    safety_secondary_b: np.ndarray = quantity("-")
    pressure_primary_a: np.ndarray = quantity("bar")
    pressure_secondary_b: np.ndarray = quantity("bar")
    safety_min: float = quantity("-")
    pressure_max: float = quantity("bar")


@dataclass
class ShiftModel:
    name: str
    equation: str
    basis: str
    validity: str
    engine_speed: float = quantity("rpm")
    ratio: float = quantity("-")
    ratio_rate: float = quantity("1/s", "overall ṙ of the set")
    intermediate_force: float = quantity("kN", "F_sA = F_pB during the shift")
    axial_speed: float = quantity("mm/s", "intermediate sheaves")


@dataclass
class SeriesResult(StageResult):
    coupling: str
    travel_limit: str                  # which radius ends the travel
    kappa_model: str
    cases: list[SeriesCase]
    shift_models: list[ShiftModel]
    shift_point: str
    pressure_pump_case: str            # the load case that sets the pressure pump's Δp
    shift_pump_case: str               # … and the shift pump's
    travel: np.ndarray = quantity("mm", "intermediate sheaves from the UD end")
    ratio_a: np.ndarray = quantity("-")
    ratio_b: np.ndarray = quantity("-")
    ratio: np.ndarray = quantity("-", "overall r = r_A r_B")
    radius_primary_a: np.ndarray = quantity("mm")
    radius_secondary_a: np.ndarray = quantity("mm")
    radius_primary_b: np.ndarray = quantity("mm")
    radius_secondary_b: np.ndarray = quantity("mm")
    travel_primary_a: np.ndarray = quantity("mm", "actuated sheave of A's primary")
    travel_secondary_b: np.ndarray = quantity("mm", "actuated sheave of B's secondary, opening "
                                                    "from closed (radius_max)")
    belt_length_a: float = quantity("mm")
    belt_length_b: float = quantity("mm")
    ud: float = quantity("-")
    od: float = quantity("-")
    coverage: float = quantity("-")
    coverage_a: float = quantity("-", "A over the coupled travel")
    coverage_b: float = quantity("-", "B over the coupled travel")
    coverage_a_full: float = quantity("-", "A's own OD/UD")
    coverage_b_full: float = quantity("-", "B's own OD/UD")
    coverage_required: float = quantity("-")
    max_shift_rate: float = quantity("1/s")
    axial_speed_primary_a: np.ndarray = quantity("mm/s", "at the max shift rate")
    axial_speed_secondary_b: np.ndarray = quantity("mm/s")
    shift_pump_flow: np.ndarray = quantity("L/min")
    pressure_pump_flow: np.ndarray = quantity("L/min")
    shift_pump_pressure: np.ndarray = quantity("bar", "|p_pA − p_sB|, the largest over the load "
                                                      "cases at each position")
    pressure_pump_pressure: np.ndarray = quantity("bar", "p_sB, the largest over the load cases")
    shift_pump_power: np.ndarray = quantity("W")
    pressure_pump_power: np.ndarray = quantity("W")
    servo_power_max: float = quantity("W", "both pumps, worst point, shifting at the max rate")
    servo_power_hold: float = quantity("W", "both pumps holding (leakage only), worst point")
    valve_line_pressure: float = quantity("bar")
    valve_flow: float = quantity("L/min", "sized for the peak shift + leakage flow")
    valve_power: float = quantity("W", "p_line Q / η, continuous")
    shift_model_spread: float = quantity("%", "largest (max − min)/|mean| of the models' ṙ "
                                              "over the evaluation points")
    residual_a: float = field(default=0.0, metadata=NOJSON)
    residual_b: float = field(default=0.0, metadata=NOJSON)
    required_safety_factor: float = quantity("-", "clamping.required_safety_factor", default=1.0)


def _variator(v):
    L = v.belt_length if v.belt_length is not None else float(
        geo.belt_length(v.centre_distance, v.radius_max, v.radius_min))
    return ser.Variator(v.centre_distance, L, v.half_sheave_angle, v.radius_min, v.radius_max)


def _kappa_fn(model, a, r, R_p, R_s, mu, beta):
    """(hold_for(F_min) → hold(lower_p, lower_s), in_range(Ψ_s)) of one variator over the
    travel: its least forces on its own equilibrium (models.strategy.hold_ratio)."""
    _, php, phs = geo.wrap_angles(a, R_p, R_s)
    inp = KappaInputs(r, php, phs, mu, beta)

    def hold_for(F_min):
        return lambda lower_p, lower_s: hold_ratio(model, inp, F_min, lower_p, lower_s)

    return hold_for, (lambda psi: model.in_range(inp, psi))


@dataclass
class _Application:
    """The SCVT's application, from ``driveline`` or from a constant-speed ``load``."""

    kind: str
    input_ratio: float
    max_power: float
    max_torque: float          # inf for a constant-speed load (power-limited)
    required_coverage: float
    coverage_path: str
    power_path: str


def _application(spec) -> _Application:
    dl = spec.driveline
    if dl is not None:
        return _Application("driveline", dl.input_ratio, dl.max_power, dl.max_torque,
                            dl.required_coverage, "driveline.required_coverage",
                            "driveline.max_power")
    ld = spec.load   # as the CS-PTO: hold the load's speed over idle … over-speed (eq. 2.1)
    P = ld.power / (ld.efficiency if ld.power_basis == "electrical" else 1.0)
    sp = spec.engine.speeds
    return _Application("constant-speed load", 1.0, P, math.inf, sp.overspeed / sp.idle,
                        "engine.speeds", "load.power")


def _case_torque(case, app, spec):
    """(τ at the engine [N·m], engine speed [rad/s], text)."""
    if case.power is not None:
        P = app.max_power if case.power == "rated" else case.power
        t = min(app.max_torque, P / spec.engine.speeds.idle)
        w = P / t
        where = ("the full-load curve's corner" if app.kind == "driveline" else
                 "idle: the largest torque a constant-speed load puts on the engine")
        return t, w, (f"{'rated ' if case.power == 'rated' else ''}{fmt(P, 'kW')}: "
                      f"{fmt(t, 'N*m', '.0f')} at {fmt(w, 'rpm', '.0f')} ({where})")
    return case.torque, spec.engine.speeds.idle, f"{case.torque:g} N·m on the engine at idle"


@dataclass
class _Map:
    """The coupled ratio map over the travel (SI), its limits and coverages."""

    A: ser.Variator
    B: ser.Variator
    g: ser.SeriesGeometry
    x: np.ndarray
    at: dict
    which: str
    resA: float
    resB: float

    @property
    def r(self):
        return self.at["r"]

    @property
    def ud(self):
        return float(min(self.r[0], self.r[-1]))

    @property
    def od(self):
        return float(max(self.r[0], self.r[-1]))

    def coverage_of(self, key):
        v = self.at[key]
        return float(max(v[-1] / v[0], v[0] / v[-1]))


def _coupled_map(spec) -> _Map:
    sv = spec.variators
    A, B = _variator(sv.A), _variator(sv.B)
    g = ser.SeriesGeometry(A, B, sv.coupling)
    _, x_max, which, _ = g.x_range()
    x = np.linspace(0.0, x_max, GRID)
    at = g.at(x)
    resA = float(np.max(ser.belt_residual(A.a, A.L, at["R_pA"], at["R_sA"])))
    resB = float(np.max(ser.belt_residual(B.a, B.L, at["R_pB"], at["R_sB"])))
    return _Map(A, B, g, x, at, which, resA, resB)


def _map_checks(spec, m: _Map, dl) -> list:
    sv, at = spec.variators, m.at
    cov, covA, covB = m.od / m.ud, m.coverage_of("r_A"), m.coverage_of("r_B")
    req, margin = dl.required_coverage, spec.requirements.coverage_margin
    w_pA_max = spec.engine.speeds.overspeed * dl.input_ratio
    w_pB_max = float(w_pA_max * np.max(at["r_A"]))
    return [
        make_check("series.length_conserved", NAME, passed=max(m.resA, m.resB) <= 1e-9,
                   value=max(m.resA, m.resB), limit=1e-9, unit="mm", spec_path="variators",
                   message=f"both belt lengths conserved at all {GRID} solved positions "
                           f"(A {fmt(m.A.L, 'mm', '.1f')}, B {fmt(m.B.L, 'mm', '.1f')})",
                   fail=f"a belt length is not conserved: off by up to "
                        f"{max(m.resA, m.resB):.3g} mm; the radii cannot be trusted"),
        make_check("series.coverage", NAME, passed=cov >= req * (1 + margin),
                   value=cov, limit=req * (1 + margin), unit="-",
                   spec_path=dl.coverage_path,
                   message=f"set coverage {cov:.2f} = A {covA:.2f} × B {covB:.2f} over the coupled "
                           f"travel (travel ends with {m.which}); the {dl.kind} needs {req:.3g}"
                           + (f" + {margin * 100:g} %" if margin else ""),
                   fail=f"set coverage {cov:.2f} = A {covA:.2f} × B {covB:.2f} is short of the "
                        f"{req * (1 + margin):.3g} the {dl.kind} needs"),
        make_check(
            "series.input_speed", NAME, passed=w_pA_max <= sv.A.max_input_speed and
            w_pB_max <= sv.B.max_input_speed, value=max(w_pA_max / sv.A.max_input_speed,
                                                         w_pB_max / sv.B.max_input_speed),
            limit=1.0, unit="-", spec_path="engine.speeds.overspeed",
            message=f"at the engine's over-speed A's primary turns {fmt(w_pA_max, 'rpm', '.0f')} "
                    f"(limit {num(sv.A.max_input_speed, 'rpm', '.0f')}), B's primary up to "
                    f"{fmt(w_pB_max, 'rpm', '.0f')} (limit {num(sv.B.max_input_speed, 'rpm', '.0f')})",
            fail=f"a primary turns too fast at the engine's over-speed: A "
                 f"{fmt(w_pA_max, 'rpm', '.0f')} (limit {num(sv.A.max_input_speed, 'rpm', '.0f')}), "
                 f"B {fmt(w_pB_max, 'rpm', '.0f')} (limit {num(sv.B.max_input_speed, 'rpm', '.0f')})"),
        make_check(
            "series.rated_power", NAME,
            passed=dl.max_power <= min(sv.A.rated_power, sv.B.rated_power),
            value=dl.max_power, limit=min(sv.A.rated_power, sv.B.rated_power), unit="kW",
            spec_path=dl.power_path,
            message=f"{'engine' if dl.kind == 'driveline' else 'load'} power within both "
                    "variators' ratings",
            fail=f"the {'engine' if dl.kind == 'driveline' else 'load'} power "
                 f"{fmt(dl.max_power, 'kW', '.3g')} exceeds a variator's rating "
                 f"({fmt(min(sv.A.rated_power, sv.B.rated_power), 'kW', '.3g')})"),
    ]


BINDING = ("safety factor", "B secondary at zero pressure", "A primary at zero pressure")


def _case(spec, m: _Map, case, dl, kappas, acts) -> SeriesCase:
    """Forces on all four pulleys, κ chain, safety factors and pressures for one load case;
    the actuated chambers never below zero pressure (the forces are raised, the chain follows)."""
    sv, at, r = spec.variators, m.at, m.r
    (kA, kA_ok), (kB, kB_ok) = kappas
    actA, actB = acts
    t_e, w_e, basis = _case_torque(case, dl, spec)
    t_pA = t_e / dl.input_ratio
    tpA, tI, tsB = ser.torques(t_pA, at["r_A"], at["r_B"])
    Fmin_A = cl.f_min(tpA, at["R_pA"], sv.A.traction_coefficient, m.A.beta)
    Fmin_B = cl.f_min(tI, at["R_pB"], sv.B.traction_coefficient, m.B.beta)
    w_pA = w_e * dl.input_ratio
    w_sB = w_pA * r
    ch = ser.clamp_chain(Fmin_A, Fmin_B, kA(Fmin_A), kB(Fmin_B), spec.clamping.required_safety_factor,
                         floor_pA=actA.floor(w_pA, at["R_pA"]), floor_sB=actB.floor(w_sB, at["R_sB"]))
    pA = np.maximum(actA.pressure(ch["F_pA"], w_pA, at["R_pA"]), 0.0)   # ≥ 0 up to rounding
    pB = np.maximum(actB.pressure(ch["F_sB"], w_sB, at["R_sB"]), 0.0)
    ok = np.asarray(kA_ok(Fmin_A / ch["F_sA"]) & kB_ok(Fmin_B / ch["F_sB"]), bool)
    sf = ch["safety"]
    return SeriesCase(case.name, basis, [ser.PULLEYS[i] for i in ch["critical"]],
                      [BINDING[i] for i in ch["binding"]], ok,
                      float(t_pA), tI, tsB, float(w_e), Fmin_A, Fmin_B, ch["F_pA"], ch["F_sA"],
                      ch["F_pB"], ch["F_sB"], ch["kappa_a"], ch["kappa_b"], *sf, pA, pB,
                      least(sf)[0], most(np.maximum(pA, pB))[0])


def _case_checks(spec, sc: SeriesCase, r, model) -> list:
    s_req = spec.clamping.required_safety_factor
    tag = slug(sc.name)
    sf = np.stack([sc.safety_primary_a, sc.safety_secondary_a, sc.safety_primary_b,
                   sc.safety_secondary_b])
    ok = sc.kappa_in_range
    i_crit = least(np.min(sf, axis=0))[1]
    slip = ~np.all(sf >= 1.0 * (1 - CHAIN_ROUNDING), axis=0)
    tol = f" (to {CHAIN_ROUNDING:g} relative: float rounding of the κ chain)"
    return [
        make_check(
            f"series.no_slip.{tag}", NAME, passed=not np.any(slip), value=sc.safety_min,
            limit=1.0, unit="-", spec_path="clamping.required_safety_factor",
            message=(f"{sc.name}: all four pulleys hold the torque (s_f ≥ 1, Ψ ≤ 1){tol}"
                     if not np.any(slip) else
                     f"{sc.name}: the {sc.critical[i_crit]} slips (s_f = {sc.safety_min:.3f} < 1) "
                     f"at {int(slip.sum())} of {slip.size} positions")),
        make_check(
            f"series.safety.{tag}", NAME, passed=bool(np.all(sf >= s_req * (1 - CHAIN_ROUNDING))),
            value=sc.safety_min, limit=s_req, unit="-", spec_path="clamping.required_safety_factor",
            message=f"{sc.name}: least safety factor {sc.safety_min:.3f} on the "
                    f"{sc.critical[i_crit]} at r = {r[i_crit]:.3f} (critical pulley: "
                    + ", ".join(f"{p} at {sum(1 for q in sc.critical if q == p)} pts"
                                for p in ser.PULLEYS if p in sc.critical) + f") ≥ {s_req:g}{tol}",
            fail=f"{sc.name}: the {sc.critical[i_crit]}'s safety factor {sc.safety_min:.3f} "
                 f"(r = {r[i_crit]:.3f}) is below the required {s_req:g}{tol}"),
        make_check(
            f"series.pressure.{tag}", NAME, passed=sc.pressure_max <= spec.actuation.max_pressure,
            value=sc.pressure_max, limit=spec.actuation.max_pressure, unit="bar",
            spec_path="actuation.max_pressure",
            message=f"{sc.name}: highest actuated pressure {fmt(sc.pressure_max, 'bar', '.1f')}",
            fail=f"{sc.name}: an actuated pressure of {fmt(sc.pressure_max, 'bar', '.1f')} exceeds "
                 f"the {fmt(spec.actuation.max_pressure, 'bar', '.1f')} the actuation gives"),
        make_check(
            f"series.kappa_range.{tag}", NAME, passed=bool(np.all(ok)), value=int(np.sum(~ok)),
            limit=0, unit="-", severity="warning", spec_path="clamping.kappa_model",
            message=(f"{sc.name}: κ model '{model.name}' inside its range ({model.validity})"
                     if np.all(ok) else
                     f"{sc.name}: κ model '{model.name}' used outside its range "
                     f"({model.validity}) at {int(np.sum(~ok))} of {GRID} points")),
    ]


def _servo_pumps(spec, m: _Map, cases, actA, actB):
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


def run(loaded, needs=None) -> StageOutput:
    spec = loaded.spec
    sv, dl = spec.variators, _application(spec)
    m = _coupled_map(spec)
    at = m.at
    checks = _map_checks(spec, m, dl)
    model = make_model(spec.clamping)
    kappas = (_kappa_fn(model, m.A.a, at["r_A"], at["R_pA"], at["R_sA"],
                        sv.A.traction_coefficient, m.A.beta),
              _kappa_fn(model, m.B.a, at["r_B"], at["R_pB"], at["R_sB"],
                        sv.B.traction_coefficient, m.B.beta))
    act = spec.actuation
    actA = actuator("primary", act.primary, act.oil_density, sv.A.radius_max, m.A.beta)
    actB = actuator("secondary", act.secondary, act.oil_density, sv.B.radius_max, m.B.beta)
    xsB = 2 * np.tan(m.B.beta) * (sv.B.radius_max - at["R_sB"])     # opening from closed
    cases = []
    for case in spec.load_cases:
        cases.append(_case(spec, m, case, dl, kappas, (actA, actB)))
        checks += _case_checks(spec, cases[-1], m.r, model)
    checks += [provenance_check(NAME, model, sv.A, "clamping.kappa_model", ".a", "variator A"),
               provenance_check(NAME, model, sv.B, "clamping.kappa_model", ".b", "variator B")]
    pumps, pump_checks = _servo_pumps(spec, m, cases, actA, actB)
    checks += pump_checks
    models, point, spread = _shift_models(spec, m.g, model, at, cases,
                                          spec.clamping.required_safety_factor)
    udA, odA = geo.ratio_limits(m.A.a, m.A.L, m.A.R_min, m.A.R_max)
    udB, odB = geo.ratio_limits(m.B.a, m.B.L, m.B.R_min, m.B.R_max)
    res = SeriesResult(
        coupling=sv.coupling, travel_limit=m.which, kappa_model=f"{model.name}: {model.source}",
        cases=cases, shift_models=models, shift_point=point, travel=m.x, ratio_a=at["r_A"],
        ratio_b=at["r_B"], ratio=m.r, radius_primary_a=at["R_pA"], radius_secondary_a=at["R_sA"],
        radius_primary_b=at["R_pB"], radius_secondary_b=at["R_sB"],
        travel_primary_a=geo.axial_travel(at["R_pA"], float(at["R_pA"][0]), m.A.beta),
        travel_secondary_b=xsB, belt_length_a=m.A.L, belt_length_b=m.B.L, ud=m.ud, od=m.od,
        coverage=m.od / m.ud, coverage_a=m.coverage_of("r_A"), coverage_b=m.coverage_of("r_B"),
        coverage_a_full=odA / udA, coverage_b_full=odB / udB,
        coverage_required=dl.required_coverage, shift_model_spread=spread, residual_a=m.resA,
        residual_b=m.resB, required_safety_factor=spec.clamping.required_safety_factor, **pumps)
    return StageOutput(NAME, TITLE, res, checks)


def _point_state(spec, g, at, case, pt, offset):
    """Forces, speeds and derivatives at one (engine speed, overall ratio) point."""
    r = at["r"]
    order = np.argsort(r)
    x0 = float(np.interp(pt.ratio, r[order], at["x"][order]))
    p = g.at(np.array([x0]))
    F = {k: float(np.interp(x0, at["x"], getattr(case, k))) for k in
         ("force_primary_a", "force_secondary_a", "force_secondary_b", "kappa_a", "kappa_b")}
    w_pA = pt.engine_speed * _application(spec).input_ratio
    rA, rB = float(p["r_A"][0]), float(p["r_B"][0])
    return dict(F_pA=F["force_primary_a"] + offset, F_sA=F["force_secondary_a"],
                F_sB=F["force_secondary_b"], kA=F["kappa_a"], kB=F["kappa_b"], w_pA=w_pA,
                w_sA=w_pA * rA, w_sB=w_pA * rA * rB, rA=rA, rB=rB,
                drA=float(p["dr_A"][0]), drB=float(p["dr_B"][0]), dr=float(p["dr"][0]),
                dRpA=float(p["dR_pA"][0]), dRpB=float(p["dR_pB"][0]),
                tA=2 * np.tan(g.A.beta), tB=2 * np.tan(g.B.beta))


def _states(st, F):
    """A's and B's ShiftState when the intermediate force (F_sA = F_pB) is F."""
    A = ShiftState(st["rA"], st["w_pA"], st["w_sA"], st["F_pA"], F, st["kA"],
                   st["drA"] / (st["tA"] * st["dRpA"]))
    B = ShiftState(st["rB"], st["w_sA"], st["w_sB"], F, st["F_sB"], st["kB"],
                   st["drB"] / (st["tB"] * st["dRpB"]))
    return A, B


def _rates(st, mA, mB):
    """(ṙ_A(F), ṙ_B(F)) of one shift model per variator, F the intermediate force."""
    return (lambda F: mA.rate(_states(st, F)[0]), lambda F: mB.rate(_states(st, F)[1]))


def _coupled(st, ra, rb):
    hi = 10 * max(st["F_pA"], st["F_sB"], st["F_sA"])
    return ser.coupled_rate(ra, rb, st["drA"], st["drB"], st["dr"], 1e-6 * hi, hi)


def _calibrated_models(sm, cal):
    """Per variator, every registered shift model with its constants; a constant the spec left
    out is identified so that the model's own rate equals Ide's at ``calibrate_at`` (at Ide's
    intermediate force; every bundled model is linear in its constant)."""
    ide = SHIFT_MODELS.get("ide")
    ides = (ide.from_scvt(sm.A), ide.from_scvt(sm.B))
    _, F_cal, _ = _coupled(cal, *_rates(cal, *ides))
    models, identified = ({}, {}), []
    for cls in SHIFT_MODELS:
        for side, prm, m_ide in (("A", sm.A, ides[0]), ("B", sm.B, ides[1])):
            if cls.constant is None or getattr(prm, cls.constant) is not None:
                models[side == "B"][cls.name] = cls.from_scvt(prm)
                continue
            k = side == "B"
            one = cls.from_scvt(prm, constant=1.0).rate(_states(cal, F_cal)[k])
            ref = m_ide.rate(_states(cal, F_cal)[k])
            models[k][cls.name] = cls.from_scvt(prm, constant=cls.calibrated(prm, ref, one))
            identified.append(f"{cls.name} {side}")
    return models, identified


def _shift_models(spec, g, model, at, cases, s_req):
    sm = spec.shift_models
    if sm is None:
        return [], "", float("nan")
    case = next((k for k in cases if k.name == sm.load_case), cases[0])
    cal = _point_state(spec, g, at, case, sm.calibrate_at, sm.force_offset)
    (mA, mB), identified = _calibrated_models(sm, cal)
    out = []
    for pt in sm.evaluate_at:
        st = _point_state(spec, g, at, case, pt, sm.force_offset)
        for cls in SHIFT_MODELS:
            rdot, Fi, xdot = _coupled(st, *_rates(st, mA[cls.name], mB[cls.name]))
            out.append(ShiftModel(cls.label, cls.equation, cls.basis, cls.validity,
                                  float(pt.engine_speed), float(pt.ratio), float(rdot), float(Fi),
                                  float(xdot)))
    spreads = []
    for pt in sm.evaluate_at:
        vals = np.array([m.ratio_rate for m in out if m.ratio == float(pt.ratio)
                         and m.engine_speed == float(pt.engine_speed)])
        spreads.append((vals.max() - vals.min()) / abs(vals.mean()))
    point = (f"{case.name}; primary force +{fmt(sm.force_offset, 'kN')} over its equilibrium, "
             f"secondary held, κ at the steady values; constants "
             + (f"identified from Ide at {fmt(sm.calibrate_at.engine_speed, 'rpm', '.0f')}, "
                f"r = {sm.calibrate_at.ratio:g}: {', '.join(identified)}" if identified else "as given"))
    return out, point, float(max(spreads))
