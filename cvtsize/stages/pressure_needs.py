"""The hydraulics stage's pressure needs: what every design point commands of the line.

Over the served band (the clamping stage's grid) and for every load case:

* holding — both arrangements of appendix A.1 at ṙ → 0, the clamping stage's forces (F_κ of
  eq. 2.27 on the clamped side, the speed-side floor, the zero-pressure floors);
* shifting — both directions over the hydraulics acceleration envelope, the same
  ω̇_e(ω_e) the pump is sized on: an accelerating engine down-shifts (ṙ = −r ω̇_e/ω_e < 0), a
  decelerating one up-shifts.  The shift model ṙ = G (F_p − κ F_s) (Ide, eq. 2.14) needs the
  difference D = ṙ/G on top of the equilibrium: up-shifting the secondary stays at F_κ and
  the primary takes F_σ = κ F_κ + D (A.5, A.25); down-shifting the primary stays at F_κ and
  the secondary takes F_σ = (F_κ − D)/κ (A.6).  The same lower bounds as holding apply, with
  the least pair on the shifted equilibrium (models/strategy.hold_ratio with ``offset=D``);
* the clutch's pressure.

Chamber pressures p = (F − c_f ω² − F_k)/A (eq. 2.8–2.10) ≥ 0; a point needs the higher of
its two.  The shift model is the control section's (``control.shift_model`` with its
constants); without a ``control`` section the spec has none: the shift increments are then
not known and the stage says so (a warning) — the line is judged on holding and the clutch.
Where the model's gain G is not positive (σ_Ide ≤ 0) it says nothing about the force a shift
needs: those points are left out and counted.

Checks (one per load case, error severity; the line must give every need: a fixed line its
value, a regulated one up to the pump and component ratings): hydraulics.hold_pressure.<case>,
hydraulics.shift_pressure.<case> (a warning ``hydraulics.shift_pressure`` when there is no
shift model), hydraulics.clutch_pressure.

Functions
---------
needs(spec, clamp, geo, acc, dec) → (list[NeedSeries], ShiftBasis)
checks(h, series, basis, w_e) → [Check]
"""
from __future__ import annotations

import numpy as np

from ..models.kappa import make_model
from ..models.strategy import hold_ratio
from ..records import dataclass
from ..results import quantity, slug
from ..units import fmt
from .build import Verdict, grid_sum, series_most, series_most_value, stack_series

HOLD_BINDING = {False: "F_κ (clamped side)", True: "the speed-side floor"}


@dataclass
class NeedSeries:
    """One load case's points of one kind and direction over the band grid."""

    load_case: str
    kind: str                         # "hold" | "shift"
    direction: str                    # "up" (decelerating engine) | "down" (accelerating)
    binding: list[str]                # what sets the forces at each point ("" where undefined)
    judged: np.ndarray                # the point is judged (the models valid there)
    engine_acceleration: np.ndarray = quantity("rpm/s", "ω̇_e of the point (0 holding)")
    force_primary: np.ndarray = quantity("kN")
    force_secondary: np.ndarray = quantity("kN")
    pressure_primary: np.ndarray = quantity("bar", "eq. 2.8")
    pressure_secondary: np.ndarray = quantity("bar", "eq. 2.9/2.10")
    need: np.ndarray = quantity("bar", "the higher chamber pressure: what the line must give")


@dataclass
class ShiftBasis:
    """Where the shift increments come from."""

    model: str                        # "" without a shift model
    note: str                         # what is assumed, or why nothing is evaluated
    excluded: int = 0                 # band points per case and direction not judged
    excluded_reason: str = ""         # why: the gain G ≤ 0, or outside the fitted ratio range
    fallback: str = ""                # judged there with the simulation's shift fallback
    fallback_points: int = 0          # … at this many band points (models/shift/validity.py)


def _fallback(spec):
    """The shift fallback the spec chose (simulation.shift_fallback), or None: the same one
    stands in for the shift model here and in the time domain."""
    sim = getattr(spec, "simulation", None)
    return None if sim is None else sim.shift_fallback


