"""Stage 3 — clamping: forces, thrust ratio, safety factors and pressures.

Per load case, across the served band (idle … long-term over-speed), for both
clamping arrangements of the CS-PTO strategy (appendix A.1):

* ``up``   — up-shift / hold: secondary at F_κ,d (eq. 2.27), primary at κ F_s;
* ``down`` — down-shift: primary at F_κ,d, secondary at F_p / κ (the ṙ → 0⁻
  limit of eq. A.6, the least secondary force the strategy gives).

Both arrangements hold the ratio with the least forces that meet every lower bound
(models/strategy.py): the strategy's F_κ,d on the torque side; with
``clamping.speed_side_floor`` s_f,req · F_min on the speed-controlled side; and on both
pulleys the zero-pressure floor c_f ω² + F_k (a chamber pressure cannot be negative).  Where
a bound raises one pulley the partner follows the equilibrium — nothing is clipped.

Equations: F_min eq. 2.5 (secondary-side variables, as the thesis), Ψ eq. 2.7,
s_f eq. 2.6, κ eq. 2.13 via the κ registry (models/kappa), pressures eq. 2.8–2.10, c_f C.1.

Checks per load case and arrangement: clamping.no_slip.* (s_f ≥ 1 and Ψ ≤ 1 on both
pulleys: physics, no spec value relaxes it), clamping.safety.* (s_f ≥ the required margin),
clamping.pressure.*, clamping.kappa_range.* (warning); clamping.kappa_provenance (warning:
the κ model was fitted on another variator type); clamping.rated_power.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.kappa import KappaInputs, make_model
from ..models.strategy import hold_ratio
from ..physics import clamping as cl
from ..physics.grids import union
from ..results import StageOutput, StageResult, least, make_check, most, quantity, slug
from ..units import fmt
from .build import Actuator, actuator, provenance_check, pto_secondary_torque
from .geometry import GeometryResult
from .kinematics import KinematicsResult

NAME = "clamping"

TITLE = "Clamping forces and safety (eq. 2.5–2.10, 2.27, A.18, 4.12–4.13)"

GRID_POINTS = 41
ARRANGEMENTS = {
    "up": "up-shift / hold: secondary at F_κ,d, primary at κ·F_s",
    "down": "down-shift: primary at F_κ,d, secondary at F_p/κ",
}


@dataclass
class Arrangement:
    name: str
    description: str
    floor_active: np.ndarray          # speed-side floor raised the forces here
    pressure_floor_active: np.ndarray  # a chamber at zero pressure raised the forces here
    kappa_in_range: np.ndarray        # κ model inside its validity range here
    force_primary: np.ndarray = quantity("kN")
    force_secondary: np.ndarray = quantity("kN")
    kappa: np.ndarray = quantity("-")
    psi_primary: np.ndarray = quantity("-")
    psi_secondary: np.ndarray = quantity("-")
    safety_primary: np.ndarray = quantity("-")
    safety_secondary: np.ndarray = quantity("-")
    safety: np.ndarray = quantity("-", "min over both pulleys, eq. 2.6")
    pressure_primary: np.ndarray = quantity("bar")
    pressure_secondary: np.ndarray = quantity("bar")
    safety_min: float = quantity("-")
    pressure_max: float = quantity("bar")


@dataclass
class LoadCaseResult:
    name: str
    kind: str
    basis: str                        # how the secondary torque was derived
    arrangements: list[Arrangement]
    torque_secondary: np.ndarray = quantity("N*m")
    torque_primary: np.ndarray = quantity("N*m")
    power_secondary: np.ndarray = quantity("kW")
    force_min: np.ndarray = quantity("kN", "F_min, eq. 2.5")
    force_kappa: np.ndarray = quantity("kN", "F_κ,d, eq. 2.27")


@dataclass
class ClampingResult(StageResult):
    kappa_model: str
    kappa_source: str
    kappa_validity: str
    speed_side_floor: bool
    band_labels: list[str]            # label per grid point ("" between bands)
    actuators: list[Actuator]         # primary, secondary (see .actuator(side))
    cases: list[LoadCaseResult]
    engine_speed: np.ndarray = quantity("rpm")
    ratio: np.ndarray = quantity("-")
    primary_speed: np.ndarray = quantity("rpm")
    secondary_speed: np.ndarray = quantity("rpm")
    radius_primary: np.ndarray = quantity("mm")
    radius_secondary: np.ndarray = quantity("mm")
    dradius_primary_dratio: np.ndarray = quantity("mm", "dR_p/dr at constant belt length")
    dradius_secondary_dratio: np.ndarray = quantity("mm", "dR_s/dr at constant belt length")
    spring_force: np.ndarray = quantity("N")
    required_safety_factor: float = quantity("-")
    c_s: float = quantity("-")
    tau_max: float = quantity("N*m")
    max_pressure: float = quantity("bar")

    def actuator(self, side: str) -> Actuator:
        """The primary's or the secondary's actuator."""
        return next(a for a in self.actuators if a.side == side)


def _bounds(name, F_min, F_k, F0_p, F0_s, s_req, floor):
    """Lower bounds (primary, secondary) [N] of an arrangement: F_κ,d on the clamped side,
    the speed-side floor on the other (when on), the zero-pressure floor on both."""
    speed = s_req * F_min if floor else 0.0
    if name == "up":      # secondary clamped at F_κ,d, primary speed-controlled
        return np.maximum(F0_p, speed), np.maximum(F0_s, F_k)
    return np.maximum(F0_p, F_k), np.maximum(F0_s, speed)


def _arrangement(name, model, inp, F_min, F_k, F0_p, F0_s, s_req, floor):
    """Forces of one arrangement (SI arrays over the grid) and which bound set them."""
    lo_p, lo_s = _bounds(name, F_min, F_k, F0_p, F0_s, s_req, floor)
    held = hold_ratio(model, inp, F_min, lo_p, lo_s)
    binds = held.p_binds if name == "up" else ~held.p_binds   # the speed side's bound set it
    speed_floor = floor & binds & ((s_req * F_min) >= (F0_p if name == "up" else F0_s))
    zero_p = (held.p_binds & (F0_p >= lo_p)) | (~held.p_binds & (F0_s >= lo_s))
    return held.F_p, held.F_s, held.kappa, speed_floor, zero_p


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult


@dataclass
class _Grid:
    """The served band on a grid, its ratios, geometry, speeds and spring forces (SI)."""

    w_e: np.ndarray
    labels: list
    r: np.ndarray
    geom: dict
    inp: KappaInputs
    w_p: np.ndarray
    w_s: np.ndarray

    @property
    def Rp(self):
        return self.geom["radius_primary"]

    @property
    def Rs(self):
        return self.geom["radius_secondary"]


def _grid(spec, kin, g) -> _Grid:
    v, sp = spec.variator, spec.engine.speeds
    served = [b for b in kin.bands if b.served]
    w_e = union(np.linspace(sp.idle, sp.overspeed, GRID_POINTS),
                [b.engine_speed for b in served])
    labels = [next((b.band for b in served if abs(b.engine_speed - w) < 1e-9), "") for w in w_e]
    r = np.clip(kin.load_speed / (kin.initial_belt_ratio * kin.final_belt_ratio * w_e), g.ud, g.od)
    geom = g.at(r)
    beta = v.half_sheave_angle
    inp = KappaInputs(r, geom["wrap_primary"], geom["wrap_secondary"], v.traction_coefficient, beta)
    w_s = np.full_like(r, kin.secondary_speed)
    return _Grid(w_e, labels, r, geom, inp, w_s / r, w_s)


def _solve_arrangement(aname, desc, model, grid, tau_s, F_min, F_k, spec, a_p, a_s):
    """One arrangement's forces, Ψ, safety factors and pressures over the grid."""
    c, v = spec.clamping, spec.variator
    mu, beta, r = v.traction_coefficient, v.half_sheave_angle, grid.r
    F0_p, F0_s = a_p.floor(grid.w_p, grid.Rp), a_s.floor(grid.w_s, grid.Rs)
    Fp, Fs, k, low, zero_p = _arrangement(aname, model, grid.inp, F_min, F_k, F0_p, F0_s,
                                          c.required_safety_factor, c.speed_side_floor)
    psi_s = cl.normalized_torque(tau_s, grid.Rs, Fs, mu, beta)
    psi_p = cl.normalized_torque(tau_s * r, grid.Rp, Fp, mu, beta)
    sf_p, sf_s = Fp / F_min, Fs / F_min
    sf = np.minimum(sf_p, sf_s)          # NaN (no equilibrium) stays NaN
    # ≥ 0 by construction (the forces are at least the zero-pressure floors); only rounding
    pp = np.maximum(a_p.pressure(Fp, grid.w_p, grid.Rp), 0.0)
    ps = np.maximum(a_s.pressure(Fs, grid.w_s, grid.Rs), 0.0)
    in_range = model.in_range(grid.inp, psi_s) & np.isfinite(k)
    sf_min = least(sf)[0]
    p_max = float(np.max(np.maximum(pp, ps)))   # NaN where κ has no solution
    return Arrangement(aname, desc, low, zero_p, in_range, Fp, Fs, k, psi_p, psi_s, sf_p, sf_s,
                       sf, pp, ps, sf_min, p_max)


