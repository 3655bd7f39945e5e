"""The pressure loop (eq. 2.35): the gain C_h over every valve point — designed, or the
as-built one checked — and every valve point evaluated at it (|S_h|, stability, margins),
with T_h for the speed loop.
"""
from __future__ import annotations

import numpy as np

from ...defaults import CONTROL_INTEGRAL_TIMES
from ...physics import control as ctl
from .result import INNER_UNIT, NAN, LoopDesign, ValvePoint


def loop_design(loop, structure, mode, unit, gd, reason=None) -> LoopDesign:
    """A LoopDesign from a physics.control.GainDesign (None: not designed, for ``reason``)."""
    if gd is None:
        return LoopDesign(loop, structure, mode, unit, False, reason, [], [], NAN)
    return LoopDesign(loop, structure, mode, unit, gd.feasible, gd.reason, gd.limits,
                      gd.intervals, gd.gain, gd.integral_time, gd.shortfall)


def as_built(loop, structure, unit, gain, ti) -> LoopDesign:
    """The as-built gain of ``control.gains`` (check mode)."""
    return LoopDesign(loop, structure, "check", unit, True, f"as built (control.gains.{loop})",
                      [], [], gain, NAN if ti is None else ti)


def integral_times(ctrl, edge) -> list:
    """The T_i [s] a PI loop searches: ``control.<loop>.integral_times``, or
    CONTROL_INTEGRAL_TIMES (first, last, count) × 1/ω_b, ω_b = ``edge`` [rad/s]."""
    return list(ctrl.integral_times) or list(np.geomspace(*CONTROL_INTEGRAL_TIMES) / edge)


def _inner_origin(c, fq):
    """The s = 0 indentation of C_h G_h: none for P on valves without an integrator, else the
    sign of lim s C_h G_h per valve point — its static gain's sign (build.Valve.low_sign: a
    measured FRF's own, from its lowest line; +1 where the data cannot tell, whose valve
    points are not certified: ``unproven``)."""
    signs = np.array([1.0 if v.low_sign is None else v.low_sign for v in fq.valves])
    return (lambda ti: None if ti is None and all(v.integrator_gain is None for v in c.valve)
            else signs)


def unproven(fq) -> list[str]:
    """Per valve point: why its pressure loop cannot be certified stable from its data ("":
    it can)."""
    return [v.low_why for v in fq.valves]


def inner_design(c, fq) -> LoopDesign:
    """The pressure-loop gain C_h over every valve point (or the as-built one)."""
    if c.gains is not None:
        return as_built("inner", c.inner.structure, INNER_UNIT, c.gains.inner,
                         c.gains.inner_integral_time)
    why = [f"valve '{v.name}': {u}" for v, u in zip(c.valve, unproven(fq)) if u]
    if why:
        return LoopDesign("inner", c.inner.structure, "design", INNER_UNIT, False,
                          "no gain can be certified stable: " + "; ".join(why), [], [], NAN)
    b, w = c.bounds.inner_sensitivity, fq.w
    bound = ctl.Bound("|S_h|", 1 / (10 ** (b.max / 20)), w <= b.below, b.max, 1.0)
    gd = ctl.design_gain(ctl.LoopProblem(
        c.inner.structure, integral_times(c.inner, b.below),
        lambda ti, out=None: np.multiply(fq.H, ctl.controller(w, ti)[None, :], out=out), w, 0,
        _inner_origin(c, fq), [bound],
        10 ** (c.margins.gain / 20), c.margins.phase, fq.inner_cap,
        [f"valve '{v.name}'" for v in c.valve]))
    return loop_design("inner", c.inner.structure, "design", INNER_UNIT, gd)


def ti_of(design: LoopDesign):
    """The design's T_i [s], None for P."""
    return None if np.isnan(design.integral_time) else design.integral_time


def inner_evaluation(c, fq, inner):
    """Every valve point at the chosen C_h: |S_h|, stability, margins; and T_h for the outer."""
    w, H, ti = fq.w, fq.H, ti_of(inner)
    b, pm_req = c.bounds.inner_sensitivity, c.margins.phase
    sources = [v.source for v in fq.valves]
    why = unproven(fq)
    if not np.isfinite(inner.gain):
        return ([ValvePoint(v.name, sources[j], False, False, v.delay, unproven=why[j],
                            note=fq.valves[j].low_note) for j, v in enumerate(c.valve)],
                np.full(H.shape, np.nan), None)
    band = w <= b.below
    L0h = H * ctl.controller(w, ti)[None, :]
    origin = _inner_origin(c, fq)(ti)
    stable_h = ctl.stable_gain_set(L0h, w, 0, origin)
    Lh = inner.gain * L0h
    Sh = 1 / (1 + Lh)
    worst_h, ih = ctl.worst_in_band(20 * np.log10(np.abs(Sh)), band)
    cross = ctl.crossings(Lh, w)                  # once, for the count and the margins
    Z = ctl.unstable_poles(Lh, w, 0, origin, cross)
    gm_up, pm, wc = ctl.margins(Lh, w, cross)
    gm_hi, gm_lo = ctl.gain_margins_at(inner.gain, stable_h, gm_up)
    valves = []
    for j, v in enumerate(c.valve):
        stable = bool(Z[j] == 0 and not why[j])     # not certified: not stable
        ok = (stable and worst_h[j] <= b.max
              and min(gm_hi[j], gm_lo[j]) >= c.margins.gain - 1e-9 and pm[j] >= pm_req - 1e-12)
        valves.append(ValvePoint(v.name, sources[j], stable, bool(ok), v.delay,
                                 float(worst_h[j]), float(w[band][ih[j]]),
                                 float(b.max - worst_h[j]), float(gm_hi[j]), float(gm_lo[j]),
                                 float(pm[j]) if np.isfinite(pm[j]) else NAN, float(wc[j]),
                                 unstable_poles=int(Z[j]), unproven=why[j],
                                 note=fq.valves[j].low_note))
    # T_h for the speed loop only from a pressure loop stable at every valve point: an
    # unstable (or uncertified) one has closed-loop poles the speed loop's count does not know
    return valves, Sh, (Lh * Sh if all(v.stable for v in valves) else None)

