"""Stage 5 — control: linearized shift dynamics, the pressure and speed loops, gains.

Steps (one function each): grid → steady state and linearization → validity checks →
frequency grid → inner-loop design → inner evaluation → outer-loop design → outer
evaluation → checks.

1. Operating grid (eq. 2.18): ω_e × ω̇_e at the target generator speed and a load
   case's secondary torque, for up- and down-shifting (appendix A.1).  At each point
   the steady F_σ and M1 … M5 of eq. 2.19 (models/speedloop.py).  Points
   where σ_Ide ≤ 0, the ratio is outside UD … OD, or no positive F_σ holds the point
   are reported and left out of the design (a model evaluated where it makes no
   physical sense is not designed on).
2. Plants G_v = M4/(s − M1), G_d = (M3 s + M2)/(s − M1) (eq. 2.20–2.22).  A down-shift
   plant has M4 < 0 (more F_σ on the secondary lowers ω_g); the speed controller acts
   with the sign that makes the feedback negative, sign(M4) C_v, so gains are > 0.
3. Valve G_h: parametric (exact delay) or measured FRF, one or more valve points.
4. Loops (eq. 2.35–2.37): S_h = 1/(1 + G_h C_h), T_h = G_h C_h S_h,
   S_v = 1/(1 + sign(M4) G_v T_h C_v), S_d = G_d S_v; bounds of eq. 2.33/2.34.
5. Stability: Nyquist count with the exact delay and the open-loop RHP poles
   (physics.control), gain and phase margins.
6. Gains: the whole set of K > 0 meeting every bound at every point with stability and
   the margins — inner loop first, then the outer with T_h of the chosen inner gain —
   or, with ``control.gains``, the as-built gains checked.

Checks: control.sigma_valid (warning), control.kappa_range (warning),
control.open_loop (warning), control.inner.design / control.outer.design (a feasible
gain exists; design mode), control.inner.{stable, margins, sensitivity},
control.outer.{stable, margins, speed_sensitivity, disturbance_sensitivity}.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..models.kappa import KappaInputs, make_model
from ..models.shift import REGISTRY as SHIFT_MODELS
from ..models.speedloop import SpeedLoop
from ..physics import control as ctl
from ..units import fmt, num, to_unit
from ..results import NOJSON, StageOutput, StageResult, make_check, quantity
from .build import Valve, pto_secondary_torque
from .clamping import ClampingResult
from .geometry import GeometryResult, Solved
from .kinematics import KinematicsResult

NAME = "control"
TITLE = "Control: shift dynamics, pressure and speed loops (section 2.4, eq. 2.17–2.38)"

INNER_UNIT, OUTER_UNIT = "1/N", "N/(rad/s)"
DIRECTIONS = ("up", "down")
NAN = float("nan")


def applies(spec) -> bool:
    return spec.control is not None


@dataclass
class OperatingPoint:
    direction: str
    valid: bool
    excluded: str                          # why it is left out of the design ("" if not)
    kappa_in_range: bool
    open_loop_unstable: bool
    arrangement: str = ""                  # A.1's up/down, or floored (the σ side at its floor)
    arrangement_reason: str = ""           # why that arrangement at this point
    stable: bool | None = None             # at the chosen / as-built gains (evaluation)
    passed: bool | None = None
    worst_bound: str = ""                  # which outer bound has the least margin
    engine_speed: float = quantity("rpm", default=NAN)
    engine_acceleration: float = quantity("rpm/s", default=NAN)
    ratio: float = quantity("-", default=NAN)
    sigma: float = quantity("1/(rad*N)", "σ_Ide(r), table 2.1", default=NAN)
    kappa: float = quantity("-", default=NAN)
    psi_secondary: float = quantity("-", default=NAN)
    force_held: float = quantity("kN", "the held pulley's force: F_κ (eq. 2.27), or s_f,req "
                                       "F_min where floored", default=NAN)
    force_sigma: float = quantity("kN", "the speed-controlled pulley's steady F_σ (A.25/A.26)",
                                  default=NAN)
    force_primary: float = quantity("kN", default=NAN)
    force_secondary: float = quantity("kN", default=NAN)
    safety_primary: float = quantity("-", "F_p/F_min", default=NAN)
    safety_secondary: float = quantity("-", "F_s/F_min", default=NAN)
    pressure_primary: float = quantity("bar", "commanded chamber pressure (eq. 2.8)", default=NAN)
    pressure_secondary: float = quantity("bar", "commanded chamber pressure (eq. 2.9)",
                                         default=NAN)
    m1: float = quantity("1/s", "∂ω̇_g/∂ω_g", default=NAN)
    m2: float = quantity("1/s", "∂ω̇_g/∂ω_e", default=NAN)
    m3: float = quantity("-", "∂ω̇_g/∂ω̇_e = ω_g/ω_e", default=NAN)
    m4: float = quantity("rad/s^2/N", "∂ω̇_g/∂F_σ", default=NAN)
    m5: float = quantity("rad/s^2/(N*m)", "∂ω̇_g/∂τ_s", default=NAN)
    speed_sensitivity: float = quantity("dB", "worst |S_v| in its band", default=NAN)
    speed_sensitivity_frequency: float = quantity("Hz", default=NAN)
    disturbance_sensitivity: float = quantity("dB", "worst |S_d| in its band", default=NAN)
    disturbance_sensitivity_frequency: float = quantity("Hz", default=NAN)
    speed_margin: float = quantity("dB", "bound − worst |S_v| (> 0: met)", default=NAN)
    disturbance_margin: float = quantity("dB", "bound − worst |S_d| (> 0: met)", default=NAN)
    gain_margin_upper: float = quantity("dB", "how far the gain may rise before a pole crosses "
                                              "(null: no limit)", default=NAN)
    gain_margin_lower: float = quantity("dB", "how far it may fall (null: no limit, the open "
                                              "loop is stable)", default=NAN)
    phase_margin: float = quantity("deg", default=NAN)
    crossover: float = quantity("Hz", default=NAN)


@dataclass
class ValvePoint:
    name: str
    source: str
    stable: bool | None
    passed: bool | None
    delay: float = quantity("ms")
    sensitivity: float = quantity("dB", "worst |S_h| in its band", default=NAN)
    sensitivity_frequency: float = quantity("Hz", default=NAN)
    margin: float = quantity("dB", "bound − worst |S_h| (> 0: met)", default=NAN)
    gain_margin_upper: float = quantity("dB", "null: no limit", default=NAN)
    gain_margin_lower: float = quantity("dB", "null: no limit", default=NAN)
    phase_margin: float = quantity("deg", default=NAN)
    crossover: float = quantity("Hz", default=NAN)


@dataclass
class LoopDesign:
    loop: str                  # inner | outer
    structure: str             # P | PI
    mode: str                  # design | check
    gain_unit: str
    feasible: bool
    reason: str                # why this gain (design) / where it falls short
    limits: list[str]          # what bounds the feasible set, or what makes it empty
    intervals: list[list[float]]   # feasible K intervals [lo, hi] in gain_unit (design)
    gain: float = float("nan")                 # the gain used (recommended or as built), SI
    integral_time: float = quantity("s", "PI only", default=float("nan"))
    shortfall: float = quantity("dB", "most-violated requirement at the best gain (design)",
                                default=float("nan"))


@dataclass
class ControlResult(StageResult):
    model: str
    strategy: str
    sigma_source: str
    sigma_zero_ratios: list[float]     # where σ_Ide changes sign inside UD … OD
    kappa_model: str
    load_case: str
    bounds: list[dict]
    frequency_count: int
    frequency_note: str
    valves: list[ValvePoint]
    points: list[OperatingPoint]
    inner: LoopDesign
    outer: LoopDesign
    load_speed: float = quantity("rpm")
    torque_secondary: float = quantity("N*m")
    frequency_min: float = quantity("Hz")
    frequency_max: float = quantity("Hz")
    gain_margin_required: float = quantity("dB")
    phase_margin_required: float = quantity("deg")
    # figures only (not in JSON): |S| over the grid
    freq: np.ndarray = field(default=None, metadata=NOJSON)
    s_h: np.ndarray = field(default=None, metadata=NOJSON)
    s_v: np.ndarray = field(default=None, metadata=NOJSON)
    s_d: np.ndarray = field(default=None, metadata=NOJSON)


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult
    clamping: ClampingResult


# --- model construction ------------------------------------------------------------------
def speed_loop(spec, kin, geo: Solved) -> tuple[SpeedLoop, Solved, object]:
    """The SpeedLoop of a spec (also used by the tests): the control section's shift model,
    the clamping section's κ model, the solved geometry (each ratio solved once)."""
    v, c = spec.variator, spec.clamping
    model = make_model(c)
    mu, t2 = v.traction_coefficient, 2 * np.tan(v.half_sheave_angle)
    cache: dict = {}

    def solved(r):   # the same ratios are asked for again and again: solve them once
        r = np.asarray(r, float)
        key = r.tobytes()
        if key not in cache:
            g = geo.at(r)
            h = 1e-6 * r
            ddp = (geo.at(r + h)["dradius_primary_dratio"]
                   - geo.at(r - h)["dradius_primary_dratio"]) / (2 * h)
            dr_dxp = 1 / (t2 * g["dradius_primary_dratio"])
            cache[key] = ((g["radius_secondary"], g["dradius_secondary_dratio"], dr_dxp,
                           -dr_dxp ** 2 * t2 * ddp), geo.kappa_inputs(r, mu))
        return cache[key]

    def kappa(r, psi):   # (κ, ∂κ/∂r, ∂κ/∂Ψ_s) of the κ model: closed form or its differences
        return model.derivatives(solved(r)[1], psi)

    def kappa_p(r, psi_p):
        return model.kappa_primary_clamped(solved(r)[1], psi_p)

    shift = SHIFT_MODELS.get(spec.control.shift_model)
    loop = SpeedLoop(kin.initial_belt_ratio, kin.final_belt_ratio, v.half_sheave_angle, mu,
                     c.c_s, c.tau_max, shift.from_control(getattr(spec.control, shift.section)),
                     lambda r: solved(r)[0], kappa, kappa_p, c.required_safety_factor)
    return loop, geo, model


