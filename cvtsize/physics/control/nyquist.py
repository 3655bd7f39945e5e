"""Nyquist counts with exact delays: real-axis crossings, stable gain sets, closed-loop RHP
poles and margins at a fixed gain (eq. 2.28).

A loop L(jω) = K · L0(jω) with the controller gain K > 0 factored out; arrays have shape
(models, frequencies), ω [rad/s].

Nyquist count.  With P open-loop RHP poles, Z = P − W(−1/K), W(p) = counter-clockwise
winding number of the closed curve L0(jω), ω ∈ (−∞, ∞), around the point p.  W(p) is
the signed count of the curve's crossings of the real axis left of p: a crossing at
ω > 0 counts twice (its mirror at −ω crosses the same way), ω = 0 once; downward
(Im from + to −) is +1.  A pole of L0 at s = 0 is passed on the right by a small
semicircle, which maps to a large arc through −∞ when lim sL0 < 0 (one upward crossing).
L0 → 0 as ω → ∞ (strictly proper; |e^{−jωT}| = 1), so the curve closes at the origin.
The grid must run past the last ω where K|L0| ≥ 1 for the gains searched; the caller
checks that.

Functions
---------
crossings(L0, w)                      real-axis crossings of L0: (model, x, direction)
gain_segments(L0, w, P, origin)       the gain axis cut at the critical gains, stable or not
stable_gain_set(L0, w, P, origin)     the gains K > 0 for which 1 + K L0 has no RHP zero
merged_by_model(segments, n)          the stable segments merged, per model
unstable_poles(L, w, P, origin, cross) Z = number of closed-loop RHP poles at a fixed gain
margins(L, w, cross)                  (gain margin, phase margin, crossover) at a fixed gain
                                      (``cross``: crossings(L, w), computed once for both)
gain_margins_at(K, stable_sets, gm)   upper and lower gain margins [dB] of a fixed gain
"""
from __future__ import annotations

import math

import numpy as np

from .gainsets import nonzero_2d, pairs

INF = np.inf


# --- Nyquist -----------------------------------------------------------------------------
def crossings(L0: np.ndarray, w: np.ndarray):
    """Crossings of the real axis by L0(jω), ω > 0 on the grid: (model index, x, d).

    x: the real part at the crossing (linear interpolation in Im), d = +1 downward
    (Im + → −), −1 upward.  Grid points exactly on the axis are nudged to +0.
    """
    up = L0.imag >= 0
    f = np.flatnonzero(up[:, 1:] != up[:, :-1])   # row-major over the (rows, n − 1) steps
    m = f // max(L0.shape[1] - 1, 1)
    a, b = np.take(L0, f + m), np.take(L0, f + m + 1)   # L0[m, i], L0[m, i + 1]
    ai = a.imag
    t = ai / (ai - b.imag)
    x = a.real + t * (b.real - a.real)
    d = np.where(ai >= 0, 1, -1)
    return m, x, d


def _events(L0, w, origin, cross=None):
    """All winding events per model: (model, x, weight) incl. ω = 0 and the s = 0 indentation;
    ``cross``: crossings(L0, w) if at hand."""
    m, x, d = crossings(L0, w) if cross is None else cross
    ms, xs, ws = [m], [x], [2 * d]
    n = L0.shape[0]
    idx = np.arange(n)
    if origin is None:   # no pole at 0: the curve passes the real axis at ω = 0 (value L0(j0⁺))
        x0 = L0[:, 0].real
        d0 = np.where(L0[:, 0].imag < 0, 1, -1)   # ν: −ε → +ε, Im from −Im(jε) to +Im(jε)
        ms.append(idx), xs.append(x0), ws.append(d0)
    else:               # pole at 0: arc through −∞ (one upward crossing) when lim sL0 < 0
        o = np.broadcast_to(np.asarray(origin, dtype=float), (n,))
        neg = o < 0
        ms.append(idx[neg]), xs.append(np.full(neg.sum(), -INF)), ws.append(-np.ones(neg.sum(), int))
    return np.concatenate(ms), np.concatenate(xs), np.concatenate(ws)


def gain_segments(L0, w, P, origin=None):
    """Every model's gain axis K > 0 cut at the critical gains −1/x of its crossings:
    (lo, hi, model, stable) arrays, the closed loop 1 + K L0 stable on (lo, hi) iff stable.

    ``P``: open-loop RHP poles per model; ``origin``: None (no pole at s = 0) or, per
    model, the sign of lim_{s→0} s L0(s).  Vectorized over models.
    """
    n = L0.shape[0]
    P = np.broadcast_to(np.asarray(P), (n,))
    if origin is None:
        m, x, wt = _events(L0, w, None)
        base = np.bincount(m, weights=np.where(x == -INF, wt, 0), minlength=n)
    else:   # the indentation's arc through −∞ only counts (one upward crossing where < 0)
        m, x, d = crossings(L0, w)
        wt = 2 * d
        base = (np.bincount(m, weights=np.where(x == -INF, wt, 0), minlength=n)
                - (np.broadcast_to(np.asarray(origin, dtype=float), (n,)) < 0))
    neg = (x < 0) & np.isfinite(x)
    m, x, wt = m[neg], x[neg], wt[neg]
    order = np.lexsort((x, m))
    m, x, wt = m[order], x[order], wt[order]
    k = len(m)
    step = m[1:] != m[:-1]                                 # a new model starts after
    first, last = np.ones(k, bool), np.ones(k, bool)
    first[1:], last[:-1] = step, step
    cum = np.cumsum(wt)
    start = np.searchsorted(m, m)                          # each model's first event
    W_after = base[m] + cum - (cum[start] - wt[start])     # W on (x_j, next)
    nxt = np.where(last, 0.0, np.concatenate((x[1:], [0.0])))
    # first segment of every model: (−∞, its first x), or (−∞, 0) without crossings
    fx = np.zeros(n)
    fx[m[first]] = x[first]
    p_hi = np.concatenate([fx, nxt])
    with np.errstate(divide="ignore"):
        lo = np.concatenate([np.zeros(n), -1 / x])         # x finite < 0; −∞ ↦ K = 0
        hi = np.where(p_hi == 0, INF, -1 / p_hi)
    keep = hi > lo
    W = np.concatenate([base, W_after])
    mods = np.concatenate([np.arange(n), m])
    return lo[keep], hi[keep], mods[keep], (W == P[mods])[keep]


