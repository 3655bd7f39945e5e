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

Modules: ``grid`` (operating and frequency grids), ``steady`` (steady state and
linearization), ``inner`` and ``outer`` (the loops), ``checks``, ``result`` (the result
types).  ``speed_loop`` and ``ControlResult`` are importable from here.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...defaults import CONTROL_DELAY_STEP, CONTROL_GAIN_HEADROOM
from ...records import dataclass
from ...results import StageOutput
from ...units import fmt, num, to_unit
from ..clamping import ClampingResult
from ..geometry import GeometryResult
from ..kinematics import KinematicsResult
from .checks import loop_checks, model_checks, pressure_check, provenance_check, sigma_check
from .grid import frequencies, operating_grid
from .inner import inner_design, inner_evaluation
from .outer import extend_for_outer, outer_design, outer_evaluation, outer_models
from .result import (NAME, NAN, OUTER_UNIT, TITLE, ControlResult, LoopDesign, OperatingPoint,
                     ValvePoint)
from .steady import points, speed_loop

__all__ = ["NAME", "TITLE", "Needs", "applies", "run", "speed_loop", "ControlResult",
           "LoopDesign", "OperatingPoint", "ValvePoint"]


def applies(spec) -> bool:
    return spec.control is not None


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult
    clamping: ClampingResult


@dataclass
class _Outcome:
    """What the steps produced, for the result."""

    grid: object             # grid.Grid
    loop: object             # models.speedloop.SpeedLoop
    kmodel: object           # the κ model
    zeros: list              # σ_Ide's sign changes in UD … OD
    w: np.ndarray            # the frequency grid [rad/s]
    valves: list
    pts: list
    inner: LoopDesign
    outer: LoopDesign
    Sh: np.ndarray
    Sv: np.ndarray
    Sd: np.ndarray


def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    c = spec.control
    kin = needs.kinematics
    acts = (needs.clamping.actuator("primary"), needs.clamping.actuator("secondary"))
    loop, geo, kmodel = speed_loop(spec, kin, needs.geometry.solved, acts)
    grid = operating_grid(spec, kin, loop)
    pts, vi = points(spec, loop, geo, kmodel, grid, acts)
    zeros, sigma = sigma_check(loop, kin, grid, pts)
    checks = ([sigma] + model_checks(kmodel, pts, len(vi))
              + [provenance_check(spec, loop.model, pts)])

    fq = frequencies(c, Path(loaded.path).parent)
    inner = inner_design(c, fq)
    outer_cap = extend_for_outer(c, fq, inner, pts, vi)
    valves, Sh, Th = inner_evaluation(c, fq, inner)
    w = fq.w
    outer = LoopDesign("outer", c.outer.structure, "design" if c.gains is None else "check",
                       OUTER_UNIT, False, "not designed: " + (
                           "the inner loop has no usable gain" if not np.isfinite(inner.gain)
                           else "the pressure loop is not stable (or not certified) at every "
                           "valve point" if Th is None else
                           "no operating point to design on (every grid point is left out; "
                           "the operating points table says why)"), [], [], NAN)
    Sv_all = Sd_all = np.full((len(pts), len(w)), np.nan)
    if Th is not None and len(vi):
        om = outer_models(c, pts, vi, w, Th)
        od = outer_design(c, om, w, outer_cap)
        outer = od.design
        Sv_all, Sd_all = outer_evaluation(c, om, w, od, pts, vi)

    checks += loop_checks(c, inner, outer, valves, pts)
    checks.append(pressure_check(spec, pts))
    out = _Outcome(grid, loop, kmodel, zeros, w, valves, pts, inner, outer, Sh, Sv_all, Sd_all)
    return StageOutput(NAME, TITLE, _result(c, out, spec.clamping.speed_side_floor), checks)


def _result(c, o: _Outcome, floor: bool) -> ControlResult:
    b, m, w = c.bounds, o.loop.model, o.w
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
        sigma_zero_ratios=[float(z) for z in o.zeros],
        kappa_model=f"{o.kmodel.name}: {o.kmodel.source}", load_case=o.grid.case.name,
        bounds=[{"name": n, "max_db": x.max, "below_hz": to_unit(x.below, "Hz"),
                 "below_rad_s": x.below} for n, x in bands],
        frequency_count=len(w),
        frequency_note=(f"{len(w)} frequencies, {num(w[0], 'Hz', '.3g')} … "
                        f"{fmt(w[-1], 'Hz', '.4g')}: every band and past the last crossover "
                        f"of every gain searched (up to {CONTROL_GAIN_HEADROOM:g}× the bounds' "
                        f"need); refined so the delay turns < {CONTROL_DELAY_STEP:g} rad per step"),
        valves=o.valves, points=o.pts, inner=o.inner, outer=o.outer, load_speed=o.grid.w_g,
        torque_secondary=o.grid.tau_s, frequency_min=float(w[0]), frequency_max=float(w[-1]),
        gain_margin_required=c.margins.gain, phase_margin_required=c.margins.phase,
        freq=w, s_h=np.abs(o.Sh), s_v=o.Sv, s_d=o.Sd)