def _shift_model(spec):
    """The control section's shift model, or (None, why not)."""
    from ..models.shift import REGISTRY

    c = spec.control
    if c is None:
        return None, ("no shift model in the spec (it has no control section): the force a "
                      "shift needs beyond holding (A.5/A.6) is not known, so the line is judged "
                      "on holding (ṙ → 0) and the clutch only")
    cls = REGISTRY.get(c.shift_model)
    return cls.from_control(getattr(c, cls.section)), ""


def _hold(clamp) -> list[NeedSeries]:
    out = []
    zeros = np.zeros_like(clamp.ratio)
    for cr in clamp.cases:
        for arr in cr.arrangements:
            binding = ["zero pressure" if z else HOLD_BINDING[bool(f)]
                       for f, z in zip(arr.floor_active, arr.pressure_floor_active)] \
                if np.ndim(arr.floor_active) == 1 else []      # one design: words
            out.append(NeedSeries(cr.name, "hold", arr.name, binding,
                                  np.ones_like(clamp.ratio, dtype=bool), zeros, arr.force_primary,
                                  arr.force_secondary, arr.pressure_primary,
                                  arr.pressure_secondary,
                                  np.maximum(arr.pressure_primary, arr.pressure_secondary)))
    return out


def _labels(direction, p_binds, lo_p_parts, lo_s_parts):
    """What set the pair at each point: the bound of the pulley that binds, by its largest
    part (the strategy's F_κ, the speed-side floor, the zero-pressure floor)."""
    names = {"up": (("at zero pressure", "at the speed-side floor"), ("at F_κ", "at zero pressure")),
             "down": (("at F_κ", "at zero pressure"), ("at zero pressure", "at the speed-side floor"))}
    # the shift force itself sits on the other pulley: F_σ = κ F_s + D (up), (F_p − D)/κ (down)
    (p_a, p_b), (s_a, s_b) = names[direction]
    out = []
    for i, pb in enumerate(p_binds):
        if pb:
            a, b = lo_p_parts[0][i], lo_p_parts[1][i]
            out.append(f"primary {p_a if a >= b else p_b}")
        else:
            a, b = lo_s_parts[0][i], lo_s_parts[1][i]
            out.append(f"secondary {s_a if a >= b else s_b}")
    return out


