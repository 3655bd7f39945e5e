"""The speed loop's steady state and linearization over the operating grid (eq. 2.19,
A.25/A.26): per point and direction its arrangement (A.1's, or floored), the steady F_σ, the
pulley forces and commanded pressures, M1 … M5, and why a point is left out of the design.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...models.kappa import KappaInputs, make_model
from ...models.shift import REGISTRY as SHIFT_MODELS
from ...models.speedloop import SpeedLoop
from ...physics.geometry import radii_at_ratio
from ...records import dataclass
from ...units import fmt
from ..geometry import Solved
from .result import DIRECTIONS, NAN, OperatingPoint


# --- model construction ------------------------------------------------------------------
class _Geometry:
    """The solved geometry at the ratios the loop asks for, each set of ratios solved once:
    r and r ± h in one root find (the belt-length bisection is element-wise, so a batch gives
    the same radii as three calls).

    ``loop(r)`` → (R_s [m], dR_s/dr [m], dr/dx_p [1/m], d(dr/dx_p)/dr [1/m]) for SpeedLoop;
    ``inputs(r)`` → the κ model's KappaInputs; ``at(r)`` → Solved.at's dict.
    """

    def __init__(self, geo: Solved, mu: float, beta: float):
        self.geo, self.mu, self.t2 = geo, mu, 2 * np.tan(beta)
        self.cache: dict = {}

    def _solve(self, r):
        r = np.asarray(r, float)
        key = (r.shape, r.tobytes())
        if key not in self.cache:
            h = 1e-6 * r
            flat = np.concatenate([r.ravel(), (r + h).ravel(), (r - h).ravel()])
            Rp, Rs = radii_at_ratio(self.geo.a, self.geo.L, flat)
            k = r.size
            part = [(Rp[i * k:(i + 1) * k].reshape(r.shape), Rs[i * k:(i + 1) * k].reshape(r.shape))
                    for i in range(3)]
            g = self.geo.at(r, part[0])
            ddp = (self.geo.at(r + h, part[1])["dradius_primary_dratio"]
                   - self.geo.at(r - h, part[2])["dradius_primary_dratio"]) / (2 * h)
            dr_dxp = 1 / (self.t2 * g["dradius_primary_dratio"])
            self.cache[key] = ((g["radius_secondary"], g["dradius_secondary_dratio"], dr_dxp,
                                -dr_dxp ** 2 * self.t2 * ddp),
                               self.geo.kappa_inputs(r, self.mu, part[0]), g)
        return self.cache[key]

    def loop(self, r):
        return self._solve(r)[0]

    def inputs(self, r):
        return self._solve(r)[1]

    def at(self, r):
        return self._solve(r)[2]


# --- model construction ------------------------------------------------------------------
def speed_loop(spec, kin, geo: Solved, acts=None) -> tuple[SpeedLoop, _Geometry, object]:
    """The SpeedLoop of a spec (also used by the tests and the simulation stage): the control
    section's shift model, the clamping section's κ model, the solved geometry (each ratio
    solved once), and with ``acts`` (the primary's and the secondary's build.Actuator) their
    zero-pressure floors; with that geometry and the κ model."""
    v, c = spec.variator, spec.clamping
    model = make_model(c)
    mu = v.traction_coefficient
    g = _Geometry(geo, mu, v.half_sheave_angle)

    def kappa(r, psi):   # (κ, ∂κ/∂r, ∂κ/∂Ψ_s) of the κ model: closed form or its differences
        return model.derivatives(g.inputs(r), psi)

    def kappa_p(r, psi_p):
        return model.kappa_primary_clamped(g.inputs(r), psi_p)

    shift = SHIFT_MODELS.get(spec.control.shift_model)
    loop = SpeedLoop(kin.initial_belt_ratio, kin.final_belt_ratio, v.half_sheave_angle, mu,
                     c.c_s, c.tau_max, shift.from_control(getattr(spec.control, shift.section)),
                     g.loop, kappa, kappa_p, c.required_safety_factor,
                     None if acts is None else tuple(acts), c.speed_side_floor)
    return loop, g, model


# --- steady state and linearization --------------------------------------------------------
SIDE = {"p": "primary", "s": "secondary"}


def _designed(grid, bad, d, M) -> np.ndarray:
    """Per point: whether _exclusion finds nothing (the same tests, over the grid at once)."""
    with np.errstate(invalid="ignore"):
        ok = (np.asarray(grid.in_ratio, bool) & ~np.asarray(bad, bool) & np.isfinite(d.F)
              & ~(d.st.F_min >= d.F) & ~(d.F_p < d.F0_p) & ~(d.F_s < d.F0_s))
    for m in M:
        ok &= np.isfinite(m)
    return ok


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
        st = loop.state(grid.w_g, grid.we, Fs, grid.tau_s, arr)
        M = loop.jacobian(grid.w_g, grid.we, grid.ae, Fs, grid.tau_s, arr, state=st)
    return F, list(M), st


def _direction(loop, grid, d, floor_on) -> _Direction:
    """A.1's arrangement for direction d — its held side at F_κ, or at its zero-pressure
    floor where that is higher — and the floored one where A.1's F_σ would fall below the σ
    side's own least force: s_f,req F_min (clamping.speed_side_floor) or its zero-pressure
    force c_f ω² + F_k, whichever is higher (the strategy the clamping stage sizes)."""
    base = loop.arrangement(d)
    F, M, st = _solve(loop, grid, base)
    n = len(F)
    side = base.input_side
    names, inputs = [d] * n, [side] * n
    reasons = [_a1_reason(d, st, base, i) for i in range(n)]
    F0 = st.F0_p if side == "p" else st.F0_s
    speed = loop.s_req * st.F_min if floor_on else np.zeros(n)
    floored = np.isfinite(F) & (F < np.maximum(speed, F0))
    if np.any(floored):
        fa = loop.arrangement(f"{d}, floored")
        F2, M2, st2 = _solve(loop, grid, fa)
        for i in np.nonzero(floored)[0]:
            names[i], inputs[i] = fa.name, fa.input_side
            reasons[i] = (f"A.1's F_σ = {fmt(F[i], 'kN', '.2f')} would be below "
                          + (f"s_f,req F_min = {fmt(speed[i], 'kN', '.2f')} "
                             "(clamping.speed_side_floor)" if speed[i] >= F0[i] else
                             f"the {SIDE[side]}'s zero-pressure force c_f ω² + F_k = "
                             f"{fmt(F0[i], 'kN', '.2f')}")
                          + ": the σ side is held there"
                          + (" (p = 0)" if speed[i] < F0[i] else "")
                          + f" and the speed controller acts on the {SIDE[fa.input_side]}")
        F = np.where(floored, F2, F)
        M = [np.where(floored, b, a) for a, b in zip(M, M2)]
        st = _merge(floored, st, st2)
    return _Direction(F, M, st, names, reasons, inputs, st.F_p, st.F_s, st.F0_p, st.F0_s)


def _a1_reason(d, st, arr, i) -> str:
    """Why A.1's arrangement at point i, and whether its held side sits at p = 0 there."""
    why = "appendix A.1's " + ("up" if d == "up" else "down") + "-shift arrangement"
    if not st.at_floor[i]:
        return why
    held = "secondary" if arr.input_side == "p" else "primary"
    return (why + f", the held {held} at its zero-pressure force c_f ω² + F_k = "
            f"{fmt(st.F_held[i], 'kN', '.2f')} (p = 0; F_κ is below it)")


