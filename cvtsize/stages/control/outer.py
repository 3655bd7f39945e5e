"""The speed loop (eq. 2.36/2.37): every designed operating point × every valve point with
T_h of the chosen pressure-loop gain; the gain C_v over all of them — designed, or the
as-built one checked — and every point evaluated at it.

The speed controller acts with sign(M4): G_v enters as |M4|/(s − M1), so gains are > 0.
"""
from __future__ import annotations

import numpy as np

from ...physics import control as ctl
from ...records import dataclass
from .grid import bounded_grid
from .inner import as_built, integral_times, loop_design, ti_of
from .result import NAN, OUTER_UNIT, LoopDesign, least_gm, point_label


def extend_for_outer(c, fq, inner, pts, vi) -> float:
    """The outer loop's gain cap; the grid's top raised if its crossovers lie higher."""
    Kh = inner.gain
    if not (np.isfinite(Kh) and len(vi)):
        return np.inf
    ch = ctl.controller(fq.coarse, ti_of(inner))
    Thc = Kh * fq.Hc * ch / (1 + Kh * fq.Hc * ch)
    M1c = np.array([pts[i].m1 for i in vi])
    M4c = np.array([pts[i].m4 for i in vi])
    L0vc = 1j * fq.coarse[None, :] - M1c[:, None]     # s − M1, then written over in place
    np.divide(np.abs(M4c)[:, None], L0vc, out=L0vc)    # sign(M4) G_v
    if len(Thc) == 1:                                   # one valve point: T_h broadcasts
        np.multiply(L0vc, Thc, out=L0vc)
    else:                                               # model n·nv + v: point n, valve v
        L0vc = (L0vc[:, None, :] * Thc[None, :, :]).reshape(-1, len(fq.coarse))
    sv = c.bounds.speed_sensitivity
    outer_cap = ctl.search_cap(L0vc, fq.coarse, 1 / 10 ** (sv.max / 20), sv.below)
    top_o = ctl.grid_top(L0vc, fq.coarse, outer_cap)
    if top_o > fq.w_top and not fq.data_end:
        bounded_grid(c, fq.w_lo, top_o, fq.t_max, outer=True)
        fq.regrid(top_o, c.frequency_points)
    return outer_cap


@dataclass
class OuterModels:
    """Every valid point × every valve point (T_h of the chosen inner gain)."""

    M1: np.ndarray
    M2: np.ndarray
    M3: np.ndarray
    M4: np.ndarray
    GvTh: np.ndarray         # sign(M4) G_v T_h per model (models, freq)
    aGd: np.ndarray          # |G_d| in the |S_d| bound's band (NaN above it)
    Th: np.ndarray           # T_h per model (models, freq), or (1, freq) with one valve
    P: np.ndarray            # open-loop RHP poles per model
    nv: int                  # valve points per operating point
    labels: object           # a name per model (labels[m], formatted when asked for)

    def origin(self, ti):
        return None if ti is None else np.where(self.M1 > 0, -1.0, 1.0).repeat(self.nv)

    def L0(self, w, ti, out=None):
        return np.multiply(self.GvTh, ctl.controller(w, ti)[None, :], out=out)


