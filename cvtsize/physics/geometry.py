"""Variator geometry (eq. 2.2–2.4, 3.7; docs/models.md §2).

All lengths [m], angles [rad].  Every function broadcasts over numpy arrays.

Functions
---------
bisect(too_high, lo, hi)         vectorized bisection on a monotone predicate
wrap_angles(a, R_p, R_s)         φ, φ_p, φ_s [rad]                       eq. 2.3–2.4
belt_length(a, R_p, R_s)         L [m]                                    eq. 2.2
radii_at_ratio(a, L, r)          (R_p, R_s) [m] at geometric ratio r = R_p/R_s, solved
                                 from the length constraint (bisection, not a fit)
partner_radius(a, L, R)          radius on the other pulley for R on one [m]
ratio_limits(a, L, R_min, R_max) (UD, OD) [-]: the ratio range the radius limits allow
radius_derivatives(a, R_p, R_s)  dR_p/dr, dR_s/dr [m] at constant L (implicit differentiation)
axial_travel(R, R_ref, beta)     x = 2 tan β (R − R_ref) [m]              eq. 3.7
"""
from __future__ import annotations

import numpy as np

_BISECT_ITERS = 80  # interval shrinks by 2^-80: far below 1e-12 m


def bisect(too_high, lo, hi, iters=_BISECT_ITERS):
    """Vectorized bisection: the point where the monotone predicate ``too_high(x)`` flips.

    ``too_high`` is False at ``lo`` and True at ``hi`` (element-wise arrays).
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        up = too_high(mid)
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    return 0.5 * (lo + hi)


def wrap_angles(a, R_p, R_s):
    """φ = asin((R_p − R_s)/a), φ_p = π + 2φ, φ_s = π − 2φ [rad] (eq. 2.3, 2.4)."""
    phi = np.arcsin((np.asarray(R_p) - R_s) / a)
    return phi, np.pi + 2 * phi, np.pi - 2 * phi


def belt_length(a, R_p, R_s):
    """Pitch length L = 2a cos φ + φ_p R_p + φ_s R_s [m] (eq. 2.2)."""
    phi, phi_p, phi_s = wrap_angles(a, R_p, R_s)
    return 2 * a * np.cos(phi) + phi_p * R_p + phi_s * R_s


def radii_at_ratio(a, L, r):
    """Running radii (R_p, R_s) [m] at geometric ratio r = R_p / R_s [-].

    Solves belt_length(a, r R_s, R_s) = L for R_s by bisection; the length is
    strictly increasing in R_s at fixed r, so the root is unique.  The bracket
    keeps |R_p − R_s| < a.
    """
    r = np.asarray(r, dtype=float)
    lo = np.zeros_like(r)
    # upper bound: both the length bound L ≥ π (R_p + R_s) and the asin domain
    hi = np.minimum(L / (np.pi * (1 + r)), a / np.maximum(np.abs(r - 1), 1e-300) * (1 - 1e-12))
    R_s = bisect(lambda x: belt_length(a, r * x, x) > L, lo, hi)
    return r * R_s, R_s


def partner_radius(a, L, R):
    """Radius [m] on the other pulley when one pulley runs at R [m] (eq. 2.2 is symmetric)."""
    R = np.asarray(R, dtype=float)
    lo = np.maximum(R - a, 0.0) * (1 + 1e-12)
    hi = R + a * (1 - 1e-12)
    hi = np.minimum(hi, L / np.pi - R)
    return bisect(lambda x: belt_length(a, R, x) > L, lo, hi)


def ratio_limits(a, L, R_min, R_max):
    """(UD, OD) geometric ratios [-] allowed by the running-radius limits.

    UD: the primary as small as allowed — R_p = R_min unless the secondary
    would then exceed R_max, in which case R_s = R_max.  OD symmetrically.
    Broadcasts over designs (arrays of a, L, R_min, R_max); floats for floats.
    """
    rs_at_min = partner_radius(a, L, R_min)
    rp_at_min = rs_at_min  # symmetric: the same partner radius
    with np.errstate(all="ignore"):   # only used where R_min's partner exceeds R_max
        at_max = partner_radius(a, L, R_max)
    fits = rs_at_min <= R_max
    ud = np.where(fits, R_min / rs_at_min, at_max / R_max)
    od = np.where(fits, rp_at_min / R_min, R_max / at_max)
    return (float(ud), float(od)) if np.ndim(ud) == 0 else (ud, od)


def radius_derivatives(a, R_p, R_s):
    """dR_p/dr and dR_s/dr [m] along the ratio r = R_p/R_s at constant belt length.

    Differentiating eq. 2.2, the cos φ and φ terms cancel (a sin φ = R_p − R_s),
    so ∂L/∂R_p = φ_p and ∂L/∂R_s = φ_s; with dL = 0 and dr = (dR_p − r dR_s)/R_s:
        dR_s/dr = −R_s / (φ_s/φ_p + r),   dR_p/dr = −(φ_s/φ_p) dR_s/dr.
    """
    _, phi_p, phi_s = wrap_angles(a, R_p, R_s)
    r = R_p / R_s
    # dR_p = −(φ_s/φ_p) dR_s ;  dr = (dR_p − r dR_s)/R_s = −dR_s (φ_s/φ_p + r)/R_s
    dRs_dr = -R_s / (phi_s / phi_p + r)
    dRp_dr = -(phi_s / phi_p) * dRs_dr
    return dRp_dr, dRs_dr


def axial_travel(R, R_ref, beta):
    """Axial sheave travel x = 2 tan β (R − R_ref) [m] (eq. 3.7, V-groove of half angle β)."""
    return 2 * np.tan(beta) * (np.asarray(R) - R_ref)
