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

import numpy as np

from ..models.kappa import KappaInputs, make_model
from ..models.strategy import hold_ratio
from ..physics import clamping as cl
from ..physics.grids import union
from ..records import dataclass
from ..results import StageOutput, StageResult, least, most, quantity, slug
from ..units import fmt
from .build import (Actuator, Verdict, actuator, bands, filled, grid_all, grid_any, grid_least_value,
                    grid_max, one, provenance_check, provenance_verdict, pto_secondary_torque)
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


@dataclass(frozen=True)
class _Floors:
    """What bounds one load case's forces from below [N] (arrays over the grid): F_min
    (eq. 2.5), F_κ,d (eq. 2.27), the zero-pressure floors F0 of both pulleys, the required
    safety factor and whether the speed-side floor s_f,req·F_min is on."""

    F_min: object
    F_k: object
    F0_p: object
    F0_s: object
    s_req: float
    floor: bool


def _bounds(name, b: _Floors):
    """Lower bounds (primary, secondary) [N] of an arrangement: F_κ,d on the clamped side,
    the speed-side floor on the other (when on), the zero-pressure floor on both."""
    speed = b.s_req * b.F_min if b.floor else 0.0
    if name == "up":      # secondary clamped at F_κ,d, primary speed-controlled
        return np.maximum(b.F0_p, speed), np.maximum(b.F0_s, b.F_k)
    return np.maximum(b.F0_p, b.F_k), np.maximum(b.F0_s, speed)


def _arrangement(name, model, inp, b: _Floors):
    """Forces of one arrangement (SI arrays over the grid) and which bound set them."""
    lo_p, lo_s = _bounds(name, b)
    held = hold_ratio(model, inp, b.F_min, lo_p, lo_s)
    binds = held.p_binds if name == "up" else ~held.p_binds   # the speed side's bound set it
    speed_floor = b.floor & binds & ((b.s_req * b.F_min) >= (b.F0_p if name == "up" else b.F0_s))
    zero_p = (held.p_binds & (b.F0_p >= lo_p)) | (~held.p_binds & (b.F0_s >= lo_s))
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


def engine_grid(sp, served):
    """The engine speeds of the band grid [rad/s]: GRID_POINTS from idle to the long-term
    over-speed and the served bands' own speeds — (M,) for one design (duplicates removed),
    (N, M) sorted over a batch (a band that falls on a grid point is there twice)."""
    if all(np.ndim(x) == 0 for x in [sp.idle, sp.overspeed] + [b.engine_speed for b in served]):
        return union(np.linspace(sp.idle, sp.overspeed, GRID_POINTS),
                     [b.engine_speed for b in served])
    inner = [b.engine_speed for b in served if b.band not in ("idle", "overspeed")]
    lo, hi, *_ = np.broadcast_arrays(sp.idle, sp.overspeed, *inner)
    lin = np.linspace(lo[:, 0], hi[:, 0], GRID_POINTS, axis=-1)
    mid = np.broadcast_to(bands(inner), lin.shape[:1] + (len(inner),))
    return np.sort(np.concatenate([lin, mid], axis=-1), axis=-1)


def _grid(spec, kin, g) -> _Grid:
    v, sp = spec.variator, spec.engine.speeds
    served = [b for b in kin.bands if b.served]
    w_e = engine_grid(sp, served)
    labels = [next((b.band for b in served if abs(b.engine_speed - w) < 1e-9), "") for w in w_e] \
        if w_e.ndim == 1 else []
    r = np.clip(kin.load_speed / (kin.initial_belt_ratio * kin.final_belt_ratio * w_e), g.ud, g.od)
    geom = g.at(r)
    beta = v.half_sheave_angle
    inp = KappaInputs(r, geom["wrap_primary"], geom["wrap_secondary"], v.traction_coefficient, beta)
    w_s = filled(r, kin.secondary_speed)
    return _Grid(w_e, labels, r, geom, inp, w_s / r, w_s)