# --- 1. grid -----------------------------------------------------------------------------
@dataclass
class _Grid:
    w_g: float               # generator speed [rad/s]
    case: object             # the load case
    tau_s: float             # its secondary torque [N·m]
    we: np.ndarray           # engine speed per point [rad/s]
    ae: np.ndarray           # engine acceleration per point [rad/s²]
    r: np.ndarray            # ratio needed per point [-]
    in_ratio: np.ndarray     # inside UD … OD


def _grid(spec, kin, loop) -> _Grid:
    """The operating grid of eq. 2.18 at the grid's generator speed and load case."""
    c = spec.control
    w_g = c.grid.load_speed or spec.load.speed
    case = (next(lc for lc in spec.load_cases if lc.name == c.grid.load_case)
            if c.grid.load_case else next(lc for lc in spec.load_cases if lc.kind == "continuous"))
    tau_s = float(pto_secondary_torque(case, spec, kin, np.ones(1))[0][0])
    if case.power is not None:     # a power case: the torque at this grid's generator speed
        tau_s *= spec.load.speed / w_g
    we, ae = np.meshgrid(np.asarray(c.grid.engine_speed), np.asarray(c.grid.engine_acceleration),
                         indexing="ij")
    we, ae = we.ravel(), ae.ravel()
    r = loop.ratio(w_g, we)
    in_ratio = (r >= kin.ud * (1 - 1e-9)) & (r <= kin.od * (1 + 1e-9))
    return _Grid(w_g, case, tau_s, we, ae, r, in_ratio)


# --- 2. steady state and linearization ---------------------------------------------------
SIDE = {"p": "primary", "s": "secondary"}


def _exclusion(grid, i, model, bad, d, M) -> str:
    """Why point i is left out of the design ("" if it is designed on); ``d`` a _Direction."""
    F, st = d.F, d.st
    if not grid.in_ratio[i]:
        return "ratio outside UD … OD"
    if bad[i]:
        return model.not_physical_reason(grid.r[i])
    if not np.isfinite(F[i]):
        return "no positive F_σ holds the point"
    if st.F_min[i] >= F[i]:
        return (f"F_σ = {fmt(F[i], 'kN', '.2f')} is below F_min = {fmt(st.F_min[i], 'kN', '.2f')}: "
                f"the σ side ({SIDE[d.input[i]]}) would slip (Ψ ≥ 1)")
    for side, F_side, F0 in (("p", d.F_p, d.F0_p), ("s", d.F_s, d.F0_s)):
        if F_side[i] < F0[i]:
            role = "σ" if side == d.input[i] else "held"
            return (f"the {role} pulley ({SIDE[side]}) at {fmt(F_side[i], 'kN', '.2f')} is below "
                    f"its zero-pressure force c_f ω² + F_k = {fmt(F0[i], 'kN', '.2f')}: its "
                    "chamber would need p < 0")
    if not all(np.isfinite(m[i]) for m in M):
        return "κ or its derivatives undefined here (no κ equilibrium)"
    return ""


