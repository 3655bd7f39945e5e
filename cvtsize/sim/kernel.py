"""The time-stepping kernel of the CS-PTO simulation, compiled with numba (imported only here).

One fixed step per iteration, every quantity in SI.  The shift model's own ``kernel`` (the
code the control stage linearizes) is compiled into it; everything that depends on the ratio
only — radii, dR/dr, the model's constants, the κ maps — comes as tables on a uniform grid
(sim/build.py fills them from the same models).  Parameters arrive packed in one float array,
a named tuple of floats (``Params``; build.py fills it by name).

Per step: the strategy of appendix A.1 with the speed-side floor (the arrangement switches
with the sign of the engine acceleration beyond a deadband), A.1's shift-force feedforward,
the speed loop's PI (anti-windup: no integration while its command cannot act), one pressure
loop per pulley (PI with anti-windup → an exact delay line of whole steps → the valve's
discretized state space → chamber pressure limited to 0 … the line), the pulley forces
F = A p + c_f ω² + F_k, κ at the secondary's Ψ_s, the shift model's ṙ limited by the pump
flow and the ratio's end stops, and the metrics of the whole run on every step.
"""
from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

# --- indices into the packed parameter array ------------------------------------------------
NAMES = (
    "dt", "every", "r_bi", "r_bf", "eta_bf", "w_ref", "tol", "beta", "cb", "cstm", "s_req",
    "floor_on", "ud", "od", "idle", "over", "A_p", "cf_p", "k0_p", "kk_p", "Rc_p",
    "A_s", "cf_s", "k0_s", "kk_s", "Rc_s", "p_cap", "Kh", "Ti_h", "Kv", "Ti_v", "delay_n",
    "has_pump", "pump_drive", "pump_ratio", "pump_speed", "vd_eta", "q_fixed", "eta_pump",
    "line_fixed", "line_value", "line_margin", "clutch_p", "rating", "feedforward",
    "deadband", "model", "r0", "r_step", "n_r", "psi_step", "n_psi", "kr_lo", "kr_hi",
    "kpsi_lo", "kpsi_hi", "r_init", "blend")
Params = namedtuple("Params", NAMES)      # the kernel reads p.<name> (a numba named tuple)

# metrics written by the kernel (index → meaning, build.py names them)
METRICS = (
    "max_dev", "sum_dev2", "t_outside", "t_out_band", "sf_p_min", "t_sf_p_min", "sf_s_min",
    "t_sf_s_min", "p_p_max", "p_s_max", "t_p_zero", "t_p_line", "t_flow", "t_stop", "t_slip",
    "t_invalid", "t_kappa_out", "energy", "n_steps", "t_no_kappa", "line_max", "t_max_dev",
    "t_below_req")
# their indices (module constants: the compiled code reads them as literals)
M_MAX_DEV = 0
M_SUM_DEV2 = 1
M_T_OUTSIDE = 2
M_T_OUT_BAND = 3
M_SF_P_MIN = 4
M_T_SF_P_MIN = 5
M_SF_S_MIN = 6
M_T_SF_S_MIN = 7
M_P_P_MAX = 8
M_P_S_MAX = 9
M_T_P_ZERO = 10
M_T_P_LINE = 11
M_T_FLOW = 12
M_T_STOP = 13
M_T_SLIP = 14
M_T_INVALID = 15
M_T_KAPPA_OUT = 16
M_ENERGY = 17
M_N_STEPS = 18
M_T_NO_KAPPA = 19
M_LINE_MAX = 20
M_T_MAX_DEV = 21
M_T_BELOW_REQ = 22

# time-series channels (columns of the output array)
CHANNELS = ("time_s", "engine_speed", "engine_acceleration", "ratio", "generator_speed",
            "deviation", "force_primary", "force_secondary", "pressure_primary",
            "pressure_secondary", "line_pressure", "safety_primary", "safety_secondary",
            "arrangement", "power", "flags", "pump_flow")

# flags (bit field of the time series)
F_SLIP, F_FLOW, F_STOP, F_ZERO, F_LINE, F_INVALID, F_KAPPA = 1, 2, 4, 8, 16, 32, 64


@numba.njit(cache=True, inline="always", error_model="numpy")
def _lin(table, r0, step, n, x):
    """Linear interpolation in a uniform 1-D table, clamped at its ends."""
    u = (x - r0) / step
    if u <= 0.0:
        return table[0]
    if u >= n - 1:
        return table[n - 1]
    i = int(u)
    t = u - i
    return table[i] * (1.0 - t) + table[i + 1] * t


