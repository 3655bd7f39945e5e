"""Presenter of the simulation stage's result: its setup, the drive cycle's metrics, the
verdict's runs (the envelope set on the nominal plant, each uncertainty corner's worst), the
drive cycle's time series as CSV, and two figures: the whole cycle (engine speed; ratio with
UD/OD; generator speed with the tolerance band; pulley and line pressures with their limits;
safety factors with the required, the commanded floor and the physical line) and the envelope
runs (simulation_envelope.py).  Drawing is decimated to a min/max envelope per pixel column;
the metrics and the CSV are not.
"""
from __future__ import annotations

import numpy as np

from ...stages.simulation import SimulationResult
from . import register
from ...units import fmt as fmt_unit
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt, shown
from .simulation_envelope import envelope_plot, pressure_limits, safety_limits

# CSV columns: (channel, header, display unit)
CSV = (("time_s", "time_s", "s"), ("engine_speed", "engine_speed_rpm", "rpm"),
       ("engine_acceleration", "engine_acceleration_rpm_s", "rpm/s"), ("ratio", "ratio", "-"),
       ("generator_speed", "generator_speed_rpm", "rpm"), ("deviation", "deviation_pct", "%"),
       ("force_primary", "force_primary_kn", "kN"), ("force_secondary", "force_secondary_kn", "kN"),
       ("pressure_primary", "pressure_primary_bar", "bar"),
       ("pressure_secondary", "pressure_secondary_bar", "bar"),
       ("line_pressure", "line_pressure_bar", "bar"), ("safety_primary", "safety_primary", "-"),
       ("safety_secondary", "safety_secondary", "-"), ("arrangement", "arrangement", "-"),
       ("power", "actuation_power_w", "W"), ("pump_flow", "pump_flow_l_min", "L/min"),
       ("acceleration_sensed", "acceleration_sensed_rpm_s", "rpm/s"),
       ("command_primary", "command_primary_kn", "kN"),
       ("command_secondary", "command_secondary_kn", "kN"),
       ("load_power", "load_power_kw", "kW"), ("flags", "flags", "-"))
ARRANGEMENTS = ("up", "down", "up, floored", "down, floored")


def _setup_table(res) -> Table:
    return Table("Drive-cycle simulation: what ran", ["item", "value", "unit"], [
        ["cycle", res.cycle, ""],
        ["simulated", f"{fmt(res.duration, 1)}", "s"],
        ["fixed step", shown(res.step, "ms", 4), "ms"],
        ["valve delay", f"{res.delay_steps} steps", ""],
        ["time series spacing", shown(res.output_interval, "ms", 1), "ms"],
        ["valve point", res.valve, ""],
        ["load", (f"{shown(res.load_power, 'kW', 2)} kW ({res.load_case})"
                  if np.isfinite(res.load_power) else "from the cycle (load_power_kw)"), ""],
        ["shift-force feedforward", "A.1's F_Δ,d" if res.feedforward else "off", ""],
        ["engine acceleration the controller reads",
         "the cycle's exact ω̇_e" if res.acceleration_sensor == "ideal"
         else "its sensor's: the sampled speed, delayed, differenced, filtered", ""],
        ["where the shift model does not hold", res.shift_fallback or "– (it holds throughout)",
         ""],
        ["uncertainty set", "; ".join(res.uncertainty) or "– (the nominal plant only)", ""],
    ], note="Assumptions: " + "; ".join(res.assumptions) + ".")


def _results_table(res) -> Table:
    rows = [
        ["largest generator-speed deviation", shown(res.max_deviation, "%", 3),
         f"% at {fmt(res.max_deviation_time, 1)} s"],
        ["RMS deviation", shown(res.rms_deviation, "%", 4), "%"],
        ["time outside the tolerance", f"{fmt(res.time_outside, 3)} ({shown(res.fraction_outside, '%', 3)} %)",
         f"s (±{shown(res.tolerance, '%', 1)} %)"],
        ["engine outside the served band", f"{fmt(res.time_out_of_band, 1)} ({shown(res.fraction_out_of_band, '%', 2)} %)", "s"],
        ["least s_f, primary", f"{fmt(res.safety_primary_min, 3)} at {fmt(res.safety_primary_min_time, 1)} s", "-"],
        ["least s_f, secondary", f"{fmt(res.safety_secondary_min, 3)} at {fmt(res.safety_secondary_min_time, 1)} s", "-"],
        ["time below the required s_f", fmt(res.time_below_required, 3),
         f"s (required {fmt(res.required_safety_factor, 2)}; floor commanded at "
         f"{fmt(res.floor_command, 3)})"],
        ["time slipping (s_f < 1)", fmt(res.time_slipping, 3), "s"],
        ["peak pressure primary / secondary / line",
         f"{shown(res.pressure_primary_max, 'bar', 1)} / {shown(res.pressure_secondary_max, 'bar', 1)} / "
         f"{shown(res.line_pressure_max, 'bar', 1)}", f"bar (limit {shown(res.pressure_limit, 'bar', 1)})"],
        ["time at p = 0 / at the line", f"{fmt(res.time_pressure_zero, 3)} / {fmt(res.time_pressure_line, 3)}", "s"],
        ["time flow-limited / at an end stop", f"{fmt(res.time_flow_limited, 3)} / {fmt(res.time_end_stop, 3)}", "s"],
        ["time outside the models (shift model / κ fit / either)",
         f"{fmt(res.time_model_invalid, 1)} / {fmt(res.time_kappa_out, 1)} / "
         f"{fmt(res.time_outside_models, 1)}", "s"],
        ["actuation energy over the run", shown(res.actuation_energy, "kJ", 1), "kJ"],
        ["mean actuation power / baseline / saving",
         f"{fmt(res.actuation_power_mean, 0)} / {fmt(res.baseline_power, 0)} / {fmt(res.saving_mean, 0)}", "W"],
        ["covered engine speed (every run)",
         " … ".join(shown(w, "rpm", 0) for w in res.covered_engine_speed), "rpm"],
        ["covered engine acceleration (every run)",
         f"|ω̇_e| ≤ {shown(res.covered_engine_acceleration, 'rpm/s', 0)}", "rpm/s"],
    ]
    return Table("Drive-cycle simulation: results", ["quantity", "value", "unit"], rows,
                 note="The drive cycle's run on the nominal plant; the covered range is every "
                      "run's. Metrics from every step; the time series (CSV, figure) every "
                      f"{shown(res.output_interval, 'ms', 1)} ms.")