@dataclass
class _Direction:
    """One direction's steady state over the grid (floored where the floor binds)."""

    F: np.ndarray            # the speed-controlled force F_σ [N]
    M: list                  # M1 … M5
    st: object               # LoopState at F
    arrangement: list        # name per point
    reason: list             # why per point
    input: list              # "p" / "s": the speed-controlled pulley per point
    F_p: np.ndarray = None
    F_s: np.ndarray = None
    F0_p: np.ndarray = None
    F0_s: np.ndarray = None


def _merge(mask, a, b):
    """a where mask is False, b where True, field by field (LoopState / ShiftState / arrays)."""
    if hasattr(a, "__dataclass_fields__"):
        return replace(a, **{f: _merge(mask, getattr(a, f), getattr(b, f))
                             for f in a.__dataclass_fields__})
    return np.where(mask, b, a)


def _solve(loop, grid, arr):
    with np.errstate(invalid="ignore", divide="ignore"):
        F = loop.steady_force(grid.w_g, grid.we, grid.ae, grid.tau_s, arr)
        F = np.where(grid.in_ratio, F, np.nan)
        Fs = np.where(np.isfinite(F), F, 1.0)   # only to evaluate; these points are excluded
        M = loop.jacobian(grid.w_g, grid.we, grid.ae, Fs, grid.tau_s, arr)
        st = loop.state(grid.w_g, grid.we, Fs, grid.tau_s, arr)
    return F, list(M), st


def _direction(loop, grid, d, floor_on, acts) -> _Direction:
    """A.1's arrangement for direction d, and the floored one where F_σ < s_f,req F_min."""
    base = loop.arrangement(d)
    F, M, st = _solve(loop, grid, base)
    n = len(F)
    names, reasons = [d] * n, ["appendix A.1's " + ("up" if d == "up" else "down")
                               + "-shift arrangement"] * n
    inputs = [base.input_side] * n
    floored = floor_on & np.isfinite(F) & (F < loop.s_req * st.F_min)
    if np.any(floored):
        fa = loop.arrangement(f"{d}, floored")
        F2, M2, st2 = _solve(loop, grid, fa)
        for i in np.nonzero(floored)[0]:
            names[i], inputs[i] = fa.name, fa.input_side
            reasons[i] = (f"A.1's F_σ = {fmt(F[i], 'kN', '.2f')} would be below s_f,req F_min = "
                          f"{fmt(loop.s_req * st.F_min[i], 'kN', '.2f')} "
                          "(clamping.speed_side_floor): the σ side is held there and the speed "
                          f"controller acts on the {SIDE[fa.input_side]}")
        F = np.where(floored, F2, F)
        M = [np.where(floored, b, a) for a, b in zip(M, M2)]
        st = _merge(floored, st, st2)
    act_p, act_s = acts
    R_p = st.r * st.R_s
    return _Direction(F, M, st, names, reasons, inputs, st.F_p, st.F_s,
                      act_p.floor(st.w_p, R_p), act_s.floor(st.w_s, st.R_s))


def _points(spec, loop, geo, kmodel, grid, acts) -> tuple[list, list[int]]:
    """Every grid point in both directions: its arrangement, steady F_σ, forces, pressures,
    M1 … M5, and why a point is left out of the design; with the indices designed on."""
    v = spec.variator
    sig, bad = loop.model.shift_constant(grid.r), loop.model.not_physical(grid.r)
    at_r = geo.at(grid.r)
    inp = KappaInputs(grid.r, at_r["wrap_primary"], at_r["wrap_secondary"],
                      v.traction_coefficient, v.half_sheave_angle)
    act_p, act_s = acts
    pts, valid = [], []
    for d in DIRECTIONS:
        dd = _direction(loop, grid, d, spec.clamping.speed_side_floor, acts)
        st, F, M = dd.st, dd.F, dd.M
        k_ok = np.asarray(kmodel.in_range(inp, st.psi), bool)
        R_p = st.r * st.R_s
        p_p = act_p.pressure(dd.F_p, st.w_p, R_p)
        p_s = act_s.pressure(dd.F_s, st.w_s, st.R_s)
        for i in range(len(grid.we)):
            why = _exclusion(grid, i, loop.model, bad, dd, M)
            m = [float(x[i]) if not why else NAN for x in M]
            solved = np.isfinite(F[i])         # κ, Ψ_s, forces are defined only at a solution
            val = (lambda x: float(x[i]) if solved else NAN)   # noqa: E731
            pts.append(OperatingPoint(
                d, not why, why, bool(k_ok[i]), bool(not why and M[0][i] > 0),
                arrangement=dd.arrangement[i], arrangement_reason=dd.reason[i],
                engine_speed=float(grid.we[i]), engine_acceleration=float(grid.ae[i]),
                ratio=float(grid.r[i]), sigma=float(sig[i]), kappa=val(st.kappa),
                psi_secondary=val(st.psi), force_held=float(st.F_held[i]), force_sigma=val(F),
                force_primary=val(dd.F_p), force_secondary=val(dd.F_s),
                safety_primary=val(dd.F_p / st.F_min), safety_secondary=val(dd.F_s / st.F_min),
                pressure_primary=val(p_p), pressure_secondary=val(p_s),
                m1=m[0], m2=m[1], m3=m[2], m4=m[3], m5=m[4]))
            if not why:
                valid.append(len(pts) - 1)
    return pts, valid