class _Labels:
    """Model m's name in messages ("up 550 rpm -600 rpm/s (valve 'a')"), made when asked for:
    only the few a message names are ever formatted."""

    def __init__(self, pts, vi, valves):
        self.pts, self.vi, self.valves = pts, vi, valves

    def __getitem__(self, m):
        nv = len(self.valves)
        i, v = self.vi[m // nv], self.valves[m % nv]
        return point_label(self.pts[i]) + (f" (valve '{v.name}')" if nv > 1 else "")

    def __len__(self):
        return len(self.vi) * len(self.valves)


def outer_models(c, pts, vi, w, Th) -> OuterModels:
    """The speed-loop models: every designed point × every valve point."""
    M1, M2, M3, M4 = (np.array([getattr(pts[i], m) for i in vi]) for m in ("m1", "m2", "m3", "m4"))
    s = 1j * w[None, :]
    Gv = s - M1[:, None]
    np.divide(np.abs(M4)[:, None], Gv, out=Gv)          # sign(M4) G_v, in place
    nd = int(np.count_nonzero(w <= c.bounds.disturbance_sensitivity.below))   # a prefix of w
    aGd = np.full(Gv.shape, np.nan)           # only its band is ever read (the |S_d| bound)
    aGd[:, :nd] = np.abs((M3[:, None] * s[:, :nd] + M2[:, None]) / (s[:, :nd] - M1[:, None]))
    nv = len(c.valve)
    if nv > 1:   # model n·nv + v: point n with valve v (one valve: T_h broadcasts as it is)
        Gv, aGd, Th = np.repeat(Gv, nv, axis=0), np.repeat(aGd, nv, axis=0), np.tile(Th, (len(vi), 1))
    return OuterModels(M1, M2, M3, M4, np.multiply(Gv, Th, out=Gv), aGd, Th,
                       np.repeat((M1 > 0).astype(int), nv), nv, _Labels(pts, vi, c.valve))


@dataclass
class OuterDesign:
    """The speed loop's gain (designed or as built), its base loop and stable gain sets."""

    design: LoopDesign
    L0: np.ndarray           # (models, freq) at the design's T_i; outer_evaluation, its one
                             # reader, writes K_v L0 over it
    stable: list             # physics.control.stable_gain_set of L0


def outer_design(c, om, w, outer_cap) -> OuterDesign:
    """The speed-loop gain C_v over every model (or the as-built one); its stable sets."""
    if c.gains is not None:
        ti = c.gains.outer_integral_time
        design = as_built("outer", c.outer.structure, OUTER_UNIT, c.gains.outer, ti)
        L0v = om.L0(w, ti)
        return OuterDesign(design, L0v, ctl.stable_gain_set(L0v, w, om.P, om.origin(ti)))
    sv, sd = c.bounds.speed_sensitivity, c.bounds.disturbance_sensitivity
    aGd, band_d = om.aGd, w <= sd.below                 # a prefix of the grid: c on it only
    bounds = [ctl.Bound("|S_v|", 1 / 10 ** (sv.max / 20), w <= sv.below, sv.max, 1.0),
              ctl.Bound("|S_d|", aGd[:, :int(np.count_nonzero(band_d))] / 10 ** (sd.max / 20),
                        band_d, sd.max, aGd)]
    gd = ctl.design_gain(ctl.LoopProblem(
        c.outer.structure, integral_times(c.outer, sv.below),
        lambda ti, out=None: om.L0(w, ti, out), w, om.P, om.origin, bounds, 10 ** (c.margins.gain / 20), c.margins.phase, outer_cap, om.labels))
    design = loop_design("outer", c.outer.structure, "design", OUTER_UNIT, gd)
    # the chosen T_i's segments (same loop, same indentation): merged, its stable gain sets
    return OuterDesign(design, gd.L0, ctl.merged_by_model(gd.stable, gd.L0.shape[0]))


def _worst(x, nv):
    """Per operating point, the worst of its valve points: (max, index of it) of (models,)."""
    x = x.reshape(-1, nv)
    return x.max(axis=1), np.arange(len(x)) * nv + np.argmax(x, axis=1)


def _stability(om, w, Lv, ti, at):
    """Closed-loop RHP poles, phase margin, crossover and the gain margins of every model at
    the loop Lv = K_v L0 (``at``: K_v and the stable gain sets)."""
    cross = ctl.crossings(Lv, w)                  # once, for the count and the margins
    Z = ctl.unstable_poles(Lv, w, om.P, om.origin(ti), cross)
    gm_up, pm, wc = ctl.margins(Lv, w, cross)
    return (Z, pm, wc) + tuple(ctl.gain_margins_at(*at, gm_up))


def outer_evaluation(c, om, w, od: OuterDesign, pts, vi):
    """Every design point at the chosen C_v (the worst over its valve points); |S_v|, |S_d|
    for the figures."""
    Sv_all = np.full((len(pts), len(w)), np.nan)
    Sd_all = np.full((len(pts), len(w)), np.nan)
    outer, L0v, stable_v = od.design, od.L0, od.stable
    Kv, ti, nv = outer.gain, ti_of(outer), om.nv
    if not np.isfinite(Kv):
        return Sv_all, Sd_all
    sv, sd = c.bounds.speed_sensitivity, c.bounds.disturbance_sensitivity
    nb_v, nb_d = int(np.count_nonzero(w <= sv.below)), int(np.count_nonzero(w <= sd.below))
    # K_v L0 written over L0 (the design's base loop, not read after this)
    Z, pm, wc, gm_hi, gm_lo = _stability(om, w, np.multiply(L0v, Kv, out=L0v), ti, (Kv, stable_v))
    rep = lambda a: np.repeat(a, nv)   # noqa: E731
    Sv, Sd = ctl.speed_loop_magnitudes(   # |S_v|, |S_d| in real arithmetic
        rep(om.M1), rep(om.M2), rep(om.M3), rep(np.abs(om.M4)),
        om.Th * Kv * ctl.controller(w, ti)[None, :], w)
    # the bands are prefixes of the grid (w ascending): the worst in band on those columns only
    # (Sv, Sd are magnitudes already: square roots)
    wv, iv_ = ctl.worst_in_band(20 * np.log10(Sv[:, :nb_v]), np.ones(nb_v, bool))
    wd, id_ = ctl.worst_in_band(20 * np.log10(Sd[:, :nb_d]), np.ones(nb_d, bool))
    sv_db, jv = _worst(wv, nv)
    sd_db, jd = _worst(wd, nv)
    pm2 = pm.reshape(-1, nv)
    ev = dict(stable=np.all(Z.reshape(-1, nv) == 0, axis=1), speed_sensitivity=sv_db,
              speed_sensitivity_frequency=w[iv_[jv]], disturbance_sensitivity=sd_db,
              disturbance_sensitivity_frequency=w[id_[jd]],
              gain_margin_upper=gm_hi.reshape(-1, nv).min(axis=1),
              gain_margin_lower=gm_lo.reshape(-1, nv).min(axis=1),
              phase_margin=np.where(np.all(np.isfinite(pm2), axis=1), pm2.min(axis=1), NAN),
              crossover=wc[jv], speed_margin=sv.max - sv_db, disturbance_margin=sd.max - sd_db)
    ev = {k: v.tolist() for k, v in ev.items()}   # Python floats and bools, once
    for n, i in enumerate(vi):
        e = {k: v[n] for k, v in ev.items()}
        e["worst_bound"] = "|S_v|" if e["speed_margin"] <= e["disturbance_margin"] else "|S_d|"
        e["passed"] = bool(e["stable"] and e["speed_margin"] >= 0 and e["disturbance_margin"] >= 0
                           and least_gm(e) >= c.margins.gain - 1e-9
                           and (np.isnan(e["phase_margin"])
                                or e["phase_margin"] >= c.margins.phase - 1e-12))
        for k, v in e.items():   # the point was made by points() for this run: set in place
            setattr(pts[i], k, v)
    Sv_all[vi], Sd_all[vi] = Sv[jv], Sd[jd]
    return Sv_all, Sd_all
