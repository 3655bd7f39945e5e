"""Presenter of the clamping stage's result: its tables (forces, safety factors, pressures per load case and arrangement) and figures.

Called through ``ClampingResult.tables()`` / ``.plots()``; reads the result only.
"""
from __future__ import annotations


import numpy as np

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


def plots(res) -> list[Plot]:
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