def _solve_arrangement(which, model, grid, load, spec, actuators):
    """One arrangement's forces, Ψ, safety factors and pressures over the grid; ``which`` its
    (name, description), ``load`` the case's (τ_s [N·m], F_min, F_κ,d [N]), ``actuators`` the
    (primary, secondary) Actuator."""
    (aname, desc), (tau_s, F_min, F_k), (a_p, a_s) = which, load, actuators
    c, v = spec.clamping, spec.variator
    mu, beta, r = v.traction_coefficient, v.half_sheave_angle, grid.r
    F0_p, F0_s = a_p.floor(grid.w_p, grid.Rp), a_s.floor(grid.w_s, grid.Rs)
    Fp, Fs, k, low, zero_p = _arrangement(aname, model, grid.inp, _Floors(
        F_min, F_k, F0_p, F0_s, c.required_safety_factor, c.speed_side_floor))
    psi_s = cl.normalized_torque(tau_s, grid.Rs, Fs, mu, beta)
    psi_p = cl.normalized_torque(tau_s * r, grid.Rp, Fp, mu, beta)
    sf_p, sf_s = Fp / F_min, Fs / F_min
    sf = np.minimum(sf_p, sf_s)          # NaN (no equilibrium) stays NaN
    # ≥ 0 by construction (the forces are at least the zero-pressure floors); only rounding
    pp = np.maximum(a_p.pressure(Fp, grid.w_p, grid.Rp), 0.0)
    ps = np.maximum(a_s.pressure(Fs, grid.w_s, grid.Rs), 0.0)
    in_range = model.in_range(grid.inp, psi_s) & np.isfinite(k)
    sf_min = grid_least_value(sf)
    p_max = one(grid_max(np.maximum(pp, ps)))   # NaN where κ has no solution
    return Arrangement(aname, desc, low, zero_p, in_range, Fp, Fs, k, psi_p, psi_s, sf_p, sf_s,
                       sf, pp, ps, sf_min, p_max)


def _held(arr, F_floor):
    """Both pulleys at or above ``F_floor`` [N] at every point: the floor compared as forces,
    F ≥ s F_min, exact — a pulley held at the floor gets that very number (``_bounds``), while
    the ratio F/F_min would round (NaN: no equilibrium, not held)."""
    return (arr.force_primary >= F_floor) & (arr.force_secondary >= F_floor)


def _arrangement_verdicts(spec, case, arr, cr) -> list[Verdict]:
    """kappa_solved (present only where κ has no equilibrium somewhere), no_slip, safety,
    pressure, kappa_range of one arrangement of one load case."""
    k, s_req, F_min = arr.kappa, spec.clamping.required_safety_factor, cr.force_min
    p_lim = spec.actuation.max_pressure
    tag = f"{slug(case.name)}.{arr.name}"
    side_path = "clamping.speed_side_floor" if arr.name == "down" else "clamping.c_s"
    if np.ndim(arr.safety_min) == 0:          # one design: the input that caused it
        i_w = least(arr.safety)[1]
        crit = "primary" if arr.safety_primary[i_w] <= arr.safety_secondary[i_w] else "secondary"
        side_path = _safety_path(spec, case, arr.name, crit,
                                 float(np.max(np.abs(cr.torque_secondary))))
    out = ~arr.kappa_in_range & np.isfinite(k)
    psi_s = arr.psi_secondary
    any_out = grid_any(out)
    return [
        Verdict(f"clamping.kappa_solved.{tag}", False, None, None, "-", "clamping.kappa_model",
                present=~grid_all(np.isfinite(k))),
        Verdict(f"clamping.no_slip.{tag}", ~grid_any(~_held(arr, F_min)), arr.safety_min, 1.0,
                "-", side_path),     # NaN (no equilibrium) counts as slipping
        Verdict(f"clamping.safety.{tag}", grid_all(_held(arr, s_req * F_min)), arr.safety_min,
                s_req, "-", side_path),
        Verdict(f"clamping.pressure.{tag}", arr.pressure_max <= p_lim, arr.pressure_max, p_lim,
                "bar", "actuation.max_pressure"),
        Verdict(f"clamping.kappa_range.{tag}", ~any_out,
                np.where(any_out, grid_max(np.where(out, psi_s, -np.inf)), grid_max(psi_s)),
                None, "-", _case_path(spec, case) or "clamping.kappa_model", "warning"),
    ]


