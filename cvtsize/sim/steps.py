"""The simulation kernel's steps up to the shift model's ṙ: everything but the model (numba;
imported only when a simulation runs).  sim/kernel.py puts them into each model's kernel.

Per step, in this order (docs/models.md §11): ``point`` (speeds, radii, F_min, F_κ at the
ratio), ``sense`` (the controller's ω_e and ω̇_e: its sensor's, or the cycle's),
``switch`` (the arrangement, by the sign of that ω̇_e beyond a deadband),
``shift_force`` (the feedforward's F_Δ,d = ṙ_d/G), ``actuate`` (A.1's σ forces, the speed
PI, the strategy's commands blended after a switch, one pressure loop per pulley: PI with
anti-windup → an exact delay line → the valve's state space → the chamber within 0 … the
line), then the shift model's ṙ (the kernel's own call), ``plant_kappa`` (κ at Ψ_s),
``outside_model``; sim/finish.py the rest.

Records (sim/records.py): ``p`` the Params record (PARAMS_DTYPE: a pointer, cheap to pass),
``plant`` Plant, ``ctrl`` Controller, ``out`` Out and its ``z`` = out.state[0] (the loop's
state), ``m`` = out.metrics[0]; ``pt`` a Point, ``f`` the Forces of a step.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from .lookup import LEAF, PART, bilin, cell, lin, lin2


class Point(NamedTuple):
    """One step's operating point: the cycle's ω_e, ω̇_e; ω_g, ω_p, ω_s [rad/s]; R_s, R_p [m],
    dR_p/dr, dR_s/dr [m], dr/dx_p [1/m]; F_min, F_κ [N]; u the ratio's grid coordinate; the
    load power P [W]."""
    we: float
    dwe: float
    wg: float
    w_p: float
    w_s: float
    Rs: float
    Rp: float
    dRp: float
    dRs: float
    dxp: float
    F_min: float
    F_k: float
    u: float
    P: float


class Forces(NamedTuple):
    """One step's pulley forces F_p, F_s [N], the valves' unlimited outputs [N], the
    arrangement (0 up, 1 down, 2 up floored, 3 down floored), the speed error e [rad/s], the
    strategy's commanded forces [N]."""
    F_p: float
    F_s: float
    raw_p: float
    raw_s: float
    arr: int
    e: float
    cmd_p: float
    cmd_s: float


@numba.njit(**PART)
def begin(p, z, m):
    """The loop's state and metrics before the first step (``out`` comes zeroed)."""
    z.r = p.run.r_init
    m.sf_p_min = m.sf_s_min = np.inf


@numba.njit(**PART)
def point(p, geo, we, dwe, P_load, r):
    """The operating point at engine speed we, acceleration dwe, load P_load and ratio r
    (eq. 2.1, 2.5, 2.27); geo the plant's (5, n_r) geometry table."""
    d, g = p.drive, p.grid
    wg, w_p, w_s = d.r_bi * d.r_bf * we * r, d.r_bi * we, d.r_bi * we * r
    u = (r - g.r0) / g.r_step
    nr = g.n_r
    Rs, Rp = lin2(geo, 0, u, nr), lin2(geo, 1, u, nr)
    dRp, dRs, dxp = lin2(geo, 2, u, nr), lin2(geo, 3, u, nr), lin2(geo, 4, u, nr)
    tau = P_load / (d.eta_bf * w_s) if w_s > 0.0 else 0.0
    cb, cstm = p.variator.cb, p.clamping.cstm
    return Point(we, dwe, wg, w_p, w_s, Rs, Rp, dRp, dRs, dxp, cb * tau / Rs,
                 cb * (tau + cstm) / Rs, u, P_load)