def stable_gain_set(L0, w, P, origin=None) -> list[np.ndarray]:
    """Per model: the gains K > 0 for which 1 + K L0 is stable, as merged intervals."""
    return merged_by_model(gain_segments(L0, w, P, origin), L0.shape[0])


def merged_by_model(segments, n: int) -> list[np.ndarray]:
    """The stable segments of gain_segments merged per model (as ``merge`` would, model by
    model): a model's segments partition its gain axis, so touching stable ones join."""
    lo, hi, mods, ok = segments
    lo, hi, mods = lo[ok], hi[ok], mods[ok]
    order = np.lexsort((lo, mods))
    lo, hi, mods = lo[order], hi[order], mods[order]
    start = np.ones(len(lo), bool)
    start[1:] = (mods[1:] != mods[:-1]) | (lo[1:] > hi[:-1])
    first = np.nonzero(start)[0]
    last = np.append(first[1:] - 1, len(lo) - 1) if len(first) else first
    rows = pairs(lo[first], hi[last])
    return np.split(rows, np.searchsorted(mods[first], np.arange(1, n)))


def unstable_poles(L, w, P, origin=None, cross=None) -> np.ndarray:
    """Closed-loop RHP poles Z of 1 + L (L at a fixed gain) per model: Z = P − W(−1);
    ``cross``: crossings(L, w) if at hand (``margins`` needs them too)."""
    P = np.broadcast_to(np.asarray(P), (L.shape[0],))
    m, x, wt = _events(L, w, origin, cross)
    W = np.bincount(m, weights=np.where(x < -1, wt, 0), minlength=L.shape[0])
    return (P - W).astype(int)


def margins(L, w, cross=None):
    """(gain margin [-], phase margin [rad], crossover [rad/s]) per model at a fixed gain.

    Gain margin: the smallest 1/|L| over the crossings of the negative real axis with
    |L| < 1 (∞ when none); phase margin: the smallest angle between L and −1 over the
    crossovers |L| = 1 (∞ when |L| < 1 everywhere).  Upper margins only; a gain set's
    lower end is reported by the caller from stable_gain_set.  ``cross``: crossings(L, w) if
    at hand.
    """
    m, x, d = crossings(L, w) if cross is None else cross
    gm = np.full(L.shape[0], INF)
    sel = (x < 0) & (x > -1)
    np.minimum.at(gm, m[sel], -1 / x[sel])
    mag = np.abs(L)
    up = mag >= 1
    mm, ii = nonzero_2d(up[:, 1:] != up[:, :-1])
    a, b = L[mm, ii], L[mm, ii + 1]
    t = (1 - np.abs(a)) / (np.abs(b) - np.abs(a))
    Lc = a + t * (b - a)
    ang = np.pi - np.abs(np.angle(Lc))
    pm = np.full(L.shape[0], INF)
    wc = np.full(L.shape[0], np.nan)
    np.minimum.at(pm, mm, ang)
    wcs = w[ii] + t * (w[ii + 1] - w[ii])
    if len(mm):   # the crossover of the smallest margin (the first of equals; NaN first, as argmin)
        order = np.lexsort((np.where(np.isnan(ang), -INF, ang), mm))
        firsts = order[np.concatenate([[True], mm[order][1:] != mm[order][:-1]])]
        wc[mm[firsts]] = wcs[firsts]
    return gm, pm, wc


def gain_margins_at(K, stable_sets, gm_up):
    """(upper, lower) gain margin [dB] of K within its stable interval, per model: how far
    K may rise or fall before a closed-loop pole crosses (∞ where no end; −∞ if unstable)."""
    up_db, down_db = np.full(len(stable_sets), -np.inf), np.full(len(stable_sets), -np.inf)
    rows = np.concatenate([np.asarray(s, float).reshape(-1, 2) for s in stable_sets])
    which = np.repeat(np.arange(len(stable_sets)), [len(s) for s in stable_sets])
    inside = (rows[:, 0] < K) & (K < rows[:, 1])   # disjoint sets: one interval at most
    for k, (lo, hi) in zip(which[inside], rows[inside]):
        g = gm_up[k]
        up_db[k] = (20 * math.log10(hi / K) if np.isfinite(hi) else
                    20 * math.log10(g) if np.isfinite(g) else np.inf)
        down_db[k] = 20 * math.log10(K / lo) if lo > 0 else np.inf
    return up_db, down_db