def _arrangement_checks(case, arr, grid, model, F_min, vs) -> list:
    """The messages of ``_arrangement_verdicts`` for one design."""
    r, k, sf = grid.r, arr.kappa, arr.safety
    solved_v, slip_v, safety_v, pressure_v, range_v = vs
    s_req, p_lim = safety_v.limit, pressure_v.limit
    aname = arr.name
    checks = []
    if solved_v.present:
        bad = ~np.isfinite(k)
        checks.append(solved_v.check(NAME, f"{case.name}, {aname}: κ model '{model.name}' has no "
                                           f"equilibrium at r = {_span(r[bad])} (beyond its slip "
                                           "limit)"))
    i_w = least(sf)[1]
    crit = "primary" if arr.safety_primary[i_w] <= arr.safety_secondary[i_w] else "secondary"
    slip = ~_held(arr, F_min)                 # NaN (no equilibrium) counts as slipping
    checks.append(slip_v.check(NAME, (
        f"{case.name}, {aname}: both pulleys hold the torque (s_f ≥ 1, Ψ ≤ 1) at every point"
        + _at_limit(sf) if slip_v.passed else
        f"{case.name}, {aname}: the {crit} pulley slips (s_f = {arr.safety_min:.3f} < 1, "
        f"Ψ = {1 / arr.safety_min:.3f} > 1) at {int(slip.sum())} of {slip.size} points, "
        f"r = {_span(r[slip])}")))
    what = arr.description.split(':')[0]
    checks.append(safety_v.check(
        NAME, f"{case.name}, {what}: least safety factor {arr.safety_min:.3f} ({crit} pulley, "
              f"r = {r[i_w]:.3f}) ≥ required {s_req:g}",
        fail=f"{case.name}, {what}: the {crit} pulley's safety factor {arr.safety_min:.3f} "
             f"(r = {r[i_w]:.3f}) is below the required {s_req:g}"))
    pp, ps = arr.pressure_primary, arr.pressure_secondary
    i_p = most(np.maximum(pp, ps))[1]
    side = "primary" if pp[i_p] >= ps[i_p] else "secondary"
    checks.append(pressure_v.check(
        NAME, f"{case.name}, {aname}: highest pulley pressure ({side}, r = {r[i_p]:.3f}) within "
              "the maximum",
        fail=f"{case.name}, {aname}: the {side} pulley needs {fmt(arr.pressure_max, 'bar', '.1f')} "
             f"(r = {r[i_p]:.3f}), more than the {fmt(p_lim, 'bar', '.1f')} the actuation gives"))
    out = ~arr.kappa_in_range & np.isfinite(k)
    psi_s = arr.psi_secondary
    checks.append(range_v.check(NAME, (
        f"{case.name}, {aname}: κ model '{model.name}' used outside its range "
        f"(valid: {model.validity}) at {int(out.sum())} of {out.size} points: "
        f"r = {_span(r[out])}, Ψ_s = {_span(psi_s[out])}") if not range_v.passed else
        f"{case.name}, {aname}: κ model '{model.name}' inside its range ({model.validity})"))
    return checks


def _rated_power_verdict(spec, cases) -> Verdict:
    v = spec.variator
    cont = [grid_max(cr.power_secondary) for cr in cases if cr.kind == "continuous"]
    p_s_max = np.maximum.reduce(np.broadcast_arrays(*cont)) if cont else 0.0
    return Verdict("clamping.rated_power", p_s_max <= v.rated_power, p_s_max, v.rated_power,
                   "kW", "variator.rated_power")


def _rated_power_check(spec, vd):
    v = spec.variator
    return vd.check(NAME, "largest continuous power through the variator within its rating",
                    fail=f"the continuous power through the variator, {fmt(vd.value, 'kW', '.3g')}"
                         f", exceeds its rating of {fmt(v.rated_power, 'kW', '.3g')}")


