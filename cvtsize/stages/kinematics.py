"""Stage 1 — kinematics: speed map, required and available ratio range, belt ratios.

Implements eq. 2.1 and fig. 2.8 through cvtsize.physics.kinematics; the
variator's UD/OD come from its radius limits (physics.geometry.ratio_limits).

Checks: kinematics.ud_covers, kinematics.od_covers, kinematics.coverage,
kinematics.primary_speed, kinematics.load_speed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..physics import geometry as geo
from ..physics import kinematics as kin
from ..results import StageOutput, StageResult, make_check, quantity
from ..units import fmt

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
    """(belt length [m], its source, UD [-], OD [-]) of the spec's variator."""
    v = spec.variator
    if v.belt_length is None:
        L, src = float(geo.belt_length(v.centre_distance, v.radius_max, v.radius_min)), \
            "derived: the belt that reaches radius_max against radius_min"
    else:
        L, src = v.belt_length, "given"
    ud, od = geo.ratio_limits(v.centre_distance, L, v.radius_min, v.radius_max)
    return L, src, ud, od


def run(loaded, needs=None) -> StageOutput:
    spec = loaded.spec
    sp, load, drive, req = spec.engine.speeds, spec.load, spec.drive, spec.requirements
    L, L_src, ud, od = variator_limits(spec)
    w_g = load.speed
    w_min, w_max = sp.idle, sp.overspeed

    if drive.initial_belt.ratio == "auto":
        r_bi, bi_src = kin.auto_initial_ratio(spec.variator.max_input_speed, w_max,
                                              drive.ratio_step), "auto"
    else:
        r_bi, bi_src = drive.initial_belt.ratio, "given"
    if drive.final_belt.ratio == "auto":
        r_bf, bf_src = kin.auto_final_ratio(w_g, w_max, r_bi, ud, req.ratio_margin,
                                            drive.ratio_step), "auto"
    else:
        r_bf, bf_src = drive.final_belt.ratio, "given"

    names = [b for b in BANDS if getattr(sp, b) is not None]
    w_e = np.array([getattr(sp, b) for b in names])
    r_need = kin.ratio_needed(w_g, w_e, r_bi, r_bf)
    r_run = np.clip(r_need, ud, od)
    w_load = kin.load_speed(w_e, r_bi, r_bf, r_need, ud, od)
    dev = w_load / w_g - 1
    rows = [BandRow(n, n in SERVED, float(w_e[i]), float(r_bi * w_e[i]), float(r_need[i]),
                    float(r_run[i]), float(w_load[i]), float(dev[i])) for i, n in enumerate(names)]

    r_lo = float(kin.ratio_needed(w_g, w_max, r_bi, r_bf))
    r_hi = float(kin.ratio_needed(w_g, w_min, r_bi, r_bf))
    c_req = kin.required_coverage(w_min, w_max)
    c_av = od / ud
    tol = load.tolerance
    held_min = w_g * (1 - tol) / (r_bi * r_bf * od)
    held_max = w_g * (1 + tol) / (r_bi * r_bf * ud)

    result = KinematicsResult(
        bands=rows, belt_length_source=L_src, belt_rule=kin.AUTO_RULE, initial_belt_source=bi_src,
        final_belt_source=bf_src, initial_belt_ratio=r_bi, final_belt_ratio=r_bf,
        secondary_speed=w_g / r_bf, load_speed=w_g, ratio_min_needed=r_lo, ratio_max_needed=r_hi,
        coverage_required=c_req, belt_length=L, ud=ud, od=od, coverage_available=c_av,
        coverage_margin=c_av / c_req - 1, engine_speed_held_min=held_min,
        engine_speed_held_max=held_max, ratio_margin=req.ratio_margin)

    return StageOutput(NAME, TITLE, result, _checks(spec, result, rows))


def _checks(spec, res, rows) -> list:
    req, tol = spec.requirements, spec.load.tolerance
    r_lo, r_hi, ud, od = res.ratio_min_needed, res.ratio_max_needed, res.ud, res.od
    c_av, c_req = res.coverage_available, res.coverage_required
    m = req.ratio_margin
    served = [r for r in rows if r.served]
    w_p_max = max(r.primary_speed for r in served)
    worst_dev = max(abs(r.load_speed_deviation) for r in served)
    return [
        make_check("kinematics.ud_covers", NAME, passed=r_lo >= ud * (1 + m),
                   value=r_lo, limit=ud * (1 + m), unit="-", spec_path="variator.radius_min",
                   message=f"ratio needed at the long-term over-speed ({r_lo:.4f}) ≥ UD·(1+margin) "
                           f"({ud * (1 + m):.4f})",
                   fail=f"the long-term over-speed needs ratio {r_lo:.4f}, below UD·(1+margin) "
                        f"= {ud * (1 + m):.4f}: the variator cannot reach it"),
        make_check("kinematics.od_covers", NAME, passed=r_hi <= od / (1 + m),
                   value=r_hi, limit=od / (1 + m), unit="-", spec_path="variator.radius_max",
                   message=f"ratio needed at idle ({r_hi:.4f}) ≤ OD/(1+margin) ({od / (1 + m):.4f})",
                   fail=f"idle needs ratio {r_hi:.4f}, above OD/(1+margin) = {od / (1 + m):.4f}: "
                        "the variator cannot reach it"),
        make_check("kinematics.coverage", NAME,
                   passed=c_av >= c_req * (1 + req.coverage_margin),
                   value=c_av, limit=c_req * (1 + req.coverage_margin), unit="-",
                   spec_path="requirements.coverage_margin",
                   message=f"available coverage {c_av:.3f} ≥ required {c_req:.3f} × "
                           f"(1 + {req.coverage_margin:g})",
                   fail=f"available coverage {c_av:.3f} is short of the required {c_req:.3f} × "
                        f"(1 + {req.coverage_margin:g}) = {c_req * (1 + req.coverage_margin):.3f}"),
        make_check("kinematics.primary_speed", NAME,
                   passed=w_p_max <= spec.variator.max_input_speed,
                   value=w_p_max, limit=spec.variator.max_input_speed, unit="rpm",
                   spec_path="variator.max_input_speed",
                   message="primary speed in the long-term band within the variator's rating",
                   fail=f"the primary turns {fmt(w_p_max, 'rpm', '.0f')} in the long-term band, "
                        f"above the variator's rating of "
                        f"{fmt(spec.variator.max_input_speed, 'rpm', '.0f')}"),
        make_check("kinematics.load_speed", NAME, passed=worst_dev <= tol,
                   value=worst_dev, limit=tol, unit="%", spec_path="load.tolerance",
                   message="load speed held within tolerance over idle … long-term over-speed",
                   fail=f"the load speed leaves its ±{fmt(tol, '%', '.3g')} tolerance inside idle … "
                        f"long-term over-speed (by up to {fmt(worst_dev, '%', '.3g')})"),
    ]