def points(spec, loop, geo, kmodel, grid, acts) -> tuple[list, list[int]]:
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
        dd = _direction(loop, grid, d, spec.clamping.speed_side_floor)
        st, F, M = dd.st, dd.F, dd.M
        k_ok = np.asarray(kmodel.in_range(inp, st.psi), bool)
        R_p = st.r * st.R_s
        p_p = act_p.pressure(dd.F_p, st.w_p, R_p)
        p_s = act_s.pressure(dd.F_s, st.w_s, st.R_s)
        col = {k: np.asarray(x, float).tolist() for k, x in dict(   # Python floats, once
            kappa=st.kappa, psi_secondary=st.psi, force_sigma=F, force_primary=dd.F_p,
            force_secondary=dd.F_s, safety_primary=dd.F_p / st.F_min,
            safety_secondary=dd.F_s / st.F_min, pressure_primary=p_p,
            pressure_secondary=p_s).items()}
        Ml = [np.asarray(x, float).tolist() for x in M]
        base = dict(engine_speed=grid.we.tolist(), engine_acceleration=grid.ae.tolist(),
                    ratio=grid.r.tolist(), sigma=np.asarray(sig, float).tolist(),
                    force_held=st.F_held.tolist())
        designed = _designed(grid, bad, dd, M).tolist()
        solved_all = np.isfinite(F).tolist()   # κ, Ψ_s, forces are defined only at a solution
        k_ok_l = k_ok.tolist()
        for i in range(len(grid.we)):
            why = "" if designed[i] else _exclusion(grid, i, loop.model, bad, dd, M)
            m = [x[i] if not why else NAN for x in Ml]
            solved = solved_all[i]
            pts.append(OperatingPoint(
                d, not why, why, k_ok_l[i], bool(not why and m[0] > 0),
                arrangement=dd.arrangement[i], arrangement_reason=dd.reason[i],
                **{k: x[i] for k, x in base.items()},
                **{k: (x[i] if solved else NAN) for k, x in col.items()},
                m1=m[0], m2=m[1], m3=m[2], m4=m[3], m5=m[4]))
            if not why:
                valid.append(len(pts) - 1)
    return pts, valid

