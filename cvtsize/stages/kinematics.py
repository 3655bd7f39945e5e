"""Stage 1 — kinematics: speed map, required and available ratio range, belt ratios.

Implements eq. 2.1 and fig. 2.8 through cvtsize.physics.kinematics; the
variator's UD/OD come from its radius limits (physics.geometry.ratio_limits).

Checks: kinematics.ud_covers, kinematics.od_covers, kinematics.coverage,
kinematics.primary_speed, kinematics.load_speed.
"""
from __future__ import annotations

import numpy as np

from ..physics import geometry as geo
from ..physics import kinematics as kin
from ..records import dataclass
from ..results import StageOutput, StageResult, quantity
from ..units import fmt
from .build import Verdict, bands, column, one

NAME = "kinematics"

TITLE = "Kinematics (eq. 2.1, fig. 2.8)"

BANDS = ("idle", "cruise", "nominal", "overspeed", "peak", "misuse")
SERVED = ("idle", "cruise", "nominal", "overspeed")


@dataclass
class BandRow:
    band: str
    served: bool                       # inside idle … long-term over-speed
    engine_speed: float = quantity("rpm")
    primary_speed: float = quantity("rpm")
    ratio_needed: float = quantity("-", "ratio that holds the load speed exactly")
    ratio: float = quantity("-", "ratio the variator runs (needed, clipped to UD … OD)")
    load_speed: float = quantity("rpm", "resulting generator speed")
    load_speed_deviation: float = quantity("%")


@dataclass
class KinematicsResult(StageResult):
    bands: list[BandRow]
    belt_length_source: str
    belt_rule: str
    initial_belt_source: str          # "given" | "auto"
    final_belt_source: str
    initial_belt_ratio: float = quantity("-")
    final_belt_ratio: float = quantity("-")
    secondary_speed: float = quantity("rpm", "variator output speed at the target load speed")
    load_speed: float = quantity("rpm", "target")
    ratio_min_needed: float = quantity("-")
    ratio_max_needed: float = quantity("-")
    coverage_required: float = quantity("-")
    belt_length: float = quantity("mm", "belt/chain pitch length")
    ud: float = quantity("-", "variator underdrive ratio (radius limits)")
    od: float = quantity("-", "variator overdrive ratio (radius limits)")
    coverage_available: float = quantity("-")
    coverage_margin: float = quantity("%", "available / required − 1")
    engine_speed_held_min: float = quantity("rpm", "lowest engine speed with the load in tolerance")
    engine_speed_held_max: float = quantity("rpm", "highest engine speed with the load in tolerance")
    ratio_margin: float = quantity("-", "requirements.ratio_margin: the band keeps UD·(1 + it)",
                                   default=0.0)


def variator_limits(spec):
    """(belt length [m], its source, UD [-], OD [-]) of the spec's variator (one design or a
    batch: build.one)."""
    v = spec.variator
    if v.belt_length is None:
        L, src = one(geo.belt_length(v.centre_distance, v.radius_max, v.radius_min)), \
            "derived: the belt that reaches radius_max against radius_min"
    else:
        L, src = v.belt_length, "given"
    ud, od = geo.ratio_limits(v.centre_distance, L, v.radius_min, v.radius_max)
    return L, src, ud, od


def _belt_ratios(spec, ud):
    """(r_bi, its source, r_bf, its source): given, or by the 'auto' rule (AUTO_RULE)."""
    sp, drive, req = spec.engine.speeds, spec.drive, spec.requirements
    if isinstance(drive.initial_belt.ratio, str):    # "auto"
        r_bi, bi_src = kin.auto_initial_ratio(spec.variator.max_input_speed, sp.overspeed,
                                              drive.ratio_step), "auto"
    else:
        r_bi, bi_src = drive.initial_belt.ratio, "given"
    if isinstance(drive.final_belt.ratio, str):      # "auto"
        r_bf, bf_src = kin.auto_final_ratio(spec.load.speed, sp.overspeed, r_bi, ud,
                                            req.ratio_margin, drive.ratio_step), "auto"
    else:
        r_bf, bf_src = drive.final_belt.ratio, "given"
    return r_bi, bi_src, r_bf, bf_src


