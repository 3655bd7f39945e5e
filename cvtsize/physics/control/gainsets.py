"""Gain sets: unions of disjoint open intervals of K > 0, as (n, 2) arrays of [lo, hi]; the
gains a sensitivity bound or a margin forbids (eq. 2.33–2.35).

Functions
---------
merge / complement / intersect / widest   unions of intervals
merge_by_model / complement_by_model      the same for every model's intervals at once
pairs(lo, hi)                         (n, 2) rows [lo, hi]
bound_forbidden(L0, c)                gains with |1 + K L0| < c at some given frequency
margin_forbidden(L0, w, segments, gm, pm, cap)
                                      gains unstable or with gain margin < gm or phase
                                      margin < pm
"""
from __future__ import annotations

import numpy as np

INF = np.inf


def nonzero_2d(mask):
    """np.nonzero of a 2-D mask (rows, columns in row-major order), through the flat indices:
    the same arrays, several times faster than numpy's 2-D nonzero."""
    return np.divmod(np.flatnonzero(mask), mask.shape[1])


def pairs(lo, hi) -> np.ndarray:
    """(n, 2) rows [lo, hi] of a 1-D array hi and lo (1-D or a scalar): np.column_stack's
    numbers in fewer calls."""
    out = np.empty((len(hi), 2))
    out[:, 0], out[:, 1] = lo, hi
    return out


# --- gain sets ---------------------------------------------------------------------------
def merge(ivs: np.ndarray) -> np.ndarray:
    """Union of intervals as sorted disjoint [lo, hi] rows (empty ones dropped)."""
    ivs = np.asarray(ivs, dtype=float).reshape(-1, 2)
    ivs = ivs[ivs[:, 1] > ivs[:, 0]]
    if not len(ivs):
        return ivs
    ivs = ivs[np.argsort(ivs[:, 0])]
    hi = np.maximum.accumulate(ivs[:, 1])
    start = np.concatenate([[True], ivs[1:, 0] > hi[:-1]])
    idx = np.nonzero(start)[0]
    return pairs(ivs[idx, 0], np.append(hi[idx[1:] - 1], hi[-1]))


def complement(forbidden: np.ndarray) -> np.ndarray:
    """(0, ∞) minus a union of intervals."""
    f = merge(forbidden)
    if not len(f):
        return np.array([[0.0, INF]])
    # the gaps of sorted disjoint intervals are sorted and disjoint already (each starts at an
    # end, past the previous gap's): only the empty ones — (0, 0), (∞, ∞) — are dropped
    gaps = pairs(np.concatenate([[0.0], f[:, 1]]), np.concatenate([f[:, 0], [INF]]))
    return gaps[gaps[:, 1] > gaps[:, 0]]


def merge_by_model(ivs: np.ndarray, mods: np.ndarray):
    """``merge`` of every model's intervals at once: (rows (k, 2), model (k,)) sorted by model
    and lo.  A model's running maximum of hi is taken on ranks (model · count + the rank of
    hi among all his), so one cumulative maximum serves every model exactly."""
    keep = ivs[:, 1] > ivs[:, 0]
    ivs, mods = ivs[keep], mods[keep]
    order = np.lexsort((ivs[:, 0], mods))
    lo, hi, mods = ivs[order, 0], ivs[order, 1], mods[order]
    if not len(lo):
        return np.zeros((0, 2)), mods
    uniq, rank = np.unique(hi, return_inverse=True)
    key = mods.astype(np.int64) * len(uniq) + rank
    H = uniq[np.maximum.accumulate(key) - mods.astype(np.int64) * len(uniq)]
    start = np.ones(len(lo), bool)
    start[1:] = (mods[1:] != mods[:-1]) | (lo[1:] > H[:-1])
    idx = np.nonzero(start)[0]
    return pairs(lo[idx], H[np.append(idx[1:] - 1, len(lo) - 1)]), mods[idx]