def _runs_table(res) -> Table:
    rows = [[r.name, fmt(r.duration, 1),
             f"{shown(r.max_deviation, '%', 3)} at {fmt(r.max_deviation_time, 2)} s",
             f"{fmt(r.safety_min, 3)} ({r.safety_min_pulley}, {fmt(r.safety_min_time, 2)} s)",
             fmt(r.slip_safety_min, 3), fmt(r.time_below_required, 3),
             shown(r.pressure_max, "bar", 1),
             f"{fmt(r.time_pressure_line, 3)} / {fmt(r.time_pressure_zero, 3)} / "
             f"{fmt(r.time_flow_limited, 3)}",
             f"{shown(r.engine_speed_min, 'rpm', 0)} … {shown(r.engine_speed_max, 'rpm', 0)}",
             shown(r.engine_acceleration_max, "rpm/s", 0), fmt(r.time_outside_models, 1)]
            for r in res.runs]
    return Table("Simulation: the verdict's runs on the nominal plant",
                 ["run", "s", "largest deviation", "least s_f", "least s_f (slip)",
                  "below s_f,req [s]", "peak p [bar]", "line / zero / flow [s]",
                  "engine speed [rpm]", "|ω̇_e| [rpm/s]", "outside models [s]"], rows,
                 note="s_f against the design's μ (s_f,req) and against the plant's (slip); "
                      "limit times: a valve asking beyond the line, below 0, the pump's flow.")


def _corners_table(res) -> Table | None:
    if not res.corners:
        return None
    rows = [[c.corner, f"{shown(c.max_deviation, '%', 3)} ({c.max_deviation_run})",
             fmt(c.time_outside, 3), f"{fmt(c.safety_min, 3)} ({c.safety_min_run})",
             fmt(c.slip_safety_min, 3), fmt(c.time_below_required, 3), fmt(c.time_slipping, 3)]
            for c in res.corners]
    return Table("Simulation: the uncertainty corners (each over the envelope set)",
                 ["plant", "largest deviation (run)", "outside tol. [s]", "least s_f (run)",
                  "least s_f (slip)", "below s_f,req [s]", "slipping [s]"], rows,
                 note="Every corner of " + "; ".join(res.uncertainty) + ".")


def tables(res) -> list[Table]:
    out = [_setup_table(res), _results_table(res), _runs_table(res)]
    corners = _corners_table(res)
    return out + ([corners] if corners is not None else [])


def csv_text(res) -> str:
    """The time series as CSV, every output interval, in display units."""
    col = {c: i for i, c in enumerate(res.channels)}
    head = ",".join(h for _, h, _ in CSV)
    data = np.column_stack([to_unit(res.series[:, col[c]], u) if u not in ("-", "s")
                            else res.series[:, col[c]] for c, _, u in CSV])
    row = ",".join(["%.10g"] * data.shape[1])      # one format per row, not one per number
    return head + "\n" + "\n".join([row % tuple(r) for r in data.tolist()]) + "\n"


def files(res) -> list[tuple[str, str]]:
    return [("simulation.csv", csv_text(res))] if res.series is not None else []


