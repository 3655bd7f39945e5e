"""What the simulation kernel reads, built from the stages' own models and results.

Functions
---------
default_step(delay, crossover)      the fixed step [s]: a whole fraction of the valve delay,
                                    ≤ 1 ms and ≤ 1/40 of the pressure loop's crossover period
valve(valve, dt) → records.Valve    G_h without its delay, Tustin-discretized (sim/numerics.py),
                                    and its steady state
tables(geo, kmodel, smodel, mu, beta, fallback)
                                    ratio-grid tables: radii, dR/dr, dr/dx_p, the shift
                                    model's constants (ShiftModel.constants, the fallback's
                                    outside its validity: models/shift/validity.py) and where
                                    it does not hold, κ(r, Ψ_s) and its primary-clamped form,
                                    where κ has an equilibrium and is inside its fitted range
kappa_tables(geo, kmodel, r, mu, beta, radii=)
                                    the κ part alone (a plant of another μ; ``radii``: the
                                    (R_p, R_s) [m] at r when solved already)
kappa_for(geo, kmodel, r, mus, beta, radii)
                                    … or None where κ does not depend on μ
span(cycle, start, duration)        (t0, t1): the part of the cycle a run covers
piecewise_linear(x, y, t)           straight lines through samples and their slopes (for a
                                    run's sorted steps laid out segment by segment)
cycle_inputs(cycle, dt, start, duration, load_power)
                                    engine speed and acceleration per step (straight lines
                                    between the samples), the load power per step
"""
from __future__ import annotations

import math

import numpy as np

from . import numerics
from ..records import dataclass
from .records import Valve

N_R, N_PSI, PSI_MAX = 801, 161, 2.0


def default_step(delay: float, crossover: float) -> float:
    """A whole fraction of the delay (the delay line is exact), ≤ 1 ms and ≤ 1/40 of the
    inner loop's crossover period."""
    cap = min(1e-3, 2 * math.pi / crossover / 40 if crossover and np.isfinite(crossover) else 1e-3)
    if delay <= 0:
        return cap
    return delay / math.ceil(delay / cap - 1e-9)


def _valve_tf(v):
    """Numerator, denominator of G_h(s) without the delay (control.valve[] parametric form)."""
    num, den = np.array([v.gain]), np.array([1.0])
    for z in v.zeros:
        num = np.polymul(num, [1 / z, 1])
    for p in v.poles:
        den = np.polymul(den, [1 / p, 1])
    for res in v.resonances:
        wn, zeta = res.frequency, res.damping
        num = num * wn ** 2
        den = np.polymul(den, [1, 2 * zeta * wn, wn ** 2])
    return num, den


def valve_state_space(v, dt):
    """(Ad, Bd, Cd, Dd) of the valve's G_h (command → pressure force [N]) at step dt: its
    controllable canonical form, discretized by the trapezoid (Tustin) rule."""
    num, den = _valve_tf(v)
    if len(den) == 1:   # a pure gain: one inert state
        return np.zeros((1, 1)), np.zeros(1), np.zeros(1), float(num[0] / den[0])
    Ad, Bd, Cd, Dd = numerics.tustin(*numerics.state_space(num, den), dt)
    return Ad, Bd.ravel(), Cd.ravel(), float(Dd.ravel()[0])


def valve(v, dt) -> Valve:
    """The valve's record for the kernel: its state space at step dt and, for the start in
    steady state, (I − Ad)⁻¹ and the static gain Cd (I − Ad)⁻¹ Bd + Dd."""
    Ad, Bd, Cd, Dd = (np.ascontiguousarray(a, dtype=np.float64) if np.ndim(a) else float(a)
                      for a in valve_state_space(v, dt))
    inv = np.linalg.inv(np.eye(Ad.shape[0]) - Ad)
    return Valve(Ad, Bd, Cd, Dd, inv, float(Dd + Cd @ (inv @ Bd)))


@dataclass
class Tables:
    r: np.ndarray
    geo: np.ndarray          # (5, n): R_s, R_p, dR_p/dr, dR_s/dr, dr/dx_p
    coeff: np.ndarray        # (k, n): the shift model's constants (ShiftModel.constants)
    bad: np.ndarray          # (n,): 1 where the shift model is not physical
    kappa: np.ndarray        # (n, m): κ(r, Ψ_s)
    kappa_ok: np.ndarray     # (n, m): 1 where κ has an equilibrium
    kappa_p: np.ndarray      # (n, m): κ with the primary's Ψ_p
    kappa_in: np.ndarray     # (n, m): 1 inside the κ model's fitted range
    psi_step: float


def _filled(k):
    """κ table with its no-equilibrium holes filled from the nearest valid Ψ (the holes are
    reported separately, as slip).  Only rows with a hole are interpolated (a row without
    one is its own interpolant, bit for bit)."""
    k = k.copy()
    holes = ~np.isfinite(k)
    idx = np.arange(k.shape[1])
    for i in np.flatnonzero(holes.any(axis=1)):
        row, ok = k[i], ~holes[i]
        if not ok.any():
            row[:] = 1.0
            continue
        row[:] = np.interp(idx, idx[ok], row[ok])
    return k


def _coefficients(smodel, r, fallback):
    """(k, n) table of the model's constants at the grid's ratios with the fallback's where
    the model does not hold (models/shift/validity.py), and the (n,) mask of those ratios."""
    from ..models.shift import validity

    rows = validity.constants(smodel, r, fallback)
    bad = (~validity.valid(smodel, r)).astype(float)
    return (np.stack(rows) if rows else np.zeros((0, r.size))), bad


