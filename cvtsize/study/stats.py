"""What a study's rows say: failure probabilities with their intervals, margins, the check
that decides each design, sensitivities and the Pareto front.

Failure probability: k failures in n designs, p = k/n with Wilson's score interval at 95 %
(z = 1.959964; Wilson 1927) — exact enough at p near 0 or 1 where the normal interval is not.
``by_check``: the designs that have the check and ran (status ok), k those where it failed
(waived or not: the physics failed); ``overall``: the designs that ran, k those that fail
the verdict (an error check failed and no waiver accepts it); ``invalid``: every design
that was written, k those that are no valid spec.

Margin of a check in a design: how far it is from flipping, relative to |limit| (absolute
where the limit is 0), positive when it passes.  Which side passes is read from the designs
themselves (a check passes either above or below its limit, the same in every design).

Sensitivity: ``sobol`` — first-order and total Sobol' indices of each check's margin
(SALib, Saltelli's scheme: the rows in design order are its samples); otherwise Spearman's
rank correlation of the margin with each input, over the designs that ran.  Inputs ranked
by the total index or |ρ|.

Functions
---------
columns(rows)                       → {column: numpy array} of row dicts (float; pass 1/0/NaN)
                                      — a sweep hands its Block's columns (block.py) instead
wilson(k, n)                        → (lo, hi)
probability(k, n)                   → {p, ci95: [lo, hi], n, failed}
failure_probability(table, checks)  → {overall, by_check, invalid, errors}
margins(table, check)               → margin per design (NaN: undefined)
deciding(table, checks)             → (deciding failed check per design, least moving margin)
sensitivity(table, checks, study)   → {method, by_check: {id: [{input, …}]}, note}
pareto(a, b)                        → indices of the non-dominated points (both minimized)
"""
from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054   # the 97.5 % quantile of the standard normal


def columns(rows) -> dict:
    from .rows import FIXED

    cols: dict = {}
    for r in rows:
        for k in r:
            cols.setdefault(k, None)
    out = {}
    for c in cols:
        vals = [r.get(c) for r in rows]
        if c in FIXED and c not in ("design", "passed"):
            out[c] = np.array(["" if v is None else str(v) for v in vals], dtype=object)
        else:
            out[c] = np.array([math.nan if v is None else float(v) for v in vals], dtype=float)
    return out


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval of k successes in n trials."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def probability(k: int, n: int) -> dict:
    lo, hi = wilson(k, n)
    return {"p": (k / n) if n else None, "ci95": [lo, hi], "n": int(n), "failed": int(k)}


def _ok(table) -> np.ndarray:
    return table["status"] == "ok"


def failure_probability(table, checks: dict) -> dict:
    """The study's failure probabilities (the module's doc says what counts)."""
    ok = _ok(table)
    status = table["status"]
    out = {"overall": probability(int(np.sum(ok & (table["passed"] == 0))), int(ok.sum())),
           "invalid": probability(int(np.sum(status == "invalid")),
                                  int(np.sum((status == "ok") | (status == "invalid")))),
           "errors": int(np.sum(status == "error")), "by_check": {}}
    for cid, meta in checks.items():
        passed = table[meta["pass"]]
        have = ok & np.isfinite(passed)
        rec = probability(int(np.sum(have & (passed == 0))), int(have.sum()))
        rec["severity"] = meta["severity"]
        out["by_check"][cid] = rec
    return out


def margins(table, meta) -> np.ndarray:
    """Signed relative margin of one check per design (positive: passes); NaN where the
    design has no value for it."""
    passed = table[meta["pass"]]
    if meta["value"] is None or meta["limit"] is None:
        return np.full(len(passed), np.nan)
    v, lim = table[meta["value"]], table[meta["limit"]]
    finite = np.isfinite(v) & np.isfinite(lim) & np.isfinite(passed) & (v != lim)
    votes = np.sign(v[finite] - lim[finite]) * np.where(passed[finite] == 1, 1.0, -1.0)
    side = 1.0 if votes.sum() >= 0 else -1.0
    scale = np.where(np.abs(lim) > 0, np.abs(lim), 1.0)
    return side * (v - lim) / scale


def deciding(table, checks: dict):
    """Per design: the error check that decides it — for a failed design the failed check
    furthest from passing (one without a value first), '' for a passing one — and its least
    margin over the error checks whose margin moves in the study (a check that sits at its
    limit in every design, by construction, says nothing about where the design is)."""
    n = len(table["status"])
    ids = [c for c, m in checks.items() if m["severity"] == "error"]
    if not ids:
        return np.array([""] * n, dtype=object), np.full(n, np.nan)
    M = np.stack([margins(table, checks[c]) for c in ids], axis=1)
    P = np.stack([table[checks[c]["pass"]] for c in ids], axis=1)
    failed = (P == 0) & _ok(table)[:, None]
    j_fail = np.argmin(np.where(failed, np.where(np.isfinite(M), M, -np.inf), np.inf), axis=1)
    who = np.where(failed.any(axis=1), np.array(ids, dtype=object)[j_fail], "")
    moving = np.array([np.nanmax(col) > np.nanmin(col) if np.isfinite(col).any() else False
                       for col in M.T])
    least = np.full(n, np.nan)
    if moving.any():
        Mm = np.where(np.isfinite(M[:, moving]), M[:, moving], np.inf)
        least = np.min(Mm, axis=1)
        least = np.where(np.isfinite(least) & _ok(table), least, np.nan)
    return who, least


