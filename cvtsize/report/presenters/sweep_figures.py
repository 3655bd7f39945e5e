"""The figures of a sweep (presenters/sweep.py registers them; this module registers
nothing): each ``draw_*(fig, result)`` fills a matplotlib Figure from the SweepResult only."""
from __future__ import annotations

import numpy as np

from ...units import pretty

#: the margin contours drawn on the pass/fail map (relative margins of the deciding checks)
MAP_LEVELS = (0.0, 0.05, 0.1, 0.2)
#: distinct colours for the deciding checks; beyond them the rest share "other checks"
MAP_CHECKS = 8
PASS_COLOUR = "#2ca02c"


def _label(name, unit) -> str:
    return name if unit == "-" else f"{name} [{pretty(unit)}]"


def draw_map(fig, res) -> None:
    """Designs over two inputs (or one input against its least margin), coloured by the
    check that fails them (green: pass), with contours of the least margin."""
    cols = res.columns
    table, inputs = cols["table"], cols["inputs"]
    by_name = {n: (n, u, c) for n, u, c in inputs}
    axes = [by_name[n] for n in cols["map"]] if len(cols["map"]) == 2 else inputs[:1]
    ax = fig.add_subplot(111)
    who, least = cols["deciding"], cols["least_margin"]
    ok = table["status"] == "ok"
    x = table[axes[0][2]]
    y = table[axes[1][2]] if len(axes) == 2 else least
    names = [k for k, _ in sorted(((k, int(np.sum(who == k))) for k in set(who) if k),
                                  key=lambda t: (-t[1], t[0]))]
    shown, other = names[:MAP_CHECKS], names[MAP_CHECKS:]
    ax.scatter(x[ok & (who == "")], y[ok & (who == "")], s=22, c=PASS_COLOUR, label="pass",
               zorder=3)
    colours = _colours(len(shown))
    for k, col in zip(shown, colours):
        sel = ok & (who == k)
        ax.scatter(x[sel], y[sel], s=22, color=col, marker="x", label=f"fails {k}", zorder=3)
    if other:
        sel = ok & np.isin(who, other)
        ax.scatter(x[sel], y[sel], s=22, c="0.4", marker="x", zorder=3,
                   label=f"fails one of {len(other)} other checks")
    if np.any(~ok):
        ax.scatter(x[~ok], y[~ok], s=18, facecolors="none", edgecolors="0.5", zorder=3,
                   label="invalid spec / error")
    if len(axes) == 2:
        _contours(ax, x, y, least)
        ax.set_ylabel(_label(*axes[1][:2]))
    else:
        ax.axhline(0, color="k", lw=0.8)
        ax.set_ylabel("least margin of the error checks [-]")
    ax.set_xlabel(_label(*axes[0][:2]))
    _pad(ax, x, y)
    ax.set_title("Designs by the check that decides them; contours: least margin")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False)


def _pad(ax, x, y, frac=0.05) -> None:
    """Limits 5 % beyond the designs, so that none sits on the frame."""
    for v, setter in ((x, ax.set_xlim), (y, ax.set_ylim)):
        v = v[np.isfinite(v)]
        if v.size:
            lo, hi = float(v.min()), float(v.max())
            pad = frac * (hi - lo) if hi > lo else (abs(lo) * frac or 1.0)
            setter(lo - pad, hi + pad)


def _colours(n):
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    picks = [1, 3, 0, 4, 5, 6, 8, 9, 7]   # tab10 without its green (the pass colour)
    return [cmap(picks[i % len(picks)]) for i in range(n)]


def _contours(ax, x, y, least) -> None:
    good = np.isfinite(x) & np.isfinite(y) & np.isfinite(least)
    if good.sum() < 4 or np.ptp(x[good]) == 0 or np.ptp(y[good]) == 0:
        return
    lo, hi = np.nanmin(least[good]), np.nanmax(least[good])
    levels = [v for v in MAP_LEVELS if lo < v < hi]
    if not levels:
        return
    try:
        cs = ax.tricontour(x[good], y[good], least[good], levels=levels, colors="0.3",
                           linewidths=[1.6 if v == 0 else 0.7 for v in levels])
    except (ValueError, RuntimeError):   # collinear points: no triangulation
        return
    ax.clabel(cs, fmt=lambda v: "margin 0" if v == 0 else f"{v:.0%}", fontsize=7)