def kappa_tables(geo, kmodel, r, mu, beta, radii=None):
    """(κ, κ has an equilibrium, κ primary-clamped, κ inside its fit, Ψ step) on the (ratio ×
    Ψ) grid for traction coefficient ``mu`` (the κ inputs' φ angles depend on it); ``radii``:
    (R_p, R_s) [m] at r when already solved.  The models see the ratio as a column and Ψ as
    a row (they broadcast: each entry is the same arithmetic as on the full grid)."""
    from ..models.kappa import KappaInputs

    psi = np.linspace(0.0, PSI_MAX, N_PSI)
    inp = geo.kappa_inputs(r, mu, radii)
    grid = KappaInputs(inp.r[:, None], inp.phi_p[:, None], inp.phi_s[:, None], mu, beta)
    shape = (r.size, psi.size)
    p = np.maximum(psi, 1e-6)[None, :]
    with np.errstate(all="ignore"):
        k = np.broadcast_to(kmodel.kappa(grid, p), shape)
        kp = np.broadcast_to(kmodel.kappa_primary_clamped(grid, p)[0], shape)
        k_in = np.broadcast_to(np.asarray(kmodel.in_range(grid, p), float), shape).copy()
    return _filled(k), np.isfinite(k).astype(float), _filled(kp), k_in, float(psi[1] - psi[0])


def kappa_for(geo, kmodel, r, mus, beta, radii):
    """The κ tables (``kappa_tables``) for μ = mus[1], or None when the κ model gives the
    same κ as at the design's μ = mus[0] on a probe of the grid (the fit, eq. A.18, has no μ).
    ``radii``: (R_p, R_s) [m] at r, solved once (they do not depend on μ)."""
    every = max(1, r.size // 8)
    probe, at = r[::every], tuple(x[::every] for x in radii)
    a, b = (kappa_tables(geo, kmodel, probe, mu, beta, at)[:4] for mu in mus)
    if all(np.array_equal(x, y) for x, y in zip(a[:4], b[:4])):
        return None
    return kappa_tables(geo, kmodel, r, mus[1], beta, radii)


def tables(geo, kmodel, smodel, mu, beta, fallback="hold") -> Tables:
    """The grid's tables (Tables) from the solved geometry, the κ model, the shift model (with
    its fallback outside its validity), μ and β."""
    r = np.linspace(geo.ud, geo.od, N_R)
    g = geo.at(r)
    dRp, dRs = g["dradius_primary_dratio"], g["dradius_secondary_dratio"]
    dr_dxp = 1 / (2 * np.tan(beta) * dRp)
    coeff, bad = _coefficients(smodel, r, fallback)
    radii = (g["radius_primary"], g["radius_secondary"])
    k, k_ok, kp, k_in, psi_step = kappa_tables(geo, kmodel, r, mu, beta, radii)
    return Tables(r, np.stack([g["radius_secondary"], g["radius_primary"], dRp, dRs, dr_dxp]),
                  coeff, bad, k, k_ok, kp, k_in, psi_step)


def span(cycle, start, duration):
    """(t0, t1) [s]: the part of the cycle a run covers, from ``start`` [s] into it for
    ``duration`` [s] (None: to its end)."""
    t0 = cycle.time[0] + start
    t1 = cycle.time[-1] if duration is None else min(cycle.time[-1], t0 + duration)
    return t0, t1


def piecewise_linear(x, y, t):
    """(f(t), f'(t)) of the straight lines through (x, y) (x strictly increasing, ≥ 2 points):
    f' is each segment's slope, exactly, the slope of the segment a point starts (the last one
    at the end); no overshoot at a corner.  Constant beyond the ends.  For sorted ``t`` (a
    run's steps) the slopes are laid out segment by segment (``_sorted_slopes``): the same
    values as one search per point, at a fraction of its cost."""
    x, y, t = (np.asarray(a, float) for a in (x, y, t))
    slope = np.diff(y) / np.diff(x)
    if t.ndim == 1 and t.size > 1 and np.all(t[1:] >= t[:-1]):
        return np.interp(t, x, y), _sorted_slopes(x, slope, t)
    i = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    inside = (t >= x[0]) & (t <= x[-1])
    return np.interp(t, x, y), np.where(inside, slope[i], 0.0)


def _sorted_slopes(x, slope, t):
    """f' at sorted t: the points before x[0] get 0, those in [x[k], x[k+1]) slope[k] (the
    segment they start), those at x[-1] the last slope, those beyond 0 — the points of each
    group counted by a search of the (few) samples among the (many) points."""
    cut = np.searchsorted(t, x, side="left")            # points before each sample
    end = np.searchsorted(t, x[-1], side="right")       # points up to the last sample
    counts = np.diff(np.concatenate(([0], cut[:-1], [end, t.size])))
    values = np.concatenate(([0.0], slope, [0.0]))      # before; per segment; beyond
    return np.repeat(values, counts)


def cycle_inputs(cycle, dt, start, duration, load_power):
    """(time, ω_e, ω̇_e, P_load) per step over [start, start + duration] of the cycle: the
    samples joined by straight lines (``piecewise_linear``), the load power likewise."""
    t0, t1 = span(cycle, start, duration)
    n = int(math.floor((t1 - t0) / dt + 1e-9)) + 1
    t = t0 + dt * np.arange(n)
    P = (np.interp(t, cycle.time, cycle.load_power) if cycle.load_power is not None
         else np.full(n, load_power))
    w, dw = piecewise_linear(cycle.time, cycle.engine_speed, t)
    return t, w, dw, P
