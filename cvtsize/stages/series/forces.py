"""Forces on all four pulleys per load case: torques, F_min (eq. 2.5), the intermediate
shaft's balance, the κ chain F_pA = κ_A κ_B F_sB, safety factors and pressures (eq. 2.8–2.10),
and their checks."""
from __future__ import annotations

import numpy as np

from ...models.kappa import KappaInputs
from ...models.strategy import hold_ratio
from ...physics import clamping as cl
from ...physics import geometry as geo
from ...physics import series as ser
from ...records import dataclass
from ...results import least, make_check, most, slug
from ...units import fmt
from .ratio_map import GRID, NAME, RatioMap
from .result import SeriesCase

#: relative tolerance of the safety floors: the forces of the four pulleys follow the κ chain
#: F_pA = κ_A κ_B F_sB from a fixed point (physics/series.py, converged to 1e-12), so a pulley
#: held exactly at s_f,req F_min reads s_f,req to float rounding; the checks say so
CHAIN_ROUNDING = 1e-9


@dataclass(frozen=True)
class Side:
    """One variator of the set over the travel: centre distance a [m], its ratio r [-] and
    running radii R_p, R_s [m], traction coefficient μ [-] and half sheave angle β [rad]."""

    a: float
    r: np.ndarray
    R_p: np.ndarray
    R_s: np.ndarray
    mu: float
    beta: float


def kappa_fn(model, s: Side):
    """(hold_for(F_min) → hold(lower_p, lower_s), in_range(Ψ_s)) of one variator over the
    travel: its least forces on its own equilibrium (models.strategy.hold_ratio)."""
    _, php, phs = geo.wrap_angles(s.a, s.R_p, s.R_s)
    inp = KappaInputs(s.r, php, phs, s.mu, s.beta)

    def hold_for(F_min):
        return lambda lower_p, lower_s: hold_ratio(model, inp, F_min, lower_p, lower_s)

    return hold_for, (lambda psi: model.in_range(inp, psi))


def case_torque(case, app, spec):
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


BINDING = ("safety factor", "B secondary at zero pressure", "A primary at zero pressure")


def case_forces(spec, m: RatioMap, case, dl, kappas, acts) -> SeriesCase:
    """Forces on all four pulleys, κ chain, safety factors and pressures for one load case;
    the actuated chambers never below zero pressure (the forces are raised, the chain follows)."""
    sv, at, r = spec.variators, m.at, m.r
    (kA, kA_ok), (kB, kB_ok) = kappas
    actA, actB = acts
    t_e, w_e, basis = case_torque(case, dl, spec)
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


def case_checks(spec, sc: SeriesCase, r, model) -> list:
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
