"""Variator geometry (eq. 2.2–2.4, 3.7; docs/models.md §2).

All lengths [m], angles [rad].  Every function broadcasts over numpy arrays.

Functions
---------
bisect(too_high, lo, hi, guess=)  vectorized bisection on a monotone predicate; with a close
                                 guess (Newton) it replays the same halvings, asking the
                                 predicate only near the root — the same bits, faster
wrap_angles(a, R_p, R_s)         φ, φ_p, φ_s [rad]                       eq. 2.3–2.4
belt_length(a, R_p, R_s)         L [m]                                    eq. 2.2
radii_at_ratio(a, L, r)          (R_p, R_s) [m] at geometric ratio r = R_p/R_s, solved
                                 from the length constraint (bisection from a Newton guess,
                                 not a fit)
partner_radius(a, L, R)          radius on the other pulley for R on one [m]
ratio_limits(a, L, R_min, R_max) (UD, OD) [-]: the ratio range the radius limits allow
radius_derivatives(a, R_p, R_s)  dR_p/dr, dR_s/dr [m] at constant L (implicit differentiation)
axial_travel(R, R_ref, beta)     x = 2 tan β (R − R_ref) [m]              eq. 3.7
"""
from __future__ import annotations

import numpy as np

_BISECT_ITERS = 80  # interval shrinks by 2^-80: far below 1e-12 m


#: relative half-width of the band around a guessed root inside which ``bisect`` asks the
#: predicate itself (outside it the predicate's answer is known: the guess is accurate to
#: a few units in the last place of the root; the band is ~50 of them wide)
_GUESS_BAND = 1e-15
_FREEZE_FROM = 45   # halvings before an interval of doubles can be down to two neighbours


