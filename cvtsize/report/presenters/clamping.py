"""Presenter of the clamping stage's result: its tables (forces, safety factors, pressures per load case and arrangement) and figures.

Registered for ``ClampingResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations


import numpy as np

from ...stages.clamping import ClampingResult
from . import register
from ...units import to_unit
from ...results import least, most
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def tables(res) -> list[Table]:
    act = Table("Pulley actuation (eq. 2.8–2.10, C.1)",
                ["pulley", header("piston area", "cm^2"), header("c_f", "N*s^2"),
                 header("spring preload", "N"), header("spring stiffness", "N/mm"), "source"],
                [[a.side, shown(a.piston_area, "cm^2", 1), f"{a.centrifugal_coefficient:.3e}",
                  fmt(a.spring_preload, 0), shown(a.spring_stiffness, "N/mm", 1),
                  f"area: {a.area_source}; c_f: {a.centrifugal_source}"] for a in res.actuators])
    out = [act]
    idx = [i for i, lab in enumerate(res.band_labels) if lab]
    for case in res.cases:
        for arr in case.arrangements:
            pick = list(idx)
            i_sf = least(arr.safety)[1]
            i_p = most(np.maximum(arr.pressure_primary, arr.pressure_secondary))[1]
            rows, hl = [], []
            for i, lab in [(i, res.band_labels[i]) for i in pick] + [(i_sf, "least s_f"),
                                                                     (i_p, "highest p")]:
                rows.append([
                    lab, shown(res.engine_speed[i], "rpm", 0), fmt(res.ratio[i], 3),
                    fmt(case.torque_secondary[i], 1), shown(case.force_min[i], "kN", 2),
                    shown(case.force_kappa[i], "kN", 2), fmt(arr.kappa[i], 3),
                    shown(arr.force_primary[i], "kN", 2), shown(arr.force_secondary[i], "kN", 2),
                    fmt(arr.psi_secondary[i], 3), fmt(arr.safety_primary[i], 2),
                    fmt(arr.safety_secondary[i], 2), shown(arr.pressure_primary[i], "bar", 1),
                    shown(arr.pressure_secondary[i], "bar", 1),
                    ("floor" if arr.floor_active[i] else "") +
                    ("" if arr.kappa_in_range[i] else (" " if arr.floor_active[i] else "") +
                     "κ out of range")])
                hl.append(bool(arr.safety[i] < res.required_safety_factor - 1e-9))
            out.append(Table(
                f"{case.name} — {arr.description}",
                ["point", header("ω_e", "rpm"), header("r", "-"), header("τ_s", "N*m"), header("F_min", "kN"),
                 header("F_κ,d", "kN"), header("κ", "-"), header("F_p", "kN"), header("F_s", "kN"),
                 header("Ψ_s", "-"), header("s_f,p", "-"), header("s_f,s", "-"), header("p_p", "bar"),
                 header("p_s", "bar"), "note"],
                rows, highlight=hl,
                note=f"{case.kind} load: {case.basis}. Least s_f {fmt(arr.safety_min, 3)} "
                     f"(required {fmt(res.required_safety_factor, 2)}), highest pressure "
                     f"{shown(arr.pressure_max, 'bar', 1)} bar (max "
                     f"{shown(res.max_pressure, 'bar', 1)} bar)."))
    out[0].note = (f"κ model: {res.kappa_model} — {res.kappa_source}; valid for "
                   f"{res.kappa_validity}. Strategy: F_κ,d = cos β (τ_s + c_s τ_max)/(2 μ R_s), "
                   f"c_s = {fmt(res.c_s, 2)}, τ_max = {fmt(res.tau_max, 1)} N·m; speed-side floor "
                   f"{'on' if res.speed_side_floor else 'off'}.")
    return out


# one colour per load case, one line style per arrangement (the same in both figures)
_STYLE = {"up": "-", "down": "--"}


def _case_colours(res):
    return {c.name: f"C{i % 10}" for i, c in enumerate(res.cases)}


def pressure_limit_force(res, side):
    """The largest force a pulley can have [N] over the grid: A p_max + c_f ω² + F_k(R) (eq.
    2.8–2.10 at the pressure limit) — what clamping.pressure compares, as a force."""
    act = res.actuator(side)
    w = res.primary_speed if side == "primary" else res.secondary_speed
    R = res.radius_primary if side == "primary" else res.radius_secondary
    return act.piston_area * res.max_pressure + act.floor(w, R)


def _forces(fig, res):
    r = res.ratio
    colours = _case_colours(res)
    ax, bx = fig.subplots(1, 2, sharex=True, sharey=True)
    for case in res.cases:
        for arr in case.arrangements:
            ls = _STYLE.get(arr.name, ":")
            ax.plot(r, to_unit(arr.force_primary, "kN"), color=colours[case.name], ls=ls,
                    label=f"{case.name}, {arr.name}-shift")
            bx.plot(r, to_unit(arr.force_secondary, "kN"), color=colours[case.name], ls=ls)
        for a in (ax, bx):
            a.plot(r, to_unit(case.force_min, "kN"), color=colours[case.name], lw=0.8,
                   ls=":", alpha=0.9)
    ax.plot([], [], color="0.3", ls=":", lw=0.8, label="F_min (s_f = 1), per case")
    for a, side, title in ((ax, "primary", "primary F_p"), (bx, "secondary", "secondary F_s")):
        cap = to_unit(pressure_limit_force(res, side), "kN")
        a.plot(r, cap, color="r", lw=1.4, ls="-.", zorder=5,
               label="pressure limit A·p_max + c_f ω² + F_k (what clamping.pressure compares)"
               if side == "primary" else None)
        lo, hi = float(np.min(cap)), float(np.max(cap))
        span = f"{lo:.0f} kN" if round(lo) == round(hi) else f"{lo:.0f} … {hi:.0f} kN"
        label = a.annotate(f"pressure limit at {to_unit(res.max_pressure, 'bar'):.0f} bar: {span}",
                           (0.98, cap[int(np.argmax(r))]), xycoords=("axes fraction", "data"),
                           textcoords="offset points", xytext=(0, -9), ha="right", va="top",
                           fontsize=8, color="r", zorder=2,
                           bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.9))
        label.set_in_layout(False)          # below its line, inside the panel
        a.set_title(title)
        a.set_xlabel("variator ratio r_ω [-]")
        a.grid(True, alpha=0.3)
    ax.set_ylabel("clamping force [kN]")
    top = max(float(np.nanmax(to_unit(pressure_limit_force(res, s), "kN")))
              for s in ("primary", "secondary"))
    ax.set_ylim(0, top * 1.08)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle("Clamping forces (eq. 2.27, A.17) with F_min and the pressure limit")


def _safety(fig, res):
    """One panel per arrangement (up-shift / hold, down-shift), a colour per load case; the
    required line behind the curves, a curve below it drawn thick and red at its worst point."""
    r = res.ratio
    colours = _case_colours(res)
    s_req = res.required_safety_factor
    names = [a.name for a in res.cases[0].arrangements]
    axes = fig.subplots(1, len(names), sharey=True, squeeze=False)[0]
    top = max(float(np.nanmax(a.safety)) for c in res.cases for a in c.arrangements)
    marks = "osv^D<>"
    n = max(len(r) // 8, 1)
    for ax, name in zip(axes, names):
        ax.axhspan(0, s_req, color="#fbe3e3", zorder=0, lw=0)
        ax.axhline(s_req, color="0.25", lw=0.9, ls=(0, (6, 3)), zorder=1,
                   label=f"required s_f = {s_req:g} (below: fails)")
        ax.axhline(1.0, color="0.5", lw=0.9, ls=":", zorder=1, label="slip (s_f = 1)")
        for i, case in enumerate(res.cases):
            arr = next(a for a in case.arrangements if a.name == name)
            fails = bool(np.any(arr.safety < s_req - 1e-12) | np.any(~np.isfinite(arr.safety)))
            ax.plot(r, arr.safety, color=colours[case.name], lw=2.6 if fails else 1.6, zorder=3,
                    marker=marks[i % len(marks)], ms=5, markevery=(i * n // 3 % n, n),
                    label=f"{case.name}" + (f" — FAILS ({name}-shift)" if fails else ""))
            if fails:
                k = int(np.nanargmin(arr.safety))
                ax.plot([r[k]], [arr.safety[k]], "o", ms=11, mfc="none", mec="r", mew=2, zorder=4)
                ax.annotate(f"{case.name}: s_f {arr.safety[k]:.3f} < {s_req:g}", (r[k], arr.safety[k]),
                            textcoords="offset points", xytext=(8, -12), color="r", fontsize=8)
        held = [c.name for c in res.cases
                if np.allclose(next(a for a in c.arrangements if a.name == name).safety, s_req)]
        title = {"up": "up-shift / hold: secondary at F_κ,d", "down": "down-shift: primary at F_κ,d"}
        ax.set_title(title.get(name, name) + (f"\n(on the required line: {', '.join(held)}, "
                                             "held at the floor)" if held else ""), fontsize=9)
        ax.set_xlabel("variator ratio r_ω [-]")
        ax.grid(True, alpha=0.3)
        ax.set_ylim(0.9, max(top * 1.08, s_req * 1.3))
    handles: dict = {}
    for ax in axes:                       # one legend: each label once ("— FAILS" where it does)
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center",
               ncol=min(len(handles), 5), fontsize=8)
    axes[0].set_ylabel("safety factor s_f [-] (the lesser of both pulleys, eq. 2.6)")
    fig.suptitle("Safety factor against ratio, per arrangement")


def plots(res) -> list[Plot]:
    return [Plot("Clamping forces against ratio", "clamping-forces", lambda f: _forces(f, res),
                 size=(11, 5.8)),
            Plot("Safety factor against ratio", "clamping-safety", lambda f: _safety(f, res),
                 size=(11, 5))]


register(ClampingResult, tables=tables, plots=plots)