@numba.njit(**PART)
def sense(p, z, w_e, dw_e, n):
    """The controller's engine speed and acceleration at step n (docs/models.md §11.3): with
    ``ideal`` the cycle's own; else the speed sensor's reading ``sense_d`` steps ago (a
    fraction of a step interpolated between the steps around it: the delay is exact at any
    step), differenced from step to step and passed through a first-order filter (state
    z.dw_c, which starts at the cycle's ω̇_e: a controller that has been measuring; with
    ``ideal`` it holds the cycle's, for the record).  Before
    the cycle's start the engine is taken to run as at its start."""
    st = p.strategy
    if st.ideal:
        z.dw_c = dw_e[n]
        return w_e[n], dw_e[n]
    w_now = _delayed(w_e, n - st.sense_d)
    if n == 0:
        z.dw_c = dw_e[0]
    else:
        w_before = _delayed(w_e, n - 1 - st.sense_d)
        z.dw_c += st.sense_a * ((w_now - w_before) / p.run.dt - z.dw_c)
    return w_now, z.dw_c


@numba.njit(**LEAF)
def _delayed(w_e, x):
    """ω_e at fractional step x (linear between steps; the first step's value before it)."""
    if x <= 0.0:
        return w_e[0]
    i = int(x)
    f = x - i
    return w_e[i] if f == 0.0 else (1.0 - f) * w_e[i] + f * w_e[i + 1]


@numba.njit(**PART)
def switch(p, z, dwe, n):
    """The arrangement by the sign of the controller's ω̇_e beyond the deadband (down 1, up 0,
    else held); a change starts the blend, the start does not (there is no arrangement before
    it).  True at the start and at a change (the σ forces are new)."""
    db = p.strategy.deadband
    a_new = 1 if dwe > db else (0 if dwe < -db else z.a)
    if n == 0:
        z.a = z.a_old = a_new
        return True
    fresh = a_new != z.a
    if fresh:
        z.a_old, z.a, z.blend_left = z.a, a_new, p.strategy.blend
    return fresh


@numba.njit(**PART)
def shift_force(w_m, dw_m, r, G):
    """A.1's F_Δ,d = ṙ_d/G for the shift rate ṙ_d = −r ω̇_e/ω_e, the controller's ω_e and ω̇_e
    (0 without a G form: G ≤ 0)."""
    rdot_d = -r * dw_m / w_m
    return rdot_d / G if G > 0.0 else 0.0


@numba.njit(**PART)
def _equilibrium(p, kappa, kappa_p, a, pt, dd):
    """The σ side's force of direction a (0 up, 1 down) at which the ratio shifts at A.1's
    rate (dd = F_Δ,d; 0: holds), and the κ that relates the two pulleys there: (eq, κ).
    up: F_p = κ(Ψ_s) F_κ + dd, Ψ_s = F_min/F_κ; down: F_s with κ(Ψ_p) F_s = F_κ − dd."""
    g = p.grid
    F_min, F_k, u = pt.F_min, pt.F_k, pt.u
    if a == 0:
        k = bilin(kappa, cell(g, u, F_min / F_k))
        return k * F_k + dd, k
    T = F_k - dd
    kp = bilin(kappa_p, cell(g, u, F_min / T)) if T > 0 else 1.0
    return T / kp, kp


@numba.njit(**PART)
def _equilibria(p, ctrl, z, pt, dd):
    """The σ forces into z.eqs: of the arrangement, and of the one it blends from while it
    does with the feedforward (the controller's κ maps)."""
    kappa, kappa_p, a = ctrl.kappa, ctrl.kappa_p, z.a
    z.eqs[2 * a], z.eqs[2 * a + 1] = _equilibrium(p, kappa, kappa_p, a, pt, dd)
    if p.strategy.feedforward and z.blend_left > 0.0:
        a = z.a_old
        z.eqs[2 * a], z.eqs[2 * a + 1] = _equilibrium(p, kappa, kappa_p, a, pt, dd)


