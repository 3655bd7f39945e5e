"""Series CVT (SCVT, chapter 4): two variators on a coupled intermediate shaft.

Lengths [m], forces [N], torques [N·m], speeds [rad/s], ratios output/input [-].

Variator A's secondary and B's primary share the intermediate shaft and their movable
sheaves are fixed to each other axially, so one axial coordinate x sets both ratios
(section 4.2).  Here x is the travel of the intermediate sheave pair from the set's UD
end (A's secondary closed at its largest radius, B's primary open at its smallest):

    R_sA(x) = R_max,A − x / (2 tan β_A)       A's secondary opens      (eq. 3.7)
    R_pB(x) = R_min,B + s x / (2 tan β_B)     s = +1 'multiply', −1 'divide'
    R_pA, R_sB from each belt length (eq. 2.2);  r_A = R_pA/R_sA,  r_B = R_pB/R_sB,
    r = r_A r_B (overall, ω_sB/ω_pA).

Functions / classes
-------------------
Variator                one variator's geometry (a, L, β, radius limits)
SeriesGeometry          the coupled set: .at(x) → radii, ratios, wrap angles, dr/dx …;
                        .x_range() → (0, x_max) where the first radius reaches its limit
                        (B=None: B locked at 1:1, the degenerate case of the tests)
torques(tau_pA, r_A, r_B)             τ_pA, τ_sA = τ_pB, τ_sB (lossless)
clamp_chain(F_min_A, F_min_B, hold_A, hold_B, s_req, floor_pA, floor_sB)
                        forces on all four pulleys with the intermediate shaft balanced
                        (F_sA = F_pB), every pulley at s_f ≥ s_req and both actuated chambers
                        at p ≥ 0; the critical pulley and the binding bound
coupled_rate(rate_A, rate_B, slopes, bracket)  the set's overall ṙ: the intermediate force F_sA = F_pB that makes
                        both variators move the shared sheaves at the same speed
"""
from __future__ import annotations

import numpy as np

from . import geometry as geo
from ..records import dataclass


@dataclass(frozen=True)
class Variator:
    a: float
    L: float
    beta: float
    R_min: float
    R_max: float


class SeriesGeometry:
    def __init__(self, A: Variator, B: Variator | None, coupling: str = "multiply"):
        self.A, self.B = A, B
        self.s = 1.0 if coupling == "multiply" else -1.0
        # B's primary starts at its small radius ('multiply') or its large one ('divide')
        self.R_pB0 = None if B is None else (B.R_min if self.s > 0 else B.R_max)

    def at(self, x):
        """dict of SI arrays at intermediate travel x [m]."""
        x = np.asarray(x, dtype=float)
        A, B = self.A, self.B
        tA = 2 * np.tan(A.beta)
        R_sA = A.R_max - x / tA
        R_pA = geo.partner_radius(A.a, A.L, R_sA)
        _, php_A, phs_A = geo.wrap_angles(A.a, R_pA, R_sA)
        dRsA = -1 / tA * np.ones_like(x)
        dRpA = -(phs_A / php_A) * dRsA            # dL = φ_p dR_p + φ_s dR_s = 0
        r_A = R_pA / R_sA
        drA = (dRpA - r_A * dRsA) / R_sA
        out = dict(x=x, R_pA=R_pA, R_sA=R_sA, r_A=r_A, phi_pA=php_A, phi_sA=phs_A,
                   dR_pA=dRpA, dR_sA=dRsA, dr_A=drA)
        if B is None:   # locked at 1:1
            one = np.ones_like(x)
            out.update(R_pB=np.nan * one, R_sB=np.nan * one, r_B=one, phi_pB=np.pi * one,
                       phi_sB=np.pi * one, dR_pB=0 * one, dR_sB=0 * one, dr_B=0 * one)
        else:
            tB = 2 * np.tan(B.beta)
            R_pB = self.R_pB0 + self.s * x / tB
            R_sB = geo.partner_radius(B.a, B.L, R_pB)
            _, php_B, phs_B = geo.wrap_angles(B.a, R_pB, R_sB)
            dRpB = self.s / tB * np.ones_like(x)
            dRsB = -(php_B / phs_B) * dRpB
            r_B = R_pB / R_sB
            drB = (dRpB - r_B * dRsB) / R_sB
            out.update(R_pB=R_pB, R_sB=R_sB, r_B=r_B, phi_pB=php_B, phi_sB=phs_B,
                       dR_pB=dRpB, dR_sB=dRsB, dr_B=drB)
        out["r"] = out["r_A"] * out["r_B"]
        out["dr"] = out["dr_A"] * out["r_B"] + out["r_A"] * out["dr_B"]
        return out

    def x_range(self):
        """(0, x_max) [m] and which radius limit ends the travel."""
        A, B = self.A, self.B
        tA = 2 * np.tan(A.beta)
        lim = {"A secondary at radius_min": (A.R_max - A.R_min) * tA}
        # A's primary grows as its secondary opens: where it reaches radius_max
        R_s_at = geo.partner_radius(A.a, A.L, A.R_max)
        lim["A primary at radius_max"] = (A.R_max - R_s_at) * tA
        if B is not None:
            tB = 2 * np.tan(B.beta)
            far = B.R_max if self.s > 0 else B.R_min
            lim["B primary at its far limit"] = abs(far - self.R_pB0) * tB
            near = B.R_min if self.s > 0 else B.R_max   # B's secondary moves the other way
            R_p_at = geo.partner_radius(B.a, B.L, near)
            lim["B secondary at its far limit"] = abs(R_p_at - self.R_pB0) * tB
            # B's secondary at the start must itself be inside its limits
        which = min(lim, key=lim.get)
        return 0.0, float(lim[which]), which, {k: float(v) for k, v in lim.items()}


