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


def plots(res) -> list[Plot]:
    r = res.ratio
    colours = _case_colours(res)

    def forces(fig):
        ax, bx = fig.subplots(1, 2, sharex=True)
        for case in res.cases:
            for arr in case.arrangements:
                ls = _STYLE.get(arr.name, ":")
                ax.plot(r, to_unit(arr.force_primary, "kN"), color=colours[case.name], ls=ls,
                        label=f"{case.name}, {arr.name}")
                bx.plot(r, to_unit(arr.force_secondary, "kN"), color=colours[case.name], ls=ls)
            for a in (ax, bx):
                a.plot(r, to_unit(case.force_min, "kN"), color=colours[case.name], lw=0.8,
                       ls=":", alpha=0.9)
        ax.plot([], [], color="0.3", ls=":", lw=0.8, label="F_min (s_f = 1), per case")
        for a, side, title in ((ax, "primary", "primary F_p"), (bx, "secondary", "secondary F_s")):
            act = res.actuator(side)
            cap = to_unit(act.piston_area * res.max_pressure, "kN")
            a.axhline(cap, color="r", lw=1.2, ls="-.")
            a.annotate(f"pressure limit: A p_max = {cap:.0f} kN (+ centrifugal, spring)",
                       (0.99, cap), xycoords=("axes fraction", "data"), ha="right", va="bottom",
                       fontsize=8, color="r")
            a.set_title(title)
            a.set_xlabel("variator ratio r_ω [-]")
            a.grid(True, alpha=0.3)
        ax.set_ylabel("clamping force [kN]")
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=4, fontsize=8)
        fig.suptitle("Clamping forces (eq. 2.27, A.17) with F_min and the pressure limit")

    def safety(fig):
        ax = fig.add_subplot()
        marks = "osv^D<>"
        n = max(len(r) // 8, 1)
        for i, case in enumerate(res.cases):
            for arr in case.arrangements:   # markers staggered per case: curves that coincide
                ax.plot(r, arr.safety, color=colours[case.name],   # (held at the floor) show
                        ls=_STYLE.get(arr.name, ":"), lw=1.6, alpha=0.9,
                        marker=marks[i % len(marks)], ms=5, markevery=(i * n // 3 % n, n),
                        label=f"{case.name}, {arr.name}")
        ax.axhline(res.required_safety_factor, color="k", lw=1, ls=(0, (6, 3)), zorder=0,
                   label=f"required {res.required_safety_factor:g}")
        ax.axhline(1.0, color="0.5", lw=1, ls=":", zorder=0, label="slip (s_f = 1)")
        top = max(float(np.nanmax(a.safety)) for c in res.cases for a in c.arrangements)
        ax.set_ylim(0.9, max(top * 1.08, res.required_safety_factor * 1.3))
        ax.set_xlabel("variator ratio r_ω [-]")
        ax.set_ylabel("safety factor s_f [-]")
        ax.set_title("Safety factor, the lesser of both pulleys (eq. 2.6); a curve on the "
                     "required line is held there (floor)", fontsize=9)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
        ax.grid(True, alpha=0.3)

    return [Plot("Clamping forces against ratio", "clamping-forces", forces, size=(11, 5.5)),
            Plot("Safety factor against ratio", "clamping-safety", safety, size=(10, 5))]


register(ClampingResult, tables=tables, plots=plots)