@numba.njit(cache=True, inline="always", error_model="numpy")
def _bilin(table, r0, rs, nr, ps, npsi, r, psi):
    """Bilinear interpolation in a uniform (ratio × Ψ) table starting at Ψ = 0, clamped."""
    u = (r - r0) / rs
    v = psi / ps
    if u < 0.0:
        u = 0.0
    if u > nr - 1.000001:
        u = nr - 1.000001
    if v < 0.0:
        v = 0.0
    if v > npsi - 1.000001:
        v = npsi - 1.000001
    i, j = int(u), int(v)
    a, b = u - i, v - j
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j]
            + (1 - a) * b * table[i, j + 1] + a * b * table[i + 1, j + 1])


# --- the shift models, compiled from their own modules ------------------------------------
def _compiled_models():
    from ..models.shift import cmm, ide, new, shafai

    jit = numba.njit(cache=True, error_model="numpy")   # x/0 → inf/nan, as numpy: the stage
    return jit(ide.kernel), jit(shafai.kernel), jit(cmm.kernel), jit(new.kernel)   # checks it


_IDE, _SHAFAI, _CMM, _NEW = _compiled_models()
#: simulation codes of the bundled shift models (ShiftModel.sim_id)
MODEL_IDS = {"ide": 0, "shafai": 1, "cmm": 2, "new": 3}


@numba.njit(cache=True, inline="always", error_model="numpy")
def _rate(model, c0, c1, c2, r, w_p, w_s, F_p, F_s, k, dr_dxp):
    if model == 0:
        return _IDE(w_p, c0, F_p, F_s, k)
    if model == 1:
        return _SHAFAI(c0, F_p, F_s, k, dr_dxp)
    if model == 2:
        return _CMM(w_p, c0, F_p, F_s, k)
    return _NEW(r, w_p, w_s, c0, c1, c2, F_p, F_s, k)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _gain(model, c0, w_p, dr_dxp):
    """G of ṙ = G (F_p − κ F_s) for the feedforward (0: the model has no such form)."""
    if model == 0:
        return w_p * c0
    if model == 1:
        return dr_dxp / c0
    return 0.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _pi(K, Ti, e, integ, dt):
    """PI output K (e + ∫e/T_i) with the integral to this instant by the trapezoid rule
    (``integ`` holds it to the last step: + e dt/2), second order in the step."""
    return K * (e + ((integ + 0.5 * e * dt) / Ti if Ti > 0.0 else 0.0))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _valve_out(x, Cd, Dd, u):
    """The valve's output (the pressure force [N]) for state x and input u: C x + D u."""
    y = Dd * u
    for i in range(x.shape[0]):
        y += Cd[i] * x[i]
    return y


@numba.njit(cache=True, inline="always", error_model="numpy")
def _valve_step(x, Ad, Bd, u):
    """Advance the valve's discrete state space by one step with input u (held: ZOH)."""
    n = x.shape[0]
    if n == 1:
        x[0] = Ad[0, 0] * x[0] + Bd[0] * u
        return
    xn = np.empty(n)
    for i in range(n):
        acc = Bd[i] * u
        for j in range(n):
            acc += Ad[i, j] * x[j]
        xn[i] = acc
    x[:] = xn


@numba.njit(cache=True, inline="always", error_model="numpy")
def _shift_force(p, r, w_p, rdot_d, c_tab, dxp, model):
    """A.1's F_Δ,d: the force difference for the shift rate ṙ_d (0 without the G form)."""
    G = _gain(model, _lin(c_tab[0], p.r0, p.r_step, int(p.n_r), r), w_p, dxp)
    return rdot_d / G if G > 0.0 else 0.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _equilibria(p, a, r, F_min, F_k, dd, k_tab, kp_tab):
    """The σ side's force of direction a (0 up, 1 down) at which the ratio shifts at A.1's
    rate (dd = F_Δ,d; 0: holds), unfloored and floored: (eq, eq_floored).
    up: F_p = κ F_κ + dd; floored: F_s with κ(Ψ_p) F_s = s_req F_min − dd.
    down: F_s with κ(Ψ_p) F_s = F_κ − dd; floored: F_p = κ(1/s_req) s_req F_min + dd."""
    r0, rs, nr, ps, npsi = p.r0, p.r_step, int(p.n_r), p.psi_step, int(p.n_psi)
    floor = p.s_req * F_min
    if a == 0:
        k = _bilin(k_tab, r0, rs, nr, ps, npsi, r, F_min / F_k)
        T = floor - dd
        kp = _bilin(kp_tab, r0, rs, nr, ps, npsi, r, F_min / T) if T > 0 else 1.0
        return k * F_k + dd, T / kp
    T = F_k - dd
    kp = _bilin(kp_tab, r0, rs, nr, ps, npsi, r, F_min / T) if T > 0 else 1.0
    k = _bilin(k_tab, r0, rs, nr, ps, npsi, r, 1.0 / p.s_req)
    return T / kp, k * floor + dd