def _shift(spec, clamp, geo, model, acc, dec):
    """Both directions of every load case over the envelope (module docstring)."""
    from ..models.shift import ShiftState, validity

    c, v = spec.clamping, spec.variator
    r, w_e = clamp.ratio, clamp.engine_speed
    w_p, w_s = clamp.primary_speed, clamp.secondary_speed
    R_p, R_s = clamp.radius_primary, clamp.radius_secondary
    ones = np.ones_like(r)
    dr_dxp = 1 / (2 * np.tan(v.half_sheave_angle) * clamp.dradius_primary_dratio)
    state, fb = ShiftState(r, w_p, w_s, ones, ones, ones, dr_dxp, 0 * ones), _fallback(spec)
    G = model.linear_gain(state) if fb is None else validity.gain(model, state, fb)
    if G is None:
        return [], ShiftBasis(model.name, f"shift model '{model.name}' is not of the form "
                              "ṙ = G (F_p − κ F_s): the shift increments are not evaluated")
    G = np.asarray(G, float) * ones
    ok = np.isfinite(G) & (G > 0)
    fit = model.fitted_on.ratio
    in_fit = np.ones_like(r, dtype=bool) if fit is None or fb else (r >= fit[0]) & (r <= fit[1])
    kappa, inp = make_model(c), geo.kappa_inputs(r, v.traction_coefficient, (R_p, R_s))
    a_p, a_s = clamp.actuator("primary"), clamp.actuator("secondary")
    F0_p, F0_s = a_p.floor(w_p, R_p), a_s.floor(w_s, R_s)
    out = []
    for cr in clamp.cases:
        speed = c.required_safety_factor * cr.force_min * (1.0 if c.speed_side_floor else 0.0)
        for direction, w_dot in (("up", -dec), ("down", acc)):
            with np.errstate(divide="ignore", invalid="ignore"):
                D = np.where(ok, -r * w_dot / w_e / np.where(ok, G, 1.0), np.nan)
            if direction == "up":
                parts_p, parts_s = (F0_p, speed), (cr.force_kappa, F0_s)
            else:
                parts_p, parts_s = (cr.force_kappa, F0_p), (F0_s, speed)
            held = hold_ratio(kappa, inp, cr.force_min, np.maximum(*parts_p),
                              np.maximum(*parts_s), offset=D)
            defined = ok & np.isfinite(held.kappa)
            F_p, F_s = np.where(defined, held.F_p, np.nan), np.where(defined, held.F_s, np.nan)
            pp = np.maximum(a_p.pressure(F_p, w_p, R_p), 0.0)     # ≥ 0 up to rounding
            ps = np.maximum(a_s.pressure(F_s, w_s, R_s), 0.0)
            labels = [lab if d else "" for lab, d in zip(
                _labels(direction, held.p_binds, parts_p, parts_s), defined)] \
                if np.ndim(defined) == 1 else []                # one design: words
            out.append(NeedSeries(cr.name, "shift", direction, labels,
                                  defined & in_fit, w_dot, F_p, F_s, pp, ps, np.maximum(pp, ps)))
    excluded = grid_sum(~(ok & in_fit))
    n_fb = grid_sum(~validity.valid(model, r)) if fb else 0
    if np.ndim(excluded) > 0:           # a batch: the count per design, no words
        return out, ShiftBasis(model.name, "", excluded, "", "", n_fb)
    why = []
    if not ok.all():
        why.append(f"its gain G of ṙ = G (F_p − κ F_s) is ≤ 0 at r = {_span(r[~ok])}: no shift "
                   "force follows from it there")
    if not in_fit.all():
        why.append(f"r = {_span(r[~in_fit])} is outside the ratio range its constants were "
                   f"fitted over ({fit[0]:.3g} … {fit[1]:.3g}, "
                   f"control.{getattr(model, 'section', '') or 'shift_model'}.fitted_on)")
    return out, ShiftBasis(model.name, f"shift model '{model.name}' of the control section "
                           "(A.5/A.6: the force difference D = ṙ/G on the equilibrium)",
                           excluded, "; ".join(why),
                           validity.describe(model, r, fb) if n_fb else "", n_fb)


def _span(x) -> str:
    lo, hi = float(np.min(x)), float(np.max(x))
    return f"{lo:.3g}" if f"{lo:.3g}" == f"{hi:.3g}" else f"{lo:.3g} … {hi:.3g}"


def needs(spec, clamp, geo, acc, dec) -> tuple[list[NeedSeries], ShiftBasis]:
    """Every design point's pressures (module docstring); ``acc``, ``dec`` [rad/s²] the
    envelope's magnitudes on the clamping grid."""
    model, why = _shift_model(spec)
    if model is None:
        return _hold(clamp), ShiftBasis("", why)
    shift, basis = _shift(spec, clamp, geo, model, acc, dec)
    return _hold(clamp) + shift, basis


# --- checks ---------------------------------------------------------------------------------
NAME = "hydraulics"
KIND = {"hold": "holding (ṙ → 0), both arrangements", "shift": "shifting, both directions"}
DIRECTION = {("hold", "up"): "up-shift / hold arrangement", ("hold", "down"): "down-shift arrangement",
             ("shift", "up"): "up-shifting", ("shift", "down"): "down-shifting"}


@dataclass(frozen=True)
class Line:
    """What the line gives: a fixed value, or a regulated line up to the lower rating."""

    available: float          # [Pa]
    what: str                 # "the fixed line's 10.0 bar"
    spec_path: str
    remedy: str               # what would pass, with {need} for the pressure needed