def ranks(x) -> np.ndarray:
    """Ranks 1 … n of ``x``, ties given their average rank (one sort)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    order = np.argsort(x, kind="mergesort")
    xs = x[order]
    start = np.flatnonzero(np.r_[True, xs[1:] != xs[:-1]])     # each run of equal values
    counts = np.diff(np.r_[start, n])
    r = np.empty(n)
    r[order] = np.repeat(start + (counts + 1) / 2, counts)      # the run's mean rank
    return r


def _pearson(rx, ry):
    rx, ry = rx - rx.mean(), ry - ry.mean()
    rho = float(np.sum(rx * ry) / np.sqrt(np.sum(rx * rx) * np.sum(ry * ry)))
    return rho if math.isfinite(rho) else None


def spearman(x, y):
    """Spearman's ρ: Pearson's correlation of the ranks (None when either is constant)."""
    good = np.isfinite(x) & np.isfinite(y)
    if good.sum() < 3 or np.ptp(x[good]) == 0 or np.ptp(y[good]) == 0:
        return None
    return _pearson(ranks(x[good]), ranks(y[good]))


def _rank(table, study, checks):
    """Spearman's ρ of each check's margin with each input; the ranks of a column over the
    same designs computed once (an input's for every check, a margin's for every input)."""
    ok = _ok(table)
    inputs = [(v.name, table[_input_col(v)]) for v in study.vary]
    cache: dict = {}

    def ranked(key, x, good):
        hit = cache.get(key)
        if hit is None or not np.array_equal(hit[0], good):
            hit = cache[key] = (good, ranks(x[good]))
        return hit[1]

    out = {}
    for cid, meta in checks.items():
        m = np.where(ok, margins(table, meta), np.nan)
        rows = []
        for name, x in inputs:
            good = np.isfinite(x) & np.isfinite(m)
            if good.sum() < 3 or np.ptp(x[good]) == 0 or np.ptp(m[good]) == 0:
                continue
            rho = _pearson(ranked(name, x, good), ranked(("margin", cid), m, good))
            if rho is not None:
                rows.append({"input": name, "rho": rho})
        if rows:
            out[cid] = sorted(rows, key=lambda r: (-abs(r["rho"]), r["input"]))
    return out


def _input_col(v) -> str:
    from .rows import label

    return label(f"input.{v.name}", v.unit)


def _sobol(table, study, checks):
    """Sobol' indices per check, or (None, why) when a design has no margin."""
    import warnings

    from SALib.analyze import sobol

    from .sampling import salib_problem

    problem, out = salib_problem(study), {}
    for cid, meta in checks.items():
        m = np.where(_ok(table), margins(table, meta), np.nan)
        if not np.all(np.isfinite(m)) or np.ptp(m) == 0:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            si = sobol.analyze(problem, m, calc_second_order=False, num_resamples=100,
                               conf_level=0.95, seed=study.seed)
        rows = [{"input": v.name, "S1": float(si["S1"][j]), "S1_conf": float(si["S1_conf"][j]),
                 "ST": float(si["ST"][j]), "ST_conf": float(si["ST_conf"][j])}
                for j, v in enumerate(study.vary)]
        out[cid] = sorted(rows, key=lambda r: (-r["ST"], r["input"]))
    return out


def sensitivity(table, checks: dict, study) -> dict:
    """The inputs ranked per check (the module's doc says how)."""
    if study.method == "sobol":
        bad = int(np.sum(~_ok(table)))
        if bad == 0:
            return {"method": "sobol", "by_check": _sobol(table, study, checks),
                    "note": "first-order (S1) and total (ST) Sobol' indices of each check's "
                            "margin, SALib (Saltelli), 95 % confidence half-widths"}
        note = (f"Sobol' indices need every design's margin: {bad} designs did not run (invalid "
                "or error), so these are Spearman rank correlations")
    else:
        note = "Spearman's rank correlation of each check's margin with each input"
    return {"method": "spearman", "by_check": _rank(table, study, checks), "note": note}


def pareto(a, b) -> np.ndarray:
    """Indices of the points (a[i], b[i]) no other point dominates, both minimized, sorted
    by a (NaN points left out)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    idx = np.flatnonzero(np.isfinite(a) & np.isfinite(b))
    idx = idx[np.lexsort((b[idx], a[idx]))]
    keep, best = [], math.inf
    for i in idx:
        if b[i] < best:
            keep.append(i)
            best = b[i]
    return np.array(keep, dtype=int)
