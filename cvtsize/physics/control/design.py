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
                                      the gains meeting everything, and the parts of it
design_gain(problem)                  → GainDesign: feasible K intervals and the recommended K
                                      (the geometric centre of the widest), or the best
                                      compromise and its shortfall in dB
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...defaults import (CONTROL_GAIN_HEADROOM, CONTROL_GRID_TOP_MARGIN, CONTROL_ROLL_OFF,
                         CONTROL_STABILITY_HEADROOM)
from ...units import fmt
from .gainsets import (bound_forbidden, complement, complement_by_model, intersect,
                       margin_forbidden, pairs, widest)
from .nyquist import crossings, gain_segments

INF = np.inf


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
    ivs = np.concatenate([mf[0]] + [b[0] for b in bound_sets] + [np.array([[cap, np.inf]])])
    mods = np.concatenate([mf[1]] + [b[1] for b in bound_sets] + [np.array([-1])])
    below = ivs[:, 0] < cap              # gains above the cap are out anyway
    below[-1] = True
    ivs, mods = ivs[below], mods[below]
    return complement(ivs), seg, mf, (ivs, mods)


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


def design_gain(pb: LoopProblem) -> GainDesign:
    """Design the gain K > 0 of one loop over every model (a LoopProblem): the feasible
    intervals and the recommendation (``recommend``), or the best compromise and its
    shortfall."""
    cols = [_columns(b.band) for b in pb.bounds]
    q = [1 - np.square(np.asarray(b.c if np.isscalar(b.c) else b.c[:, k], float))   # 1 − c²
         for b, k in zip(pb.bounds, cols)]
    q_neg = [bool(np.all(qb < 0)) for qb in q]

    work: dict = {}    # the base loop, |L0| and Re L0 of one attempt: written over by the next

    def attempt(ti):
        L0 = work["L0"] = pb.L0_of(ti, out=work.get("L0"))
        mag = work["mag"] = np.abs(L0, out=work.get("mag"))
        re = L0.real      # a view: a contiguous copy costs about what the strided reads save
        bsets = [bound_forbidden(L0[:, k], None, mag=mag[:, k], q=qb, re=re[:, k], q_negative=n)
                 for k, qb, n in zip(cols, q, q_neg)]
        total, stable, mf, forbidden = admissible(pb, L0, pb.origin_of(ti), bsets, (mag, re))
        return (ti, None, total, stable, mf, forbidden, pb.cap)   # L0 made again when chosen

    def width(r):
        iv = widest(r[2])
        return -np.inf if iv is None else np.log10(iv[1] / max(iv[0], 1e-300))

    def ti_of(ti):
        return float("nan") if ti is None else ti

    results = _search_integral_times(pb.structure, pb.tis, attempt, width)
    feasible = [r for r in results if width(r) > -np.inf]
    if not feasible:
        return _infeasible(pb, results, ti_of)
    ti, _, total, stable, mf, forbidden, _ = max(feasible, key=width)
    L0 = pb.L0_of(ti, out=work.pop("L0"))   # the attempts are done: their buffer, no new one
    K, reason = recommend(total)
    if pb.structure == "PI" and len(results) > 1:
        reason += (f"; T_i = {ti:.3g} s gives the widest interval of the {len(results)} evaluated "
                   f"(every other of the {len(pb.tis)} candidates, then the best one's neighbours)")
    return GainDesign(True, reason, _ends_set_by(total, L0.shape[0], forbidden, pb.labels),
                      [[float(a), float(b)] for a, b in total], K, ti_of(ti), float("nan"),
                      L0, stable)