def _held(arr, F_floor):
    """Both pulleys at or above ``F_floor`` [N] at every point: the floor compared as forces,
    F ≥ s F_min, exact — a pulley held at the floor gets that very number (``_bounds``), while
    the ratio F/F_min would round (NaN: no equilibrium, not held)."""
    return (arr.force_primary >= F_floor) & (arr.force_secondary >= F_floor)


def _arrangement_checks(spec, case, arr, grid, model, F_min) -> list:
    r, k, sf = grid.r, arr.kappa, arr.safety
    s_req, p_lim = spec.clamping.required_safety_factor, spec.actuation.max_pressure
    tag, aname = f"{slug(case.name)}.{arr.name}", arr.name
    checks = []
    if not np.all(np.isfinite(k)):
        bad = ~np.isfinite(k)
        checks.append(make_check(
            f"clamping.kappa_solved.{tag}", NAME, passed=False, value=None, limit=None,
            unit="-", spec_path="clamping.kappa_model",
            message=f"{case.name}, {aname}: κ model '{model.name}' has no equilibrium at "
                    f"r = {_span(r[bad])} (beyond its slip limit)"))
    i_w = least(sf)[1]
    crit = "primary" if arr.safety_primary[i_w] <= arr.safety_secondary[i_w] else "secondary"
    slip = ~_held(arr, F_min)                 # NaN (no equilibrium) counts as slipping
    checks.append(make_check(
        f"clamping.no_slip.{tag}", NAME, passed=not np.any(slip), value=arr.safety_min, limit=1.0,
        unit="-", spec_path="clamping.speed_side_floor" if aname == "down" else "clamping.c_s",
        message=(f"{case.name}, {aname}: both pulleys hold the torque (s_f ≥ 1, Ψ ≤ 1) at every "
                 "point" + _at_limit(sf) if not np.any(slip) else
                 f"{case.name}, {aname}: the {crit} pulley slips (s_f = {arr.safety_min:.3f} < 1, "
                 f"Ψ = {1 / arr.safety_min:.3f} > 1) at {int(slip.sum())} of {slip.size} points, "
                 f"r = {_span(r[slip])}")))
    checks.append(make_check(
        f"clamping.safety.{tag}", NAME,
        passed=bool(np.all(_held(arr, s_req * F_min))),
        value=arr.safety_min, limit=s_req, unit="-",
        spec_path="clamping.speed_side_floor" if aname == "down" else "clamping.c_s",
        message=f"{case.name}, {arr.description.split(':')[0]}: least safety factor "
                f"{arr.safety_min:.3f} ({crit} pulley, r = {r[i_w]:.3f}) ≥ required {s_req:g}",
        fail=f"{case.name}, {arr.description.split(':')[0]}: the {crit} pulley's safety factor "
             f"{arr.safety_min:.3f} (r = {r[i_w]:.3f}) is below the required {s_req:g}"))
    pp, ps = arr.pressure_primary, arr.pressure_secondary
    i_p = most(np.maximum(pp, ps))[1]
    side = "primary" if pp[i_p] >= ps[i_p] else "secondary"
    checks.append(make_check(
        f"clamping.pressure.{tag}", NAME, passed=arr.pressure_max <= p_lim,
        value=arr.pressure_max, limit=p_lim, unit="bar", spec_path="actuation.max_pressure",
        message=f"{case.name}, {aname}: highest pulley pressure ({side}, r = "
                f"{r[i_p]:.3f}) within the maximum",
        fail=f"{case.name}, {aname}: the {side} pulley needs {fmt(arr.pressure_max, 'bar', '.1f')} "
             f"(r = {r[i_p]:.3f}), more than the {fmt(p_lim, 'bar', '.1f')} the actuation gives"))
    out = ~arr.kappa_in_range & np.isfinite(k)
    psi_s = arr.psi_secondary
    checks.append(make_check(
        f"clamping.kappa_range.{tag}", NAME, passed=not np.any(out), severity="warning",
        value=float(np.max(psi_s[out])) if np.any(out) else float(np.max(psi_s)),
        limit=None, unit="-", spec_path=_case_path(spec, case) or "clamping.kappa_model",
        message=(f"{case.name}, {aname}: κ model '{model.name}' used outside its range "
                 f"(valid: {model.validity}) at {int(out.sum())} of {out.size} points: "
                 f"r = {_span(r[out])}, Ψ_s = {_span(psi_s[out])}") if np.any(out) else
                f"{case.name}, {aname}: κ model '{model.name}' inside its range "
                f"({model.validity})"))
    return checks


