"""Presenter of the control stage's result: its tables (loop design summary, valve points, operating points) and figures.

Registered for ``ControlResult`` (presenters.register); reads the result only.
"""
from __future__ import annotations


import numpy as np

from ...stages.control import ControlResult
from . import register
from ...units import fmt as fmt_unit
from ...units import num, pretty, to_unit
from ..plots import Plot
from ..tables import Table, fmt, header, shown


def _gain(k, unit):
    return "–" if k is None or not np.isfinite(k) else f"{k:.4g} {pretty(unit)}"


def tables(res) -> list[Table]:
    bounds = {b["name"]: b for b in res.bounds}
    summary_rows = [
        ["shift model", res.model, ""],
        ["clamping strategy", res.strategy, ""],
        ["σ_Ide", res.sigma_source, "1/(rad·N)"],
        ["κ", res.kappa_model, "-"],
        ["operating point", f"ω_g = {fmt_unit(res.load_speed, 'rpm', '.0f')}, τ_s = {res.torque_secondary:.1f} "
                            f"N·m ({res.load_case})", ""],
        ["frequency grid", res.frequency_note, ""],
    ]
    for name, b in bounds.items():
        summary_rows.append([f"bound {name}", f"< {b['max_db']:g} dB below {b['below_hz']:.4g} Hz "
                             f"({b['below_rad_s']:.4g} rad/s)", "dB"])
    summary_rows.append(["least margins", f"gain {res.gain_margin_required:g} dB, phase "
                         f"{num(res.phase_margin_required, 'deg')}°", ""])
    for d in (res.inner, res.outer):
        name = "C_h (pressure loop)" if d.loop == "inner" else "C_v (speed loop)"
        ti = "" if not np.isfinite(d.integral_time) else f", T_i = {d.integral_time:.4g} s"
        verdict = ("as built" if d.mode == "check" else
                   "recommended" if d.feasible else "best compromise (infeasible)")
        summary_rows.append([name, f"{d.structure}: {_gain(d.gain, d.gain_unit)}{ti} ({verdict})",
                             pretty(d.gain_unit)])
        if d.mode == "design":
            ivs = ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in d.intervals) or "none"
            summary_rows.append([f"{name} feasible set", ivs, pretty(d.gain_unit)])
            summary_rows.append([f"{name} why", d.reason + ("; " + "; ".join(d.limits) if d.limits
                                                           else ""), ""])
    summary = Table("Control design summary (eq. 2.19–2.38)", ["item", "value", "unit"], summary_rows,
                    note="Gains: C_h in valve command per N of force error, C_v in N of F_σ per "
                         "rad/s of generator-speed error (1 N/(rad/s) = 0.1047 N/rpm). The speed "
                         "controller acts with sign(M4), so a down-shift plant (M4 < 0) gets "
                         "negative feedback from a positive gain.")
    vrows = [[v.name, v.source, fmt(v.sensitivity, 1), shown(v.sensitivity_frequency, "Hz", 3),
              fmt(v.margin, 1), _gm(v.gain_margin_upper), _gm(v.gain_margin_lower),
              "–" if not np.isfinite(v.phase_margin) else num(v.phase_margin, "deg", ".0f"),
              shown(v.crossover, "Hz", 2), fmt(v.stable), fmt(v.passed)] for v in res.valves]
    valves = Table(
        f"Pressure loop S_h = 1/(1 + G_h C_h) per valve point (bound "
        f"{bounds['|S_h|']['max_db']:g} dB below {bounds['|S_h|']['below_hz']:.3g} Hz)",
        ["valve", "G_h", header("worst |S_h|", "dB"), header("at", "Hz"), header("margin", "dB"),
         header("GM ↑", "dB"), header("GM ↓", "dB"), header("PM", "deg"), header("crossover", "Hz"),
         "stable", "pass"], vrows,
        highlight=[v.passed is False for v in res.valves])
    prow, hl = [], []
    for p in res.points:
        if not p.valid:
            prow.append([p.direction, shown(p.engine_speed, "rpm", 0), shown(p.engine_acceleration, "rpm/s", 0),
                         fmt(p.ratio, 3), f"{p.sigma:.3g}", p.arrangement, *["–"] * 12,
                         "excluded: " + p.excluded])
            hl.append(False)
            continue
        prow.append([p.direction, shown(p.engine_speed, "rpm", 0), shown(p.engine_acceleration, "rpm/s", 0),
                     fmt(p.ratio, 3), f"{p.sigma:.3g}", p.arrangement,
                     shown(p.force_primary, "kN", 2), shown(p.force_secondary, "kN", 2),
                     shown(p.pressure_primary, "bar", 1), shown(p.pressure_secondary, "bar", 1),
                     f"{p.m1:.3g}", f"{p.m4:.3g}", fmt(p.speed_sensitivity, 1),
                     fmt(p.disturbance_sensitivity, 1), _gm(p.gain_margin_upper),
                     _gm(p.gain_margin_lower),
                     "–" if not np.isfinite(p.phase_margin) else num(p.phase_margin, "deg", ".0f"),
                     fmt(p.stable), "pass" if p.passed else "FAIL" if p.passed is False else "–"])
        hl.append(p.passed is False)
    points = Table(
        f"Speed loop per operating point (S_v bound {bounds['|S_v|']['max_db']:g} dB, S_d bound "
        f"{bounds['|S_d|']['max_db']:g} dB, below {bounds['|S_v|']['below_hz']:.3g} Hz)",
        ["dir", header("ω_e", "rpm"), header("ω̇_e", "rpm/s"), header("r", "-"), header("σ", "1/(rad*N)"),
         "arrangement", header("F_p", "kN"), header("F_s", "kN"), header("p_p", "bar"),
         header("p_s", "bar"), header("M1", "1/s"), header("M4", "rad/s^2/N"),
         header("worst |S_v|", "dB"), header("worst |S_d|", "dB"), header("GM ↑", "dB"),
         header("GM ↓", "dB"), header("PM", "deg"), "stable", "verdict"], prow,
        highlight=hl,
        note="Arrangement: A.1's up (F_s = F_κ, F_p = F_σ) or down (F_p = F_κ, F_s = F_σ), "
             "a held side at its zero-pressure force c_f ω² + F_k where that is higher; "
             "'floored' where A.1's F_σ would fall below s_f,req F_min or below that side's "
             "zero-pressure force, so that side is held there and the speed controller acts on "
             "the other pulley (the operating point's arrangement_reason says which). p_p, p_s: the "
             "commanded chamber pressures. M1 > 0: the open loop is unstable there (the Nyquist "
             "count includes the pole). GM ↑ / ↓: how far the gain may rise / fall within the "
             "stable gain range (∞: no limit).", keys=3)
    return [summary, valves, points]