def complement_by_model(ivs: np.ndarray, mods: np.ndarray, n: int):
    """``complement`` of every model's intervals at once, for models 0 … n−1 (``mods`` −1:
    an interval every model has): (rows (k, 2), model (k,)) sorted by model and lo."""
    shared = mods == -1
    own = np.concatenate([ivs[~shared], np.tile(ivs[shared], (n, 1))])
    own_m = np.concatenate([mods[~shared], np.repeat(np.arange(n), int(shared.sum()))])
    f, fm = merge_by_model(own, own_m)
    first = np.ones(len(fm), bool)
    first[1:] = fm[1:] != fm[:-1]
    last = np.ones(len(fm), bool)
    last[:-1] = fm[1:] != fm[:-1]
    # per model: (0, first lo), (hi, next lo) …, (last hi, ∞); a model with none: (0, ∞)
    lo = np.where(first, 0.0, np.roll(f[:, 1], 1))
    has = np.zeros(n, bool)        # np.setdiff1d(np.arange(n), fm), without np.unique (whose
    has[fm.astype(np.intp)] = True  # first call imports numpy.ma: physics/grids.py)
    none = np.flatnonzero(~has)
    lo = np.concatenate([lo, f[last, 1], np.zeros(len(none))])
    hi = np.concatenate([f[:, 0], np.full(int(last.sum()) + len(none), INF)])
    m = np.concatenate([fm, fm[last], none])
    return merge_by_model(pairs(lo, hi), m)