# --- 3. validity checks ------------------------------------------------------------------
def _sigma_check(loop, kin, grid, pts):
    n_pts = len(grid.we)
    r, in_ratio = grid.r, grid.in_ratio
    r_lo, r_hi = float(np.min(r[in_ratio])) if in_ratio.any() else kin.ud, \
        float(np.max(r[in_ratio])) if in_ratio.any() else kin.od
    zeros = loop.model.sign_changes(min(r_lo, kin.ud), max(r_hi, kin.od))
    bad = loop.model.not_physical(r[:n_pts])
    bad_sigma = [p for k, p in enumerate(pts[:n_pts]) if bad[k] and in_ratio[k]]
    rng = np.linspace(kin.ud, kin.od, 2001)
    neg = rng[loop.model.not_physical(rng)]
    msg = ("σ_Ide > 0 over UD … OD" if not len(neg) else
           f"σ_Ide ≤ 0 for r_ω {neg.min():.3g} … {neg.max():.3g} inside the variator's range "
           f"{kin.ud:.3g} … {kin.od:.3g} (sign change at r ≈ "
           f"{', '.join(f'{z:.3f}' for z in zeros)}): the Ide model is not physical there; "
           + (f"{len(bad_sigma)} engine speed(s) × accelerations left out of the design: "
              + ", ".join(sorted({f"{fmt(p.engine_speed, 'rpm', '.0f')} (r = {p.ratio:.3f})"
                                  for p in bad_sigma}))
              if bad_sigma else "no grid point falls there"))
    return zeros, make_check("control.sigma_valid", NAME, passed=not len(neg),
                             value=float(neg.max()) if len(neg) else None, limit=None, unit="-",
                             message=msg, severity="warning", spec_path="control.sigma_ide")


def _model_checks(kmodel, pts, n_valid):
    """κ range, slip and open-loop stability over the grid (warnings)."""
    krange = [p for p in pts if p.valid and not p.kappa_in_range]
    slipping = [p for p in pts if "slip" in p.excluded]
    unstable_ol = [p for p in pts if p.open_loop_unstable]
    return [
        make_check(
            "control.kappa_range", NAME, passed=not krange, value=len(krange), limit=0, unit="-",
            message=(f"κ model '{kmodel.name}' inside its range ({kmodel.validity}) at every point"
                     if not krange else
                     f"κ model '{kmodel.name}' used outside its range ({kmodel.validity}) at "
                     f"{len(krange)} of {n_valid} design points (Ψ_s "
                     f"{min(p.psi_secondary for p in krange):.3g} … "
                     f"{max(p.psi_secondary for p in krange):.3g})"),
            severity="warning", spec_path="clamping.kappa_model"),
        make_check(
            "control.slip", NAME, passed=not slipping, value=len(slipping), limit=0, unit="-",
            severity="warning", spec_path="control.grid",
            message=("no operating point needs the σ side below F_min" if not slipping else
                     f"{len(slipping)} point(s) would need F_σ < F_min (the σ side slips; the Ide "
                     "model assumes no gross slip) and are left out of the design: "
                     + _pts(slipping))),
        make_check(
            "control.open_loop", NAME, passed=not unstable_ol, value=len(unstable_ol), limit=0,
            unit="-", severity="warning", spec_path="control.grid",
            message=("every design point's open loop is stable (M1 < 0)" if not unstable_ol else
                     f"open loop unstable (M1 > 0) at {len(unstable_ol)} point(s): "
                     + ", ".join(_point_label(p)
                                 for p in unstable_ol[:6])
                     + (" …" if len(unstable_ol) > 6 else "")
                     + "; the Nyquist count includes these poles")),
    ]


def _provenance_check(spec, model, pts):
    """The shift model against what its constants were fitted on: declared at all, the same
    variator type, the design points' ratios inside the fitted range (warning)."""
    f, vt = model.fitted_on, spec.variator.type
    path = f"control.{model.section}.fitted_on"
    if not f.source:
        return make_check("control.model_provenance", NAME, passed=False, value=None, limit=None,
                          unit="-", severity="warning", spec_path=f"control.{model.section}",
                          message=f"shift model '{model.name}': the provenance of its constants "
                                  f"is not declared ({path}); its validity cannot be judged")
    issues = []
    if f.variator_type is not None and f.variator_type != vt:
        issues.append(f"fitted on a {f.variator_type} variator, used on a {vt}")
    design = [p for p in pts if p.valid]
    if f.ratio is not None:
        out = [p for p in design if not f.ratio[0] <= p.ratio <= f.ratio[1]]
        if out:
            issues.append(f"{len(out)} of {len(design)} design points outside its ratio range "
                          f"{f.ratio[0]:g} … {f.ratio[1]:g}")
    return make_check(
        "control.model_provenance", NAME, passed=not issues, value=None, limit=None, unit="-",
        severity="warning", spec_path=path,
        message=(f"shift model '{model.name}' ({f.source}) used inside what it was fitted on"
                 if not issues else f"shift model '{model.name}' ({f.source}): "
                 + "; ".join(issues)))


# --- 4. frequency grid -------------------------------------------------------------------
@dataclass
class _Freq:
    """The frequency grid and the valve responses on it (and on a coarse search grid)."""

    valves: list             # build.Valve per valve point
    coarse: np.ndarray       # [rad/s] coarse log grid for the caps and the grid's top
    Hc: np.ndarray           # G_h on it (valves, coarse)
    w_lo: float
    w_top: float
    t_max: float             # largest valve delay [s]
    edges: list              # the bounds' band edges (on the grid exactly)
    data_end: list           # last measured frequency of every FRF valve
    inner_cap: float
    w: np.ndarray = None
    H: np.ndarray = None

    def regrid(self, w_top, points):
        self.w_top = w_top
        self.w = ctl.frequency_grid(self.w_lo, w_top, self.t_max, points, anchors=self.edges)
        self.H = np.array([v.response(self.w) for v in self.valves])


def _frequencies(c, base) -> _Freq:
    """Every band, and past the last crossover of every gain searched.

    The gains searched are capped at 4× the largest gain of the first two crossings of the
    negative real axis (beyond them a delayed loop is unstable) and at GAIN_HEADROOM× the
    bounds' need; a coarse log grid finds where K_cap |L0| < 0.5.
    """
    b = c.bounds
    bands = [b.inner_sensitivity, b.speed_sensitivity, b.disturbance_sensitivity]
    w_lo = min(x.below for x in bands) / 1000
    w_band = 10 * max(x.below for x in bands)
    coarse = np.geomspace(w_lo, 1e7, 1400)
    valves = [Valve(v, base) for v in c.valve]
    Hc = np.array([v.response(coarse) for v in valves])
    data_end = [v.data_end for v in valves if v.data_end is not None]
    need_h = 1 / (10 ** (b.inner_sensitivity.max / 20))
    inner_cap = ctl.search_cap(Hc, coarse, need_h, b.inner_sensitivity.below)
    w_top = max(ctl.grid_top(Hc, coarse, inner_cap), w_band)
    if data_end:   # measured data: the grid ends with the data; gains still loud there are unproven
        w_top = min(w_top, min(data_end))
        inner_cap = min(inner_cap, 0.5 / float(np.max(np.abs(
            np.array([v.response(np.array([w_top])) for v in valves])))))
    t_max = max((v.delay for v in c.valve), default=0.0)
    _bounded_grid(c, w_lo, w_top, t_max)
    fq = _Freq(valves, coarse, Hc, w_lo, w_top, t_max, [x.below for x in bands], data_end,
               inner_cap)
    fq.regrid(w_top, c.frequency_points)
    return fq


