"""What the simulation kernel reads, built from the stages' own models and results.

Functions
---------
default_step(delay, crossover)      the fixed step [s]: a whole fraction of the valve delay,
                                    ≤ 1 ms and ≤ 1/40 of the pressure loop's crossover period
valve(valve, dt) → records.Valve    G_h without its delay, Tustin-discretized (sim/numerics.py),
                                    and its steady state
tables(geo, kmodel, smodel, mu, beta)  ratio-grid tables: radii, dR/dr, dr/dx_p, the shift
                                    model's constants (ShiftModel.constants) and validity,
                                    κ(r, Ψ_s) and its primary-clamped form, where κ has an
                                    equilibrium and is inside its fitted range
span(cycle, start, duration)        (t0, t1): the part of the cycle a run covers
cycle_inputs(cycle, dt, start, duration, load_power)
                                    engine speed and acceleration per step (a monotone cubic
                                    through the samples, PCHIP:
                                    sim/numerics.py), the load power per step
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import numerics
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
    reported separately, as slip)."""
    k = k.copy()
    for i in range(k.shape[0]):
        row, ok = k[i], np.isfinite(k[i])
        if not ok.any():
            row[:] = 1.0
            continue
        idx = np.arange(row.size)
        row[:] = np.interp(idx, idx[ok], row[ok])
    return k


def _coefficients(smodel, r):
    """(k, n) table of the model's constants at the grid's ratios (a constant repeated)."""
    rows = [np.broadcast_to(np.asarray(c, dtype=np.float64), r.shape)
            for c in smodel.constants(r)]
    return np.stack(rows) if rows else np.zeros((0, r.size))


def tables(geo, kmodel, smodel, mu, beta) -> Tables:
    r = np.linspace(geo.ud, geo.od, N_R)
    g = geo.at(r)
    dRp, dRs = g["dradius_primary_dratio"], g["dradius_secondary_dratio"]
    dr_dxp = 1 / (2 * np.tan(beta) * dRp)
    psi = np.linspace(0.0, PSI_MAX, N_PSI)
    inp = geo.kappa_inputs(r, mu)
    R, Pg = np.meshgrid(np.arange(N_R), psi, indexing="ij")
    from ..models.kappa import KappaInputs

    grid = KappaInputs(inp.r[R], inp.phi_p[R], inp.phi_s[R], mu, beta)
    with np.errstate(all="ignore"):
        k = kmodel.kappa(grid, np.maximum(Pg, 1e-6))
        kp, _ = kmodel.kappa_primary_clamped(grid, np.maximum(Pg, 1e-6))
        k_in = np.asarray(kmodel.in_range(grid, np.maximum(Pg, 1e-6)), float)
    return Tables(r, np.stack([g["radius_secondary"], g["radius_primary"], dRp, dRs, dr_dxp]),
                  _coefficients(smodel, r), np.asarray(smodel.not_physical(r), float),
                  _filled(k), np.isfinite(k).astype(float), _filled(kp), k_in,
                  float(psi[1] - psi[0]))


def span(cycle, start, duration):
    """(t0, t1) [s]: the part of the cycle a run covers, from ``start`` [s] into it for
    ``duration`` [s] (None: to its end)."""
    t0 = cycle.time[0] + start
    t1 = cycle.time[-1] if duration is None else min(cycle.time[-1], t0 + duration)
    return t0, t1


def cycle_inputs(cycle, dt, start, duration, load_power):
    """(time, ω_e, ω̇_e, P_load) per step over [start, start + duration] of the cycle."""
    t0, t1 = span(cycle, start, duration)
    n = int(math.floor((t1 - t0) / dt + 1e-9)) + 1
    t = t0 + dt * np.arange(n)
    P = (np.interp(t, cycle.time, cycle.load_power) if cycle.load_power is not None
         else np.full(n, load_power))
    w, dw = numerics.monotone_cubic(cycle.time, cycle.engine_speed, t)
    return t, w, dw, P
