"""The simulation kernel's step after the shift model's ṙ (numba; imported only when a
simulation runs): ṙ within the pump's flow and the end stops, the speed loop's anti-windup,
the step's record, the metrics, the time series, the ratio's step (Adams–Bashforth 2).
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from .lookup import LEAF, PART
from .records import F_FLOW, F_INVALID, F_KAPPA, F_LINE, F_SLIP, F_STOP, F_ZERO

#: the served band's edges are met within this relative margin (the cycle's own samples at
#: idle and over-speed, converted from rpm); the safety factors have none: a floor is ≥
_BAND_EPS = 1e-9


@numba.njit(**LEAF)
def _pump_flow(pump, pt):
    """(gross, net) flow [m³/s] of the pump; net: what it has for filling a piston (after
    clutch, lubrication, leakage)."""
    drive = pump.drive
    if drive == 0:
        shaft = pt.we
    elif drive == 1:
        shaft = pt.w_p
    elif drive == 2:
        shaft = pt.w_s
    elif drive == 3:
        shaft = pt.wg
    else:
        shaft = pump.speed
    gross = pump.vd_eta * shaft * pump.ratio / (2.0 * np.pi)
    return gross, max(gross - pump.q_fixed, 0.0)


@numba.njit(**LEAF)
def _limit_rate(p, rdot, r, pt, q_net):
    """ṙ within what the pump can fill and the ratio's end stops; (ṙ, flow-limited, at a stop)."""
    flow, t2 = False, p.variator.t2
    if p.pump.has_pump and p.pump.limit_flow:
        if rdot > 0.0 and pt.dRp > 0.0:
            top = q_net / (p.primary.A * t2 * pt.dRp)
            if rdot > top:
                rdot, flow = top, True
        elif rdot < 0.0 and pt.dRs < 0.0:
            bottom = -q_net / (p.secondary.A * t2 * (-pt.dRs))
            if rdot < bottom:
                rdot, flow = bottom, True
    vr = p.variator
    stop = (r <= vr.ud and rdot < 0.0) or (r >= vr.od and rdot > 0.0)
    return (0.0 if stop else rdot), flow, stop


class Step(NamedTuple):
    """What a step records: time [s], ω_e, ω̇_e, r, ω_g, deviation, forces [N], chamber and
    line pressures [Pa], safety factors, arrangement, actuation power [W], flags, pump flow
    [m³/s] (CHANNELS' order), whether κ had an equilibrium, the controller's ω̇_e and the
    commanded forces, the load power."""
    t: float
    we: float
    dwe: float
    r: float
    wg: float
    dev: float
    F_p: float
    F_s: float
    pp: float
    pss: float
    line: float
    sf_p: float
    sf_s: float
    arr: int
    power: float
    flags: int
    gross: float
    kok: bool
    dw_c: float
    cmd_p: float
    cmd_s: float
    P: float


@numba.njit(**LEAF)
def _flags(p, f, sf, lims, kappa, limits):
    """The step's flag bits from its forces f, safety factors sf (the design's μ; slip with
    the plant's), the valves' limits, κ's (equilibrium, in its fit) and the rate's
    (flow-limited, end stop, outside the shift model)."""
    kok, kin = kappa
    flow, stop, invalid = limits
    slip = min(sf[0], sf[1]) * p.variator.slip_scale < 1.0 or not kok
    return ((F_SLIP if slip else 0) | (F_FLOW if flow else 0)
            | (F_STOP if stop else 0) | (F_ZERO if f.raw_p < 0 or f.raw_s < 0 else 0)
            | (F_LINE if f.raw_p > lims[0] or f.raw_s > lims[1] else 0)
            | (F_INVALID if invalid else 0) | (F_KAPPA if not kin else 0))


@numba.njit(**PART)
def _step(p, z, pt, f, n, rates):
    """The step's record from its point, forces and (gross flow, flow, stop, invalid, κ ok,
    κ in its fit)."""
    gross, flow, stop, invalid, kok, kin = rates
    sf_p, sf_s = (f.F_p / pt.F_min, f.F_s / pt.F_min) if pt.F_min > 0.0 else (np.inf, np.inf)
    pp, pss = z.y[0] / p.primary.A, z.y[1] / p.secondary.A
    pu, cap = p.pump, p.loops.p_cap
    line = pu.line_value if pu.line_fixed else \
        min(max(pp, pss, pu.clutch_p) + pu.line_margin, pu.rating)
    power = line * gross / pu.eta if pu.has_pump else 0.0
    lims = (p.primary.A * cap, p.secondary.A * cap)
    flags = _flags(p, f, (sf_p, sf_s), lims, (kok, kin), (flow, stop, invalid))
    return Step(n * p.run.dt, pt.we, pt.dwe, z.r, pt.wg, pt.wg / p.drive.w_ref - 1.0, f.F_p,
                f.F_s, pp, pss, line, sf_p, sf_s, f.arr, power, flags, gross, kok, z.dw_c,
                f.cmd_p, f.cmd_s, pt.P)