def bisect(too_high, lo, hi, iters=_BISECT_ITERS, guess=None, scale=0.0):
    """Vectorized bisection: the point where the monotone predicate ``too_high(x)`` flips.

    ``too_high`` is False at ``lo`` and True at ``hi`` (element-wise arrays).  ``guess``: the
    root, known closely (Newton): the same halvings are made, but the predicate is asked only
    where a midpoint falls within _GUESS_BAND · (|guess| + ``scale``) of the guess (``scale``:
    the size of the quantities the predicate rounds, e.g. L; elsewhere ``mid > guess`` is its
    answer), as ``too_high(x, where)`` at those points alone (``where`` a mask over the
    flattened shape, or an index array into it: one point per value) — the same result bit
    for bit (tests/test_batch_numerics.py), at a fraction of the cost; and halving stops once
    no interval can change any more.  Up to _REPLAY_UP_TO points, the predicate is asked once
    at every double of each band instead, where that settles the halvings' end
    (``_windowed``), and the halvings are replayed elsewhere (``_replayed``).
    """
    lo, hi = np.broadcast_arrays(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    if guess is None:
        for _ in range(iters):
            mid = 0.5 * (lo + hi)
            up = too_high(mid)
            hi = np.where(up, mid, hi)
            lo = np.where(up, lo, mid)
        return 0.5 * (lo + hi)
    shape = lo.shape
    lo, hi = lo.reshape(-1), hi.reshape(-1)
    guess = np.broadcast_to(guess, shape).reshape(-1)
    band = _GUESS_BAND * (np.abs(guess) + np.broadcast_to(scale, shape).reshape(-1))
    g_lo, g_hi = guess - band, guess + band
    if lo.size <= _REPLAY_UP_TO:
        out, rest = _windowed(too_high, (lo, hi, g_lo, g_hi), iters)
        if rest.size:
            out[rest] = _replayed(too_high, tuple(x[rest] for x in (lo, hi, g_lo, g_hi)),
                                  iters, (rest, lo.size))
        return out.reshape(shape)[()]
    for i in range(iters):
        mid = 0.5 * (lo + hi)
        up = mid > g_hi
        near = ~(up | (mid < g_lo))                        # NaN guess: always asked
        if near.any():
            up[near] = too_high(mid[near], near)
        # an interval of doubles cannot reach its two neighbours before ~50 halvings
        if i >= _FREEZE_FROM and np.all(np.where(up, mid == hi, mid == lo)):
            break                    # nothing changes, now or after (the same midpoints)
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    return (0.5 * (lo + hi)).reshape(shape)[()]


#: up to this many points ``bisect`` finds each point's end in its guess band at once
#: (``_windowed``) and, for the points that does not settle, replays the halvings the guess
#: answers on Python floats (IEEE doubles: the same sums and products as numpy's) and only the
#: few near each root as arrays (``_replayed``) — for a few hundred points, a fraction of 80
#: array passes
_REPLAY_UP_TO = 512


#: the most doubles per point ``_windowed`` asks the predicate at (a band of ~1e-15 (R + L)
#: around R holds a few hundred)
_WINDOW_MAX = 1024
_SPARE_HALVINGS = 8   # _windowed: the halvings to the neighbours at least this far within iters


def _windowed(too_high, bounds, iters):
    """``bisect`` with a guess where its halvings need not be made: the predicate asked once at
    every double of each point's band [g_lo, g_hi] (``where``: the point of each value, an
    index array).  Outside the band the halvings take mid < g_lo as False and mid > g_hi as
    True; where the band's answers rise too (False … True), that rule is monotone on every
    double, so the halvings from any bracket [lo, hi] around the band end on its flip: the
    last False double f and its neighbour t, as 0.5 (f + t) — once they can reach neighbours
    within ``iters`` (the width (hi − lo) over the spacing at f, _SPARE_HALVINGS to spare).
    → (results, the flat indices where that does not hold: a band whose answers fall and
    rise (rounding), a NaN, a band not strictly inside its bracket — for ``_replayed``)."""
    lo, hi, g_lo, g_hi = bounds
    out = np.full(lo.size, np.nan)
    with np.errstate(invalid="ignore"):
        ok = ((lo >= 0) & (lo < g_lo) & (g_lo > 0) & (g_lo <= g_hi) & (g_hi < hi)
              & np.isfinite(hi))
    b_lo = np.where(ok, g_lo, 1.0).view(np.int64)      # positive doubles: their bits count them
    count = np.where(ok, g_hi, 1.0).view(np.int64) - b_lo + 1
    ok &= count <= _WINDOW_MAX
    pts = np.flatnonzero(ok)
    if pts.size:
        b_lo, count = b_lo[pts], count[pts]
        K = int(count.max())
        bits = b_lo[:, None] + np.minimum(np.arange(K)[None, :], (count - 1)[:, None])
        up = np.asarray(too_high(bits.view(np.float64).reshape(-1), np.repeat(pts, K)),
                        bool).reshape(pts.size, K)
        t_bits = b_lo + np.where(up.any(axis=1), np.argmax(up, axis=1), count)
        t, f = t_bits.view(np.float64), (t_bits - 1).view(np.float64)
        good = (np.all(up[:, 1:] >= up[:, :-1], axis=1)
                & (hi[pts] - lo[pts] < np.spacing(f) * 2.0 ** (iters - _SPARE_HALVINGS)))
        out[pts[good]] = 0.5 * (f[good] + t[good])
        ok[pts[~good]] = False
    return out, np.flatnonzero(~ok)


def _known_halvings(lo, hi, g_lo, g_hi, iters):
    """Per point (flat arrays): the halvings whose answer lies outside the guess's band
    [g_lo, g_hi], made on Python floats until a midpoint falls inside it (or is NaN) →
    (lo, hi, halvings made) lists; ``iters`` halvings made: the point is final (its interval
    no longer changes, or all were made)."""
    los, his, made = [], [], []
    for lo_, hi_, gl, gh in zip(lo.tolist(), hi.tolist(), g_lo.tolist(), g_hi.tolist()):
        k = 0
        while k < iters:
            mid = 0.5 * (lo_ + hi_)
            if mid > gh:
                if mid == hi_:
                    k = iters
                    break
                hi_ = mid
            elif mid < gl:
                if mid == lo_:
                    k = iters
                    break
                lo_ = mid
            else:
                break            # near the guess (or NaN): the predicate is asked
            k += 1
        los.append(lo_)
        his.append(hi_)
        made.append(k)
    return los, his, made


def _replayed(too_high, bounds, iters, subset):
    """``bisect`` with a guess, the known halvings on floats (_known_halvings), the rest as
    arrays over the points still open, each to its own ``iters`` halvings or until its
    interval stops changing: every point ends where the all-array loop leaves it (a point's
    halvings depend on that point alone).  ``bounds``: flat (lo, hi, g_lo, g_hi); ``subset``:
    (their flat indices, the size) in the predicate's problem, of which they are a part."""
    los, his, made = _known_halvings(*bounds, iters)
    out_lo, out_hi, k = np.array(los), np.array(his), np.array(made)
    idx = np.flatnonzero(k < iters)
    lo, hi, k, g_lo, g_hi = out_lo[idx], out_hi[idx], k[idx], bounds[2][idx], bounds[3][idx]
    at, size = subset
    where = np.zeros(size, dtype=bool)
    while idx.size:
        mid = 0.5 * (lo + hi)
        up = mid > g_hi
        near = ~(up | (mid < g_lo))
        if near.any():
            where[:] = False
            where[at[idx[near]]] = True
            up[near] = too_high(mid[near], where)
        fixed = np.where(up, mid == hi, mid == lo)
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
        k += 1
        done = fixed | (k >= iters)
        if done.any():
            out_lo[idx[done]], out_hi[idx[done]] = lo[done], hi[done]
            keep = ~done
            idx, lo, hi, k, g_lo, g_hi = (x[keep] for x in (idx, lo, hi, k, g_lo, g_hi))
    return 0.5 * (out_lo + out_hi)


def _flat(shape, *xs):
    """``xs`` broadcast to ``shape`` and flattened (floats kept): what ``bisect``'s flat masks
    pick from."""
    return [x if np.ndim(x) == 0 else np.broadcast_to(x, shape).reshape(-1) for x in xs]


def _pick(xs, where):
    return [x if np.ndim(x) == 0 else x[where] for x in xs]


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
    flat = _flat(np.broadcast_shapes(np.shape(lo), np.shape(hi)), a, r, L)

    def too_long(x, where):
        a_, r_, L_ = _pick(flat, where)
        return belt_length(a_, r_ * x, x) > L_

    R_s = bisect(too_long, lo, hi, guess=_newton_Rs(a, L, r, hi), scale=L)
    return r * R_s, R_s


_NEWTON_STEPS = 4   # from above, quadratic: 6e-14 after 3, 2e-15 (rounding) after 4


def _newton_Rs(a, L, r, hi):
    """R_s [m] with belt_length(a, r R_s, R_s) = L by Newton's method, dL/dR_s = r φ_p + φ_s
    (radius_derivatives): L is convex and rising in R_s and the start (the length without the
    wrap's φ terms, at most ``hi``) lies above the root, so the steps fall onto it monotonically.
    NaN where it leaves the geometry (the bisection then decides alone)."""
    with np.errstate(all="ignore"):
        x = np.minimum((L - 2 * a) / (np.pi * (1 + r)), hi)
        for _ in range(_NEWTON_STEPS):
            phi, php, phs = wrap_angles(a, r * x, x)
            x = x - (2 * a * np.cos(phi) + php * r * x + phs * x - L) / (r * php + phs)
    return x


def partner_radius(a, L, R):
    """Radius [m] on the other pulley when one pulley runs at R [m] (eq. 2.2 is symmetric)."""
    R = np.asarray(R, dtype=float)
    lo = np.maximum(R - a, 0.0) * (1 + 1e-12)
    hi = R + a * (1 - 1e-12)
    hi = np.minimum(hi, L / np.pi - R)
    with np.errstate(all="ignore"):  # Newton from above: L ≥ π (R + x) + 2a (cos φ + φ sin φ ≥ 1)
        x = np.minimum((L - 2 * a) / np.pi - R, hi)
        for _ in range(_NEWTON_STEPS):
            phi, _, phs = wrap_angles(a, R, x)
            x = x - (belt_length(a, R, x) - L) / phs
    flat = _flat(np.broadcast_shapes(np.shape(lo), np.shape(hi)), a, R, L)

    def too_long(y, where):
        a_, R_, L_ = _pick(flat, where)
        return belt_length(a_, R_, y) > L_

    return bisect(too_long, lo, hi, guess=x, scale=L)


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
