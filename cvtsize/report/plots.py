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


_BUILDERS = {"kinematics": _kinematics, "clamping": _clamping, "hydraulics": _hydraulics}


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
