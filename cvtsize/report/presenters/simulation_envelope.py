"""The simulation's envelope figure (drawn for presenters/simulation.py) and the limit lines
both figures draw: every envelope run
of the nominal plant in a column — engine speed with the served band, generator-speed
deviation with the tolerance band, safety factors with the required, the commanded floor and
slip, chamber and line pressures with the chambers' limit — and, dashed, the uncertainty
corners' runs that decided the largest deviation and the least s_f.  The rows of a column
share its time axis, read under the last row (as the drive cycle's figure); the title names
the range the time-domain verdict covered.
"""
from __future__ import annotations

import numpy as np

from ...units import to_unit
from ..plots import Plot

#: rows of the figure: (label, unit)
ROWS = (("engine speed", "rpm"), ("generator speed\ndeviation", "%"), ("safety factor", "-"),
        ("pressure", "bar"))


def safety_limits(ax, res):
    """The required s_f, the factor the floor is commanded at (when above it), slip."""
    ax.axhline(res.required_safety_factor, color="k", ls="--", lw=1,
               label=f"required {res.required_safety_factor:g}")
    if res.floor_command > res.required_safety_factor:
        ax.axhline(res.floor_command, color="0.5", ls="-.", lw=0.8,
                   label=f"floor commanded {res.floor_command:.3g}")
    ax.axhline(1.0, color="r", ls=":", lw=1.2, label="slip (s_f = 1)")


def pressure_limits(ax, res):
    """The chambers' highest pressure (the actuation limit and the line's) and 0."""
    lim = to_unit(res.pressure_limit, "bar")
    ax.axhline(lim, color="k", ls="--", lw=1, label=f"chamber limit {lim:.0f} bar")
    ax.axhline(0.0, color="k", ls=":", lw=0.8)


def _col(res):
    return {c: i for i, c in enumerate(res.channels)}


def _engine(ax, res, S, c, style):
    t = S[:, c["time_s"]]
    ax.plot(t, to_unit(S[:, c["engine_speed"]], "rpm"), color="C0", lw=0.9, label="engine",
            **style)
    if not style:
        for w, name, ls in ((res.idle_speed, "idle", ":"), (res.overspeed, "over-speed", "-.")):
            ax.axhline(to_unit(w, "rpm"), color="k", lw=0.8, ls=ls,
                       label=f"{name} {to_unit(w, 'rpm'):.0f} rpm")
        P = to_unit(S[:, c["load_power"]], "kW")
        if np.ptp(P) > 0:     # load steps: the load on a scale of its own
            tw = ax.twinx()
            tw.plot(t, P, color="C1", lw=0.9)
            tw.set_ylabel("load [kW]", color="C1", fontsize=8)
            tw.tick_params(axis="y", colors="C1", labelsize=7)
            tw.grid(False)


def _deviation(ax, res, S, c, style):
    t = S[:, c["time_s"]]
    ax.plot(t, 100 * S[:, c["deviation"]], color="C2", lw=0.9,
            label="deviation" if not style else "worst plant", **style)
    if not style:
        tol = 100 * res.tolerance
        ax.axhspan(-tol, tol, color="0.9", zorder=0, label=f"±{tol:g} % tolerance")


def _safety(ax, res, S, c, style):
    t = S[:, c["time_s"]]
    for ch, lab, colr in (("safety_primary", "primary", "C3"),
                          ("safety_secondary", "secondary", "C4")):
        ax.plot(t, np.minimum(S[:, c[ch]], 4.0), color=colr, lw=0.9,
                label=lab if not style else None, **style)
    if not style:
        safety_limits(ax, res)


def _pressure(ax, res, S, c, style):
    t = S[:, c["time_s"]]
    for ch, lab, colr in (("pressure_primary", "primary", "C3"),
                          ("pressure_secondary", "secondary", "C4"),
                          ("line_pressure", "line", "0.4")):
        ax.plot(t, to_unit(S[:, c[ch]], "bar"), color=colr, lw=0.9,
                label=lab if not style else None, **style)
    if not style:
        pressure_limits(ax, res)


PANELS = (_engine, _deviation, _safety, _pressure)


def _worst(res, name):
    """The decided-by corner runs of this run name: [(label, series)]."""
    return [(k.split(" @ ", 1)[1], S) for k, S in res.envelope_series.items()
            if " @ " in k and k.split(" @ ", 1)[0] == name]


def _draw(fig, res):
    names = [k for k in res.envelope_series if " @ " not in k]
    c = _col(res)
    fig.set_layout_engine(None)     # a fixed grid: constrained layout of 24 axes takes ~5 s
    fig.subplots_adjust(left=0.055, right=0.885, top=0.935, bottom=0.085, wspace=0.3,
                        hspace=0.14)
    # a column's rows share its time axis: time tick labels under the last row alone (those of
    # 18 panels cost ~0.3 s to lay out and draw; save_png draws the unlabelled ticks at once)
    axes = fig.subplots(len(ROWS), len(names), sharex="col", sharey="row", squeeze=False)
    worst = set()
    for j, name in enumerate(names):
        S = res.envelope_series[name]
        for i, panel in enumerate(PANELS):
            ax = axes[i, j]
            for label, W in _worst(res, name):
                panel(ax, res, W, c, {"ls": "--", "alpha": 0.8})
                worst.add(label)
            panel(ax, res, S, c, {})
            ax.grid(True, alpha=0.3)
            ax.set_xlim(S[0, 0], S[-1, 0])
        axes[0, j].set_title(name, fontsize=9)
        axes[-1, j].set_xlabel("time [s]")
    top = max(100 * res.tolerance, max(100 * np.max(np.abs(S[:, c["deviation"]]))
                                       for S in res.envelope_series.values()))
    axes[1, 0].set_ylim(-1.15 * top, 1.15 * top)
    axes[2, 0].set_ylim(0.8, 4.0)
    for i, (label, unit) in enumerate(ROWS):
        axes[i, 0].set_ylabel(f"{label} [{unit}]")
        twin = any(o is not axes[i, -1] and o.get_position().bounds ==
                   axes[i, -1].get_position().bounds for o in fig.axes)   # the load's scale
        axes[i, -1].legend(loc="upper left", bbox_to_anchor=(1.22 if twin else 1.02, 1.0),
                           fontsize=7, borderaxespad=0)       # beyond the twin's tick labels
    lo, hi = (to_unit(w, "rpm") for w in res.covered_engine_speed)
    fig.suptitle(f"Envelope runs, nominal plant (solid): the verdict covered {lo:.0f} … "
                 f"{hi:.0f} rpm, |ω̇_e| ≤ "
                 f"{to_unit(res.covered_engine_acceleration, 'rpm/s'):.0f} rpm/s")
    if worst:
        fig.supxlabel("dashed: the corner with the largest deviation or the least s_f — "
                      + " | ".join(sorted(worst)), fontsize=7)


def envelope_plot(res) -> list[Plot]:
    """The envelope figure, when the result has envelope runs."""
    if not any(" @ " not in k for k in res.envelope_series):
        return []
    return [Plot("The envelope runs through the closed loop: engine speed, generator speed, "
                 "safety factors, pressures, with their limits and the covered range",
                 "simulation-envelope", lambda fig: _draw(fig, res), size=(17, 10))]
