"""Gain design of one loop over every model at once (eq. 2.33–2.38): the feasible K > 0
meeting stability, margins and every sensitivity bound at every model, the recommended gain,
or the best compromise and its shortfall; PI searches its integral time.

A loop L(jω) = K · L0(jω) with the controller gain K > 0 factored out (P: L0 = G; PI:
L0 = G (1 + 1/(T_i jω))); arrays have shape (models, frequencies), ω [rad/s].

Records and functions
---------------------
Bound                                 a sensitivity bound |N S| ≤ 10^(max_db/20) on a band
LoopProblem                           one loop's design problem: structure, T_i candidates,
                                      base loops, open-loop RHP poles, bounds, margins, cap
GainDesign                            the outcome: feasible intervals, gain, T_i, shortfall
search_cap / grid_top                 the largest gain worth searching; the grid's top frequency
admissible(problem, L0, origin, bound_sets)
                                      the gains of one loop meeting everything, and the parts
                                      of it (design_gain evaluates a round of T_i stacked, in
                                      _attempts, with the same parts: tests/test_control_stacked
                                      holds the two to each other)
design_gain(problem)                  → GainDesign: feasible K intervals and the recommended K
                                      (the geometric centre of the widest), or the best
                                      compromise and its shortfall in dB
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ...defaults import (CONTROL_GAIN_HEADROOM, CONTROL_GRID_TOP_MARGIN, CONTROL_ROLL_OFF,
                         CONTROL_STABILITY_HEADROOM)
from ...records import dataclass
from ...units import fmt
from .gainsets import (bound_forbidden, complement, complement_by_model, intersect,
                       margin_forbidden, pairs, widest)
from .nyquist import crossings, gain_segments

INF = np.inf
#: a round of the T_i search is evaluated in stacked passes of at most this many bytes of base
#: loops [B] (complex (models, freq) blocks, at least one): a one-valve pressure loop's round
#: in one pass (per-pass call overhead dominates there); a speed loop's 48 models × 1114
#: frequencies (0.85 MB a T_i) one T_i a pass, as its arrays already leave the core's cache
STACK_BYTES = 1 << 18


def search_cap(L0c, wc, need, wb):
    """Largest gain worth searching: min(CONTROL_GAIN_HEADROOM × the bound's need at its band
    edge, CONTROL_STABILITY_HEADROOM × the largest gain at the first two negative-real-axis
    crossings of any model — beyond those a delayed loop is unstable).  ``need``: 1/bound."""
    i_b = min(int(np.searchsorted(wc, wb)), len(wc) - 1)
    cap_need = CONTROL_GAIN_HEADROOM * float(np.max(need / np.abs(L0c[:, i_b])))
    m, x, _ = crossings(L0c, wc)
    neg = x < 0
    m, x = m[neg], x[neg]                      # by model, then by frequency
    if not len(m):
        return cap_need
    first = np.searchsorted(m, m)              # each model's first crossing
    two = np.arange(len(m)) - first < 2        # … and its second
    return min(cap_need, CONTROL_STABILITY_HEADROOM * float(np.max(1 / np.abs(x[two]))))


def grid_top(L0c, wc, cap):
    """A frequency beyond which cap·|L0| < CONTROL_ROLL_OFF for every model (no crossover
    above it), CONTROL_GRID_TOP_MARGIN past the last louder one."""
    loud = np.nonzero(np.any(cap * np.abs(L0c) >= CONTROL_ROLL_OFF, axis=0))[0]
    return (float(wc[min(loud[-1] + 1, len(wc) - 1)]) * CONTROL_GRID_TOP_MARGIN if len(loud)
            else float(wc[0]))



@dataclass
class Bound:
    """A sensitivity bound |N S| ≤ 10^(max_db/20) on the band (N = 1 for |S|, |G_d| for |S_d|)."""

    name: str
    c: object               # 10^(−max_db/20)·|N|: scalar, (models, freq), or (models, n)
                            # when the band is the grid's first n frequencies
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


@dataclass
class LoopProblem:
    """One loop's gain design over every model (``design_gain``).

    ``L0_of(ti, out=None)`` → (models, freq) base loop for integral time ``ti`` (None: P),
    written into ``out`` when given (numpy's ``out``);
    ``origin_of(ti)`` → the s = 0 indentation (see gain_segments); ``P``: open-loop RHP
    poles per model; ``bounds``: [Bound]; ``gm`` [-] and ``pm`` [rad] the least margins;
    ``cap``: the largest gain searched; ``labels``: a name per model for the messages.
    """

    structure: str           # P | PI
    tis: list                # T_i candidates [s] (PI)
    L0_of: Callable
    w: np.ndarray            # [rad/s]
    P: object                # scalar or (models,)
    origin_of: Callable
    bounds: list
    gm: float
    pm: float
    cap: float
    labels: list


def admissible(pb: LoopProblem, L0, origin, bound_sets, parts=None):
    """The gains meeting stability, margins and every bound at every model, capped at
    ``pb.cap`` (∩ of the complements = complement of the union of everything forbidden);
    ``parts``: (|L0|, Re L0) if at hand."""
    cap = pb.cap
    mag, re = parts or (None, None)
    seg = gain_segments(L0, pb.w, pb.P, origin)
    mf = margin_forbidden(L0, pb.w, seg, pb.gm, pb.pm, cap, mag=mag, re=re)
    total, forbidden = _admitted(cap, mf, bound_sets)
    return total, seg, mf, forbidden


def _admitted(cap, mf, bound_sets):
    """The complement of everything forbidden (margin_forbidden's ``mf``, the bounds' sets,
    the gains above ``cap``), and everything forbidden below the cap (intervals, model)."""
    ivs = np.concatenate([mf[0]] + [b[0] for b in bound_sets] + [np.array([[cap, np.inf]])])
    mods = np.concatenate([mf[1]] + [b[1] for b in bound_sets] + [np.array([-1])])
    below = ivs[:, 0] < cap              # gains above the cap are out anyway
    below[-1] = True
    ivs, mods = ivs[below], mods[below]
    return complement(ivs), (ivs, mods)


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
        ok = complement(np.concatenate([pairs(lo[~good], hi[~good]),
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


def _search_integral_times(structure, tis, attempts, width):
    """PI: every other T_i first, then the neighbours of the best (all of them if none is
    feasible, for the least shortfall); P: the one attempt.  ``attempts(tis)``: the attempts
    of a list of T_i, in its order (each round in one call: ``_attempts`` stacks them)."""
    tis = list(tis) if structure == "PI" else [None]
    first = list(range(0, len(tis), 2))
    done = dict(zip(first, attempts([tis[i] for i in first])))
    best = max(done, key=lambda i: width(done[i]))
    todo = [i for i in range(len(tis)) if i not in done and
            (width(done[best]) == -np.inf or abs(i - best) == 1)]
    if todo:
        done.update(zip(todo, attempts([tis[i] for i in todo])))
    return [done[i] for i in sorted(done)]


def _split(parts, mods, k: int, n: int):
    """Per block t < k of a stacked problem (model t·n + m: model m of attempt t): the rows of
    ``parts`` (arrays along ``mods``) of its models, in their order, and their own model
    index m (``mods`` − t·n).  Every row-wise function's output restricted to one block is the
    output it gives for that block alone, so these are the block's own (unmerged) sets."""
    if k == 1:
        return [(parts, mods)]
    blk = mods // n
    out = []
    for t in range(k):
        sel = blk == t
        out.append(([a[sel] for a in parts], mods[sel] - t * n))
    return out


def _stacked(pb: LoopProblem, tis, work):
    """The base loops of ``tis`` stacked: (len(tis)·models, freq), each written by
    ``pb.L0_of`` into its block of one buffer (``work``: kept for the next round); with the
    stacked P and s = 0 indentation (None: none for every T_i)."""
    k, n = len(tis), len(pb.labels)
    buf = _buffer(work, "L0", (k, n, len(pb.w)), complex)
    for j, ti in enumerate(tis):
        pb.L0_of(ti, out=buf[j])
    origins = [pb.origin_of(ti) for ti in tis]
    origin = None if origins[0] is None else np.concatenate(
        [np.broadcast_to(np.asarray(o, float), (n,)) for o in origins])
    P = np.tile(np.broadcast_to(np.asarray(pb.P), (n,)), k)
    return buf.reshape(k * n, len(pb.w)), P, origin, n


def _attempts(pb: LoopProblem, prep, work, tis):
    """The attempts of every T_i in ``tis`` (one round of the search) in one stacked pass:
    per T_i (ti, None, feasible gains, its gain_segments, margin_forbidden's sets, everything
    forbidden, cap) — the numbers of that T_i's attempt on its own.  ``prep``: the bounds'
    columns, 1 − c² and whether it is < 0 everywhere."""
    if len(tis) > 1 and len({pb.origin_of(ti) is None for ti in tis}) > 1:
        return [r for ti in tis for r in _attempts(pb, prep, work, [ti])]
    cols, q, q_neg = prep
    L0, P, origin, n = _stacked(pb, tis, work)
    k = len(tis)
    mag = np.abs(L0, out=_buffer(work, "mag", L0.shape))
    re = L0.real      # a view: a contiguous copy costs about what the strided reads save
    qs = [qb if qb.ndim == 0 or k == 1 else np.tile(qb, (k, 1)) for qb in q]
    bsets = [_split((b[0],), b[1], k, n) for b in (
        bound_forbidden(L0[:, c], None, mag=mag[:, c], q=qb, re=re[:, c], q_negative=ng)
        for c, qb, ng in zip(cols, qs, q_neg))]
    seg = gain_segments(L0, pb.w, P, origin)
    mf = margin_forbidden(L0, pb.w, seg, pb.gm, pb.pm, pb.cap, mag=mag, re=re)
    segs = _split(seg[:2] + seg[3:], seg[2], k, n)
    mfs = _split((mf[0],), mf[1], k, n)
    out = []
    for t, ti in enumerate(tis):
        (lo, hi, ok), m = segs[t]
        stable, mft = (lo, hi, m, ok), (mfs[t][0][0], mfs[t][1])
        total, forbidden = _admitted(pb.cap, mft, [(b[t][0][0], b[t][1]) for b in bsets])
        out.append((ti, None, total, stable, mft, forbidden, pb.cap))   # L0 made again
    return out


def _buffer(work, name, shape, dtype=float):
    """An array of ``shape`` from ``work``: the first blocks of the largest one made so far
    (a round of the search writes over the previous round's numbers)."""
    buf = work.get(name)
    if buf is None or buf.shape[0] < shape[0] or buf.shape[1:] != shape[1:]:
        buf = work[name] = np.empty(shape, dtype)
    return buf[:shape[0]]


def _ends_set_by(total, n, forbidden, labels):
    """Which model's own admissible set ends where the widest feasible interval ends (the
    first model, in order, with an end within 1e-9 of it); ``forbidden``: (intervals, model)
    of everything forbidden (model −1: every model)."""
    limits = []
    best = widest(total)
    own, m = complement_by_model(*forbidden, n)
    for end, which in ((best[0], 0), (best[1], 1)):
        hit = np.abs(own[:, which] - end) <= 1e-9 * max(end, 1e-300)
        if hit.any():
            k = int(np.min(m[hit]))
            limits.append(f"{'lower' if which == 0 else 'upper'} end set by {labels[k]}")
    return limits


def _infeasible(pb: LoopProblem, results, ti_of):
    """No T_i gives a feasible gain: the best compromise and the shortfall, for each T_i."""
    bounds, w, labels = pb.bounds, pb.w, pb.labels
    tries = []
    for ti, _, total, stable, mf, _, cap in results:
        L0 = pb.L0_of(ti)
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


def _columns(band):
    """A band's columns: a slice when it is a prefix of the grid (a view), else the mask."""
    n = int(np.count_nonzero(band))
    return slice(0, n) if band[:n].all() else band


def _prepare(pb: LoopProblem):
    """What every attempt of ``pb`` shares: per bound its columns, 1 − c² on them and whether
    that is < 0 everywhere."""
    cols = [_columns(b.band) for b in pb.bounds]
    q = [1 - np.square(np.asarray(b.c if np.isscalar(b.c) else b.c[:, k], float))   # 1 − c²
         for b, k in zip(pb.bounds, cols)]
    return cols, q, [bool(np.all(qb < 0)) for qb in q]


def design_gain(pb: LoopProblem) -> GainDesign:
    """Design the gain K > 0 of one loop over every model (a LoopProblem): the feasible
    intervals and the recommendation (``recommend``), or the best compromise and its
    shortfall."""
    prep, work = _prepare(pb), {}   # work: the stacked base loops and |L0| of a round
    per = max(STACK_BYTES // (16 * len(pb.labels) * len(pb.w)), 1)   # T_i per stacked pass

    def attempts(tis):
        return [r for j in range(0, len(tis), per)
                for r in _attempts(pb, prep, work, tis[j:j + per])]

    def width(r):
        iv = widest(r[2])
        return -np.inf if iv is None else np.log10(iv[1] / max(iv[0], 1e-300))

    def ti_of(ti):
        return float("nan") if ti is None else ti

    results = _search_integral_times(pb.structure, pb.tis, attempts, width)
    feasible = [r for r in results if width(r) > -np.inf]
    if not feasible:
        return _infeasible(pb, results, ti_of)
    ti, _, total, stable, mf, forbidden, _ = max(feasible, key=width)
    L0 = pb.L0_of(ti, out=work.pop("L0")[0])   # the attempts are done: a block of their buffer
    K, reason = recommend(total)
    if pb.structure == "PI" and len(results) > 1:
        reason += (f"; T_i = {ti:.3g} s gives the widest interval of the {len(results)} evaluated "
                   f"(every other of the {len(pb.tis)} candidates, then the best one's neighbours)")
    return GainDesign(True, reason, _ends_set_by(total, L0.shape[0], forbidden, pb.labels),
                      [[float(a), float(b)] for a, b in total], K, ti_of(ti), float("nan"),
                      L0, stable)