@numba.njit(**PART)
def _record(m, p, s):
    """The run's metrics after step s (METRICS)."""
    dt, ad = p.run.dt, abs(s.dev)
    if ad > m.max_dev:
        m.max_dev, m.t_max_dev = ad, s.t
    m.sum_dev2 += s.dev * s.dev
    if ad > p.drive.tol:
        m.t_outside += dt
    if s.we < p.drive.idle * (1 - _BAND_EPS) or s.we > p.drive.over * (1 + _BAND_EPS):
        m.t_out_band += dt
    if s.sf_p < m.sf_p_min:
        m.sf_p_min, m.t_sf_p_min = s.sf_p, s.t
    if s.sf_s < m.sf_s_min:
        m.sf_s_min, m.t_sf_s_min = s.sf_s, s.t
    m.p_p_max = max(m.p_p_max, s.pp)
    m.p_s_max = max(m.p_s_max, s.pss)
    m.line_max = max(m.line_max, s.line)
    _flag_times(m, s.flags, dt)
    if min(s.sf_p, s.sf_s) < p.clamping.s_req:     # a floor: s_f ≥ s_req, no tolerance
        m.t_below_req += dt
    if not s.kok:
        m.t_no_kappa += dt
    m.energy += s.power * dt


@numba.njit(**LEAF)
def _flag_times(m, flags, dt):
    """dt more in each metric that counts the time with one of the flags."""
    if flags & F_ZERO:
        m.t_p_zero += dt
    if flags & F_LINE:
        m.t_p_line += dt
    if flags & F_FLOW:
        m.t_flow += dt
    if flags & F_STOP:
        m.t_stop += dt
    if flags & F_SLIP:
        m.t_slip += dt
    if flags & F_INVALID:
        m.t_invalid += dt
    if flags & F_KAPPA:
        m.t_kappa_out += dt
    if flags & (F_INVALID | F_KAPPA):    # either model outside its range: the union's time
        m.t_models_out += dt


@numba.njit(**LEAF)
def _row(series, i, s):
    """Row i of the time series (CHANNELS)."""
    o = series
    o[i, 0], o[i, 1], o[i, 2], o[i, 3], o[i, 4], o[i, 5] = s.t, s.we, s.dwe, s.r, s.wg, s.dev
    o[i, 6], o[i, 7], o[i, 8], o[i, 9], o[i, 10] = s.F_p, s.F_s, s.pp, s.pss, s.line
    o[i, 11], o[i, 12], o[i, 13], o[i, 14], o[i, 15], o[i, 16] = (s.sf_p, s.sf_s, s.arr,
                                                                  s.power, s.flags, s.gross)
    o[i, 17], o[i, 18], o[i, 19], o[i, 20] = s.dw_c, s.cmd_p, s.cmd_s, s.P


@numba.njit(**PART)
def finish(p, z, m, series, pt, step):
    """The rest of a step after the shift model's ṙ and κ, ``step`` = (its Forces, its
    number n, (ṙ, invalid, κ ok, κ in its fit)): ṙ limited, the speed loop's anti-windup, the
    metrics m, the time series' row, the ratio's step by Adams–Bashforth 2 (Euler on the first
    step and after a stop)."""
    f, n, plant_rate = step
    dt = p.run.dt
    rdot, invalid, kok, kin = plant_rate
    r = z.r
    gross, q_net = _pump_flow(p.pump, pt)
    rdot, flow, stop = _limit_rate(p, rdot, r, pt, q_net)
    # the speed loop integrates only while its command can act: not into an end stop, not
    # against a flow limit acting in the direction it asks for
    e, vr = f.e, p.variator
    into_stop = (r <= vr.ud and e < 0.0) or (r >= vr.od and e > 0.0)
    if not (into_stop or (flow and e * rdot > 0.0)):
        z.I_v += e * dt
    s = _step(p, z, pt, f, n, (gross, flow, stop, invalid, kok, kin))
    _record(m, p, s)
    if n == z.next_row and z.row < series.shape[0]:
        _row(series, z.row, s)
        z.row += 1
        z.next_row += p.run.every
    step_r = dt * (1.5 * rdot - 0.5 * z.rdot_old) if n > 0 and not stop else dt * rdot
    z.rdot_old = rdot
    z.r = min(max(r + step_r, vr.ud), vr.od)
