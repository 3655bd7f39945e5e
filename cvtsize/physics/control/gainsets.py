"""Gain sets: unions of disjoint open intervals of K > 0, as (n, 2) arrays of [lo, hi]; the
gains a sensitivity bound or a margin forbids (eq. 2.33–2.35).

Functions
---------
merge / complement / intersect / widest   unions of intervals
bound_forbidden(L0, c)                gains with |1 + K L0| < c at some given frequency
margin_forbidden(L0, w, segments, gm, pm, cap)
                                      gains unstable or with gain margin < gm or phase
                                      margin < pm
"""
from __future__ import annotations

import numpy as np

INF = np.inf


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
    return np.column_stack([ivs[idx, 0], np.append(hi[idx[1:] - 1], hi[-1])])


def complement(forbidden: np.ndarray) -> np.ndarray:
    """(0, ∞) minus a union of intervals."""
    f = merge(forbidden)
    if not len(f):
        return np.array([[0.0, INF]])
    lo = np.concatenate([[0.0], f[:, 1]])
    hi = np.concatenate([f[:, 0], [INF]])
    return merge(np.column_stack([lo, hi]))


def intersect(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Intersection of two unions of intervals."""
    if not len(a) or not len(b):
        return np.zeros((0, 2))
    lo = np.maximum(a[:, None, 0], b[None, :, 0])
    hi = np.minimum(a[:, None, 1], b[None, :, 1])
    keep = hi > lo
    return merge(np.column_stack([lo[keep], hi[keep]]))


def bound_forbidden(L0, c):
    """The gains K > 0 with |1 + K L0(jω)| < c(ω) at some given frequency, for every model:
    (intervals (n, 2), model index (n,)) — unmerged.

    |1 + K L0|² ≥ c² ⟺ |L0|² K² + 2 Re(L0) K + 1 − c² ≥ 0: forbidden between the real
    roots.  ``c`` broadcasts against L0: 1/b for |S| ≤ b, |G_d|/b for |G_d S| ≤ b.
    """
    c = np.broadcast_to(c, L0.shape)
    a2 = np.abs(L0) ** 2
    bre = L0.real
    disc = bre ** 2 - a2 * (1 - c ** 2)
    real = disc > 0
    sq = np.sqrt(np.where(real, disc, 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        k1 = (-bre - sq) / a2
        k2 = (-bre + sq) / a2
    k1 = np.maximum(k1, 0.0)
    ok = real & (k2 > k1) & (a2 > 0)
    # intervals from 0 (the usual |S| ≤ b < 1 case) reduce to one per model: (0, max k2)
    zero = ok & (k1 == 0)
    top = np.max(np.where(zero, k2, -INF), axis=1)
    mz = np.nonzero(np.isfinite(top))[0]
    rest = ok & ~zero
    m = np.nonzero(rest)[0]
    return (np.concatenate([np.column_stack([np.zeros(len(mz)), top[mz]]),
                            np.column_stack([k1[rest], k2[rest]])]),
            np.concatenate([mz, m]))


def margin_forbidden(L0, w, segments, gm: float, pm: float, cap: float = INF):
    """Gains that are unstable, or whose gain margin is < gm (within each stable segment, at
    both ends) or phase margin < pm [rad] (|K L0| = 1 where L0 is within pm of −180°), for
    every model: (intervals (n, 2), model index (n,)) — unmerged.  ``segments``: from
    gain_segments."""
    lo, hi, mods, ok = segments
    ivs = [np.column_stack([lo[~ok], hi[~ok]])]
    mods_out = [mods[~ok]]
    if gm > 1:
        l, h, mm = lo[ok], hi[ok], mods[ok]
        low = l > 0
        ivs += [np.column_stack([l[low], l[low] * gm]), np.column_stack([h / gm, h])]
        mods_out += [mm[low], mm]
    ivs, mods = list(ivs), list(mods_out)
    # angle between L0 and −1 (K > 0 keeps it) below pm ⟺ −Re L0 > cos(pm) |L0|, only where
    # |L0| ≥ 1/cap (K = 1/|L0| ≤ cap)
    mag = np.abs(L0)
    mi, ii = np.nonzero((mag * cap >= 1) & (-L0.real > np.cos(pm) * mag))
    if len(mi):   # runs of consecutive samples near −180°: the K that put them on |L| = 1
        starts = np.concatenate([[0], np.nonzero((np.diff(ii) != 1) | (np.diff(mi) != 0))[0] + 1])
        v = 1 / mag[mi, ii]
        ivs.append(np.column_stack([np.minimum.reduceat(v, starts) * (1 - 1e-9),
                                    np.maximum.reduceat(v, starts) * (1 + 1e-9)]))
        mods.append(mi[starts])
    return np.concatenate(ivs), np.concatenate(mods)


def widest(ivs: np.ndarray):
    """The widest interval in dB (finite ends), or None."""
    if not len(ivs):
        return None
    lo = np.maximum(ivs[:, 0], 1e-300)
    width = np.log10(ivs[:, 1] / lo)
    return ivs[int(np.argmax(width))]