def _bounded_grid(c, w_lo, w_top, t_max, outer=False):
    """The grid must reach where the loop has lost its gain, in steps that resolve the delay:
    a valve that never rolls off (a pure gain with a delay), or a shift model whose constants
    make the speed loop far faster than any variator, would need hundreds of thousands of
    frequencies — a spec problem at control.valve or at the shift model's section, with the
    limit in the message."""
    from ..spec.consistency import MAX_FREQUENCIES   # one limit, checked there first
    from ..spec.errors import SpecProblem

    n = ctl.grid_size(w_lo, w_top, t_max, c.frequency_points)
    if n <= MAX_FREQUENCIES:
        return
    said = (f"the {'speed' if outer else 'pressure'} loop keeps its gain up to "
            f"{w_top / (2 * math.pi):.3g} Hz, so the frequency grid would need {n} points "
            f"(limit {MAX_FREQUENCIES}, the {t_max * 1e3:.3g} ms delay resolved)")
    if outer:
        section = SHIFT_MODELS.get(c.shift_model).section
        raise SpecProblem(("control", section), said + (
            f": the shift model's constants (control.{section}) make the ratio respond far "
            "faster than a variator does (σ_Ide of table 2.1: |c_m|, |c_n| ≤ 2e-6 1/(rad·N))"))
    raise SpecProblem(("control", "valve"), said + (
        ": give the valve the poles it has (fig. 2.14 rolls off from about 5 Hz)"))


# --- 5. the inner (pressure) loop --------------------------------------------------------
def _loop_design(loop, structure, mode, unit, gd, reason=None) -> LoopDesign:
    if gd is None:
        return LoopDesign(loop, structure, mode, unit, False, reason, [], [], NAN)
    return LoopDesign(loop, structure, mode, unit, gd.feasible, gd.reason, gd.limits,
                      gd.intervals, gd.gain, gd.integral_time, gd.shortfall)


def _as_built(loop, structure, unit, gain, ti) -> LoopDesign:
    return LoopDesign(loop, structure, "check", unit, True, f"as built (control.gains.{loop})",
                      [], [], gain, NAN if ti is None else ti)


def _inner_origin(c):
    return (lambda ti: None if ti is None and all(v.integrator_gain is None for v in c.valve)
            else np.ones(len(c.valve)))


def _inner_design(c, fq) -> LoopDesign:
    """The pressure-loop gain C_h over every valve point (or the as-built one)."""
    if c.gains is not None:
        return _as_built("inner", c.inner.structure, INNER_UNIT, c.gains.inner,
                         c.gains.inner_integral_time)
    b, w = c.bounds.inner_sensitivity, fq.w
    tis = list(c.inner.integral_times) or list(np.geomspace(1e-3, 1e1, 9) / b.below)
    bound = ctl.Bound("|S_h|", 1 / (10 ** (b.max / 20)), w <= b.below, b.max, 1.0)
    gd = ctl.design_gain(c.inner.structure, tis, lambda ti: fq.H * ctl.controller(w, ti)[None, :],
                         w, 0, _inner_origin(c), [bound], 10 ** (c.margins.gain / 20),
                         c.margins.phase, fq.inner_cap, [f"valve '{v.name}'" for v in c.valve])
    return _loop_design("inner", c.inner.structure, "design", INNER_UNIT, gd)


def _ti(design: LoopDesign):
    return None if np.isnan(design.integral_time) else design.integral_time


def _extend_for_outer(c, fq, inner, pts, vi) -> float:
    """The outer loop's gain cap; the grid's top raised if its crossovers lie higher."""
    Kh = inner.gain
    if not (np.isfinite(Kh) and len(vi)):
        return np.inf
    ch = ctl.controller(fq.coarse, _ti(inner))
    Thc = Kh * fq.Hc * ch / (1 + Kh * fq.Hc * ch)
    M1c = np.array([pts[i].m1 for i in vi])
    M4c = np.array([pts[i].m4 for i in vi])
    L0vc = (np.abs(M4c)[:, None] / (1j * fq.coarse[None, :] - M1c[:, None]))[:, None, :] \
        * Thc[None, :, :]
    L0vc = L0vc.reshape(-1, len(fq.coarse))
    sv = c.bounds.speed_sensitivity
    outer_cap = ctl.search_cap(L0vc, fq.coarse, 1 / 10 ** (sv.max / 20), sv.below)
    top_o = ctl.grid_top(L0vc, fq.coarse, outer_cap)
    if top_o > fq.w_top and not fq.data_end:
        _bounded_grid(c, fq.w_lo, top_o, fq.t_max, outer=True)
        fq.regrid(top_o, c.frequency_points)
    return outer_cap


def _inner_evaluation(c, fq, inner):
    """Every valve point at the chosen C_h: |S_h|, stability, margins; and T_h for the outer."""
    w, H, ti = fq.w, fq.H, _ti(inner)
    b, pm_req = c.bounds.inner_sensitivity, c.margins.phase
    sources = [v.source for v in fq.valves]
    if not np.isfinite(inner.gain):
        return ([ValvePoint(v.name, sources[j], False, False, v.delay)
                 for j, v in enumerate(c.valve)], np.full(H.shape, np.nan), None)
    band = w <= b.below
    L0h = H * ctl.controller(w, ti)[None, :]
    origin = _inner_origin(c)(ti)
    stable_h = ctl.stable_gain_set(L0h, w, 0, origin)
    Lh = inner.gain * L0h
    Sh = 1 / (1 + Lh)
    worst_h, ih = ctl.worst_in_band(20 * np.log10(np.abs(Sh)), band)
    Z = ctl.unstable_poles(Lh, w, 0, origin)
    gm_up, pm, wc = ctl.margins(Lh, w)
    gm_hi, gm_lo = ctl.gain_margins_at(inner.gain, stable_h, gm_up)
    valves = []
    for j, v in enumerate(c.valve):
        ok = (Z[j] == 0 and worst_h[j] <= b.max
              and min(gm_hi[j], gm_lo[j]) >= c.margins.gain - 1e-9 and pm[j] >= pm_req - 1e-12)
        valves.append(ValvePoint(v.name, sources[j], bool(Z[j] == 0), bool(ok), v.delay,
                                 float(worst_h[j]), float(w[band][ih[j]]),
                                 float(b.max - worst_h[j]), float(gm_hi[j]), float(gm_lo[j]),
                                 float(pm[j]) if np.isfinite(pm[j]) else NAN, float(wc[j])))
    return valves, Sh, Lh * Sh