def intersect(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Intersection of two unions of intervals."""
    if not len(a) or not len(b):
        return np.zeros((0, 2))
    lo = np.maximum(a[:, None, 0], b[None, :, 0])
    hi = np.minimum(a[:, None, 1], b[None, :, 1])
    keep = hi > lo
    return merge(pairs(lo[keep], hi[keep]))


def bound_forbidden(L0, c, *, mag=None, q=None, re=None, q_negative=None):
    """The gains K > 0 with |1 + K L0(jω)| < c(ω) at some given frequency, for every model:
    (intervals (n, 2), model index (n,)) — unmerged.

    |1 + K L0|² ≥ c² ⟺ |L0|² K² + 2 Re(L0) K + 1 − c² ≥ 0: forbidden between the real
    roots.  ``c`` broadcasts against L0: 1/b for |S| ≤ b, |G_d|/b for |G_d S| ≤ b.  A caller
    with |L0| (``mag``), Re L0 (``re``), 1 − c² (``q``, then ``c`` is not read) or whether it
    is negative everywhere (``q_negative``) at hand passes them.
    """
    if q is None:
        q = 1 - np.broadcast_to(c, L0.shape) ** 2
    a2 = (np.abs(L0) if mag is None else mag) ** 2
    bre = L0.real if re is None else re
    disc = np.square(bre)         # Re² − |L0|² (1 − c²), the square's array written over
    disc -= a2 * q
    neg = bool(np.all(q < 0)) if q_negative is None else q_negative
    if a2.size and a2.min() > 0 and (not neg or disc.min() > 0):
        fast = _positive(bre, disc, a2, neg)
        if fast is not None:
            return fast
    nbre = -bre
    if neg:
        # c > 1 (|S| ≤ b < 1): the lower root is < 0, every interval is (0, k2)
        return _from_zero(nbre, disc, a2)
    real = disc > 0
    sq = np.sqrt(np.where(real, disc, 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        k1 = (nbre - sq) / a2
        k2 = (nbre + sq) / a2
    np.maximum(k1, 0.0, out=k1)
    ok = real & (k2 > k1) & (a2 > 0)
    # intervals from 0 (the usual |S| ≤ b < 1 case) reduce to one per model: (0, max k2)
    zero = ok & (k1 == 0)
    top = np.max(np.where(zero, k2, -INF), axis=1)
    mz = np.nonzero(np.isfinite(top))[0]
    rest = ok & ~zero
    m = nonzero_2d(rest)[0]
    return (np.concatenate([pairs(0.0, top[mz]),
                            pairs(k1[rest], k2[rest])]),
            np.concatenate([mz, m]))


def _positive(bre, disc, a2, neg):
    """bound_forbidden where |L0|² > 0 everywhere (and, when 1 − c² < 0 everywhere (``neg``),
    the discriminant too): the same intervals in fewer passes, or None where a NaN needs the
    general path.  k2 = (√disc − Re L0)/|L0|², −k1 = (√disc + Re L0)/|L0|² (the same roundings
    as (−Re L0 ± √disc)/|L0|²).  A model's intervals from 0 are those with k1 ≤ 0: their
    largest k2, when > 0 (the others' k2 ≤ 0 change no positive maximum; where disc ≤ 0, √disc
    is NaN, or 0 with k2 = −k1, and nothing is counted); the rest, k1 > 0 and k2 > k1, are few.
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        sq = np.sqrt(disc)
        k2 = sq - bre
        k2 /= a2
        if neg:
            top = np.max(k2, axis=1)
        else:
            sq += bre
            sq /= a2                                    # −k1
            top = np.max(k2, axis=1, where=sq >= 0, initial=-INF)
    if np.isnan(top).any():
        return None
    mz = np.flatnonzero((top > 0) & np.isfinite(top))
    zero = pairs(0.0, top[mz])
    if neg:
        return zero, mz
    cand = np.flatnonzero(sq < 0)                       # k1 > 0
    k1, k2 = -np.take(sq, cand), np.take(k2, cand)
    keep = k2 > k1
    return (np.concatenate([zero, pairs(k1[keep], k2[keep])]),
            np.concatenate([mz, cand[keep] // sq.shape[1]]))


def _from_zero(nbre, disc, a2):
    """bound_forbidden where 1 − c² < 0 everywhere: the roots straddle 0, so each model's
    forbidden gains are (0, its largest upper root) — the same numbers as the general case."""
    real = (disc > 0) & (a2 > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = (nbre + np.sqrt(np.where(real, disc, 0))) / a2
    ok = real & (k2 > 0)
    top = np.max(np.where(ok, k2, -INF), axis=1)
    mz = np.nonzero(np.isfinite(top))[0]
    return pairs(0.0, top[mz]), mz


def margin_forbidden(L0, w, segments, gm: float, pm: float, cap: float = INF, *, mag=None,
                     re=None):
    """Gains that are unstable, or whose gain margin is < gm (within each stable segment, at
    both ends) or phase margin < pm [rad] (|K L0| = 1 where L0 is within pm of −180°), for
    every model: (intervals (n, 2), model index (n,)) — unmerged.  ``segments``: from
    gain_segments; ``mag``: |L0|, ``re``: Re L0 if at hand."""
    lo, hi, mods, ok = segments
    ivs = [pairs(lo[~ok], hi[~ok])]
    mods_out = [mods[~ok]]
    if gm > 1:
        l, h, mm = lo[ok], hi[ok], mods[ok]
        low = l > 0
        ivs += [pairs(l[low], l[low] * gm), pairs(h / gm, h)]
        mods_out += [mm[low], mm]
    ivs, mods = list(ivs), list(mods_out)
    # angle between L0 and −1 (K > 0 keeps it) below pm ⟺ −Re L0 > cos(pm) |L0|, only where
    # |L0| ≥ 1/cap (K = 1/|L0| ≤ cap)
    mag = np.abs(L0) if mag is None else mag
    # −Re L0 > cos(pm)|L0| ⟺ Re L0 < −cos(pm)|L0| (a few samples), then |L0| cap ≥ 1 of those
    near = np.flatnonzero((L0.real if re is None else re) < mag * -np.cos(pm))
    a = np.take(mag, near)
    loud = a * cap >= 1
    near, a = near[loud], a[loud]
    if len(near):   # runs of consecutive samples near −180°: the K that put them on |L| = 1
        mi, ii = np.divmod(near, mag.shape[1])
        # a run ends where the next sample is not the next one, or is in the next row
        starts = np.concatenate([[0], np.flatnonzero((np.diff(near) != 1) | (ii[1:] == 0)) + 1])
        v = 1 / a
        ivs.append(pairs(np.minimum.reduceat(v, starts) * (1 - 1e-9),
                         np.maximum.reduceat(v, starts) * (1 + 1e-9)))
        mods.append(mi[starts])
    return np.concatenate(ivs), np.concatenate(mods)


def widest(ivs: np.ndarray):
    """The widest interval in dB (finite ends), or None."""
    if not len(ivs):
        return None
    lo = np.maximum(ivs[:, 0], 1e-300)
    width = np.log10(ivs[:, 1] / lo)
    return ivs[int(np.argmax(width))]