def draw_probability(fig, res) -> None:
    """Failure probability of each check that failed, with its 95 % interval."""
    fp = res.summary["failure_probability"]
    by = fp["by_check"]
    ids = sorted((k for k, v in by.items() if v["failed"]),
                 key=lambda k: (by[k]["severity"] != "error", -by[k]["p"], k))
    items = [("overall (the verdict)", fp["overall"])] + [(k, by[k]) for k in ids[:15]]
    ax = fig.add_subplot(111)
    ypos = np.arange(len(items))[::-1]
    p = np.array([r["p"] or 0.0 for _, r in items])
    lo = np.array([r["ci95"][0] for _, r in items])
    hi = np.array([r["ci95"][1] for _, r in items])
    colours = ["0.3"] + ["#d62728" if by[k]["severity"] == "error" else "#ff7f0e"
                         for k, _ in items[1:]]
    ax.barh(ypos, p, color=colours, alpha=0.8)
    ax.errorbar(p, ypos, xerr=[p - lo, hi - p], fmt="none", ecolor="k", capsize=3, lw=1)
    ax.set_yticks(ypos, [f"{k} (n {r['n']})" for k, r in items], fontsize=7)
    ax.set_xlim(0, 1)
    ax.set_xlabel("failure probability [-] (bars: p; whiskers: Wilson 95 % interval)")
    more = len(ids) - 15
    ax.set_title("Failure probability per check (red: error, orange: warning)"
                 + (f"; {more} more in the JSON" if more > 0 else ""))


def draw_tornado(fig, res) -> None:
    """The inputs' sensitivities for the checks that fail most often (up to three)."""
    sens = res.summary["sensitivity"]
    by_p = res.summary["failure_probability"]["by_check"]
    def rank(k):
        rec = by_p.get(k, {})
        return rec.get("severity") != "error", -(rec.get("p") or 0), k

    ids = [k for k in sorted(sens["by_check"], key=rank) if sens["by_check"][k]][:3]
    axes = fig.subplots(len(ids), 1, squeeze=False, sharex=sens["method"] != "sobol")[:, 0]
    for ax, cid in zip(axes, ids):
        rows = sens["by_check"][cid]
        names = [r["input"] for r in rows][::-1]
        ypos = np.arange(len(rows))
        if sens["method"] == "sobol":
            ax.barh(ypos + 0.2, [r["ST"] for r in rows][::-1], height=0.4, color="#1f77b4",
                    label="total ST")
            ax.barh(ypos - 0.2, [r["S1"] for r in rows][::-1], height=0.4, color="#aec7e8",
                    label="first order S1")
            ax.set_xlabel("Sobol' index of the margin [-]")
            ax.legend(fontsize=7)
        else:
            rho = np.array([r["rho"] for r in rows][::-1])
            ax.barh(ypos, rho, color=np.where(rho >= 0, "#1f77b4", "#d62728"))
            ax.axvline(0, color="k", lw=0.8)
            ax.set_xlim(-1.05, 1.05)
            if ax is axes[-1]:
                ax.set_xlabel("Spearman ρ(input, margin) [-]")
        ax.set_yticks(ypos, names, fontsize=7)
        p = by_p.get(cid, {}).get("p")
        ax.set_title(f"{cid}" + (f" (p(fail) = {p:.3g})" if p is not None else ""), fontsize=8)
    fig.suptitle("Sensitivity of the margin to each input (positive: more margin as it grows)",
                 fontsize=9)


def draw_pareto(fig, res) -> None:
    """The two results of every design that ran (passing ones solid), the front through the
    passing designs no other beats in both."""
    p = res.summary["pareto"]
    a, b, passed = res.columns["pareto"]
    ax = fig.add_subplot(111)
    ax.scatter(a[~passed], b[~passed], s=14, marker="x", c="0.6", label="fails a check")
    ax.scatter(a[passed], b[passed], s=16, c=PASS_COLOUR, label="passes")
    if p["points"]:
        pts = np.array(p["points"])
        ax.plot(pts[:, 0], pts[:, 1], "-o", color="#d62728", ms=5, lw=1.5,
                label=f"Pareto front ({len(pts)} designs)", zorder=4)
    (xa, ya) = p["axes"]
    ax.set_xlabel(f"{_label(xa['result'], xa['unit'])} ({xa['sense']})")
    ax.set_ylabel(f"{_label(ya['result'], ya['unit'])} ({ya['sense']})")
    ax.set_title("Pareto front of the passing designs")
    ax.legend(fontsize=8)