@numba.njit(**LEAF)
def _commands(p, a, pt, u, eqs):
    """(F_p, F_s, arrangement) of A.1 with the speed controller's u on the σ side: up 0 (F_s
    = F_κ, F_p = eq + u), down 1 (F_p = F_κ, F_s = eq − u).  With the speed-side floor, a σ
    force δ below s_cmd F_min is held at the floor and δ moves to the other pulley through
    κ, so that the shift force F_p − κ F_s is the one asked for: up 2 (F_s = F_κ + δ/κ), down
    3 (F_p = F_κ + κ δ).  Both pulleys stay at or above their bounds (F_κ on the clamped one,
    the floor on the other: the least pair of the clamping stage's strategy), and the
    commands are continuous where the floor takes over."""
    floor = p.clamping.s_cmd * pt.F_min
    eq, k = eqs[2 * a], eqs[2 * a + 1]
    if a == 0:    # up: secondary at F_κ, the primary speed-controlled
        Fp = eq + u
        if p.clamping.floor_on and Fp < floor:
            return floor, pt.F_k + (floor - Fp) / k, 2
        return Fp, pt.F_k, 0
    Fs = eq - u   # down: primary at F_κ, the secondary speed-controlled
    if p.clamping.floor_on and Fs < floor:
        return pt.F_k + k * (floor - Fs), floor, 3
    return pt.F_k, Fs, 1


@numba.njit(**LEAF)
def _blended(p, z, pt, u):
    """The strategy's commands, blended linearly over the blend time after a switch of
    arrangement, from the old arrangement's commands (with the feedforward its σ forces are
    the live ones, without it those of the start or the switch).  The start takes its
    commands as they are."""
    Fp, Fs, arr = _commands(p, z.a, pt, u, z.eqs)
    if z.blend_left > 0.0:
        Fp_o, Fs_o, _ = _commands(p, z.a_old, pt, u, z.eqs)
        wt = 1.0 - z.blend_left / p.strategy.blend
        Fp, Fs = wt * Fp + (1.0 - wt) * Fp_o, wt * Fs + (1.0 - wt) * Fs_o
        z.blend_left -= p.run.dt
    return Fp, Fs, arr


@numba.njit(**LEAF)
def _pi(K, Ti, e, integ, dt):
    """PI output K (e + ∫e/T_i) with the integral to this instant by the trapezoid rule
    (``integ`` holds it to the last step: + e dt/2), second order in the step."""
    return K * (e + ((integ + 0.5 * e * dt) / Ti if Ti > 0.0 else 0.0))


@numba.njit(**LEAF)
def _valve_out(x, k, v, u):
    """Valve k's output (the pressure force [N]) for its state x[k] and input u: C x + D u."""
    y = v.Dd * u
    for i in range(x.shape[1]):
        y += v.Cd[i] * x[k, i]
    return y


@numba.njit(**PART)
def _valve_step(x, k, v, u):
    """Advance valve k's discrete state space x[k] by one step with input u (held: ZOH); row
    2 of x is scratch."""
    n = x.shape[1]
    if n == 1:
        x[k, 0] = v.Ad[0, 0] * x[k, 0] + v.Bd[0] * u
        return
    for i in range(n):
        acc = v.Bd[i] * u
        for j in range(n):
            acc += v.Ad[i, j] * x[k, j]
        x[2, i] = acc
    for i in range(n):
        x[k, i] = x[2, i]


@numba.njit(**PART)
def _pressure_loop(lp, z, v, work, k, target_lim):
    """Pulley k's pressure loop (0 primary, 1 secondary), a sampled controller: measure the
    chamber's force, run the PI (anti-windup), send its command into the delay line, hold the
    delayed command on the valve for the step.  With a delay of ≥ 1 step the measurement is
    this step's (the valve's input now is the command of D steps ago, already known); with
    none it is the last step's.  ``work`` = (delay lines, valve states); ``target_lim`` = (the
    target force, its lower and upper limit [N], the step [s]); lp the Loops record.  Updates
    z.y[k], z.I_h[k]; returns the unlimited output."""
    ring, x = work
    target, lo, lim, dt = target_lim
    if lp.delay_n > 0:
        d = ring[k, z.idx]
        raw = _valve_out(x, k, v, d)
        y = min(max(raw, lo), lim)
        e = target - y
        ring[k, z.idx] = _pi(lp.Kh, lp.Ti_h, e, z.I_h[k], dt)
    else:
        e = target - z.y[k]
        d = _pi(lp.Kh, lp.Ti_h, e, z.I_h[k], dt)
        raw = _valve_out(x, k, v, d)
        y = min(max(raw, lo), lim)
    _valve_step(x, k, v, d)
    if not ((raw > lim and e > 0) or (raw < lo and e < 0)):
        z.I_h[k] += e * dt
    z.y[k] = y
    return raw