def _envelope(t, y, buckets=1500):
    """Min/max per time bucket (for drawing only): a 1800 s run stays readable.  Per bucket
    its least and its largest defined sample (the first of equal ones), and where it holds an
    undefined one (NaN) also the first of those, so that the line shows the gap and still
    reaches the bucket's peaks — in time order."""
    if len(t) <= 2 * buckets:
        return t, y
    edges = np.linspace(0, len(t), buckets + 1).astype(int)
    start, size = edges[:-1], np.diff(edges)
    k = start[:, None] + np.arange(size.max())          # the buckets as rows, padded
    pad = k >= (start + size)[:, None]
    seg = y[np.minimum(k, len(y) - 1)]
    nan = np.isnan(seg) & ~pad
    i = np.argmin(np.where(pad | nan, np.inf, seg), axis=1)   # padding and NaN never win:
    j = np.argmax(np.where(pad | nan, -np.inf, seg), axis=1)  # ties go to the first
    n = np.where(nan.any(axis=1), np.argmax(nan, axis=1), -1)   # the first NaN, or none
    picks = np.sort(np.stack([i, j, n], axis=1), axis=1)
    keep = picks >= 0
    defined = (~nan & ~pad).any(axis=1)                         # an all-NaN bucket: one gap
    keep &= defined[:, None] | (picks == n[:, None])
    keep[:, 1:] &= defined[:, None] | (picks[:, 1:] != picks[:, :-1])
    at = (start[:, None] + picks)[keep]
    return t[at], y[at]


def _panel(ax, t, y, **kw):
    tt, yy = _envelope(t, y)
    ax.plot(tt, yy, lw=0.7, **kw)


def _legend(ax):
    """Legends outside the panel, on its right: nothing drawn under them."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)


def _engine(ax, res, t, S, col):
    _panel(ax, t, to_unit(S[:, col["engine_speed"]], "rpm"), color="C0", label="engine")
    for lim, name, ls in ((res.idle_speed, "idle", ":"), (res.overspeed, "over-speed", "-.")):
        ax.axhline(to_unit(lim, "rpm"), color="k", lw=0.8, ls=ls,
                   label=f"{name} {to_unit(lim, 'rpm'):.0f} rpm")
    ax.set_ylabel("engine\nspeed [rpm]")
    _legend(ax)


def _ratio(ax, res, t, S, col):
    _panel(ax, t, S[:, col["ratio"]], color="C1", label="ratio")
    for lim, name, ls in ((res.ud, "UD", ":"), (res.od, "OD", "-.")):
        ax.axhline(lim, color="k", lw=0.8, ls=ls, label=f"{name} {lim:.3f}")
    ax.set_ylabel("ratio r [-]")
    _legend(ax)


def _deviation(ax, res, t, S, col):
    dev = 100 * S[:, col["deviation"]]
    tol, top = 100 * res.tolerance, max(100 * res.max_deviation, 1e-9)
    _panel(ax, t, dev, color="C2", label=f"every {fmt_unit(res.output_interval, 'ms', '.3g')}")
    ax.axvline(res.max_deviation_time, color="C2", lw=0.8, ls="--",
               label=f"largest {100 * res.max_deviation:.3g} % at {res.max_deviation_time:.1f} s"
                     "\n(every step)")
    if top >= tol / 5:     # the band is on this scale: draw it
        ax.axhspan(-tol, tol, color="0.9", zorder=0, label=f"±{tol:g} % tolerance")
        ax.set_ylim(-1.2 * max(tol, top), 1.2 * max(tol, top))
    else:                  # a deviation far inside the band: its own scale, the band named
        ax.set_ylim(-1.3 * top, 1.3 * top)
        ax.plot([], [], " ", label=f"tolerance ±{tol:g} %:\n{tol / top:.0f}× this scale")
    ax.set_ylabel("generator speed\ndeviation [%]")
    _legend(ax)


def _pressures(ax, res, t, S, col):
    for c, lab, colr in (("pressure_primary", "primary", "C3"),
                         ("pressure_secondary", "secondary", "C4"), ("line_pressure", "line", "0.4")):
        _panel(ax, t, to_unit(S[:, col[c]], "bar"), color=colr, label=lab)
    pressure_limits(ax, res)
    ax.set_ylabel("pressure\n[bar]")
    _legend(ax)


def _safety(ax, res, t, S, col):
    for c, lab, colr in (("safety_primary", "primary", "C3"), ("safety_secondary", "secondary", "C4")):
        _panel(ax, t, np.minimum(S[:, col[c]], 10), color=colr, label=lab)
    safety_limits(ax, res)
    ax.set_ylabel("safety\nfactor [-]")
    ax.set_xlabel("time [s]")
    _legend(ax)


def plots(res) -> list[Plot]:
    if res.series is None or not len(res.series):
        return []
    col = {c: i for i, c in enumerate(res.channels)}
    S = res.series
    t = S[:, col["time_s"]]

    def draw(fig):
        axes = fig.subplots(5, 1, sharex=True)
        for ax, panel in zip(axes, (_engine, _ratio, _deviation, _pressures, _safety)):
            panel(ax, res, t, S, col)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlim(t[0], t[-1])
        fig.suptitle(f"Closed loop over {res.cycle.split(',')[0]} "
                     f"(step {fmt_unit(res.step, 'ms', '.3g')})")

    return [Plot("The drive cycle through the closed loop: engine, ratio, generator speed, "
                 "pressures, safety factors", "simulation-cycle", draw, size=(11, 10))] + \
        envelope_plot(res)


register(SimulationResult, tables=tables, plots=plots, files=files)