# --- 6. the outer (speed) loop -----------------------------------------------------------
@dataclass
class _OuterModels:
    """Every valid point × every valve point (T_h of the chosen inner gain)."""

    M1: np.ndarray
    M2: np.ndarray
    M3: np.ndarray
    M4: np.ndarray
    Gv: np.ndarray           # sign(M4) G_v per model (models, freq)
    Gd: np.ndarray
    Th: np.ndarray
    P: np.ndarray            # open-loop RHP poles per model
    nv: int                  # valve points per operating point
    labels: list

    def origin(self, ti):
        return None if ti is None else np.where(self.M1 > 0, -1.0, 1.0).repeat(self.nv)

    def L0(self, w, ti):
        return self.Gv * self.Th * ctl.controller(w, ti)[None, :]


def _outer_models(c, pts, vi, w, Th) -> _OuterModels:
    M1, M2, M3, M4 = (np.array([getattr(pts[i], m) for i in vi]) for m in ("m1", "m2", "m3", "m4"))
    s = 1j * w[None, :]
    Gv = (np.abs(M4)[:, None]) / (s - M1[:, None])      # sign(M4) G_v
    Gd = (M3[:, None] * s + M2[:, None]) / (s - M1[:, None])
    nv = len(c.valve)
    labels = [_point_label(pts[i]) + (f" (valve '{v.name}')" if nv > 1 else "")
              for i in vi for v in c.valve]
    return _OuterModels(M1, M2, M3, M4, np.repeat(Gv, nv, axis=0), np.repeat(Gd, nv, axis=0),
                        np.tile(Th, (len(vi), 1)), np.repeat((M1 > 0).astype(int), nv), nv, labels)


def _outer_design(c, om, w, outer_cap):
    """The speed-loop gain C_v over every model (or the as-built one); its stable sets."""
    if c.gains is not None:
        ti = c.gains.outer_integral_time
        design = _as_built("outer", c.outer.structure, OUTER_UNIT, c.gains.outer, ti)
        L0v = om.L0(w, ti)
        return design, L0v, ctl.stable_gain_set(L0v, w, om.P, om.origin(ti))
    sv, sd = c.bounds.speed_sensitivity, c.bounds.disturbance_sensitivity
    tis = list(c.outer.integral_times) or list(np.geomspace(1e-3, 1e1, 9) / sv.below)
    bounds = [ctl.Bound("|S_v|", 1 / 10 ** (sv.max / 20), w <= sv.below, sv.max, 1.0),
              ctl.Bound("|S_d|", np.abs(om.Gd) / 10 ** (sd.max / 20), w <= sd.below, sd.max,
                        np.abs(om.Gd))]
    gd = ctl.design_gain(c.outer.structure, tis, lambda ti: om.L0(w, ti), w, om.P, om.origin,
                         bounds, 10 ** (c.margins.gain / 20), c.margins.phase, outer_cap,
                         om.labels)
    design = _loop_design("outer", c.outer.structure, "design", OUTER_UNIT, gd)
    return design, gd.L0, ctl.stable_gain_set(gd.L0, w, om.P, om.origin(_ti(design)))


def _outer_evaluation(c, om, w, outer, L0v, stable_v, pts, vi):
    """Every design point at the chosen C_v (the worst over its valve points); |S_v|, |S_d|
    for the figures."""
    Sv_all = np.full((len(pts), len(w)), np.nan)
    Sd_all = np.full((len(pts), len(w)), np.nan)
    Kv, ti, nv = outer.gain, _ti(outer), om.nv
    if not np.isfinite(Kv):
        return Sv_all, Sd_all
    sv, sd = c.bounds.speed_sensitivity, c.bounds.disturbance_sensitivity
    band_v, band_d = w <= sv.below, w <= sd.below
    Lv = Kv * L0v
    rep = lambda a: np.repeat(a, nv)   # noqa: E731
    Sv, Sd = ctl.speed_loop_magnitudes(   # |S_v|, |S_d| in real arithmetic
        rep(om.M1), rep(om.M2), rep(om.M3), rep(np.abs(om.M4)),
        om.Th * Kv * ctl.controller(w, ti)[None, :], w)
    origin = om.origin(ti)
    Z = ctl.unstable_poles(Lv, w, om.P, origin)
    gm_up, pm, wc = ctl.margins(Lv, w)
    gm_hi, gm_lo = ctl.gain_margins_at(Kv, stable_v, gm_up)
    wv, iv_ = ctl.worst_in_band(20 * np.log10(np.abs(Sv)), band_v)
    wd, id_ = ctl.worst_in_band(20 * np.log10(np.abs(Sd)), band_d)
    for n, i in enumerate(vi):
        sl = slice(n * nv, (n + 1) * nv)   # the worst over the valve points
        jv = n * nv + int(np.argmax(wv[sl]))
        jd = n * nv + int(np.argmax(wd[sl]))
        ev = dict(stable=bool(np.all(Z[sl] == 0)), speed_sensitivity=float(np.max(wv[sl])),
                  speed_sensitivity_frequency=float(w[band_v][iv_[jv]]),
                  disturbance_sensitivity=float(np.max(wd[sl])),
                  disturbance_sensitivity_frequency=float(w[band_d][id_[jd]]),
                  gain_margin_upper=float(np.min(gm_hi[sl])),
                  gain_margin_lower=float(np.min(gm_lo[sl])),
                  phase_margin=float(np.min(pm[sl])) if np.all(np.isfinite(pm[sl])) else NAN,
                  crossover=float(wc[jv]))
        ev["speed_margin"] = sv.max - ev["speed_sensitivity"]
        ev["disturbance_margin"] = sd.max - ev["disturbance_sensitivity"]
        ev["worst_bound"] = "|S_v|" if ev["speed_margin"] <= ev["disturbance_margin"] else "|S_d|"
        ev["passed"] = bool(ev["stable"] and ev["speed_margin"] >= 0
                            and ev["disturbance_margin"] >= 0
                            and _least_gm(ev) >= c.margins.gain - 1e-9
                            and (np.isnan(ev["phase_margin"])
                                 or ev["phase_margin"] >= c.margins.phase - 1e-12))
        pts[i] = replace(pts[i], **ev)
        Sv_all[i] = np.abs(Sv[jv])
        Sd_all[i] = np.abs(Sd[jd])
    return Sv_all, Sd_all


