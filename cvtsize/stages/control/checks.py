"""The control stage's checks: model validity over the grid (σ_Ide, κ range, slip, open
loop, the shift model's provenance), the commanded pressures, the loop designs, and both
loops at their gains (stability, sensitivity bounds, margins).
"""
from __future__ import annotations

import math

import numpy as np

from ...results import make_check
from ...units import fmt
from .result import INNER_UNIT, NAME, OUTER_UNIT, least_gm, point_label, point_list


def sigma_check(loop, kin, grid, pts):
    """control.sigma_valid (warning): where the shift model is not physical in UD … OD; with
    its sign changes."""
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


def model_checks(kmodel, pts, n_valid):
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
                     + point_list(slipping))),
        make_check(
            "control.open_loop", NAME, passed=not unstable_ol, value=len(unstable_ol), limit=0,
            unit="-", severity="warning", spec_path="control.grid",
            message=("every design point's open loop is stable (M1 < 0)" if not unstable_ol else
                     f"open loop unstable (M1 > 0) at {len(unstable_ol)} point(s): "
                     + ", ".join(point_label(p)
                                 for p in unstable_ol[:6])
                     + (" …" if len(unstable_ol) > 6 else "")
                     + "; the Nyquist count includes these poles")),
    ]


def provenance_check(spec, model, pts):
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


def pressure_check(spec, pts):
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
                 f"{point_label(worst)}) within the pulleys' maximum" if not over else
                 f"the strategy commands more than the pulleys' {fmt(limit, 'bar', '.0f')} at "
                 f"{len(over)} design point(s): " + point_list(over)))


def _fmt_gain(k, unit):
    return "–" if not np.isfinite(k) else f"{k:.4g} {unit}"


def loop_checks(c, inner, outer, valves, pts):
    """The designs, and both loops at their gains (design points only for the outer)."""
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


def _margins_met(gm_db, pm, gm_req, pm_req) -> bool:
    return gm_db >= gm_req - 1e-9 and (not np.isfinite(pm) or pm >= pm_req - 1e-12)


def _unstable(v, gain) -> str:
    """Why the pressure loop of valve point v is not (certified) stable."""
    if v.unproven:
        return (f"cannot prove the pressure loop stable from the FRF of valve '{v.name}': "
                + v.unproven)
    note = f"; {v.note}" if v.note else ""
    if gain == "–":
        return (f"no stable pressure loop at {v.name}: no C_h to evaluate (none was designed)"
                + note)
    return (f"pressure loop unstable at {v.name} with C_h = {gain}: {v.unstable_poles} "
            "closed-loop pole(s) in the right half plane (Nyquist count, exact delay); a gain "
            "inside the loop's stable range passes" + note)


def _inner_checks(c, inner, valves):
    """The pressure loop at its gain: stable, |S_h| bound, margins, at every valve point."""
    if not valves:
        return []
    gm, pm = c.margins.gain, c.margins.phase
    bound = c.bounds.inner_sensitivity
    unstable = [v for v in valves if not v.stable]
    worst = min(valves, key=lambda v: v.margin if np.isfinite(v.margin) else -np.inf)
    low = [v for v in valves if not _margins_met(least_gm(v), v.phase_margin, gm, pm)]
    gain = _fmt_gain(inner.gain, INNER_UNIT)
    none = "no C_h to evaluate (none was designed: control.inner.design says why)"
    return [
        make_check("control.inner.stable", NAME, passed=not unstable,
                   value=len(unstable), limit=0, unit="-", spec_path="control.valve",
                   message=(f"pressure loop stable at every valve point with C_h = {gain} "
                            "(Nyquist, exact delay)" if not unstable else
                            "; ".join(_unstable(v, gain) for v in unstable))),
        make_check("control.inner.sensitivity", NAME,
                   passed=bool(np.isfinite(worst.margin) and worst.margin >= 0),
                   value=worst.sensitivity, limit=bound.max, unit="dB",
                   spec_path="control.bounds.inner_sensitivity",
                   message=f"worst |S_h| below {fmt(bound.below, 'Hz', '.3g')}: "
                           f"{worst.sensitivity:.1f} dB at "
                           f"{fmt(worst.sensitivity_frequency, 'Hz', '.3g')} "
                           f"(valve '{worst.name}'; bound {bound.max:g} dB)",
                   fail=(f"|S_h| reaches {worst.sensitivity:.1f} dB at "
                         f"{fmt(worst.sensitivity_frequency, 'Hz', '.3g')} (valve '{worst.name}'), "
                         f"above the bound of {bound.max:g} dB below "
                         f"{fmt(bound.below, 'Hz', '.3g')}" if gain != "–" else none)),
        make_check("control.inner.margins", NAME, passed=not low,
                   value=min(least_gm(v) for v in valves), limit=gm, unit="dB",
                   spec_path="control.margins",
                   message=("gain and phase margins met at every valve point" if not low else
                            none if gain == "–" else "margins below the required "
                            f"{gm:g} dB / {math.degrees(pm):g}° at "
                            + ", ".join(f"{v.name} (GM {least_gm(v):.1f} dB, PM "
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
                 f"{getattr(worst, key):.1f} dB ({point_label(worst)}; bound {bound.max:g} dB)"),
        fail=(f"{name} exceeds its bound of {bound.max:g} dB below {fmt(bound.below, 'Hz', '.3g')} "
              f"at {len(short)} of {len(design)} points, worst {getattr(worst, key):.1f} dB at "
              f"{point_label(worst)}: " + point_list(short)))


def _outer_checks(c, outer, design):
    """The speed loop at its gain: stable, |S_v| and |S_d| bounds, margins, at every point."""
    if not design:
        return []
    gm, pm = c.margins.gain, c.margins.phase
    bad = [p for p in design if not p.stable]
    low = [p for p in design if not (least_gm(p) >= gm - 1e-9 and
                                     (np.isnan(p.phase_margin) or p.phase_margin >= pm - 1e-12))]
    b = c.bounds
    return [
        make_check("control.outer.stable", NAME, passed=not bad, value=len(bad), limit=0,
                   unit="-", spec_path="control.grid",
                   message=(f"speed loop stable at all {len(design)} design points with "
                            f"C_v = {_fmt_gain(outer.gain, OUTER_UNIT)}" if not bad else
                            f"speed loop unstable at {len(bad)} of {len(design)} points: "
                            + point_list(bad))),
        _bound_check("speed_sensitivity", "speed_margin", b.speed_sensitivity,
                     "control.bounds.speed_sensitivity", design),
        _bound_check("disturbance_sensitivity", "disturbance_margin", b.disturbance_sensitivity,
                     "control.bounds.disturbance_sensitivity", design),
        make_check("control.outer.margins", NAME, passed=not low,
                   value=min(least_gm(p) for p in design), limit=gm, unit="dB",
                   spec_path="control.margins",
                   message=("gain and phase margins met at every design point" if not low
                            else f"margins below {gm:g} dB / {math.degrees(pm):g}° at "
                            f"{len(low)} point(s): " + point_list(low))),
    ]

