"""Where a shift model holds, and what stands in for it where it does not: the fallback that
a spec chooses (``simulation.shift_fallback``), shared by the time-domain simulation and the
hydraulics stage's shift pressures, so that one choice decides both (docs/models.md §5.1).

A model is *valid* at a ratio where it is physical (``ShiftModel.not_physical`` is False:
Ide's σ > 0) and inside the ratio range its constants were fitted on (``fitted_on.ratio``,
when declared).  Outside, a model extrapolated may ask for anything: Ide's table 2.1 falls to
σ = 0 at r = 0.474, where the shift force D = ṙ/(ω_p σ) a shift needs grows without bound,
and a σ ≤ 0 holds or reverses the ratio whatever the forces.

Fallbacks (FALLBACKS):

``hold``   the model's constants held at their last valid value: at every ratio outside,
           those of the nearest valid ratio (Ide: σ(r) = σ(0.5) below the fit's r = 0.5).  The
           model's own form keeps running (a change of its constants table, not of its kernel).

Without a fallback (a spec without a simulation) the hydraulics stage leaves the points
outside unjudged (a warning); the simulation always has one (``hold`` unless chosen).

Functions
---------
valid(model, r)                  → bool array: the model holds at r
held_at(model, r)                → the ratio whose constants stand in at each r
constants(model, r, fallback)    → the constants its time-domain form reads, each an array
                                   of r's shape, with the fallback's outside
gain(model, state, fallback)     → G of ṙ = G (F_p − κ F_s) with the fallback's constants
                                   (NaN outside without one; None for a model of another form)
describe(model, r, fallback)     → one line: where the model is left, what stands in
"""
from __future__ import annotations

import numpy as np

from ...physics.grids import union

#: the fallbacks a spec may choose (module docstring)
FALLBACKS = ("hold",)


def valid(model, r) -> np.ndarray:
    """True where ``model`` holds at ratios ``r``: physical and inside its fitted ratio range."""
    r = np.asarray(r, dtype=float)
    ok = ~np.asarray(model.not_physical(r), dtype=bool)
    fit = model.fitted_on.ratio
    if fit is not None:
        ok &= (r >= fit[0]) & (r <= fit[1])
    return np.broadcast_to(ok, r.shape).copy()


def _nearest_valid(r, ok):
    """For each ratio, the index of the nearest valid one (itself where valid)."""
    idx = np.nonzero(ok)[0]
    order = np.argsort(r[idx], kind="stable")
    rv, iv = r[idx][order], idx[order]
    if len(rv) == 1:
        return np.full(r.shape, iv[0])
    j = np.clip(np.searchsorted(rv, r), 1, len(rv) - 1)
    left_closer = np.abs(r - rv[j - 1]) <= np.abs(rv[j] - r)
    return np.where(ok, np.arange(r.size), np.where(left_closer, iv[j - 1], iv[j]))


#: the fine grid over the ratios asked for on which the nearest valid ratio is found (with the
#: fit's own edges on it: every caller holds the same value, whatever its own grid)
_FINE = 4001


def held_at(model, r) -> np.ndarray:
    """The ratio whose constants stand in at each of ``r`` (itself where the model holds):
    the nearest valid one on a fine grid over r's span that contains the fitted range's edges
    exactly (Ide on the reference: 0.5 below it, 2.0 above)."""
    r = np.asarray(r, dtype=float)
    ok = valid(model, r)
    if ok.all() or r.size == 0:
        return r.copy()
    lo, hi = float(r.min()), float(r.max())
    fit = model.fitted_on.ratio
    edges = [x for x in (fit or ()) if lo <= x <= hi]
    cand = union(np.linspace(lo, hi, _FINE), edges)
    ok_c = valid(model, cand)
    if not ok_c.any():
        return np.where(ok, r, np.nan)
    near = _nearest_valid(np.concatenate([cand, r]), np.concatenate([ok_c, np.zeros(r.size, bool)]))
    return np.where(ok, r, cand[near[cand.size:]])


def constants(model, r, fallback: str | None = "hold") -> tuple:
    """The model's constants at ratios ``r`` (1-D), each as an array of r's shape, with those
    outside its validity replaced by the fallback's (``hold``: those of ``held_at``; None:
    NaN).  A model valid nowhere on ``r`` gets NaN everywhere outside."""
    r = np.asarray(r, dtype=float)
    ok = valid(model, r)
    if fallback == "hold" and not ok.all():
        at = held_at(model, r)
        if np.isfinite(at).all():
            return tuple(np.broadcast_to(np.asarray(c, dtype=float), r.shape).copy()
                         for c in model.constants(at))
    rows = [np.broadcast_to(np.asarray(c, dtype=float), r.shape).copy()
            for c in model.constants(r)]
    return tuple(np.where(ok, c, np.nan) for c in rows)


def gain(model, state, fallback: str | None):
    """G [1/(s·N)] of ṙ = G (F_p − κ F_s) at ``state`` (a ShiftState over 1-D ratios) with the
    fallback's constants outside the model's validity (None: NaN there); None for a model
    of another form."""
    td = model.time_domain
    if td is None or td.gain is None:
        return None
    c = constants(model, state.r, fallback)
    return np.asarray(td.gain(c, state), dtype=float) * np.ones(np.shape(state.r))


def _intervals(r, mask) -> list[str]:
    """The runs of ``mask`` over ratios ``r`` as 'lo … hi' (one value for a single point)."""
    out, i = [], 0
    while i < len(r):
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(r) and mask[j + 1]:
            j += 1
        out.append(f"{r[i]:.4g}" if i == j else f"{r[i]:.4g} … {r[j]:.4g}")
        i = j + 1
    return out


def describe(model, r, fallback: str | None) -> str:
    """Where on ratios ``r`` the model is left and what stands in for it ("" where it holds
    throughout)."""
    r = np.sort(np.asarray(r, dtype=float))
    ok = valid(model, r)
    if ok.all():
        return ""
    where = "r = " + ", ".join(_intervals(r, ~ok))
    held = "its constants held at their last valid value"
    at = held_at(model, r)
    if fallback == "hold" and np.isfinite(at).all():
        edges = sorted({f"{x:.4g}" for x in at[~ok]}, key=float)
        return (f"{model.label} holds on r = {', '.join(_intervals(r, ok))}; at {where} "
                f"{held} (those at r = {', '.join(edges)})")
    return f"{model.label} holds on r = {', '.join(_intervals(r, ok)) or '–'}; at {where} nothing stands in"