# --- the stage ---------------------------------------------------------------------------
def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    c = spec.control
    kin = needs.kinematics
    loop, geo, kmodel = speed_loop(spec, kin, needs.geometry.solved)
    grid = _grid(spec, kin, loop)
    acts = (needs.clamping.actuator("primary"), needs.clamping.actuator("secondary"))
    pts, vi = _points(spec, loop, geo, kmodel, grid, acts)
    zeros, sigma_check = _sigma_check(loop, kin, grid, pts)
    checks = ([sigma_check] + _model_checks(kmodel, pts, len(vi))
              + [_provenance_check(spec, loop.model, pts)])

    fq = _frequencies(c, Path(loaded.path).parent)
    inner = _inner_design(c, fq)
    outer_cap = _extend_for_outer(c, fq, inner, pts, vi)
    valves, Sh, Th = _inner_evaluation(c, fq, inner)
    w = fq.w
    outer = LoopDesign("outer", c.outer.structure, "design" if c.gains is None else "check",
                       OUTER_UNIT, False, "not designed: the inner loop has no usable gain",
                       [], [], NAN)
    Sv_all = Sd_all = np.full((len(pts), len(w)), np.nan)
    if Th is not None and len(vi):
        om = _outer_models(c, pts, vi, w, Th)
        outer, L0v, stable_v = _outer_design(c, om, w, outer_cap)
        Sv_all, Sd_all = _outer_evaluation(c, om, w, outer, L0v, stable_v, pts, vi)

    checks += _checks(c, inner, outer, valves, pts)
    checks.append(_pressure_check(spec, pts))
    return StageOutput(NAME, TITLE, _result(c, grid, loop, kmodel, zeros, w, valves, pts, inner,
                                            outer, Sh, Sv_all, Sd_all,
                                            spec.clamping.speed_side_floor), checks)


def _pressure_check(spec, pts):
    """The pulley pressures the strategy commands at every design point ≤ actuation.max_pressure."""
    design = [p for p in pts if p.valid]
    limit = spec.actuation.max_pressure
    worst = max(design, key=lambda p: max(p.pressure_primary, p.pressure_secondary), default=None)
    if worst is None:
        return make_check("control.pressure", NAME, passed=True, value=None, limit=limit,
                          unit="bar", spec_path="actuation.max_pressure",
                          message="no design point to command a pressure at")
    high = max(worst.pressure_primary, worst.pressure_secondary)
    side = "primary" if worst.pressure_primary >= worst.pressure_secondary else "secondary"
    over = [p for p in design if max(p.pressure_primary, p.pressure_secondary) > limit]
    return make_check(
        "control.pressure", NAME, passed=not over, value=high, limit=limit, unit="bar",
        spec_path="actuation.max_pressure",
        message=(f"highest commanded pulley pressure {fmt(high, 'bar', '.1f')} ({side}, "
                 f"{_point_label(worst)}) within the pulleys' maximum" if not over else
                 f"the strategy commands more than the pulleys' {fmt(limit, 'bar', '.0f')} at "
                 f"{len(over)} design point(s): " + _pts(over)))


def _result(c, grid, loop, kmodel, zeros, w, valves, pts, inner, outer, Sh, Sv_all, Sd_all,
            floor):
    b, m = c.bounds, loop.model
    bands = [("|S_h|", b.inner_sensitivity), ("|S_v|", b.speed_sensitivity),
             ("|S_d|", b.disturbance_sensitivity)]
    return ControlResult(
        model=f"{m.label} ({m.equation}) in the generator-speed loop (eq. 2.17), linearized "
              "(eq. 2.19)",
        strategy=("appendix A.1: up-shift F_s = F_κ, F_p = F_σ; down-shift F_p = F_κ, F_s = F_σ"
                  + ("; with the speed-side floor, a point whose F_σ would fall below "
                     "s_f,req F_min holds that side at the floor and the speed controller acts "
                     "on the other (floored) — the strategy the clamping stage sizes"
                     if floor else "")),
        sigma_source=m.description,
        sigma_zero_ratios=[float(z) for z in zeros],
        kappa_model=f"{kmodel.name}: {kmodel.source}", load_case=grid.case.name,
        bounds=[{"name": n, "max_db": x.max, "below_hz": to_unit(x.below, "Hz"),
                 "below_rad_s": x.below} for n, x in bands],
        frequency_count=len(w),
        frequency_note=(f"{len(w)} frequencies, {num(w[0], 'Hz', '.3g')} … "
                        f"{fmt(w[-1], 'Hz', '.4g')}: every band and past the last crossover "
                        f"of every gain searched (up to {ctl.GAIN_HEADROOM:g}× the bounds' need); "
                        f"refined so the delay turns < 0.25 rad per step"),
        valves=valves, points=pts, inner=inner, outer=outer, load_speed=grid.w_g,
        torque_secondary=grid.tau_s, frequency_min=float(w[0]), frequency_max=float(w[-1]),
        gain_margin_required=c.margins.gain, phase_margin_required=c.margins.phase,
        freq=w, s_h=np.abs(Sh), s_v=Sv_all, s_d=Sd_all)


def _fmt_gain(k, unit):
    return "–" if not np.isfinite(k) else f"{k:.4g} {unit}"


def _checks(c, inner, outer, valves, pts):
    design = [p for p in pts if p.valid and p.passed is not None]
    return (_design_checks(inner, outer) + _inner_checks(c, inner, valves)
            + _outer_checks(c, outer, design))


