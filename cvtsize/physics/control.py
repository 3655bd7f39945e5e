"""Loop analysis on frequency responses: exact delays, Nyquist counts, gain sets (eq. 2.28, 2.33–2.38).

Angular frequencies ω [rad/s]; a loop L(jω) = K · L0(jω) with the controller gain K > 0
factored out (P: L0 = G; PI: L0 = G (1 + 1/(T_i jω))).  Every array of responses has
shape (models, frequencies).

Functions
---------
frequency_grid(w_lo, w_hi, delay)     log grid, refined so that a delay e^{−jωT} turns < 0.25 rad
                                      per step (the Nyquist count needs a continuous curve)
rational(w, gain, zeros, poles, resonances, integrators)
                                      K Π(1+s/z)/Π(1+s/p) Π ω_n²/(s²+2ζω_n s+ω_n²) / s^n at s = jω
delay(w, T)                           e^{−jωT}, exact (no Padé approximation)
speed_loop_magnitudes(M1..M4, X, w)   |S_v|, |S_d| of the first-order speed plants, real arithmetic
crossings(L0, w)                      negative-real-axis crossings of L0: (model, x, direction)
stable_gain_set(L0, w, P, origin)     the gains K > 0 for which 1 + K L0 has no RHP zero
                                      (argument principle via real-axis crossings, below)
bound_forbidden(L0, c)                gains with |1 + K L0| < c at some given frequency
margin_forbidden(L0, w, stable, gm, pm)  gains unstable or with gain margin < gm or phase
                                      margin < pm
merge / complement / intersect / widest   unions of intervals
unstable_poles(L, w, P, origin)       Z = number of closed-loop RHP poles at a fixed gain
margins(L, w)                         (gain margin, phase margin, crossover) at a fixed gain

Gain design (one loop, every model at once)
controller(w, ti)                     1 (P) or 1 + 1/(T_i jω) (PI)
search_cap / grid_top                 the largest gain worth searching; the grid's top frequency
design_gain(...)                      → GainDesign: feasible K intervals and the recommended K
                                      (the geometric centre of the widest), or the best
                                      compromise and its shortfall in dB; PI searches T_i
gain_margins_at(K, stable_sets, gm)   upper and lower gain margins [dB] of a fixed gain

Nyquist count.  With P open-loop RHP poles, Z = P − W(−1/K), W(p) = counter-clockwise
winding number of the closed curve L0(jω), ω ∈ (−∞, ∞), around the point p.  W(p) is
the signed count of the curve's crossings of the real axis left of p: a crossing at
ω > 0 counts twice (its mirror at −ω crosses the same way), ω = 0 once; downward
(Im from + to −) is +1.  A pole of L0 at s = 0 is passed on the right by a small
semicircle, which maps to a large arc through −∞ when lim sL0 < 0 (one upward crossing).
L0 → 0 as ω → ∞ (strictly proper; |e^{−jωT}| = 1), so the curve closes at the origin.
The grid must run past the last ω where K|L0| ≥ 1 for the gains searched; the caller
checks that.

Gain sets are unions of disjoint open intervals, as an (n, 2) array of [lo, hi].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..units import fmt

INF = np.inf


# --- frequency responses -----------------------------------------------------------------
def _lattice(w_lo, w_hi, delay, per_decade, max_step):
    """The log lattice w_lo·10^(k/per_decade) up to w_hi, and where the delay's phase step
    ωT·(10^(1/per_decade) − 1) would exceed ``max_step`` (None: nowhere below w_hi)."""
    n = max(int(np.ceil(np.log10(w_hi / w_lo) * per_decade)), 1)
    w = w_lo * 10 ** (np.arange(n + 1) / per_decade)
    if delay > 0 and w_hi * delay * (10 ** (1 / per_decade) - 1) > max_step:
        return w, max_step / (delay * (10 ** (1 / per_decade) - 1))
    return w, None


def _linear_count(w_end, w_lin0, delay, max_step) -> int:
    return int(np.ceil((w_end - w_lin0) * delay / max_step)) + 1


def frequency_grid(w_lo: float, w_hi: float, delay: float = 0.0, per_decade: int = 200,
                   max_step: float = 0.25, anchors=()) -> np.ndarray:
    """ω [rad/s] from w_lo to w_hi: ``per_decade`` log-spaced points on a fixed lattice
    w_lo·10^(k/per_decade) (so the points do not move with w_hi), refined where the delay's
    phase ωT would turn more than ``max_step`` rad between neighbours, plus ``anchors``
    (e.g. the bounds' band edges) exactly."""
    w, w_lin0 = _lattice(w_lo, w_hi, delay, per_decade, max_step)
    if w_lin0 is not None:   # from w_lin0 on, log steps are too wide: linear steps
        lin = w_lin0 + np.arange(_linear_count(w[-1], w_lin0, delay, max_step)) * max_step / delay
        w = np.union1d(w[w < w_lin0], lin)
    anchors = [a for a in anchors if w_lo <= a <= w[-1]]
    return np.union1d(w, anchors) if anchors else w


def grid_size(w_lo: float, w_hi: float, delay: float = 0.0, per_decade: int = 200,
              max_step: float = 0.25) -> int:
    """How many points frequency_grid(w_lo, w_hi, delay, per_decade) has (without anchors),
    without building its linear part (a guard against grids no run can afford)."""
    w, w_lin0 = _lattice(w_lo, w_hi, delay, per_decade, max_step)
    if w_lin0 is None:
        return len(w)
    return int(np.count_nonzero(w < w_lin0)) + _linear_count(w[-1], w_lin0, delay, max_step)


def rational(w, gain=1.0, zeros=(), poles=(), resonances=(), integrators=0):
    """Frequency response of a stable rational model at s = jω (corner frequencies in rad/s)."""
    s = 1j * np.asarray(w, dtype=float)
    h = np.full(s.shape, complex(gain))
    for z in zeros:
        h = h * (1 + s / z)
    for p in poles:
        h = h / (1 + s / p)
    for wn, zeta in resonances:
        h = h * wn ** 2 / (s ** 2 + 2 * zeta * wn * s + wn ** 2)
    if integrators:
        h = h / s ** integrators
    return h


def delay(w, T: float):
    """The exact delay e^{−jωT}."""
    return np.exp(-1j * np.asarray(w) * T)


def speed_loop_magnitudes(M1, M2, M3, M4, X, w):
    """|S_v| and |S_d| (eq. 2.36/2.37) of G_v = M4/(s − M1), G_d = (M3 s + M2)/(s − M1)
    with the rest of the loop X(jω) = T_h C_v, for every model × frequency, in real
    arithmetic: S_v = (s − M1)/(s − M1 + M4 X), S_d = (M3 s + M2)/(s − M1 + M4 X).

    M*: (models,) arrays; X: (freq,) or (models, freq) complex; w: (freq,) [rad/s].
    """
    M1, M2, M3, M4 = (np.asarray(m, float)[:, None] for m in (M1, M2, M3, M4))
    Xr, Xi = np.real(X), np.imag(X)
    a = M4 * Xr
    a -= M1
    a *= a
    b = M4 * Xi
    b += w
    b *= b
    a += b                        # |s − M1 + M4 X|²
    w2 = w * w
    s_v = np.sqrt((M1 * M1 + w2) / a)
    s_d = np.sqrt((M2 * M2 + (M3 * M3) * w2) / a)
    return s_v, s_d


# --- Nyquist -----------------------------------------------------------------------------
def crossings(L0: np.ndarray, w: np.ndarray):
    """Crossings of the real axis by L0(jω), ω > 0 on the grid: (model index, x, d).

    x: the real part at the crossing (linear interpolation in Im), d = +1 downward
    (Im + → −), −1 upward.  Grid points exactly on the axis are nudged to +0.
    """
    im = L0.imag
    sgn = np.where(im >= 0, 1, -1)
    m, i = np.nonzero(sgn[:, 1:] != sgn[:, :-1])
    a, b = L0[m, i], L0[m, i + 1]
    t = a.imag / (a.imag - b.imag)
    x = a.real + t * (b.real - a.real)
    d = np.where(sgn[m, i] > 0, 1, -1)
    return m, x, d


def _events(L0, w, origin):
    """All winding events per model: (model, x, weight) incl. ω = 0 and the s = 0 indentation."""
    m, x, d = crossings(L0, w)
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
    m, x, wt = _events(L0, w, origin)
    base = np.bincount(m, weights=np.where(x == -INF, wt, 0), minlength=n)
    neg = (x < 0) & np.isfinite(x)
    m, x, wt = m[neg], x[neg], wt[neg]
    order = np.lexsort((x, m))
    m, x, wt = m[order], x[order], wt[order]
    cum = np.cumsum(wt)
    first = np.concatenate([[True], m[1:] != m[:-1]]) if len(m) else np.zeros(0, bool)
    start_cum = np.maximum.accumulate(np.where(first, np.arange(len(m)), 0)) if len(m) else m
    before = cum[start_cum] - wt[start_cum] if len(m) else cum
    W_after = base[m] + cum - before                       # W on (x_j, next)
    last = np.concatenate([m[1:] != m[:-1], [True]]) if len(m) else np.zeros(0, bool)
    nxt = np.where(last, 0.0, np.append(x[1:], 0.0))
    # first segment of every model: (−∞, its first x) or (−∞, 0) without crossings
    has = np.zeros(n, bool)
    has[m] = True
    fx = np.zeros(n)
    fx[m[first]] = x[first]
    p_lo = np.concatenate([np.full(n, -INF), x])
    p_hi = np.concatenate([np.where(has, fx, 0.0), nxt])
    W = np.concatenate([base, W_after])
    mods = np.concatenate([np.arange(n), m])
    with np.errstate(divide="ignore"):
        lo = np.where(np.isinf(p_lo), 0.0, -1 / p_lo)
        hi = np.where(p_hi == 0, INF, -1 / p_hi)
    keep = hi > lo
    return lo[keep], hi[keep], mods[keep], (W == P[mods])[keep]


def stable_gain_set(L0, w, P, origin=None) -> list[np.ndarray]:
    """Per model: the gains K > 0 for which 1 + K L0 is stable, as merged intervals."""
    lo, hi, mods, ok = gain_segments(L0, w, P, origin)
    return [merge(np.column_stack([lo[ok & (mods == k)], hi[ok & (mods == k)]]))
            for k in range(L0.shape[0])]


def unstable_poles(L, w, P, origin=None) -> np.ndarray:
    """Closed-loop RHP poles Z of 1 + L (L at a fixed gain) per model: Z = P − W(−1)."""
    P = np.broadcast_to(np.asarray(P), (L.shape[0],))
    m, x, wt = _events(L, w, origin)
    W = np.bincount(m, weights=np.where(x < -1, wt, 0), minlength=L.shape[0])
    return (P - W).astype(int)


def margins(L, w):
    """(gain margin [-], phase margin [rad], crossover [rad/s]) per model at a fixed gain.

    Gain margin: the smallest 1/|L| over the crossings of the negative real axis with
    |L| < 1 (∞ when none); phase margin: the smallest angle between L and −1 over the
    crossovers |L| = 1 (∞ when |L| < 1 everywhere).  Upper margins only; a gain set's
    lower end is reported by the caller from stable_gain_set.
    """
    m, x, d = crossings(L, w)
    gm = np.full(L.shape[0], INF)
    sel = (x < 0) & (x > -1)
    np.minimum.at(gm, m[sel], -1 / x[sel])
    mag = np.abs(L)
    up = mag >= 1
    mm, ii = np.nonzero(up[:, 1:] != up[:, :-1])
    a, b = L[mm, ii], L[mm, ii + 1]
    t = (1 - np.abs(a)) / (np.abs(b) - np.abs(a))
    Lc = a + t * (b - a)
    ang = np.pi - np.abs(np.angle(Lc))
    pm = np.full(L.shape[0], INF)
    wc = np.full(L.shape[0], np.nan)
    np.minimum.at(pm, mm, ang)
    wcs = w[ii] + t * (w[ii + 1] - w[ii])
    for k in range(L.shape[0]):   # the crossover of the smallest margin
        s = mm == k
        if s.any():
            wc[k] = wcs[s][np.argmin(ang[s])]
    return gm, pm, wc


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
    # angle between L0 and −1 (K > 0 keeps it), only where |L0| ≥ 1/cap (K = 1/|L0| ≤ cap)
    mi, ii = np.nonzero(np.abs(L0) * cap >= 1)
    near = np.abs(np.angle(-L0[mi, ii])) < pm
    mi, ii = mi[near], ii[near]
    if len(mi):   # runs of consecutive samples near −180°: the K that put them on |L| = 1
        starts = np.concatenate([[0], np.nonzero((np.diff(ii) != 1) | (np.diff(mi) != 0))[0] + 1])
        v = 1 / np.abs(L0[mi, ii])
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


# --- gain design -------------------------------------------------------------------------
GAIN_HEADROOM = 1e3      # gains searched up to this factor above the bound's need …
STABILITY_HEADROOM = 4   # … and above the largest gain at the first two critical crossings


def controller(w, ti):
    """c(jω) of C = K c: 1 (P, ``ti`` None) or 1 + 1/(T_i jω) (PI)."""
    return np.ones_like(w, dtype=complex) if ti is None else 1 + 1 / (1j * w * ti)


def worst_in_band(mag_db, band):
    """Worst (largest) |S| in dB within the band and the frequency index, per model."""
    m = np.where(band[None, :], mag_db, -np.inf)
    i = np.argmax(m, axis=1)
    return m[np.arange(m.shape[0]), i], i


def search_cap(L0c, wc, need, wb):
    """Largest gain worth searching: min(GAIN_HEADROOM × the bound's need at its band edge,
    STABILITY_HEADROOM × the largest gain at the first two negative-real-axis crossings of
    any model — beyond those a delayed loop is unstable).  ``need``: 1/bound."""
    i_b = min(int(np.searchsorted(wc, wb)), len(wc) - 1)
    cap_need = GAIN_HEADROOM * float(np.max(need / np.abs(L0c[:, i_b])))
    m, x, _ = crossings(L0c, wc)
    neg = x < 0
    ks = [float(np.max(1 / np.abs(x[neg & (m == k)][:2])))
          for k in range(L0c.shape[0]) if np.any(neg & (m == k))]
    return min(cap_need, STABILITY_HEADROOM * max(ks)) if ks else cap_need


def grid_top(L0c, wc, cap):
    """A frequency beyond which cap·|L0| < 0.5 for every model (no crossover above it)."""
    loud = np.nonzero(np.any(cap * np.abs(L0c) >= 0.5, axis=0))[0]
    return float(wc[min(loud[-1] + 1, len(wc) - 1)]) * 1.5 if len(loud) else float(wc[0])


def gain_margins_at(K, stable_sets, gm_up):
    """(upper, lower) gain margin [dB] of K within its stable interval, per model: how far
    K may rise or fall before a closed-loop pole crosses (∞ where no end; −∞ if unstable)."""
    up_db, down_db = [], []
    for s, g in zip(stable_sets, gm_up):
        inside = [(lo, hi) for lo, hi in s if lo < K < hi]
        if not inside:
            up_db.append(-np.inf)
            down_db.append(-np.inf)
            continue
        lo, hi = inside[0]
        up_db.append(20 * math.log10(hi / K) if np.isfinite(hi) else
                     20 * math.log10(g) if np.isfinite(g) else np.inf)
        down_db.append(20 * math.log10(K / lo) if lo > 0 else np.inf)
    return np.array(up_db), np.array(down_db)


@dataclass
class Bound:
    """A sensitivity bound |N S| ≤ 10^(max_db/20) on the band (N = 1 for |S|, |G_d| for |S_d|)."""

    name: str
    c: object               # 10^(−max_db/20)·|N|: scalar or (models, freq)
    band: np.ndarray        # frequency mask
    max_db: float
    numerator: object       # |N|: scalar or (models, freq)


@dataclass
class GainDesign:
    """The outcome of one loop's design: the feasible gains, a recommendation, or why not."""

    feasible: bool
    reason: str
    limits: list[str]
    intervals: list[list[float]]
    gain: float
    integral_time: float     # NaN for P
    shortfall: float         # NaN when feasible
    L0: np.ndarray           # the base loop of the chosen T_i
    stable: tuple            # gain_segments of that loop


def admissible(L0, w, P, origin, gm, pm, bound_sets, cap):
    """The gains meeting stability, margins and every bound at every model, capped at ``cap``
    (∩ of the complements = complement of the union of everything forbidden)."""
    seg = gain_segments(L0, w, P, origin)
    mf = margin_forbidden(L0, w, seg, gm, pm, cap)
    ivs = np.concatenate([mf[0]] + [b[0] for b in bound_sets] + [np.array([[cap, np.inf]])])
    mods = np.concatenate([mf[1]] + [b[1] for b in bound_sets] + [np.array([-1])])
    below = ivs[:, 0] < cap              # gains above the cap are out anyway
    below[-1] = True
    ivs, mods = ivs[below], mods[below]
    total = complement(ivs)

    def per_model(m):
        return complement(ivs[(mods == m) | (mods == -1)])
    return total, seg, mf, per_model


def recommend(total):
    """Geometric centre of the widest feasible interval (equal dB to both ends)."""
    iv = widest(total)
    if iv is None:
        return None, ""
    lo, hi = iv
    if not np.isfinite(hi):
        return lo * 2, "the feasible set is unbounded above; 6 dB above its lower end"
    k = math.sqrt(lo * hi)
    return k, (f"geometric centre of the widest feasible interval: the gain can vary by "
               f"±{10 * math.log10(hi / lo):.1f} dB and every bound still holds at every point")


def bound_margins(L0, gains, bounds):
    """Per bound: (margin [dB] (gains, models), index of the worst band frequency), using
    |1 + K L0|² = |L0|² K² + 2 Re(L0) K + 1 for every gain at once."""
    out = []
    for b in bounds:
        L = L0[:, b.band]
        q = (np.abs(L) ** 2)[None] * gains[:, None, None] ** 2 \
            + 2 * L.real[None] * gains[:, None, None] + 1
        num = np.broadcast_to(b.numerator, L0.shape)
        s_db = 20 * np.log10(np.abs(num[:, b.band])[None]) - 10 * np.log10(np.maximum(q, 1e-300))
        out.append((b.max_db - np.max(s_db, axis=2), np.argmax(s_db, axis=2)))
    return out


def best_compromise(L0, bounds, stable, mf, cap):
    """When nothing is feasible: the gain with the least bound violation among the gains
    that are stable with the margins (or merely stable), and that violation."""
    ok = complement(np.concatenate([mf[0], np.array([[cap, np.inf]])]))
    basis = "stable with the required margins at every point"
    if not len(ok):
        lo, hi, _, good = stable     # gain_segments of every model
        ok = complement(np.concatenate([np.column_stack([lo[~good], hi[~good]]),
                                        np.array([[cap, np.inf]])]))
        basis = "stable at every point (the margins cannot be met)"
    if not len(ok):
        return None, np.nan, "no gain stabilizes every point", []
    grid = np.concatenate([np.geomspace(max(lo, hi * 1e-6, 1e-300), hi if np.isfinite(hi) else
                                        max(lo, 1e-300) * 1e6, 48)[1:-1] for lo, hi in ok])

    def best_of(gains):
        per_bound = bound_margins(L0, gains, bounds)
        worst = np.min(np.stack([m.min(axis=1) for m, _ in per_bound]), axis=0)
        g = int(np.argmax(worst))
        return g, gains[g], worst[g], [(m[g], idx[g]) for m, idx in per_bound]

    g, best, best_val, best_detail = best_of(grid)
    if grid.size > 2:   # refine between the neighbours of the best grid gain
        fine = np.geomspace(grid[max(g - 1, 0)], grid[min(g + 1, grid.size - 1)], 49)
        _, k, val, detail = best_of(fine)
        if val > best_val and intersect(ok, np.array([[k * 0.999999, k * 1.000001]])).size:
            best, best_val, best_detail = k, val, detail
    return best, -best_val, basis, best_detail


def _search_integral_times(structure, tis, attempt, width):
    """PI: every other T_i first, then the neighbours of the best (all of them if none is
    feasible, for the least shortfall); P: the one attempt."""
    tis = list(tis) if structure == "PI" else [None]
    done = {i: attempt(tis[i]) for i in range(0, len(tis), 2)}
    best = max(done, key=lambda i: width(done[i]))
    todo = [i for i in range(len(tis)) if i not in done and
            (width(done[best]) == -np.inf or abs(i - best) == 1)]
    done.update({i: attempt(tis[i]) for i in todo})
    return [done[i] for i in sorted(done)]


def _ends_set_by(total, L0, per_model, labels):
    """Which model's own admissible set ends where the widest feasible interval ends."""
    limits = []
    best = widest(total)
    for end, which in ((best[0], 0), (best[1], 1)):
        for m in range(L0.shape[0]):
            if any(abs(iv[which] - end) <= 1e-9 * max(end, 1e-300) for iv in per_model(m)):
                limits.append(f"{'lower' if which == 0 else 'upper'} end set by {labels[m]}")
                break
    return limits


def _infeasible(results, bounds, w, labels, ti_of):
    """No T_i gives a feasible gain: the best compromise and the shortfall, for each T_i."""
    tries = []
    for ti, L0, total, stable, mf, per_model, cap in results:
        Kb, short, basis, detail = best_compromise(L0, bounds, stable, mf, cap)
        tries.append((np.inf if Kb is None else short, ti, L0, stable, Kb, short, basis, detail))
    _, ti, L0, stable, Kb, short, basis, detail = min(tries, key=lambda t: t[0])
    if Kb is None:
        return GainDesign(False, "no gain stabilizes every point", ["no stabilizing gain"], [],
                          float("nan"), ti_of(ti), float("nan"), L0, stable)
    limits = []
    for b, (margin, idx) in zip(bounds, detail):
        for m in np.argsort(margin)[:3]:
            if margin[m] < 0:
                limits.append(f"{b.name} at {labels[m]}: short by {-margin[m]:.1f} dB at "
                              f"{fmt(w[b.band][idx[m]], 'Hz', '.3g')}")
    reason = (f"no gain meets every bound at every point with the margins; the best gain "
              f"{basis} leaves the worst bound {short:.1f} dB short")
    return GainDesign(False, reason, limits, [], Kb, ti_of(ti), short, L0, stable)


def design_gain(structure, tis, L0_of, w, P, origin_of, bounds, gm, pm, cap, labels):
    """Design the gain K > 0 of one loop over every model: the feasible intervals and the
    recommendation (``recommend``), or the best compromise and its shortfall.

    ``L0_of(ti)`` → (models, freq) base loop for integral time ``ti`` (None: P);
    ``origin_of(ti)`` → the s = 0 indentation (see gain_segments); ``bounds``: [Bound];
    ``gm`` [-] and ``pm`` [rad] the least margins; ``cap``: the largest gain searched;
    ``labels``: a name per model for the messages.
    """
    def attempt(ti):
        L0 = L0_of(ti)
        bsets = [bound_forbidden(L0[:, b.band], b.c if np.isscalar(b.c) else b.c[:, b.band])
                 for b in bounds]
        total, stable, mf, per_model = admissible(L0, w, P, origin_of(ti), gm, pm, bsets, cap)
        return (ti, L0, total, stable, mf, per_model, cap)

    def width(r):
        iv = widest(r[2])
        return -np.inf if iv is None else np.log10(iv[1] / max(iv[0], 1e-300))

    def ti_of(ti):
        return float("nan") if ti is None else ti

    results = _search_integral_times(structure, tis, attempt, width)
    feasible = [r for r in results if width(r) > -np.inf]
    if not feasible:
        return _infeasible(results, bounds, w, labels, ti_of)
    ti, L0, total, stable, mf, per_model, _ = max(feasible, key=width)
    K, reason = recommend(total)
    if structure == "PI" and len(results) > 1:
        reason += (f"; T_i = {ti:.3g} s gives the widest interval of the {len(results)} evaluated "
                   f"(every other of the {len(tis)} candidates, then the best one's neighbours)")
    return GainDesign(True, reason, _ends_set_by(total, L0, per_model, labels),
                      [[float(a), float(b)] for a, b in total], K, ti_of(ti), float("nan"),
                      L0, stable)