@numba.njit(**LEAF)
def _start(lp, z, v, work, k, target):
    """Pulley k's steady state under its first command (no start-up transient)."""
    ring, x = work
    u0 = target / v.dc
    n = v.inv.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += v.inv[i, j] * (v.Bd[j] * u0)
        x[k, i] = acc
    for i in range(ring.shape[1]):
        ring[k, i] = u0
    z.I_h[k] = u0 * lp.Ti_h / lp.Kh if lp.Ti_h > 0.0 else 0.0
    z.y[k] = target


@numba.njit(**LEAF)
def _floors(p, pt):
    """Zero-pressure forces c_f ω² + F_k of both pulleys [N] (the spring from closed)."""
    a, b, t2 = p.primary, p.secondary, p.variator.t2
    Fp0 = a.cf * pt.w_p * pt.w_p + a.k0 + a.kk * t2 * (a.Rc - pt.Rp)
    Fs0 = b.cf * pt.w_s * pt.w_s + b.k0 + b.kk * t2 * (b.Rc - pt.Rs)
    return Fp0, Fs0


@numba.njit(**PART)
def actuate(p, z, tables, work, pt, ff):
    """The strategy's σ forces when ``ff`` = (new, F_Δ,d) says they are new (the start, a
    switch, and every step with the feedforward), the speed PI, the commands, both pressure
    loops: the step's Forces.  ``tables`` = (the Controller, the valve), ``work`` = (delay
    lines, valve states)."""
    ctrl, v = tables
    ring, x = work
    if ff[0]:
        _equilibria(p, ctrl, z, pt, ff[1])
    lp, dt = p.loops, p.run.dt
    e = p.drive.w_ref - pt.wg
    u = _pi(lp.Kv, lp.Ti_v, e, z.I_v, dt)
    Fp_c, Fs_c, arr = _blended(p, z, pt, u)
    Fp0, Fs0 = _floors(p, pt)
    A_p, A_s = p.primary.A, p.secondary.A
    lo_p, lo_s, lim_p, lim_s = A_p * lp.p_min, A_s * lp.p_min, A_p * lp.p_cap, A_s * lp.p_cap
    tp, ts = min(max(Fp_c - Fp0, lo_p), lim_p), min(max(Fs_c - Fs0, lo_s), lim_s)
    if not z.started:
        _start(lp, z, v, (ring, x), 0, tp)
        _start(lp, z, v, (ring, x), 1, ts)
        z.started = True
    raw_p = _pressure_loop(lp, z, v, (ring, x), 0, (tp, lo_p, lim_p, dt))
    raw_s = _pressure_loop(lp, z, v, (ring, x), 1, (ts, lo_s, lim_s, dt))
    z.idx += 1
    if z.idx >= max(lp.delay_n, 1):
        z.idx = 0
    return Forces(z.y[0] + Fp0, z.y[1] + Fs0, raw_p, raw_s, arr, e, Fp_c, Fs_c)


@numba.njit(**PART)
def outside_model(bad, pt, n):
    """The ratio is outside the shift model's validity (the plant's table ``bad``: not
    physical, e.g. σ ≤ 0, or outside its fit): the plant runs on the fallback's constants."""
    return lin(bad, pt.u, n) > 0.5


@numba.njit(**PART)
def plant_kappa(p, kappa, kappa_ok, kappa_in, pt, F_s):
    """κ at the secondary's Ψ_s = F_min/F_s in the plant's maps, F_min with the plant's μ:
    (κ, κ has an equilibrium, κ inside its fit)."""
    c = cell(p.grid, pt.u, pt.F_min / (p.variator.slip_scale * F_s))
    return bilin(kappa, c), bilin(kappa_ok, c) > 0.5, bilin(kappa_in, c) > 0.5