def _design_checks(*loops):
    """control.<loop>.design: a feasible gain exists (design mode only)."""
    out = []
    for d in loops:
        if d.mode != "design":
            continue
        ivs = ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in d.intervals)
        width = (20 * math.log10(d.intervals[0][1] / d.intervals[0][0])
                 if d.feasible and len(d.intervals) and d.intervals[0][0] > 0
                 and np.isfinite(d.intervals[0][1]) else (-d.shortfall if not d.feasible else None))
        out.append(make_check(
            f"control.{d.loop}.design", NAME, passed=d.feasible, value=width,
            limit=0, unit="dB", spec_path=f"control.{d.loop}",
            message=(f"{d.structure} gains meeting every bound at every point: {ivs} {d.gain_unit}; "
                     f"recommended {_fmt_gain(d.gain, d.gain_unit)} ({d.reason})" if d.feasible else
                     f"no {d.structure} gain is feasible: {d.reason}"
                     + (f"; {'; '.join(d.limits[:4])}" if d.limits else ""))))
    return out


def _least_gm(x) -> float:
    """The smaller of the upper and lower gain margins [dB] (of a point, valve or dict)."""
    get = x.get if isinstance(x, dict) else (lambda k: getattr(x, k))
    return min(get("gain_margin_upper"), get("gain_margin_lower"))


def _margins_met(gm_db, pm, gm_req, pm_req) -> bool:
    return gm_db >= gm_req - 1e-9 and (not np.isfinite(pm) or pm >= pm_req - 1e-12)


def _inner_checks(c, inner, valves):
    """The pressure loop at its gain: stable, |S_h| bound, margins, at every valve point."""
    if not valves:
        return []
    gm, pm = c.margins.gain, c.margins.phase
    bound = c.bounds.inner_sensitivity
    unstable = [v for v in valves if not v.stable]
    worst = min(valves, key=lambda v: v.margin if np.isfinite(v.margin) else -np.inf)
    low = [v for v in valves if not _margins_met(_least_gm(v), v.phase_margin, gm, pm)]
    gain = _fmt_gain(inner.gain, INNER_UNIT)
    return [
        make_check("control.inner.stable", NAME, passed=not unstable,
                   value=len(unstable), limit=0, unit="-", spec_path="control.valve",
                   message=(f"pressure loop stable at every valve point with C_h = {gain} "
                            "(Nyquist, exact delay)" if not unstable else
                            f"pressure loop unstable at {', '.join(v.name for v in unstable)}"
                            f" with C_h = {gain}")),
        make_check("control.inner.sensitivity", NAME,
                   passed=bool(np.isfinite(worst.margin) and worst.margin >= 0),
                   value=worst.sensitivity, limit=bound.max, unit="dB",
                   spec_path="control.bounds.inner_sensitivity",
                   message=f"worst |S_h| below {fmt(bound.below, 'Hz', '.3g')}: "
                           f"{worst.sensitivity:.1f} dB at "
                           f"{fmt(worst.sensitivity_frequency, 'Hz', '.3g')} "
                           f"(valve '{worst.name}'; bound {bound.max:g} dB)",
                   fail=f"|S_h| reaches {worst.sensitivity:.1f} dB at "
                        f"{fmt(worst.sensitivity_frequency, 'Hz', '.3g')} (valve '{worst.name}'), "
                        f"above the bound of {bound.max:g} dB below {fmt(bound.below, 'Hz', '.3g')}"),
        make_check("control.inner.margins", NAME, passed=not low,
                   value=min(_least_gm(v) for v in valves), limit=gm, unit="dB",
                   spec_path="control.margins",
                   message=("gain and phase margins met at every valve point" if not low else
                            "margins below the required "
                            f"{gm:g} dB / {math.degrees(pm):g}° at "
                            + ", ".join(f"{v.name} (GM {_least_gm(v):.1f} dB, PM "
                                        f"{math.degrees(v.phase_margin):.0f}°)" for v in low))),
    ]


def _bound_check(key, attr, bound, path, design):
    short = [p for p in design if not getattr(p, attr) >= 0]
    worst = max(design, key=lambda p: getattr(p, key))
    name = "|S_v|" if key == "speed_sensitivity" else "|S_d|"
    return make_check(
        f"control.outer.{key}", NAME, passed=not short, value=getattr(worst, key),
        limit=bound.max, unit="dB", spec_path=path,
        message=(f"worst {name} below {fmt(bound.below, 'Hz', '.3g')}: "
                 f"{getattr(worst, key):.1f} dB ({_point_label(worst)}; bound {bound.max:g} dB)"),
        fail=(f"{name} exceeds its bound of {bound.max:g} dB below {fmt(bound.below, 'Hz', '.3g')} "
              f"at {len(short)} of {len(design)} points, worst {getattr(worst, key):.1f} dB at "
              f"{_point_label(worst)}: " + _pts(short)))


def _outer_checks(c, outer, design):
    """The speed loop at its gain: stable, |S_v| and |S_d| bounds, margins, at every point."""
    if not design:
        return []
    gm, pm = c.margins.gain, c.margins.phase
    bad = [p for p in design if not p.stable]
    low = [p for p in design if not (_least_gm(p) >= gm - 1e-9 and
                                     (np.isnan(p.phase_margin) or p.phase_margin >= pm - 1e-12))]
    b = c.bounds
    return [
        make_check("control.outer.stable", NAME, passed=not bad, value=len(bad), limit=0,
                   unit="-", spec_path="control.grid",
                   message=(f"speed loop stable at all {len(design)} design points with "
                            f"C_v = {_fmt_gain(outer.gain, OUTER_UNIT)}" if not bad else
                            f"speed loop unstable at {len(bad)} of {len(design)} points: "
                            + _pts(bad))),
        _bound_check("speed_sensitivity", "speed_margin", b.speed_sensitivity,
                     "control.bounds.speed_sensitivity", design),
        _bound_check("disturbance_sensitivity", "disturbance_margin", b.disturbance_sensitivity,
                     "control.bounds.disturbance_sensitivity", design),
        make_check("control.outer.margins", NAME, passed=not low,
                   value=min(_least_gm(p) for p in design), limit=gm, unit="dB",
                   spec_path="control.margins",
                   message=("gain and phase margins met at every design point" if not low
                            else f"margins below {gm:g} dB / {math.degrees(pm):g}° at "
                            f"{len(low)} point(s): " + _pts(low))),
    ]


def _point_label(p) -> str:
    """"up 550 rpm -600 rpm/s": an operating point in messages."""
    return (f"{p.direction} {fmt(p.engine_speed, 'rpm', '.0f')} "
            f"{fmt(p.engine_acceleration, 'rpm/s', '+.0f')}")


def _pts(ps, n=6):
    s = ", ".join(_point_label(p) for p in ps[:n])
    return s + (f" … (+{len(ps) - n})" if len(ps) > n else "")