def solve(spec, kin, geometry):
    """(ClampingResult, its _Grid, the κ model): the stage's numbers for one design or a batch
    (stages/build.py: over designs)."""
    c, act, v = spec.clamping, spec.actuation, spec.variator
    mu, beta = v.traction_coefficient, v.half_sheave_angle
    model = make_model(c)
    actuators = [actuator("primary", act.primary, act.oil_density, v.radius_max, beta),
                 actuator("secondary", act.secondary, act.oil_density, v.radius_max, beta)]
    a_p, a_s = actuators
    grid = _grid(spec, kin, geometry.solved)
    r, Rs = grid.r, grid.Rs
    cases = []
    for case in spec.load_cases:
        tau_s, basis = pto_secondary_torque(case, spec, kin, r)
        F_min = cl.f_min(tau_s, Rs, mu, beta)
        F_k = cl.f_kappa(tau_s, Rs, c.c_s, c.tau_max, mu, beta)
        arrs = [_solve_arrangement(which, model, grid, (tau_s, F_min, F_k), spec, (a_p, a_s))
                for which in ARRANGEMENTS.items()]
        cases.append(LoadCaseResult(case.name, case.kind, basis, arrs, tau_s,
                                    tau_s * r, tau_s * grid.w_s, F_min, F_k))
    return ClampingResult(
        kappa_model=model.name, kappa_source=model.source, kappa_validity=model.validity,
        speed_side_floor=c.speed_side_floor, band_labels=grid.labels, actuators=actuators,
        cases=cases, engine_speed=grid.w_e, ratio=r, primary_speed=grid.w_p,
        secondary_speed=grid.w_s, radius_primary=grid.Rp, radius_secondary=Rs,
        dradius_primary_dratio=grid.geom["dradius_primary_dratio"],
        dradius_secondary_dratio=grid.geom["dradius_secondary_dratio"],
        spring_force=a_s.spring(Rs), required_safety_factor=c.required_safety_factor, c_s=c.c_s,
        tau_max=c.tau_max, max_pressure=act.max_pressure), grid, model


def verdicts(spec, res) -> list[Verdict]:
    """The stage's checks as numbers, in the order of its checks (one design or a batch)."""
    out = []
    for case, cr in zip(spec.load_cases, res.cases):
        for arr in cr.arrangements:
            out += _arrangement_verdicts(spec, case, arr, cr)
    model = make_model(spec.clamping)
    return out + [_rated_power_verdict(spec, res.cases),
                  provenance_verdict(NAME, model, spec.variator, "clamping.kappa_model")]


def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    result, grid, model = solve(spec, needs.kinematics, needs.geometry)
    vs = verdicts(spec, result)
    checks, i = [], 0
    for case, cr in zip(spec.load_cases, result.cases):
        for arr in cr.arrangements:
            checks += _arrangement_checks(case, arr, grid, model, cr.force_min, vs[i:i + 5])
            i += 5
    checks.append(_rated_power_check(spec, vs[i]))
    checks.append(provenance_check(NAME, model, spec.variator, "clamping.kappa_model"))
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


def _safety_path(spec, case, aname, crit, tau_s_max) -> str:
    """The input a safety or no-slip check points at: the speed-side floor when the pulley
    the κ equilibrium sets is the weak one; on the clamped pulley (F_κ,d), the load case when
    its secondary torque exceeds the strategy's τ_max (a raised load, not c_s, is the cause),
    else c_s."""
    if crit != ("secondary" if aname == "up" else "primary"):
        return "clamping.speed_side_floor"
    if tau_s_max <= spec.clamping.tau_max * (1 + 1e-9):    # τ_s = P/ω: rounding
        return "clamping.c_s"
    i = spec.load_cases.index(case)
    if case.torque is not None:
        return f"load_cases[{i}].torque"
    return "load.power" if case.power == "rated" else f"load_cases[{i}].power"


def _case_path(spec, case) -> str:
    i = spec.load_cases.index(case)
    return f"load_cases[{i}]"
