"""Figures for the markdown report (matplotlib, imported only here, only when plotting).

Functions
---------
stage_plots(stage)            → [Plot]  the figures of one StageOutput (may be empty)
write_plots(run, folder)      → {stage name: [(title, file name)]}  PNGs written into ``folder``

A ``Plot`` is a title, a file stem and a ``draw(fig)`` callable that fills a
matplotlib Figure from the result object only.  PNGs are written without a
timestamp or software tag, so the same spec gives the same files.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..units import to_unit


@dataclass
class Plot:
    title: str
    stem: str
    draw: Callable


def _kinematics(res):
    def draw(fig):
        ax = fig.add_subplot()
        bands = [b for b in res.bands]
        ne = np.array([to_unit(b.engine_speed, "rpm") for b in bands])
        ax.plot(ne, [b.ratio_needed for b in bands], "o--", label="ratio needed")
        ax.plot(ne, [b.ratio for b in bands], "s-", label="variator ratio")
        ax.axhline(res.ud, color="k", lw=0.8, ls=":", label=f"UD {res.ud:.3f}")
        ax.axhline(res.od, color="k", lw=0.8, ls="-.", label=f"OD {res.od:.3f}")
        for b, x in zip(bands, ne):
            ax.annotate(b.band, (x, b.ratio_needed), textcoords="offset points", xytext=(4, 4),
                        fontsize=8)
        ax.set_xlabel("engine speed [rpm]")
        ax.set_ylabel("variator ratio r_ω [-]")
        ax.set_title("Speed map (eq. 2.1)")
        ax.legend(fontsize=8)
    return [Plot("Variator ratio against engine speed", "kinematics-speed-map", draw)]


def _clamping(res):
    r = res.ratio

    def forces(fig):
        ax = fig.add_subplot()
        pairs = [(c, a) for c in res.cases for a in c.arrangements]
        for k, (case, arr) in enumerate(pairs):
            ax.plot(r, to_unit(arr.force_primary, "kN"), color=f"C{k % 10}",
                    label=f"{case.name} {arr.name}: F_p")
            ax.plot(r, to_unit(arr.force_secondary, "kN"), color=f"C{k % 10}", ls="--",
                    label=f"{case.name} {arr.name}: F_s")
        ax.set_xlabel("variator ratio r_ω [-]")
        ax.set_ylabel("clamping force [kN]")
        ax.set_title("Clamping forces (eq. 2.27, A.17)")
        ax.legend(fontsize=7, ncol=2)

    def safety(fig):
        ax = fig.add_subplot()
        for case in res.cases:
            for arr in case.arrangements:
                ax.plot(r, arr.safety, label=f"{case.name} {arr.name}")
        ax.axhline(res.required_safety_factor, color="r", lw=1, ls="--",
                   label=f"required {res.required_safety_factor:g}")
        ax.set_xlabel("variator ratio r_ω [-]")
        ax.set_ylabel("safety factor s_f [-]")
        ax.set_title("Safety factor, min over both pulleys (eq. 2.6)")
        ax.legend(fontsize=7)

    return [Plot("Clamping forces against ratio", "clamping-forces", forces),
            Plot("Safety factor against ratio", "clamping-safety", safety)]


def _hydraulics(res):
    def flows(fig):
        ax = fig.add_subplot()
        ne = to_unit(res.engine_speed, "rpm")
        ax.plot(ne, to_unit(res.demand_flow, "L/min"), label="demand")
        ax.plot(ne, to_unit(res.pump_flow, "L/min"), label="pump delivers")
        ax.plot(ne, to_unit(res.shift_flow, "L/min"), ls="--", label="shift flow")
        ax.set_xlabel("engine speed [rpm]")
        ax.set_ylabel("flow [L/min]")
        ax.set_title("Pump flow against demand (section 2.3.2)")
        ax.legend(fontsize=8)
    return [Plot("Pump flow against demand", "hydraulics-flow", flows)]


def _control(res):
    f = res.freq / (2 * np.pi)
    bounds = {b["name"]: b for b in res.bounds}

    def sens(fig, which, name, title):
        axes = fig.subplots(1, 2, sharey=True)
        data = getattr(res, which)
        b = bounds[name]
        for ax, d in zip(axes, ("up", "down")):
            for p, row in zip(res.points, data):
                if p.direction != d or not p.valid or not np.all(np.isfinite(row)):
                    continue
                ax.semilogx(f, 20 * np.log10(row), lw=0.8, label=f"{p.engine_speed * 60 / (2 * np.pi):.0f} "
                            f"rpm {p.engine_acceleration * 60 / (2 * np.pi):+.0f} rpm/s")
            ax.plot([f[0], b["below_hz"]], [b["max_db"]] * 2, "r--", lw=1.5, label=f"bound {b['max_db']:g} dB")
            ax.set_title(f"{d}-shifting")
            ax.set_xlabel("frequency [Hz]")
            ax.set_xlim(f[0], max(b["below_hz"] * 1e3, f[0] * 10))
        axes[0].set_ylabel(f"{name} [dB]")
        axes[0].set_ylim(-80, 20)
        axes[1].legend(fontsize=5, ncol=2, loc="lower right")
        fig.suptitle(title)

    def inner(fig):
        ax = fig.add_subplot()
        b = bounds["|S_h|"]
        for v, row in zip(res.valves, res.s_h):
            if np.all(np.isfinite(row)):
                ax.semilogx(f, 20 * np.log10(row), label=f"valve {v.name}")
        ax.plot([f[0], b["below_hz"]], [b["max_db"]] * 2, "r--", lw=1.5, label=f"bound {b['max_db']:g} dB")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|S_h| [dB]")
        ax.set_ylim(-80, 20)
        ax.set_title("Pressure-loop sensitivity S_h (eq. 2.35)")
        ax.legend(fontsize=8)

    return [Plot("|S_h| against frequency with the bound", "control-sh", inner),
            Plot("|S_v| against frequency for every operating point (cf. fig. 2.19/2.20)",
                 "control-sv", lambda fig: sens(fig, "s_v", "|S_v|", "Speed-loop sensitivity S_v (eq. 2.36)")),
            Plot("|S_d| against frequency for every operating point (cf. fig. 2.19/2.20)",
                 "control-sd", lambda fig: sens(fig, "s_d", "|S_d|", "Disturbance sensitivity S_d = G_d S_v (eq. 2.37)"))]


def _series(res):
    def ratios(fig):
        ax = fig.add_subplot()
        x = to_unit(res.travel, "mm")
        ax.semilogy(x, res.ratio_a, label="r_A")
        ax.semilogy(x, res.ratio_b, label="r_B")
        ax.semilogy(x, res.ratio, "k", lw=2, label=f"r = r_A r_B (coverage {res.coverage:.2f})")
        ax.set_xlabel("intermediate sheave travel x [mm]")
        ax.set_ylabel("ratio [-]")
        ax.set_title("Coupled ratio map of the series CVT")
        ax.legend(fontsize=8)

    def safety(fig):
        axes = fig.subplots(1, len(res.cases), sharey=True, squeeze=False)[0]
        for ax, c in zip(axes, res.cases):
            for s, lab in ((c.safety_primary_a, "A primary"), (c.safety_secondary_a, "A secondary"),
                           (c.safety_primary_b, "B primary"), (c.safety_secondary_b, "B secondary")):
                ax.semilogx(res.ratio, s, label=lab)
            ax.set_title(c.name)
            ax.set_xlabel("overall ratio r [-]")
        axes[0].set_ylabel("safety factor s_f [-]")
        axes[0].legend(fontsize=7)
        fig.suptitle("Safety factor of all four pulleys")

    return [Plot("Ratios of A, B and the set against the intermediate travel", "series-ratio", ratios),
            Plot("Safety factor of all four pulleys against the overall ratio", "series-safety", safety)]


_BUILDERS = {"kinematics": _kinematics, "clamping": _clamping, "hydraulics": _hydraulics,
             "control": _control, "series": _series}


def stage_plots(stage) -> list[Plot]:
    builder = _BUILDERS.get(stage.name)
    return builder(stage.result) if builder else []


def write_plots(run, folder, prefix: str = "") -> dict[str, list[tuple[str, str]]]:
    """Draw every stage's plots into ``folder`` as PNG; return titles and file names."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from pathlib import Path

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out: dict[str, list[tuple[str, str]]] = {}
    with plt.rc_context({"figure.dpi": 100, "savefig.dpi": 100, "font.size": 9,
                         "axes.grid": True, "grid.alpha": 0.3}):
        for stage in run.stages:
            for p in stage_plots(stage):
                fig = plt.figure(figsize=(7.5, 4.5), layout="constrained")
                try:
                    p.draw(fig)
                    name = f"{prefix}{p.stem}.png"
                    fig.savefig(folder / name, format="png", metadata={"Software": None})
                finally:
                    plt.close(fig)
                out.setdefault(stage.name, []).append((p.title, name))
    return out