def line(h) -> Line:
    """What the line gives (one design, or a batch: ``available`` per design, words only for
    one design; the path the base's where the ratings' order varies)."""
    lp, pump, comp = h.line_pressure, h.pump.max_pressure, h.component_max_pressure
    if lp.strategy == "fixed":
        return Line(lp.value, _words(lambda: f"the fixed line's {fmt(lp.value, 'bar', '.1f')}",
                                     lp.value),
                    "hydraulics.line_pressure.value",
                    "raise hydraulics.line_pressure.value to ≥ {need}, or regulate the line "
                    "(strategy: regulated)")
    rating = np.minimum(pump, comp)
    path = ("hydraulics.component_max_pressure" if np.all(comp <= pump)
            else "hydraulics.pump.max_pressure")
    return Line(rating, _words(lambda: f"the regulated line's limit ({fmt(rating, 'bar', '.1f')}: "
                               "the pump and component ratings)", rating), path,
                "raise the ratings (hydraulics.component_max_pressure, pump.max_pressure) to ≥ "
                "{need}, or lower the need (larger pistons, actuation.*.piston_*)")


def _words(text, value) -> str:
    return text() if np.ndim(value) == 0 else ""


def _point(s, i, w_e) -> str:
    side = "primary" if s.pressure_primary[i] >= s.pressure_secondary[i] else "secondary"
    acc = "" if s.kind == "hold" else f" {fmt(s.engine_acceleration[i], 'rpm/s', '+.0f')}"
    return (f"{DIRECTION[(s.kind, s.direction)]} at {fmt(w_e[i], 'rpm', '.0f')}{acc}, the "
            f"{side} needs {fmt(s.need[i], 'bar', '.1f')} (set by {s.binding[i]})")


def _need_verdict(cid, series, ln) -> Verdict:
    """The line against every point of ``series``: the highest need against what the line
    gives (a ≥ comparison, no tolerance); failed without a value where no point is defined."""
    needs = [np.where(s.judged, s.need, np.nan) for s in series]
    worst = series_most_value(needs)
    n = sum(grid_sum(np.isfinite(x)) for x in needs)
    n_short = sum(grid_sum(np.isfinite(x) & (x > ln.available)) for x in needs)
    return Verdict(cid, (n > 0) & (n_short == 0), np.where(n > 0, worst, np.nan), ln.available,
                   "bar", ln.spec_path)


def _need_check(v, series, ln, w_e, what, extra=""):
    """The message of ``_need_verdict`` for one design."""
    need = stack_series([np.where(s.judged, s.need, np.nan) for s in series])
    worst, j, i = series_most(need)
    defined = np.isfinite(need)
    short = defined & (need > ln.available)
    n, n_short = int(defined.sum()), int(short.sum())
    if n == 0:
        return v.check(NAME, f"{what}: no point has a defined pressure (see "
                             "clamping.kappa_solved)" + extra)
    label = _point(series[j], i, w_e)
    need_txt = fmt(worst, "bar", ".1f")
    return v.check(
        NAME, f"{what}: {ln.what} gives every need at all {n} points; the highest: {label}"
              + extra,
        fail=f"{what}: {ln.what} falls short at {n_short} of {n} points; worst {label}; "
             + ln.remedy.format(need=need_txt) + extra)


def _model_check(v, series, basis, ln, w_e):
    """Warning: band points where the shift model says nothing reliable (its gain ≤ 0, or
    outside the ratio range its constants were fitted over), with what it asks for there;
    with the simulation's fallback they are judged on it, and the warning says so."""
    if basis.fallback_points and not basis.excluded:
        return v.check(
            NAME, f"the line pressure while shifting is judged at {basis.fallback_points} of "
                  f"{len(w_e)} band points on the shift model's fallback, as the simulation "
                  f"runs it: {basis.fallback}")
    rest = [s for s in series if s.kind == "shift"]
    worst, j, i = series_most(stack_series([np.where(~s.judged, s.need, np.nan) for s in rest]))
    there = ""
    if np.isfinite(worst):
        over = "beyond" if worst > ln.available else "within"
        there = (f"; there it asks for up to {fmt(worst, 'bar', '.1f')} ({rest[j].load_case}, "
                 f"{DIRECTION[('shift', rest[j].direction)]} at {fmt(w_e[i], 'rpm', '.0f')} "
                 f"{fmt(rest[j].engine_acceleration[i], 'rpm/s', '+.0f')}), {over} {ln.what}")
    return v.check(NAME, f"the line pressure while shifting is not judged at {basis.excluded} of "
                         f"{len(w_e)} band points (shift model '{basis.model}': "
                         f"{basis.excluded_reason}){there}")