def solve(spec) -> KinematicsResult:
    """The stage's numbers for one design, or a batch of designs (build: over designs)."""
    sp, load, req = spec.engine.speeds, spec.load, spec.requirements
    L, L_src, ud, od = variator_limits(spec)
    w_g = load.speed
    w_min, w_max = sp.idle, sp.overspeed
    r_bi, bi_src, r_bf, bf_src = _belt_ratios(spec, ud)

    names = [b for b in BANDS if getattr(sp, b) is not None]
    w_e = bands([getattr(sp, b) for b in names])
    r_need = kin.ratio_needed(w_g, w_e, r_bi, r_bf)
    r_run = np.clip(r_need, ud, od)
    w_load = kin.load_speed(w_e, r_bi, r_bf, r_need, ud, od)
    dev = w_load / w_g - 1
    rows = [BandRow(n, n in SERVED, *(column(x, i) for x in (w_e, r_bi * w_e, r_need, r_run,
                                                              w_load, dev)))
            for i, n in enumerate(names)]

    r_lo = one(kin.ratio_needed(w_g, w_max, r_bi, r_bf))
    r_hi = one(kin.ratio_needed(w_g, w_min, r_bi, r_bf))
    c_req = kin.required_coverage(w_min, w_max)
    c_av = od / ud
    tol = load.tolerance
    held_min = w_g * (1 - tol) / (r_bi * r_bf * od)
    held_max = w_g * (1 + tol) / (r_bi * r_bf * ud)

    return KinematicsResult(
        bands=rows, belt_length_source=L_src, belt_rule=kin.AUTO_RULE, initial_belt_source=bi_src,
        final_belt_source=bf_src, initial_belt_ratio=r_bi, final_belt_ratio=r_bf,
        secondary_speed=w_g / r_bf, load_speed=w_g, ratio_min_needed=r_lo, ratio_max_needed=r_hi,
        coverage_required=c_req, belt_length=L, ud=ud, od=od, coverage_available=c_av,
        coverage_margin=c_av / c_req - 1, engine_speed_held_min=held_min,
        engine_speed_held_max=held_max, ratio_margin=req.ratio_margin)


def run(loaded, needs=None) -> StageOutput:
    result = solve(loaded.spec)
    return StageOutput(NAME, TITLE, result, _checks(loaded.spec, result, verdicts(loaded.spec,
                                                                                   result)))


def verdicts(spec, res) -> list[Verdict]:
    """The stage's checks as numbers (one design or a batch)."""
    req, tol = spec.requirements, spec.load.tolerance
    r_lo, r_hi, ud, od = res.ratio_min_needed, res.ratio_max_needed, res.ud, res.od
    c_av, c_req = res.coverage_available, res.coverage_required
    m = req.ratio_margin
    served = [r for r in res.bands if r.served]
    w_p_max = np.maximum.reduce(np.broadcast_arrays(*(r.primary_speed for r in served)))
    worst_dev = np.maximum.reduce(np.broadcast_arrays(*(abs(r.load_speed_deviation)
                                                        for r in served)))
    c_lim = c_req * (1 + req.coverage_margin)
    w_max = spec.variator.max_input_speed
    return [
        Verdict("kinematics.ud_covers", r_lo >= ud * (1 + m), r_lo, ud * (1 + m), "-",
                "variator.radius_min"),
        Verdict("kinematics.od_covers", r_hi <= od / (1 + m), r_hi, od / (1 + m), "-",
                "variator.radius_max"),
        Verdict("kinematics.coverage", c_av >= c_lim, c_av, c_lim, "-",
                "requirements.coverage_margin"),
        Verdict("kinematics.primary_speed", w_p_max <= w_max, w_p_max, w_max, "rpm",
                "variator.max_input_speed"),
        Verdict("kinematics.load_speed", worst_dev <= tol, worst_dev, tol, "%",
                "load.tolerance"),
    ]


def _checks(spec, res, vs) -> list:
    """The checks of one design: the verdicts with their messages."""
    req, tol = spec.requirements, spec.load.tolerance
    (ud_v, od_v, cov_v, speed_v, load_v) = vs
    r_lo, r_hi, ud_lim, od_lim = res.ratio_min_needed, res.ratio_max_needed, ud_v.limit, od_v.limit
    c_av, c_req = res.coverage_available, res.coverage_required
    w_p_max, worst_dev = speed_v.value, load_v.value
    return [
        ud_v.check(NAME, f"ratio needed at the long-term over-speed ({r_lo:.4f}) ≥ UD·(1+margin) "
                         f"({ud_lim:.4f})",
                   fail=f"the long-term over-speed needs ratio {r_lo:.4f}, below UD·(1+margin) "
                        f"= {ud_lim:.4f}: the variator cannot reach it"),
        od_v.check(NAME, f"ratio needed at idle ({r_hi:.4f}) ≤ OD/(1+margin) ({od_lim:.4f})",
                   fail=f"idle needs ratio {r_hi:.4f}, above OD/(1+margin) = {od_lim:.4f}: "
                        "the variator cannot reach it"),
        cov_v.check(NAME, f"available coverage {c_av:.3f} ≥ required {c_req:.3f} × "
                          f"(1 + {req.coverage_margin:g})",
                    fail=f"available coverage {c_av:.3f} is short of the required {c_req:.3f} × "
                         f"(1 + {req.coverage_margin:g}) = {cov_v.limit:.3f}"),
        speed_v.check(NAME, "primary speed in the long-term band within the variator's rating",
                      fail=f"the primary turns {fmt(w_p_max, 'rpm', '.0f')} in the long-term "
                           f"band, above the variator's rating of "
                           f"{fmt(spec.variator.max_input_speed, 'rpm', '.0f')}"),
        load_v.check(NAME, "load speed held within tolerance over idle … long-term over-speed",
                     fail=f"the load speed leaves its ±{fmt(tol, '%', '.3g')} tolerance inside "
                          f"idle … long-term over-speed (by up to {fmt(worst_dev, '%', '.3g')})"),
    ]