def _rated_power_check(spec, cases):
    v = spec.variator
    p_s_max = max(float(np.max(cr.power_secondary)) for cr in cases if cr.kind == "continuous") \
        if any(cr.kind == "continuous" for cr in cases) else 0.0
    return make_check(
        "clamping.rated_power", NAME, passed=p_s_max <= v.rated_power,
        value=p_s_max, limit=v.rated_power, unit="kW", spec_path="variator.rated_power",
        message="largest continuous power through the variator within its rating",
        fail=f"the continuous power through the variator, {fmt(p_s_max, 'kW', '.3g')}, exceeds its "
             f"rating of {fmt(v.rated_power, 'kW', '.3g')}")


def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    kin = needs.kinematics
    c, act, v = spec.clamping, spec.actuation, spec.variator
    mu, beta = v.traction_coefficient, v.half_sheave_angle
    g = needs.geometry.solved
    model = make_model(c)
    actuators = [actuator("primary", act.primary, act.oil_density, v.radius_max, beta),
                 actuator("secondary", act.secondary, act.oil_density, v.radius_max, beta)]
    a_p, a_s = actuators
    grid = _grid(spec, kin, g)
    r, Rs = grid.r, grid.Rs

    cases, checks = [], []
    for case in spec.load_cases:
        tau_s, basis = pto_secondary_torque(case, spec, kin, r)
        F_min = cl.f_min(tau_s, Rs, mu, beta)
        F_k = cl.f_kappa(tau_s, Rs, c.c_s, c.tau_max, mu, beta)
        arrs = [_solve_arrangement(aname, desc, model, grid, tau_s, F_min, F_k, spec, a_p, a_s)
                for aname, desc in ARRANGEMENTS.items()]
        for arr in arrs:
            checks += _arrangement_checks(spec, case, arr, grid, model, F_min)
        cases.append(LoadCaseResult(case.name, case.kind, basis, arrs, tau_s, tau_s * r,
                                    tau_s * grid.w_s, F_min, F_k))
    checks.append(_rated_power_check(spec, cases))
    checks.append(provenance_check(NAME, model, v, "clamping.kappa_model"))

    result = ClampingResult(
        kappa_model=model.name, kappa_source=model.source, kappa_validity=model.validity,
        speed_side_floor=c.speed_side_floor, band_labels=grid.labels, actuators=actuators,
        cases=cases, engine_speed=grid.w_e, ratio=r, primary_speed=grid.w_p,
        secondary_speed=grid.w_s, radius_primary=grid.Rp, radius_secondary=Rs,
        dradius_primary_dratio=grid.geom["dradius_primary_dratio"],
        dradius_secondary_dratio=grid.geom["dradius_secondary_dratio"],
        spring_force=a_s.spring(Rs), required_safety_factor=c.required_safety_factor, c_s=c.c_s,
        tau_max=c.tau_max, max_pressure=act.max_pressure)
    return StageOutput(NAME, TITLE, result, checks)


def _at_limit(sf) -> str:
    """What a pass at s_f = 1 exactly means: the slip limit itself, said (a ≥ comparison)."""
    n = int(np.sum(sf == 1.0))      # F = F_min exactly (c_s = 0: F_κ is F_min's expression)
    return (f"; at the slip limit itself at {n} of {sf.size} points (s_f = 1, Ψ = 1: the "
            "friction fully used, no margin for any deviation of the forces)" if n else "")


def _span(x) -> str:
    x = np.asarray(x)
    lo, hi = float(np.min(x)), float(np.max(x))
    return f"{lo:.3g}" if abs(hi - lo) < 1e-12 else f"{lo:.3g} … {hi:.3g}"


def _case_path(spec, case) -> str:
    i = spec.load_cases.index(case)
    return f"load_cases[{i}]"