def _gm(x) -> str:
    """A gain margin [dB]: ∞ where there is no limit."""
    return "∞" if x is not None and np.isinf(x) and x > 0 else fmt(x, 1)


#: what each sensitivity is, for the axis label (both are ratios of like quantities)
_SENS_UNIT = {"|S_v|": "|S_v| [dB re 1 (rad/s)/(rad/s)]",
              "|S_d|": "|S_d| = |δω_g/δω_e| [dB re 1 (rad/s)/(rad/s)]"}


def _groups(res, data):
    """{(direction, engine speed [rpm]): [(acceleration [rpm/s], |S| in dB)]} of the valid
    points with a finite response."""
    out: dict = {}
    for p, row in zip(res.points, data):
        if p.valid and np.all(np.isfinite(row)):
            key = (p.direction, round(float(to_unit(p.engine_speed, "rpm"))))
            out.setdefault(key, []).append((round(float(to_unit(p.engine_acceleration, "rpm/s"))),
                                            20 * np.log10(row)))
    return out


def _sensitivity_figure(fig, res, which, name, title):
    """A panel per shift direction; per engine speed (a discrete colour) the band over its
    accelerations and its upper edge; the bound; the worst point below the bound's frequency
    marked with its margin."""
    f = to_unit(res.freq, "Hz")
    b = {x["name"]: x for x in res.bounds}[name]
    groups = _groups(res, getattr(res, which))
    speeds = sorted({w for _, w in groups})
    colour = {w: f"C{i % 10}" for i, w in enumerate(speeds)}
    axes = fig.subplots(1, 2, sharey=True)
    band = f <= b["below_hz"]
    for ax, d in zip(axes, ("up", "down")):
        worst = None
        for w in speeds:
            rows = groups.get((d, w))
            if not rows:
                continue
            db = np.stack([r for _, r in rows])
            ax.fill_between(f, db.min(axis=0), db.max(axis=0), color=colour[w], alpha=0.2, lw=0)
            ax.semilogx(f, db.max(axis=0), color=colour[w], lw=1.5,
                        label=f"{w} rpm (band over {len(rows)} accelerations)")
            for a, r in rows:
                if band.any() and (worst is None or np.max(r[band]) > worst[0]):
                    k = int(np.argmax(np.where(band, r, -np.inf)))
                    worst = (float(r[k]), float(f[k]), w, a)
        ax.plot([f[0], b["below_hz"]], [b["max_db"]] * 2, color="r", lw=2.4, solid_capstyle="butt",
                label=f"bound {b['max_db']:g} dB below {b['below_hz']:.3g} Hz")
        ax.axvline(b["below_hz"], color="r", lw=0.8, ls=":")
        if worst is not None:
            ax.plot([worst[1]], [worst[0]], "o", ms=9, mfc="none", mec="k", mew=1.8, zorder=5,
                    label="worst point below the bound's frequency")
            note = ax.annotate(
                f"worst {worst[0]:.1f} dB\n({worst[2]} rpm, {worst[3]:+d} rpm/s):\n"
                f"{abs(b['max_db'] - worst[0]):.1f} dB "
                f"{'inside' if worst[0] <= b['max_db'] else 'beyond'} the bound",
                (worst[1], worst[0]), textcoords="offset points", xytext=(12, -6), ha="left",
                va="top", fontsize=8,
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.6", alpha=0.95))
            note.set_in_layout(False)
        ax.set_title(f"{d}-shifting")
        ax.set_xlabel("frequency [Hz]")
        ax.set_xlim(f[0], max(b["below_hz"] * 1e3, f[0] * 10))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel(_SENS_UNIT.get(name, f"{name} [dB]"))
    axes[0].set_ylim(-80, 20)
    handles: dict = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center",
               ncol=min(len(handles), 3), fontsize=8)
    fig.suptitle(title)