def _groups(series):
    """(check id, kind, load case, its series) of every need check, in order."""
    cases = list(dict.fromkeys(s.load_case for s in series))
    return [(f"hydraulics.{kind}_pressure.{slug(case)}", kind, case, mine)
            for kind in ("hold", "shift") for case in cases
            for mine in [[s for s in series if s.kind == kind and s.load_case == case]] if mine]


def verdicts(h, series, basis: ShiftBasis) -> list[Verdict]:
    """hydraulics.hold_pressure.<case>, .shift_pressure.<case>, .shift_model (a warning, present
    where points are not judged), .shift_pressure (a warning without a shift model),
    .clutch_pressure (present where the clutch needs a pressure) — as numbers, one design or a
    batch."""
    ln = line(h)
    out = [_need_verdict(cid, mine, ln) for cid, _, _, mine in _groups(series)]
    if any(s.kind == "shift" for s in series):
        on_fallback = np.all(np.asarray(basis.excluded) == 0) and \
            np.any(np.asarray(basis.fallback_points) > 0)
        out.append(Verdict("hydraulics.shift_model", False, None, None, "bar",
                           "simulation.shift_fallback" if on_fallback else "control.shift_model",
                           "warning",
                           present=(basis.excluded > 0) | (basis.fallback_points > 0)))
    else:
        out.append(Verdict("hydraulics.shift_pressure", False, None, None, "bar",
                           "hydraulics.line_pressure", "warning"))
    p = h.clutch_pressure
    out.append(Verdict("hydraulics.clutch_pressure", p <= ln.available, p, ln.available, "bar",
                       ln.spec_path, present=p > 0))
    return out


def checks(h, series, basis: ShiftBasis, w_e) -> list:
    """The checks of ``verdicts`` with their messages, one design (module docstring)."""
    ln = line(h)
    vs = verdicts(h, series, basis)
    out = []
    for v, (_, kind, case, mine) in zip(vs, _groups(series)):
        extra = ""
        if kind == "shift":
            extra = (f" (the acceleration envelope over the band; {basis.model}"
                     + (f"; {basis.excluded} of {len(w_e)} band points not judged: see "
                        "hydraulics.shift_model" if basis.excluded else "") + ")")
        out.append(_need_check(v, mine, ln, w_e, f"{case}, {KIND[kind]}", extra))
    model_v, clutch_v = vs[-2], vs[-1]
    if model_v.id == "hydraulics.shift_model" and model_v.present:
        out.append(_model_check(model_v, series, basis, ln, w_e))
    if model_v.id == "hydraulics.shift_pressure":
        out.append(model_v.check(NAME, f"line pressure while shifting not evaluated: {basis.note}"
                                       "; give control.shift_model and its constants "
                                       "(control.sigma_ide) to check it"))
    if clutch_v.present:
        p = h.clutch_pressure
        out.append(clutch_v.check(
            NAME, f"the clutch's {fmt(p, 'bar', '.1f')}: within {ln.what}",
            fail=f"the clutch needs {fmt(p, 'bar', '.1f')}, more than {ln.what}; "
                 + ln.remedy.format(need=fmt(p, "bar", ".1f"))))
    return out


def served(verdicts_) -> object:
    """Whether the line serves every need: no present hold, shift or clutch verdict failed (a
    bool, or (N, 1) over a batch)."""
    out = True
    for v in verdicts_:
        if v.severity == "error":
            out = out & (v.passed | ~np.asarray(v.present))
    return out