@numba.njit(cache=True, inline="always", error_model="numpy")
def _commands(p, a, F_min, F_k, u, eq, eq_f):
    """(F_p, F_s, arrangement) of A.1 with the speed controller's u on the σ side: up 0, down 1;
    with the floor and the σ force below s_req F_min, floored: up 2, down 3 (the σ side held
    at the floor, u on the other pulley)."""
    floor = p.s_req * F_min
    if a == 0:    # up: secondary at F_κ, the primary speed-controlled
        Fp = eq + u
        if p.floor_on > 0.5 and Fp < floor:
            return floor, eq_f - u, 2
        return Fp, F_k, 0
    Fs = eq - u   # down: primary at F_κ, the secondary speed-controlled
    if p.floor_on > 0.5 and Fs < floor:
        return eq_f + u, floor, 3
    return F_k, Fs, 1


@numba.njit(cache=True, inline="always", error_model="numpy")
def _pump_flow(p, we, w_p, w_s, wg):
    """Net flow [m³/s] the pump has for filling a piston (after clutch, lubrication, leakage)."""
    drive = int(p.pump_drive)
    if drive == 0:
        shaft = we
    elif drive == 1:
        shaft = w_p
    elif drive == 2:
        shaft = w_s
    elif drive == 3:
        shaft = wg
    else:
        shaft = p.pump_speed
    gross = p.vd_eta * shaft * p.pump_ratio / (2.0 * np.pi)
    return gross, max(gross - p.q_fixed, 0.0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _floors(p, w_p, w_s, Rp, Rs):
    """Zero-pressure forces c_f ω² + F_k of both pulleys [N] (the spring from closed)."""
    t2 = 2.0 * np.tan(p.beta)
    Fp0 = p.cf_p * w_p * w_p + p.k0_p + p.kk_p * t2 * (p.Rc_p - Rp)
    Fs0 = p.cf_s * w_s * w_s + p.k0_s + p.kk_s * t2 * (p.Rc_s - Rs)
    return Fp0, Fs0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _limit_rate(p, rdot, r, dRp, dRs, q_net):
    """ṙ within what the pump can fill and the ratio's end stops; (ṙ, flow-limited, at a stop)."""
    t2 = 2.0 * np.tan(p.beta)
    flow = False
    if p.has_pump > 0.5:
        if rdot > 0.0 and dRp > 0.0:
            top = q_net / (p.A_p * t2 * dRp)
            if rdot > top:
                rdot, flow = top, True
        elif rdot < 0.0 and dRs < 0.0:
            bottom = -q_net / (p.A_s * t2 * (-dRs))
            if rdot < bottom:
                rdot, flow = bottom, True
    stop = (r <= p.ud and rdot < 0.0) or (r >= p.od and rdot > 0.0)
    return (0.0 if stop else rdot), flow, stop


@numba.njit(cache=True, inline="always", error_model="numpy")
def _pressure_loop(p, target, y, integ, ring, idx, x, Ad, Bd, Cd, Dd, lim):
    """One pulley's pressure loop, a sampled controller: measure the chamber's force, run the
    PI (anti-windup), send its command into the delay line, hold the delayed command on the
    valve for the step.  With a delay of ≥ 1 step the measurement is this step's (the valve's
    input now is the command of D steps ago, already known); with none it is the last step's.
    Returns (limited force y, integrator, unlimited valve output)."""
    if p.delay_n > 0:
        d = ring[idx]
        raw = _valve_out(x, Cd, Dd, d)
        y = min(max(raw, 0.0), lim)
        e = target - y
        ring[idx] = _pi(p.Kh, p.Ti_h, e, integ, p.dt)
    else:
        e = target - y
        d = _pi(p.Kh, p.Ti_h, e, integ, p.dt)
        raw = _valve_out(x, Cd, Dd, d)
        y = min(max(raw, 0.0), lim)
    _valve_step(x, Ad, Bd, d)
    if not ((raw > lim and e > 0) or (raw < 0.0 and e < 0)):
        integ += e * p.dt
    return y, integ, raw


@numba.njit(cache=True, inline="always", error_model="numpy")
def _start(p, tp, ts, inv, dc, Bd, x_p, x_s, ring_p, ring_s):
    """The steady state of the first commands (no start-up transient); returns integrators."""
    u0p, u0s = tp / dc, ts / dc
    x_p[:], x_s[:] = inv @ (Bd * u0p), inv @ (Bd * u0s)
    ring_p[:], ring_s[:] = u0p, u0s
    if p.Ti_h > 0.0:
        return u0p * p.Ti_h / p.Kh, u0s * p.Ti_h / p.Kh
    return 0.0, 0.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _blended(p, a, a_old, blend_left, F_min, F_k, u, eqs):
    """The strategy's commands, blended linearly over p.blend after a switch of arrangement.
    ``eqs``: the σ forces (eq, eq_floored) of both directions, [2 a + floored]; with the
    feedforward they are the live ones, without it those of the start or the last switch."""
    Fp, Fs, arr = _commands(p, a, F_min, F_k, u, eqs[2 * a], eqs[2 * a + 1])
    if blend_left > 0.0:
        Fp_o, Fs_o, _ = _commands(p, a_old, F_min, F_k, u, eqs[2 * a_old], eqs[2 * a_old + 1])
        wt = 1.0 - blend_left / p.blend
        Fp, Fs = wt * Fp + (1.0 - wt) * Fp_o, wt * Fs + (1.0 - wt) * Fs_o
        blend_left -= p.dt
    return Fp, Fs, arr, blend_left


@numba.njit(cache=True, inline="always", error_model="numpy")
def _update_equilibria(p, eqs, live, fresh, a, r, w_p, F_min, F_k, rdot_d, k_tab, kp_tab,
                       cf_tab, dxp, model):
    """Fill ``eqs`` for direction a: every step with the feedforward (A.1: κ F_κ + F_Δ,d live),
    without it only when ``fresh`` (the start, a switch): F_σ is then that steady force + the
    PI, the loop the control stage linearizes (eq. 2.19, F_σ its input)."""
    if live or fresh:
        dd = _shift_force(p, r, w_p, rdot_d, cf_tab, dxp, model) if live else 0.0
        eqs[2 * a], eqs[2 * a + 1] = _equilibria(p, a, r, F_min, F_k, dd, k_tab, kp_tab)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _plant(p, model, r, w_p, w_s, F_p, F_s, F_min, dxp, c_tab, bad_t, k_tab, kok_tab, kin_tab):
    """The shift model's ṙ at the actual forces; (ṙ, κ has a solution, κ in its fit, invalid)."""
    r0, rs, nr, ps, npsi = p.r0, p.r_step, int(p.n_r), p.psi_step, int(p.n_psi)
    psi = F_min / F_s
    k = _bilin(k_tab, r0, rs, nr, ps, npsi, r, psi)
    kok = _bilin(kok_tab, r0, rs, nr, ps, npsi, r, psi) > 0.5
    kin = _bilin(kin_tab, r0, rs, nr, ps, npsi, r, psi) > 0.5
    c0, c1, c2 = (_lin(c_tab[0], r0, rs, nr, r), _lin(c_tab[1], r0, rs, nr, r),
                  _lin(c_tab[2], r0, rs, nr, r))
    rdot = _rate(model, c0, c1, c2, r, w_p, w_s, F_p, F_s, k, dxp)
    invalid = _lin(bad_t, r0, rs, nr, r) > 0.5
    if invalid:
        rdot = 0.0   # the model is not physical here: the run holds the ratio (and says so)
    return rdot, kok, kin, invalid


@numba.njit(cache=True, inline="always", error_model="numpy")
def _row(row, t, we, dwe, r, wg, dev, F_p, F_s, pp, pss, line, sf_p, sf_s, arr, power, flow,
         stop, raw_p, raw_s, lim_p, lim_s, invalid, kok, kin, gross):
    """One row of the time series (CHANNELS) with its flags."""
    flags = ((F_SLIP if min(sf_p, sf_s) < 1.0 or not kok else 0) | (F_FLOW if flow else 0)
             | (F_STOP if stop else 0) | (F_ZERO if raw_p < 0 or raw_s < 0 else 0)
             | (F_LINE if raw_p > lim_p or raw_s > lim_s else 0)
             | (F_INVALID if invalid else 0) | (F_KAPPA if not kin else 0))
    row[0], row[1], row[2], row[3], row[4], row[5] = t, we, dwe, r, wg, dev
    row[6], row[7], row[8], row[9], row[10] = F_p, F_s, pp, pss, line
    row[11], row[12], row[13], row[14], row[15], row[16] = sf_p, sf_s, arr, power, flags, gross


@numba.njit(cache=True, error_model="numpy")
def simulate(p, w_e, dw_e, P_load, geo, c_tab, cf_tab, bad_t, k_tab, kok_tab, kp_tab, kin_tab,
             Ad, Bd, Cd, Dd, out, metrics):
    """Run the whole cycle (one entry of w_e, dw_e, P_load per step); fill ``out`` (every
    ``every``-th step, CHANNELS) and ``metrics`` (METRICS).  ``c_tab``: the plant's shift
    constants, ``cf_tab``: the controller's (its feedforward); equal unless a mismatch is set."""
    dt, every = p.dt, int(p.every)
    r0, rs, nr = p.r0, p.r_step, int(p.n_r)
    model, w_ref = int(p.model), p.w_ref
    D = int(p.delay_n)
    ring_p, ring_s = np.zeros(max(D, 1)), np.zeros(max(D, 1))
    x_p, x_s = np.zeros(Ad.shape[0]), np.zeros(Ad.shape[0])
    I_hp = I_hs = I_v = y_p = y_s = blend_left = rdot_old = 0.0
    r, a, a_old, idx = p.r_init, 0, 0, 0
    live = p.feedforward > 0.5
    eqs = np.zeros(4)            # σ forces (eq, eq_floored) of up and down, see _blended
    lim_p, lim_s = p.A_p * p.p_cap, p.A_s * p.p_cap
    metrics[:] = 0.0
    metrics[M_SF_P_MIN] = metrics[M_SF_S_MIN] = np.inf
    inv = np.linalg.inv(np.eye(Ad.shape[0]) - Ad)     # the valve's static gain: a gain valve
    dc = Dd + Cd @ (inv @ Bd)
    for n in range(w_e.shape[0]):
        we, dwe = w_e[n], dw_e[n]
        wg, w_p, w_s = p.r_bi * p.r_bf * we * r, p.r_bi * we, p.r_bi * we * r
        Rs, Rp = _lin(geo[0], r0, rs, nr, r), _lin(geo[1], r0, rs, nr, r)
        dRp, dRs, dxp = (_lin(geo[2], r0, rs, nr, r), _lin(geo[3], r0, rs, nr, r),
                         _lin(geo[4], r0, rs, nr, r))
        tau = P_load[n] / (p.eta_bf * w_s) if w_s > 0.0 else 0.0
        F_min, F_k = p.cb * tau / Rs, p.cb * (tau + p.cstm) / Rs
        a_new = 1 if dwe > p.deadband else (0 if dwe < -p.deadband else a)
        fresh = n == 0 or a_new != a
        if a_new != a:
            a_old, a, blend_left = a, a_new, p.blend
        rdot_d = -r * dwe / we if live else 0.0
        _update_equilibria(p, eqs, live, fresh, a, r, w_p, F_min, F_k, rdot_d, k_tab, kp_tab,
                           cf_tab, dxp, model)
        if live and blend_left > 0.0:
            _update_equilibria(p, eqs, live, fresh, a_old, r, w_p, F_min, F_k, rdot_d, k_tab,
                               kp_tab, cf_tab, dxp, model)
        e = w_ref - wg
        u = _pi(p.Kv, p.Ti_v, e, I_v, dt)
        Fp_c, Fs_c, arr, blend_left = _blended(p, a, a_old, blend_left, F_min, F_k, u, eqs)
        Fp0, Fs0 = _floors(p, w_p, w_s, Rp, Rs)
        tp, ts = min(max(Fp_c - Fp0, 0.0), lim_p), min(max(Fs_c - Fs0, 0.0), lim_s)
        if n == 0:
            I_hp, I_hs = _start(p, tp, ts, inv, dc, Bd, x_p, x_s, ring_p, ring_s)
            y_p, y_s = tp, ts
        y_p, I_hp, raw_p = _pressure_loop(p, tp, y_p, I_hp, ring_p, idx, x_p, Ad, Bd, Cd, Dd, lim_p)
        y_s, I_hs, raw_s = _pressure_loop(p, ts, y_s, I_hs, ring_s, idx, x_s, Ad, Bd, Cd, Dd, lim_s)
        idx = (idx + 1) % max(D, 1)
        F_p, F_s = y_p + Fp0, y_s + Fs0
        rdot, kok, kin, invalid = _plant(p, model, r, w_p, w_s, F_p, F_s, F_min, dxp, c_tab,
                                         bad_t, k_tab, kok_tab, kin_tab)
        gross, q_net = _pump_flow(p, we, w_p, w_s, wg)
        rdot, flow, stop = _limit_rate(p, rdot, r, dRp, dRs, q_net)
        # the speed loop integrates only while its command can act: not into an end stop, not
        # against a flow limit acting in the direction it asks for
        into_stop = (r <= p.ud and e < 0.0) or (r >= p.od and e > 0.0)
        if not (into_stop or (flow and e * rdot > 0.0)):
            I_v += e * dt
        sf_p, sf_s = (F_p / F_min, F_s / F_min) if F_min > 0.0 else (np.inf, np.inf)
        pp, pss = y_p / p.A_p, y_s / p.A_s
        line = p.line_value if p.line_fixed > 0.5 else \
            min(max(pp, pss, p.clutch_p) + p.line_margin, p.rating)
        power = line * gross / p.eta_pump if p.has_pump > 0.5 else 0.0
        dev, t = wg / w_ref - 1.0, n * dt
        _record(metrics, p, t, dt, dev, sf_p, sf_s, pp, pss, raw_p, raw_s, lim_p, lim_s, flow,
                stop, invalid, kok, kin, power, line, we)
        if n % every == 0 and n // every < out.shape[0]:
            _row(out[n // every], t, we, dwe, r, wg, dev, F_p, F_s, pp, pss, line, sf_p, sf_s,
                 arr, power, flow, stop, raw_p, raw_s, lim_p, lim_s, invalid, kok, kin, gross)
        # Adams–Bashforth 2 (second order; Euler on the first step and after a stop)
        step_r = dt * (1.5 * rdot - 0.5 * rdot_old) if n > 0 and not stop else dt * rdot
        rdot_old = rdot
        r = min(max(r + step_r, p.ud), p.od)
    metrics[M_N_STEPS] = w_e.shape[0]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _record(m, p, t, dt, dev, sf_p, sf_s, pp, pss, raw_p, raw_s, lim_p, lim_s, flow, stop,
            invalid, kok, kin, power, line, we):
    ad = abs(dev)
    if ad > m[M_MAX_DEV]:
        m[M_MAX_DEV], m[M_T_MAX_DEV] = ad, t
    m[M_SUM_DEV2] += dev * dev
    if ad > p.tol:
        m[M_T_OUTSIDE] += dt
    if we < p.idle * (1 - 1e-9) or we > p.over * (1 + 1e-9):
        m[M_T_OUT_BAND] += dt
    if sf_p < m[M_SF_P_MIN]:
        m[M_SF_P_MIN], m[M_T_SF_P_MIN] = sf_p, t
    if sf_s < m[M_SF_S_MIN]:
        m[M_SF_S_MIN], m[M_T_SF_S_MIN] = sf_s, t
    m[M_P_P_MAX] = max(m[M_P_P_MAX], pp)
    m[M_P_S_MAX] = max(m[M_P_S_MAX], pss)
    m[M_LINE_MAX] = max(m[M_LINE_MAX], line)
    if raw_p < 0.0 or raw_s < 0.0:
        m[M_T_P_ZERO] += dt
    if raw_p > lim_p or raw_s > lim_s:
        m[M_T_P_LINE] += dt
    if flow:
        m[M_T_FLOW] += dt
    if stop:
        m[M_T_STOP] += dt
    if min(sf_p, sf_s) < 1.0 or not kok:
        m[M_T_SLIP] += dt
    if min(sf_p, sf_s) < p.s_req * (1 - 1e-3):   # below by more than the 0.1 % a PI tracks to
        m[M_T_BELOW_REQ] += dt
    if not kok:
        m[M_T_NO_KAPPA] += dt
    if invalid:
        m[M_T_INVALID] += dt
    if not kin:
        m[M_T_KAPPA_OUT] += dt
    m[M_ENERGY] += power * dt