def plots(res) -> list[Plot]:
    f = to_unit(res.freq, "Hz")
    bounds = {b["name"]: b for b in res.bounds}

    def sens(fig, which, name, title):
        _sensitivity_figure(fig, res, which, name, title)

    def inner(fig):
        ax = fig.add_subplot()
        b = bounds["|S_h|"]
        for v, row in zip(res.valves, res.s_h):
            if np.all(np.isfinite(row)):
                ax.semilogx(f, 20 * np.log10(row), label=f"valve {v.name}")
        ax.plot([f[0], b["below_hz"]], [b["max_db"]] * 2, color="r", lw=2.2,
                label=f"bound {b['max_db']:g} dB")
        ax.axvline(b["below_hz"], color="r", lw=0.8, ls=":")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|S_h| [dB]")
        ax.set_ylim(-80, 20)
        ax.set_title("Pressure-loop sensitivity S_h (eq. 2.35)")
        ax.legend(fontsize=8)

    return [Plot("|S_h| against frequency with the bound", "control-sh", inner),
            Plot("|S_v| against frequency for every operating point (cf. fig. 2.19/2.20)",
                 "control-sv", lambda fig: sens(fig, "s_v", "|S_v|", "Speed-loop sensitivity S_v "
                                                "(eq. 2.36)"), size=(11, 5.5)),
            Plot("|S_d| against frequency for every operating point (cf. fig. 2.19/2.20)",
                 "control-sd", lambda fig: sens(fig, "s_d", "|S_d|", "Disturbance sensitivity "
                                                "S_d = G_d S_v (eq. 2.37)"), size=(11, 5.5))]


register(ControlResult, tables=tables, plots=plots)
