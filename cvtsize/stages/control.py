"""Stage 5 — control: linearized shift dynamics, the pressure and speed loops, gains.

1. Operating grid (eq. 2.18): ω_e × ω̇_e at the target generator speed and a load
   case's secondary torque, for up- and down-shifting (appendix A.1).  At each point
   the steady F_σ and M1 … M5 of eq. 2.19 in closed form (physics.shift).  Points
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
from pathlib import Path

import numpy as np

from ..models.kappa import KappaInputs, make_model
from ..physics import control as ctl
from ..models.shift import REGISTRY as SHIFT_MODELS
from ..models.shift.ide import SigmaIde
from ..models.speedloop import SpeedLoop
from ..results import NOJSON, StageOutput, StageResult, make_check, quantity
from .build import pto_secondary_torque
from .geometry import GeometryResult, Solved
from .kinematics import KinematicsResult

NAME = "control"
TITLE = "Control: shift dynamics, pressure and speed loops (section 2.4, eq. 2.17–2.38)"

INNER_UNIT, OUTER_UNIT = "1/N", "N/(rad/s)"
DIRECTIONS = ("up", "down")
GAIN_HEADROOM = 1e3      # gains searched up to this factor above the bound's need …
STABILITY_HEADROOM = 4   # … and above the largest gain at the first two critical crossings


def applies(spec) -> bool:
    return spec.control is not None


@dataclass
class OperatingPoint:
    direction: str
    valid: bool
    excluded: str                          # why it is left out of the design ("" if not)
    kappa_in_range: bool
    open_loop_unstable: bool
    stable: bool | None                    # at the chosen / as-built gains
    passed: bool | None
    worst_bound: str                       # which outer bound has the least margin
    engine_speed: float = quantity("rpm")
    engine_acceleration: float = quantity("rpm/s")
    ratio: float = quantity("-")
    sigma: float = quantity("1/(rad*N)", "σ_Ide(r), table 2.1")
    kappa: float = quantity("-")
    psi_secondary: float = quantity("-")
    force_kappa: float = quantity("kN", "F_κ, eq. 2.27")
    force_sigma: float = quantity("kN", "steady F_σ (A.25/A.26)")
    m1: float = quantity("1/s", "∂ω̇_g/∂ω_g")
    m2: float = quantity("1/s", "∂ω̇_g/∂ω_e")
    m3: float = quantity("-", "∂ω̇_g/∂ω̇_e = ω_g/ω_e")
    m4: float = quantity("rad/s^2/N", "∂ω̇_g/∂F_σ")
    m5: float = quantity("rad/s^2/(N*m)", "∂ω̇_g/∂τ_s")
    speed_sensitivity: float = quantity("dB", "worst |S_v| in its band")
    speed_sensitivity_frequency: float = quantity("Hz")
    disturbance_sensitivity: float = quantity("dB", "worst |S_d| in its band")
    disturbance_sensitivity_frequency: float = quantity("Hz")
    speed_margin: float = quantity("dB", "bound − worst |S_v| (> 0: met)")
    disturbance_margin: float = quantity("dB", "bound − worst |S_d| (> 0: met)")
    gain_margin: float = quantity("dB", "least of the upper and lower gain margins")
    phase_margin: float = quantity("deg")
    crossover: float = quantity("Hz")


@dataclass
class ValvePoint:
    name: str
    source: str
    stable: bool | None
    passed: bool | None
    delay: float = quantity("ms")
    sensitivity: float = quantity("dB", "worst |S_h| in its band")
    sensitivity_frequency: float = quantity("Hz")
    margin: float = quantity("dB", "bound − worst |S_h| (> 0: met)")
    gain_margin: float = quantity("dB")
    phase_margin: float = quantity("deg")
    crossover: float = quantity("Hz")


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

    shift = SHIFT_MODELS.get("ide")
    loop = SpeedLoop(kin.initial_belt_ratio, kin.final_belt_ratio, v.half_sheave_angle, mu,
                     c.c_s, c.tau_max, shift.from_control(getattr(spec.control, shift.section)),
                     lambda r: solved(r)[0], kappa, kappa_p)
    return loop, geo, model


class _Valve:
    """One valve point's G_h(jω) [N per unit command]: parametric, or measured FRF data read
    once (log-magnitude and unwrapped phase interpolated in log ω)."""

    def __init__(self, valve, base: Path):
        self.spec = valve
        self.data_end = None           # last measured frequency [rad/s] (FRF only)
        if valve.frf_file is None:
            parts = [f"{'K' if valve.gain is not None else 'K/s'}"]
            parts += [f"{len(valve.poles)} pole(s)"] * bool(valve.poles)
            parts += [f"{len(valve.zeros)} zero(s)"] * bool(valve.zeros)
            parts += [f"{len(valve.resonances)} resonance(s)"] * bool(valve.resonances)
            self.source = f"parametric ({', '.join(parts)}, delay {valve.delay * 1e3:g} ms)"
            return
        from ..spec.frf import read_frf

        self.wd, hd = read_frf(base / valve.frf_file, valve.frf_magnitude)
        self.log_mag, self.phase = np.log(np.abs(hd)), np.unwrap(np.angle(hd))
        self.data_end = float(self.wd[-1])
        self.source = f"measured FRF {valve.frf_file} ({len(self.wd)} points)"

    def response(self, w):
        v = self.spec
        if v.frf_file is None:
            k = v.gain if v.gain is not None else v.integrator_gain
            h = ctl.rational(w, k, v.zeros, v.poles, [(r.frequency, r.damping) for r in v.resonances],
                             integrators=0 if v.gain is not None else 1)
            return h * ctl.delay(w, v.delay)
        lw = np.log(w)
        return np.exp(np.interp(lw, np.log(self.wd), self.log_mag)
                      + 1j * np.interp(lw, np.log(self.wd), self.phase))


def _controller(w, ti):
    """c(jω) of C = K c: 1 (P) or 1 + 1/(T_i jω) (PI)."""
    return np.ones_like(w, dtype=complex) if ti is None else 1 + 1 / (1j * w * ti)


# --- design ------------------------------------------------------------------------------
def _admissible(L0, w, P, origin, gm, pm, bound_sets, cap):
    """The gains meeting stability, margins and every bound at every model, capped at ``cap``
    (∩ of the complements = complement of the union of everything forbidden)."""
    seg = ctl.gain_segments(L0, w, P, origin)
    mf = ctl.margin_forbidden(L0, w, seg, gm, pm, cap)
    stable = seg
    ivs = np.concatenate([mf[0]] + [b[0] for b in bound_sets] + [np.array([[cap, np.inf]])])
    mods = np.concatenate([mf[1]] + [b[1] for b in bound_sets] + [np.array([-1])])
    below = ivs[:, 0] < cap              # gains above the cap are out anyway
    below[-1] = True
    ivs, mods = ivs[below], mods[below]
    total = ctl.complement(ivs)

    def per_model(m):
        return ctl.complement(ivs[(mods == m) | (mods == -1)])
    return total, stable, mf, per_model


def _cap(L0c, wc, need, wb):
    """Largest gain worth searching: min(GAIN_HEADROOM × the bound's need at its band edge,
    STABILITY_HEADROOM × the largest gain at the first two negative-real-axis crossings of
    any model — beyond those a delayed loop is unstable)."""
    i_b = min(int(np.searchsorted(wc, wb)), len(wc) - 1)
    cap_need = GAIN_HEADROOM * float(np.max(need / np.abs(L0c[:, i_b])))
    m, x, _ = ctl.crossings(L0c, wc)
    neg = x < 0
    ks = [float(np.max(1 / np.abs(x[neg & (m == k)][:2])))
          for k in range(L0c.shape[0]) if np.any(neg & (m == k))]
    return min(cap_need, STABILITY_HEADROOM * max(ks)) if ks else cap_need


def _top(L0c, wc, cap):
    """A frequency beyond which cap·|L0| < 0.5 for every model (no crossover above it)."""
    loud = np.nonzero(np.any(cap * np.abs(L0c) >= 0.5, axis=0))[0]
    return float(wc[min(loud[-1] + 1, len(wc) - 1)]) * 1.5 if len(loud) else float(wc[0])


def _recommend(total):
    """Geometric centre of the widest feasible interval (equal dB to both ends)."""
    iv = ctl.widest(total)
    if iv is None:
        return None, ""
    lo, hi = iv
    if not np.isfinite(hi):
        return lo * 2, "the feasible set is unbounded above; 6 dB above its lower end"
    k = math.sqrt(lo * hi)
    return k, (f"geometric centre of the widest feasible interval: the gain can vary by "
               f"±{10 * math.log10(hi / lo):.1f} dB and every bound still holds at every point")


def _band(w, below):
    return w <= below


def _worst(mag_db, band):
    """Worst (largest) |S| in dB within the band and the frequency index, per model."""
    m = np.where(band[None, :], mag_db, -np.inf)
    i = np.argmax(m, axis=1)
    return m[np.arange(m.shape[0]), i], i


def _evaluate(L, w, P, origin):
    Z = ctl.unstable_poles(L, w, P, origin)
    gm, pm, wc = ctl.margins(L, w)
    return Z, gm, pm, wc


def _gain_margin_db(K, stable_sets, gm_up):
    """Least of upper and lower gain margin [dB] of K within its stable interval."""
    out = []
    for s, g in zip(stable_sets, gm_up):
        inside = [(lo, hi) for lo, hi in s if lo < K < hi]
        if not inside:
            out.append(-np.inf)
            continue
        lo, hi = inside[0]
        up = 20 * math.log10(hi / K) if np.isfinite(hi) else 20 * math.log10(g) if np.isfinite(g) else np.inf
        down = 20 * math.log10(K / lo) if lo > 0 else np.inf
        out.append(min(up, down))
    return np.array(out)


def _bound_margins(L0, gains, cs, bands, bounds_db):
    """Per bound: (margin [dB] (gains, models), index of the worst band frequency), using
    |1 + K L0|² = |L0|² K² + 2 Re(L0) K + 1 for every gain at once."""
    out = []
    for c, band, bdb in zip(cs, bands, bounds_db):
        L = L0[:, band]
        q = (np.abs(L) ** 2)[None] * gains[:, None, None] ** 2 \
            + 2 * L.real[None] * gains[:, None, None] + 1
        s_db = 20 * np.log10(np.abs(c[1][:, band])[None]) - 10 * np.log10(np.maximum(q, 1e-300))
        out.append((bdb - np.max(s_db, axis=2), np.argmax(s_db, axis=2)))
    return out


def _best_compromise(L0, cs, bands, bounds_db, stable, mf, cap):
    """When nothing is feasible: the gain with the least bound violation among the gains
    that are stable with the margins (or merely stable), and that violation."""
    ok = ctl.complement(np.concatenate([mf[0], np.array([[cap, np.inf]])]))
    basis = "stable with the required margins at every point"
    if not len(ok):
        lo, hi, _, good = stable     # gain_segments of every model
        ok = ctl.complement(np.concatenate([np.column_stack([lo[~good], hi[~good]]),
                                            np.array([[cap, np.inf]])]))
        basis = "stable at every point (the margins cannot be met)"
    if not len(ok):
        return None, np.nan, "no gain stabilizes every point", []
    grid = np.concatenate([np.geomspace(max(lo, hi * 1e-6, 1e-300), hi if np.isfinite(hi) else
                                        max(lo, 1e-300) * 1e6, 48)[1:-1] for lo, hi in ok])

    def best_of(gains):
        per_bound = _bound_margins(L0, gains, cs, bands, bounds_db)
        worst = np.min(np.stack([m.min(axis=1) for m, _ in per_bound]), axis=0)
        g = int(np.argmax(worst))
        return g, gains[g], worst[g], [(m[g], idx[g]) for m, idx in per_bound]

    g, best, best_val, best_detail = best_of(grid)
    if grid.size > 2:   # refine between the neighbours of the best grid gain
        fine = np.geomspace(grid[max(g - 1, 0)], grid[min(g + 1, grid.size - 1)], 49)
        _, k, val, detail = best_of(fine)
        if val > best_val and ctl.intersect(ok, np.array([[k * 0.999999, k * 1.000001]])).size:
            best, best_val, best_detail = k, val, detail
    return best, -best_val, basis, best_detail


def _design(loop, structure, tis, L0_of, w, P, origin_of, bounds, gm, pm, cap_of, unit, labels):
    """Design the gain of one loop: the feasible intervals over every model, a recommendation.

    ``L0_of(ti)`` → (models, freq) base loop; ``bounds``: list of (name, c(ω) array
    (models, freq) or scalar, band mask, bound dB, numerator |N| for |N S|).
    """
    def attempt(ti):
        L0 = L0_of(ti)
        origin = origin_of(ti)
        cap = cap_of(L0)
        bsets = [ctl.bound_forbidden(L0[:, band], c if np.isscalar(c) else c[:, band])
                 for _, c, band, _, _ in bounds]
        total, stable, mf, per_model = _admissible(L0, w, P, origin, gm, pm, bsets, cap)
        return (ti, L0, total, stable, mf, per_model, cap, bsets)

    def width(r):
        iv = ctl.widest(r[2])
        return -np.inf if iv is None else np.log10(iv[1] / max(iv[0], 1e-300))

    # PI: every other T_i first, then the neighbours of the best (all of them if none is
    # feasible, for the least shortfall)
    tis = list(tis) if structure == "PI" else [None]
    done = {i: attempt(tis[i]) for i in range(0, len(tis), 2)}
    best = max(done, key=lambda i: width(done[i]))
    todo = [i for i in range(len(tis)) if i not in done and
            (width(done[best]) == -np.inf or abs(i - best) == 1)]
    done.update({i: attempt(tis[i]) for i in todo})
    results = [done[i] for i in sorted(done)]
    # the structure's best T_i: the widest feasible interval in dB; if none is feasible,
    # the one whose best compromise leaves the least shortfall
    feasible = [r for r in results if width(r) > -np.inf]
    ti_of = lambda ti: float("nan") if ti is None else ti   # noqa: E731
    if feasible:
        ti, L0, total, stable, mf, per_model, cap, bsets = max(feasible, key=width)
        K, reason = _recommend(total)
        if structure == "PI" and len(results) > 1:
            reason += f"; T_i = {ti:.3g} s gives the widest interval of the {len(results)} searched"
        limits = []
        d = LoopDesign(loop, structure, "design", unit, True, reason, limits,
                       [[float(a), float(b)] for a, b in total], K, ti_of(ti))
        # what sets the ends: the model whose own admissible set ends there
        best = ctl.widest(total)
        for end, which in ((best[0], 0), (best[1], 1)):
            for m in range(L0.shape[0]):
                if any(abs(iv[which] - end) <= 1e-9 * max(end, 1e-300) for iv in per_model(m)):
                    limits.append(f"{'lower' if which == 0 else 'upper'} end set by {labels[m]}")
                    break
        return d, L0, stable
    # infeasible: the best compromise and the shortfall, for each T_i
    bands = [b[2] for b in bounds]
    tries = []
    for ti, L0, total, stable, mf, per_model, cap, bsets in results:
        cs = [(b[0], np.broadcast_to(b[4], L0.shape)) for b in bounds]
        Kb, short, basis, detail = _best_compromise(L0, cs, bands, [b[3] for b in bounds],
                                                    stable, mf, cap)
        tries.append((np.inf if Kb is None else short, ti, L0, stable, Kb, short, basis, detail))
    _, ti, L0, stable, Kb, short, basis, detail = min(tries, key=lambda t: t[0])
    if Kb is None:
        d = LoopDesign(loop, structure, "design", unit, False, "no gain stabilizes every point",
                       ["no stabilizing gain"], [], float("nan"), ti_of(ti), float("nan"))
        return d, L0, stable
    limits = []
    for (name, _, band, bdb, _), (margin, idx) in zip(bounds, detail):
        for m in np.argsort(margin)[:3]:
            if margin[m] < 0:
                limits.append(f"{name} at {labels[m]}: short by {-margin[m]:.1f} dB at "
                              f"{w[band][idx[m]] / (2 * math.pi):.3g} Hz")
    reason = (f"no gain meets every bound at every point with the margins; the best gain "
              f"{basis} leaves the worst bound {short:.1f} dB short")
    d = LoopDesign(loop, structure, "design", unit, False, reason, limits, [], Kb, ti_of(ti), short)
    return d, L0, stable


# --- the stage ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult


def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    c = spec.control
    kin = needs.kinematics
    loop, geo, kmodel = speed_loop(spec, kin, needs.geometry.solved)
    checks = []
    rpm = 2 * math.pi / 60

    # operating grid and load
    w_g = c.grid.load_speed or spec.load.speed
    case = (next(lc for lc in spec.load_cases if lc.name == c.grid.load_case)
            if c.grid.load_case else next(lc for lc in spec.load_cases if lc.kind == "continuous"))
    tau_s = float(pto_secondary_torque(case, spec, kin, np.ones(1))[0][0])
    if case.power is not None:     # a power case: the torque at this grid's generator speed
        tau_s *= spec.load.speed / w_g
    we, ae = np.meshgrid(np.asarray(c.grid.engine_speed), np.asarray(c.grid.engine_acceleration),
                         indexing="ij")
    we, ae = we.ravel(), ae.ravel()
    n_pts = len(we)
    r = loop.ratio(w_g, we)
    in_ratio = (r >= kin.ud * (1 - 1e-9)) & (r <= kin.od * (1 + 1e-9))
    sig = loop.model.sigma.value(r)

    per_dir = {}
    for d in DIRECTIONS:
        with np.errstate(invalid="ignore", divide="ignore"):
            F = loop.steady_force(w_g, we, ae, tau_s, d)
            F = np.where(in_ratio, F, np.nan)
            Fs = np.where(np.isfinite(F), F, 1.0)
            M = loop.jacobian(w_g, we, ae, Fs, tau_s, d)
            parts = loop.state(w_g, we, Fs, tau_s, d)
        per_dir[d] = (F, M, parts)
    pts: list[OperatingPoint] = []
    valid_idx = []
    at_r = geo.at(r)
    inp = KappaInputs(r, at_r["wrap_primary"], at_r["wrap_secondary"],
                      spec.variator.traction_coefficient, spec.variator.half_sheave_angle)
    for d in DIRECTIONS:
        F, M, parts = per_dir[d]
        psi = parts.psi
        k_ok = np.asarray(kmodel.in_range(inp, psi), bool)
        for i in range(n_pts):
            slip = np.isfinite(F[i]) and parts.F_min[i] >= F[i]
            why = ("ratio outside UD … OD" if not in_ratio[i] else
                   f"σ_Ide = {sig[i]:.3g} 1/(rad·N) ≤ 0" if sig[i] <= 0 else
                   "no positive F_σ holds the point" if not np.isfinite(F[i]) else
                   f"F_σ = {F[i] / 1e3:.2f} kN is below F_min = {parts.F_min[i] / 1e3:.2f} kN: "
                   "the σ side would slip (Ψ ≥ 1)" if slip else
                   "κ or its derivatives undefined here (no κ equilibrium)"
                   if not all(np.isfinite(m[i]) for m in M) else "")
            pts.append(OperatingPoint(
                d, not why, why, bool(k_ok[i]), bool(not why and M[0][i] > 0), None, None, "",
                float(we[i]), float(ae[i]), float(r[i]), float(sig[i]), float(parts.kappa[i]),
                float(psi[i]), float(parts.F_held[i]), float(F[i]),
                *(float(m[i]) if not why else float("nan") for m in M),
                *([float("nan")] * 9)))
            if not why:
                valid_idx.append(len(pts) - 1)

    # σ validity over the ratio range actually used
    r_lo, r_hi = float(np.min(r[in_ratio])) if in_ratio.any() else kin.ud, \
        float(np.max(r[in_ratio])) if in_ratio.any() else kin.od
    zeros = loop.model.sigma.zero_crossings(min(r_lo, kin.ud), max(r_hi, kin.od))
    bad_sigma = [p for p in pts[:n_pts] if p.sigma <= 0 and in_ratio[pts.index(p)]]
    rng = np.linspace(kin.ud, kin.od, 2001)
    sig_rng = loop.model.sigma.value(rng)
    neg = rng[sig_rng <= 0]
    msg = ("σ_Ide > 0 over UD … OD" if not len(neg) else
           f"σ_Ide ≤ 0 for r_ω {neg.min():.3g} … {neg.max():.3g} inside the variator's range "
           f"{kin.ud:.3g} … {kin.od:.3g} (sign change at r ≈ "
           f"{', '.join(f'{z:.3f}' for z in zeros)}): the Ide model is not physical there; "
           + (f"{len(bad_sigma)} engine speed(s) × accelerations left out of the design: "
              + ", ".join(sorted({f'{p.engine_speed / rpm:.0f} rpm (r = {p.ratio:.3f})' for p in bad_sigma}))
              if bad_sigma else "no grid point falls there"))
    checks.append(make_check("control.sigma_valid", NAME, passed=not len(neg),
                             value=float(neg.max()) if len(neg) else None, limit=None, unit="-",
                             message=msg, severity="warning", spec_path="control.sigma_ide"))
    krange = [p for p in pts if p.valid and not p.kappa_in_range]
    checks.append(make_check(
        "control.kappa_range", NAME, passed=not krange, value=len(krange), limit=0, unit="-",
        message=(f"κ model '{kmodel.name}' inside its range ({kmodel.validity}) at every point"
                 if not krange else
                 f"κ model '{kmodel.name}' used outside its range ({kmodel.validity}) at "
                 f"{len(krange)} of {len(valid_idx)} design points (Ψ_s "
                 f"{min(p.psi_secondary for p in krange):.3g} … "
                 f"{max(p.psi_secondary for p in krange):.3g})"),
        severity="warning", spec_path="clamping.kappa_model"))
    slipping = [p for p in pts if "slip" in p.excluded]
    checks.append(make_check(
        "control.slip", NAME, passed=not slipping, value=len(slipping), limit=0, unit="-",
        severity="warning", spec_path="control.grid",
        message=("no operating point needs the σ side below F_min" if not slipping else
                 f"{len(slipping)} point(s) would need F_σ < F_min (the σ side slips; the Ide "
                 "model assumes no gross slip) and are left out of the design: "
                 + _pts(slipping, rpm))))
    unstable_ol = [p for p in pts if p.open_loop_unstable]
    checks.append(make_check(
        "control.open_loop", NAME, passed=not unstable_ol, value=len(unstable_ol), limit=0,
        unit="-", severity="warning", spec_path="control.grid",
        message=("every design point's open loop is stable (M1 < 0)" if not unstable_ol else
                 f"open loop unstable (M1 > 0) at {len(unstable_ol)} point(s): "
                 + ", ".join(f"{p.direction} {p.engine_speed / rpm:.0f} rpm "
                             f"{p.engine_acceleration / rpm:+.0f} rpm/s" for p in unstable_ol[:6])
                 + (" …" if len(unstable_ol) > 6 else "")
                 + "; the Nyquist count includes these poles")))

    # frequency grid: every band, and past the last crossover of every gain searched.
    # The gains searched are capped at 4× the largest gain of the first two crossings of
    # the negative real axis (beyond them a delayed loop is unstable) and at
    # GAIN_HEADROOM× the bounds' need; a coarse log grid finds where K_cap |L0| < 0.5.
    b = c.bounds
    bands = [("|S_h|", b.inner_sensitivity), ("|S_v|", b.speed_sensitivity),
             ("|S_d|", b.disturbance_sensitivity)]
    w_lo = min(x.below for _, x in bands) / 1000
    w_band = 10 * max(x.below for _, x in bands)
    base = Path(loaded.path).parent
    t_max = max((v.delay for v in c.valve), default=0.0)
    coarse = np.geomspace(w_lo, 1e7, 1400)
    valves_h = [_Valve(v, base) for v in c.valve]
    Hc = np.array([v.response(coarse) for v in valves_h])
    data_end = [v.data_end for v in valves_h if v.data_end is not None]
    need_h = 1 / (10 ** (b.inner_sensitivity.max / 20))
    wb_h = b.inner_sensitivity.below
    inner_cap = _cap(Hc, coarse, need_h, wb_h)
    w_top = max(_top(Hc, coarse, inner_cap), w_band)
    if data_end:   # measured data: the grid ends with the data; gains still loud there are unproven
        w_top = min(w_top, min(data_end))
        inner_cap = min(inner_cap, 0.5 / float(np.max(np.abs(
            np.array([v.response(np.array([w_top])) for v in valves_h])))))
    edges = [x.below for _, x in bands]
    w = ctl.frequency_grid(w_lo, w_top, t_max, c.frequency_points, anchors=edges)
    H = np.array([v.response(w) for v in valves_h])
    sources = [v.source for v in valves_h]
    gm_req = 10 ** (c.margins.gain / 20)
    pm_req = c.margins.phase
    valve_labels = [f"valve '{v.name}'" for v in c.valve]

    # ---- inner loop -----------------------------------------------------------------
    inner_ti = [None] if c.inner.structure == "P" else (
        list(c.inner.integral_times) or list(np.geomspace(1e-3, 1e1, 9) / wb_h))
    origin_h = (lambda ti: None if ti is None and all(v.integrator_gain is None for v in c.valve)
                else np.ones(len(c.valve)))
    L0h_of = lambda ti: H * _controller(w, ti)[None, :]   # noqa: E731
    if c.gains is None:
        inner, _, _ = _design(
            "inner", c.inner.structure, inner_ti, L0h_of, w, 0, origin_h,
            [("|S_h|", need_h, _band(w, wb_h), b.inner_sensitivity.max, 1.0)], gm_req, pm_req,
            lambda L0: inner_cap, INNER_UNIT, valve_labels)
    else:
        inner = LoopDesign("inner", c.inner.structure, "check", INNER_UNIT, True,
                           "as built (control.gains.inner)", [], [], c.gains.inner,
                           float("nan") if c.gains.inner_integral_time is None
                           else c.gains.inner_integral_time)
    Kh = inner.gain
    ti_h = None if np.isnan(inner.integral_time) else inner.integral_time
    vi = np.array(valid_idx, dtype=int)
    if np.isfinite(Kh) and len(vi):   # the outer loop may need a higher grid top
        Thc = Kh * Hc * _controller(coarse, ti_h) / (1 + Kh * Hc * _controller(coarse, ti_h))
        M1c = np.array([pts[i].m1 for i in vi])
        M4c = np.array([pts[i].m4 for i in vi])
        L0vc = (np.abs(M4c)[:, None] / (1j * coarse[None, :] - M1c[:, None]))[:, None, :] \
            * Thc[None, :, :]
        L0vc = L0vc.reshape(-1, len(coarse))
        outer_cap = _cap(L0vc, coarse, 1 / 10 ** (b.speed_sensitivity.max / 20),
                         b.speed_sensitivity.below)
        top_o = _top(L0vc, coarse, outer_cap)
        if top_o > w_top and not data_end:
            w_top = top_o
            w = ctl.frequency_grid(w_lo, w_top, t_max, c.frequency_points, anchors=edges)
            H = np.array([v.response(w) for v in valves_h])
    else:
        outer_cap = np.inf
    band_h = _band(w, wb_h)
    L0h = H * _controller(w, ti_h)[None, :]
    stable_h = ctl.stable_gain_set(L0h, w, 0, origin_h(ti_h))
    valves = []
    if np.isfinite(Kh):
        Lh = Kh * L0h
        Sh = 1 / (1 + Lh)
        Sh_db = 20 * np.log10(np.abs(Sh))
        worst_h, ih = _worst(Sh_db, band_h)
        Z, gm_up, pm, wc = _evaluate(Lh, w, 0, origin_h(ti_h))
        gmdb = _gain_margin_db(Kh, stable_h, gm_up)
        for j, v in enumerate(c.valve):
            ok = (Z[j] == 0 and worst_h[j] <= b.inner_sensitivity.max
                  and gmdb[j] >= c.margins.gain - 1e-9 and pm[j] >= pm_req - 1e-12)
            valves.append(ValvePoint(v.name, sources[j], bool(Z[j] == 0), bool(ok), v.delay,
                                     float(worst_h[j]), float(w[band_h][ih[j]]),
                                     float(b.inner_sensitivity.max - worst_h[j]), float(gmdb[j]),
                                     float(pm[j]) if np.isfinite(pm[j]) else float("nan"),
                                     float(wc[j])))
        Th = Lh * Sh
    else:
        Sh = np.full(H.shape, np.nan)
        Th = None
        for j, v in enumerate(c.valve):
            valves.append(ValvePoint(v.name, sources[j], False, False, v.delay, *([float("nan")] * 6)))

    # ---- outer loop -----------------------------------------------------------------
    sv = b.speed_sensitivity
    sd = b.disturbance_sensitivity
    labels_o = []
    outer = LoopDesign("outer", c.outer.structure, "design" if c.gains is None else "check",
                       OUTER_UNIT, False, "not designed: the inner loop has no usable gain",
                       [], [], float("nan"))
    Sv_all = np.full((len(pts), len(w)), np.nan)
    Sd_all = np.full((len(pts), len(w)), np.nan)
    if Th is not None and len(vi):
        M1 = np.array([pts[i].m1 for i in vi])
        M2 = np.array([pts[i].m2 for i in vi])
        M3 = np.array([pts[i].m3 for i in vi])
        M4 = np.array([pts[i].m4 for i in vi])
        s = 1j * w[None, :]
        Gv = (np.abs(M4)[:, None]) / (s - M1[:, None])      # sign(M4) G_v
        Gd = (M3[:, None] * s + M2[:, None]) / (s - M1[:, None])
        nv = len(c.valve)
        # models: every valid point × every valve point (T_h of the chosen inner gain)
        Gv_m = np.repeat(Gv, nv, axis=0)
        Gd_m = np.repeat(Gd, nv, axis=0)
        Th_m = np.tile(Th, (len(vi), 1))
        P_m = np.repeat((M1 > 0).astype(int), nv)
        for i in vi:
            for v in c.valve:
                p = pts[i]
                labels_o.append(f"{p.direction} {p.engine_speed / rpm:.0f} rpm "
                                f"{p.engine_acceleration / rpm:+.0f} rpm/s"
                                + (f" (valve '{v.name}')" if nv > 1 else ""))
        band_v, band_d = _band(w, sv.below), _band(w, sd.below)
        need_v = 1 / 10 ** (sv.max / 20)
        cd = np.abs(Gd_m) / 10 ** (sd.max / 20)
        outer_ti = [None] if c.outer.structure == "P" else (
            list(c.outer.integral_times) or list(np.geomspace(1e-3, 1e1, 9) / sv.below))
        L0v_of = lambda ti: Gv_m * Th_m * _controller(w, ti)[None, :]   # noqa: E731
        origin_v = lambda ti: None if ti is None else np.where(M1 > 0, -1.0, 1.0).repeat(nv)  # noqa: E731

        def cap_v(L0):
            return outer_cap

        if c.gains is None:
            outer, L0v, _ = _design(
                "outer", c.outer.structure, outer_ti, L0v_of, w, P_m, origin_v,
                [("|S_v|", need_v, band_v, sv.max, 1.0), ("|S_d|", cd, band_d, sd.max, np.abs(Gd_m))],
                gm_req, pm_req, cap_v, OUTER_UNIT, labels_o)
            stable_v = ctl.stable_gain_set(L0v, w, P_m, origin_v(
                None if np.isnan(outer.integral_time) else outer.integral_time))
        else:
            ti = c.gains.outer_integral_time
            L0v = L0v_of(ti)
            stable_v = ctl.stable_gain_set(L0v, w, P_m, origin_v(ti))
            outer = LoopDesign("outer", c.outer.structure, "check", OUTER_UNIT, True,
                               "as built (control.gains.outer)", [], [], c.gains.outer,
                               float("nan") if ti is None else ti)
        Kv = outer.gain
        if np.isfinite(Kv):
            Lv = Kv * L0v
            ti = None if np.isnan(outer.integral_time) else outer.integral_time
            rep = lambda a: np.repeat(a, nv)   # noqa: E731
            Sv, Sd = ctl.speed_loop_magnitudes(   # |S_v|, |S_d| in real arithmetic
                rep(M1), rep(M2), rep(M3), rep(np.abs(M4)), Th_m * Kv * _controller(w, ti)[None, :], w)
            Z, gm_up, pm, wc = _evaluate(Lv, w, P_m, origin_v(ti))
            gmdb = _gain_margin_db(Kv, stable_v, gm_up)
            wv, iv_ = _worst(20 * np.log10(np.abs(Sv)), band_v)
            wd, id_ = _worst(20 * np.log10(np.abs(Sd)), band_d)
            for n, i in enumerate(vi):
                sl = slice(n * nv, (n + 1) * nv)   # the worst over the valve points
                j = n * nv + int(np.argmax(wv[sl]))
                p = pts[i]
                p.stable = bool(np.all(Z[sl] == 0))
                p.speed_sensitivity = float(np.max(wv[sl]))
                p.speed_sensitivity_frequency = float(w[band_v][iv_[n * nv + int(np.argmax(wv[sl]))]])
                p.disturbance_sensitivity = float(np.max(wd[sl]))
                p.disturbance_sensitivity_frequency = float(w[band_d][id_[n * nv + int(np.argmax(wd[sl]))]])
                p.speed_margin = sv.max - p.speed_sensitivity
                p.disturbance_margin = sd.max - p.disturbance_sensitivity
                p.gain_margin = float(np.min(gmdb[sl]))
                p.phase_margin = float(np.min(pm[sl])) if np.all(np.isfinite(pm[sl])) else float("nan")
                p.crossover = float(wc[j])
                p.worst_bound = "|S_v|" if p.speed_margin <= p.disturbance_margin else "|S_d|"
                p.passed = bool(p.stable and p.speed_margin >= 0 and p.disturbance_margin >= 0
                                and p.gain_margin >= c.margins.gain - 1e-9
                                and (np.isnan(p.phase_margin) or p.phase_margin >= pm_req - 1e-12))
                worst_v = n * nv + int(np.argmax(wv[sl]))
                Sv_all[i] = np.abs(Sv[worst_v])
                Sd_all[i] = np.abs(Sd[n * nv + int(np.argmax(wd[sl]))])

    checks += _checks(c, inner, outer, valves, pts, rpm)
    res = ControlResult(
        model="Ide (eq. 2.14) in the generator-speed loop (eq. 2.17), linearized (eq. 2.19)",
        strategy="appendix A.1: up-shift F_s = F_κ, F_p = F_σ; down-shift F_p = F_κ, F_s = F_σ",
        sigma_source=SigmaIde.from_spec(c.sigma_ide).description, sigma_zero_ratios=[float(z) for z in zeros],
        kappa_model=f"{kmodel.name}: {kmodel.source}", load_case=case.name,
        bounds=[{"name": n, "max_db": x.max, "below_hz": x.below / (2 * math.pi),
                 "below_rad_s": x.below} for n, x in bands],
        frequency_count=len(w),
        frequency_note=(f"{len(w)} frequencies, {w[0] / (2 * math.pi):.3g} … "
                        f"{w[-1] / (2 * math.pi):.4g} Hz: every band and past the last crossover "
                        f"of every gain searched (up to {GAIN_HEADROOM:g}× the bounds' need); "
                        f"refined so the delay turns < 0.25 rad per step"),
        valves=valves, points=pts, inner=inner, outer=outer, load_speed=w_g,
        torque_secondary=tau_s, frequency_min=float(w[0]), frequency_max=float(w[-1]),
        gain_margin_required=c.margins.gain, phase_margin_required=pm_req,
        freq=w, s_h=np.abs(Sh), s_v=Sv_all, s_d=Sd_all)
    return StageOutput(NAME, TITLE, res, checks)


def _fmt_gain(k, unit):
    return "–" if not np.isfinite(k) else f"{k:.4g} {unit}"


def _checks(c, inner, outer, valves, pts, rpm):
    out = []
    gm, pm = c.margins.gain, c.margins.phase
    for d in (inner, outer):
        if d.mode != "design":
            continue
        ivs = ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in d.intervals)
        out.append(make_check(
            f"control.{d.loop}.design", NAME, passed=d.feasible,
            value=(20 * math.log10(d.intervals[0][1] / d.intervals[0][0])
                   if d.feasible and len(d.intervals) and d.intervals[0][0] > 0
                   and np.isfinite(d.intervals[0][1]) else (-d.shortfall if not d.feasible else None)),
            limit=0, unit="dB", spec_path=f"control.{d.loop}",
            message=(f"{d.structure} gains meeting every bound at every point: {ivs} {d.gain_unit}; "
                     f"recommended {_fmt_gain(d.gain, d.gain_unit)} ({d.reason})" if d.feasible else
                     f"no {d.structure} gain is feasible: {d.reason}"
                     + (f"; {'; '.join(d.limits[:4])}" if d.limits else ""))))
    # inner loop at its gain
    if valves:
        unstable = [v for v in valves if not v.stable]
        worst = min(valves, key=lambda v: v.margin if np.isfinite(v.margin) else -np.inf)
        out.append(make_check("control.inner.stable", NAME, passed=not unstable,
                              value=len(unstable), limit=0, unit="-", spec_path="control.valve",
                              message=(f"pressure loop stable at every valve point with C_h = "
                                       f"{_fmt_gain(inner.gain, INNER_UNIT)} (Nyquist, exact delay)"
                                       if not unstable else
                                       f"pressure loop unstable at {', '.join(v.name for v in unstable)}"
                                       f" with C_h = {_fmt_gain(inner.gain, INNER_UNIT)}")))
        out.append(make_check("control.inner.sensitivity", NAME,
                              passed=bool(np.isfinite(worst.margin) and worst.margin >= 0),
                              value=worst.sensitivity, limit=c.bounds.inner_sensitivity.max, unit="dB",
                              spec_path="control.bounds.inner_sensitivity",
                              message=f"worst |S_h| below {c.bounds.inner_sensitivity.below / (2 * math.pi):.3g} Hz: "
                                      f"{worst.sensitivity:.1f} dB at {worst.sensitivity_frequency / (2 * math.pi):.3g} Hz "
                                      f"(valve '{worst.name}'; bound {c.bounds.inner_sensitivity.max:g} dB)"))
        low = [v for v in valves if not (v.gain_margin >= gm - 1e-9 and
                                         (not np.isfinite(v.phase_margin) or v.phase_margin >= pm - 1e-12))]
        out.append(make_check("control.inner.margins", NAME, passed=not low,
                              value=min(v.gain_margin for v in valves), limit=gm, unit="dB",
                              spec_path="control.margins",
                              message=("gain and phase margins met at every valve point" if not low else
                                       "margins below the required "
                                       f"{gm:g} dB / {math.degrees(pm):g}° at "
                                       + ", ".join(f"{v.name} (GM {v.gain_margin:.1f} dB, PM "
                                                   f"{math.degrees(v.phase_margin):.0f}°)" for v in low))))
    design = [p for p in pts if p.valid and p.passed is not None]
    if design:
        bad = [p for p in design if not p.stable]
        out.append(make_check("control.outer.stable", NAME, passed=not bad, value=len(bad), limit=0,
                              unit="-", spec_path="control.grid",
                              message=(f"speed loop stable at all {len(design)} design points with "
                                       f"C_v = {_fmt_gain(outer.gain, OUTER_UNIT)}" if not bad else
                                       f"speed loop unstable at {len(bad)} of {len(design)} points: "
                                       + _pts(bad, rpm))))
        for key, attr, bound, path in (
                ("speed_sensitivity", "speed_margin", c.bounds.speed_sensitivity,
                 "control.bounds.speed_sensitivity"),
                ("disturbance_sensitivity", "disturbance_margin", c.bounds.disturbance_sensitivity,
                 "control.bounds.disturbance_sensitivity")):
            short = [p for p in design if not getattr(p, attr) >= 0]
            worst = max(design, key=lambda p: getattr(p, key))
            name = "|S_v|" if key == "speed_sensitivity" else "|S_d|"
            out.append(make_check(
                f"control.outer.{key}", NAME, passed=not short, value=getattr(worst, key),
                limit=bound.max, unit="dB", spec_path=path,
                message=(f"worst {name} below {bound.below / (2 * math.pi):.3g} Hz: "
                         f"{getattr(worst, key):.1f} dB ({worst.direction} "
                         f"{worst.engine_speed / rpm:.0f} rpm {worst.engine_acceleration / rpm:+.0f} "
                         f"rpm/s; bound {bound.max:g} dB)"
                         + (f"; short at {len(short)} of {len(design)} points: " + _pts(short, rpm)
                            if short else ""))))
        low = [p for p in design if not (p.gain_margin >= gm - 1e-9 and
                                         (np.isnan(p.phase_margin) or p.phase_margin >= pm - 1e-12))]
        out.append(make_check("control.outer.margins", NAME, passed=not low,
                              value=min(p.gain_margin for p in design), limit=gm, unit="dB",
                              spec_path="control.margins",
                              message=("gain and phase margins met at every design point" if not low
                                       else f"margins below {gm:g} dB / {math.degrees(pm):g}° at "
                                       f"{len(low)} point(s): " + _pts(low, rpm))))
    return out


def _pts(ps, rpm, n=6):
    s = ", ".join(f"{p.direction} {p.engine_speed / rpm:.0f} rpm {p.engine_acceleration / rpm:+.0f} rpm/s"
                  for p in ps[:n])
    return s + (f" … (+{len(ps) - n})" if len(ps) > n else "")