def belt_residual(a, L, R_p, R_s):
    return np.abs(geo.belt_length(a, R_p, R_s) - L)


def torques(tau_pA, r_A, r_B):
    """τ_pA, τ_sA = τ_pB (intermediate shaft), τ_sB [N·m], lossless (τ ω conserved)."""
    tau_sA = np.asarray(tau_pA) / r_A
    return tau_pA * np.ones_like(tau_sA), tau_sA, tau_sA / r_B


def clamp_chain(F_min_A, F_min_B, hold_A, hold_B, s_req, *, floor_pA=0.0, floor_sB=0.0,
                iters=50):
    """Forces on all four pulleys [N] with every s_f ≥ s_req and no negative chamber pressure.

    Steady state: the intermediate shaft is not actuated, so F_sA = F_pB; with
    κ_A = F_pA/F_sA and κ_B = F_pB/F_sB the actuated forces are tied, F_pA = κ_A κ_B F_sB.
    Each variator holds its ratio with the least pair on its own equilibrium that meets its
    lower bounds (``hold_X(lower_p, lower_s)`` → models.strategy.HeldForces):

        B: F_pB ≥ s max(F_min,A, F_min,B) (it is A's secondary too),  F_sB ≥ max(s F_min,B, floor_sB)
        A: F_pA ≥ max(s F_min,A, floor_pA),                           F_sA ≥ F_pB

    and where A needs its secondary above B's primary, B's primary is raised to it (and B's
    secondary follows) until F_sA = F_pB.  The forces only rise, so this converges; a κ model
    without an equilibrium at some bound never stalls it (the other bound sets the pair).
    ``floor_*``: c_f ω² + spring, the force at zero chamber pressure.
    Returns dict with F_pA, F_sA, F_pB, F_sB, κ_A, κ_B, safety of each, critical index, and
    ``binding``: 0 a safety factor, 1 B's secondary at zero pressure, 2 A's primary at zero
    pressure.
    """
    F_min_A, F_min_B = np.asarray(F_min_A, float), np.asarray(F_min_B, float)
    lo_pA = np.maximum(s_req * F_min_A, floor_pA)
    lo_sB = np.maximum(s_req * F_min_B, floor_sB)
    lo_pB = s_req * np.maximum(F_min_A, F_min_B)
    for _ in range(iters):
        B = hold_B(lo_pB, lo_sB)
        A = hold_A(lo_pA, B.F_p)
        done = ~(A.F_s > B.F_p * (1 + 1e-12))         # NaN: nothing better to find
        if np.all(done):
            break
        lo_pB = np.where(done, lo_pB, A.F_s)
    F_pA, F_sB, F_pB = A.F_p, B.F_s, B.F_p
    with np.errstate(divide="ignore", invalid="ignore"):   # F_min = 0 (locked): s_f = ∞
        sf = np.stack([F_pA / F_min_A, F_pB / F_min_A, F_pB / F_min_B, F_sB / F_min_B])
    zero_sB = ~B.p_binds & (np.broadcast_to(floor_sB, F_sB.shape) >= s_req * F_min_B)
    zero_pA = A.p_binds & (np.broadcast_to(floor_pA, F_pA.shape) >= s_req * F_min_A)
    crit = np.argmin(np.where(np.isfinite(sf), sf, -np.inf), axis=0)
    return dict(F_pA=F_pA, F_sA=F_pB, F_pB=F_pB, F_sB=F_sB, kappa_a=A.kappa, kappa_b=B.kappa,
                safety=sf, critical=crit, binding=np.where(zero_sB, 1, np.where(zero_pA, 2, 0)))


PULLEYS = ("A primary", "A secondary", "B primary", "B secondary")


def coupled_rate(rate_A, rate_B, slopes, bracket, *, iters=200):
    """Overall ṙ [1/s] of the set: the intermediate force F (= F_sA = F_pB) at which both
    variators move the shared sheave pair at the same axial speed,
        ẋ = rate_A(F)/(dr_A/dx) = rate_B(F)/(dr_B/dx),   ṙ = (dr/dx) ẋ.
    ``slopes`` = (dr_A/dx, dr_B/dx, dr/dx) [1/m]; rate_A(F) falls and rate_B(F) rises with F,
    so the excess is monotone: bisection on ``bracket`` = (F_lo, F_hi) [N].
    Returns (ṙ, F, ẋ)."""
    dr_A_dx, dr_B_dx, dr_dx = slopes
    F_lo, F_hi = bracket
    def excess(F):   # A's axial speed minus B's
        return rate_A(F) / dr_A_dx - rate_B(F) / dr_B_dx

    lo, hi = F_lo, F_hi
    falling = excess(lo) > excess(hi)   # the excess is monotone in F; either way round
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if (excess(mid) > 0) == falling:
            lo = mid
        else:
            hi = mid
    F = 0.5 * (lo + hi)
    xdot = rate_A(F) / dr_A_dx
    return dr_dx * xdot, F, xdot
