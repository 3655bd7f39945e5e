"""The simulation stage's typed result: the drive cycle's run in detail (its metrics, its time
series), a summary of every run of the verdict (the envelope set, each uncertainty corner),
and what the verdict covered.

Classes
-------
RunSummary        one run: its metrics (SI), which run and plant
CornerSummary     one plant of the uncertainty set: its worst run by each measure
SimulationResult  the stage's result (JSON: the cycle's metrics, ``runs``, ``corners``,
                  ``covered_engine_speed``, ``covered_engine_acceleration``)

Functions
---------
summary(name, kind, corner, outcome, slip_scale) → RunSummary
corner_summary(label, runs)                      → CornerSummary
covered(runs)                                    → ([min, max] ω_e, max |ω̇_e|)
assumptions(spec, setup, cycle)                  → what the runs assume, as listed
build(spec, setup, cycle, runs, needs)           → SimulationResult
"""
from __future__ import annotations

import math
from dataclasses import field

import numpy as np

from ...records import dataclass
from ...results import NOJSON, StageResult, quantity
from ...units import fmt, num


@dataclass
class RunSummary:
    """One run of the verdict (SI).  ``safety_min`` is against the design's μ (what the
    controller clamps for, judged against s_f,req); ``slip_safety_min`` the plant's (slip)."""
    name: str
    kind: str                                  # cycle, band, slow, steps
    corner: str                                # "nominal" or the corner's label
    duration: float = quantity("s")
    max_deviation: float = quantity("%", "largest |ω_g/ω_g,ref − 1|")
    max_deviation_time: float = quantity("s")
    time_outside: float = quantity("s", "outside load.tolerance")
    safety_min: float = quantity("-", "least s_f (the design's μ)")
    safety_min_pulley: str
    safety_min_time: float = quantity("s")
    slip_safety_min: float = quantity("-", "least s_f with the plant's μ")
    time_below_required: float = quantity("s")
    time_slipping: float = quantity("s")
    pressure_max: float = quantity("bar", "highest chamber pressure")
    line_pressure_max: float = quantity("bar")
    time_pressure_zero: float = quantity("s")
    time_pressure_line: float = quantity("s")
    time_flow_limited: float = quantity("s")
    time_end_stop: float = quantity("s")
    time_out_of_band: float = quantity("s")
    time_outside_models: float = quantity("s", "either model outside its range (their union)")
    time_shift_model_out: float = quantity("s", "the shift model outside its validity: its "
                                                "fallback ran")
    time_kappa_out: float = quantity("s", "κ outside its fitted range")
    engine_speed_min: float = quantity("rpm")
    engine_speed_max: float = quantity("rpm")
    engine_acceleration_max: float = quantity("rpm/s", "largest |ω̇_e|")
    defined: bool = True


def summary(name, kind, corner, outcome, slip_scale) -> RunSummary:
    """The RunSummary of one kernel Outcome (sim/run.py)."""
    m, t0 = outcome.metrics, outcome.time[0]
    p_side = m["sf_p_min"] <= m["sf_s_min"]
    least = min(m["sf_p_min"], m["sf_s_min"])
    S = outcome.series
    keys = ("max_dev", "sum_dev2", "sf_p_min", "sf_s_min", "energy")
    defined = all(np.isfinite(m[k]) for k in keys) and bool(np.all(np.isfinite(S[:, 1:6])))
    w_lo, w_hi, dw = outcome.engine
    return RunSummary(
        name, kind, corner, outcome.duration, m["max_dev"], m["t_max_dev"] + t0,
        m["t_outside"], least, "primary" if p_side else "secondary",
        (m["t_sf_p_min"] if p_side else m["t_sf_s_min"]) + t0, least * slip_scale,
        m["t_below_req"], m["t_slip"], max(m["p_p_max"], m["p_s_max"]), m["line_max"],
        m["t_p_zero"], m["t_p_line"], m["t_flow"], m["t_stop"], m["t_out_band"],
        m["t_models_out"], m["t_invalid"], m["t_kappa_out"], w_lo, w_hi, dw, defined)


@dataclass
class CornerSummary:
    """One plant of the uncertainty set over its runs: each measure's worst and the run."""
    corner: str
    max_deviation: float = quantity("%")
    max_deviation_run: str
    time_outside: float = quantity("s")
    safety_min: float = quantity("-")
    safety_min_run: str
    slip_safety_min: float = quantity("-")
    time_below_required: float = quantity("s")
    time_slipping: float = quantity("s")


def corner_summary(label, runs) -> CornerSummary:
    dev = max(runs, key=lambda r: r.max_deviation)
    sf = min(runs, key=lambda r: r.safety_min)
    return CornerSummary(label, dev.max_deviation, dev.name, sum(r.time_outside for r in runs),
                         sf.safety_min, sf.name, min(r.slip_safety_min for r in runs),
                         sum(r.time_below_required for r in runs),
                         sum(r.time_slipping for r in runs))


def covered(runs) -> tuple[list[float], float]:
    """What the runs covered: [least, largest] engine speed [rad/s], the largest |ω̇_e|."""
    return ([min(r.engine_speed_min for r in runs), max(r.engine_speed_max for r in runs)],
            max(r.engine_acceleration_max for r in runs))


@dataclass
class SimulationResult(StageResult):
    cycle: str
    valve: str
    load_case: str
    feedforward: bool
    assumptions: list[str]
    delay_steps: int                                       # the valve delay in whole steps
    acceleration_sensor: str                               # how the controller sees ω̇_e
    shift_fallback: str                                    # where the shift model is left
    uncertainty: list[str]                                 # the ranges, as given
    step: float = quantity("ms", "fixed integration step")
    duration: float = quantity("s")
    output_interval: float = quantity("ms", "spacing of the time series (metrics: every step)")
    load_power: float = quantity("kW", "at the generator shaft (when the cycle gives none)")
    load_speed: float = quantity("rpm", "the generator's target speed")
    ud: float = quantity("-")
    od: float = quantity("-")
    idle_speed: float = quantity("rpm", "the served band: idle …")
    overspeed: float = quantity("rpm", "… long-term over-speed")
    max_deviation: float = quantity("%", "largest |ω_g/ω_g,ref − 1|")
    max_deviation_time: float = quantity("s")
    rms_deviation: float = quantity("%")
    tolerance: float = quantity("%")
    time_outside: float = quantity("s", "generator speed outside the tolerance")
    fraction_outside: float = quantity("%")
    time_out_of_band: float = quantity("s", "engine outside idle … long-term over-speed")
    fraction_out_of_band: float = quantity("%")
    safety_primary_min: float = quantity("-")
    safety_primary_min_time: float = quantity("s")
    safety_secondary_min: float = quantity("-")
    safety_secondary_min_time: float = quantity("s")
    required_safety_factor: float = quantity("-")
    floor_command: float = quantity("-", "the factor the speed-side floor is commanded at")
    time_below_required: float = quantity("s", "a pulley below the required safety factor")
    time_slipping: float = quantity("s", "a pulley below s_f = 1, or no κ equilibrium")
    pressure_primary_max: float = quantity("bar")
    pressure_secondary_max: float = quantity("bar")
    line_pressure_max: float = quantity("bar")
    pressure_limit: float = quantity("bar", "the chambers' highest: actuation and line")
    time_pressure_zero: float = quantity("s", "a valve asking for p < 0 (the chamber at 0)")
    time_pressure_line: float = quantity("s", "a valve asking for more than the line gives")
    time_flow_limited: float = quantity("s", "the shift rate limited by the pump's flow")
    time_end_stop: float = quantity("s", "the ratio at UD or OD")
    time_model_invalid: float = quantity("s", "the shift model outside its validity: its "
                                              "fallback ran")
    time_kappa_out: float = quantity("s", "κ outside the range its model was fitted on")
    time_outside_models: float = quantity("s", "either model outside its range (the union)")
    actuation_energy: float = quantity("kJ", "∫ p_line Q_pump / η_pump dt")
    actuation_power_mean: float = quantity("W")
    baseline_power: float = quantity("W", "the constant-flow system compared against")
    saving_mean: float = quantity("W", "baseline − mean actuation power over the cycle")
    covered_engine_speed: list = quantity("rpm", "[least, largest] over every run")
    covered_engine_acceleration: float = quantity("rpm/s", "largest |ω̇_e| over every run")
    runs: list = field(default_factory=list)               # RunSummary: the nominal plant's
    corners: list = field(default_factory=list)            # CornerSummary: each corner's
    series: np.ndarray = field(default=None, metadata=NOJSON)   # sim.records.CHANNELS columns
    channels: tuple = field(default=(), metadata=NOJSON)
    envelope_series: dict = field(default_factory=dict, metadata=NOJSON)  # run name → series
    every_run: list = field(default_factory=list, metadata=NOJSON)   # RunSummary, all plants


def assumptions(spec, setup, cycle) -> list[str]:
    """What the runs assume, as the report lists it."""
    sim = spec.simulation
    p = setup.params
    out = ["the cycle's samples are joined by straight lines: ω̇_e is each segment's slope, "
           "with no overshoot at a corner",
           f"the valve delay is exactly {p.loops.delay_n:.0f} steps of "
           f"{fmt(setup.step, 'ms', '.4g')} (a delay line, no Padé)"]
    if sim.step is not None and abs(setup.step - sim.step) > 1e-12 * sim.step:
        out.append(f"the step {fmt(sim.step, 'ms', '.4g')} asked for is rounded to "
                   f"{fmt(setup.step, 'ms', '.4g')}, a whole fraction of the "
                   f"{fmt(setup.delay, 'ms', '.4g')} valve delay")
    s = sim.acceleration_sensor
    if s.kind == "ideal":
        out.append("the controller reads the cycle's exact ω̇_e (an ideal sensor)")
    else:
        out.append(f"the controller reads ω̇_e from the engine speed sampled every step, "
                   f"{fmt(s.delay, 'ms', '.3g')} late, differenced and filtered (first order, "
                   f"{fmt(s.time_constant, 'ms', '.3g')})")
    out += ["the arrangement changes with the sign of that ω̇_e beyond "
            f"±{fmt(sim.shift_deadband, 'rpm/s', '.3g')} (up-shift / hold below, down-shift above)",
            (setup.validity or "the shift model holds over the whole ratio range"),
            "the shift rate is limited by the pump's net flow into the filling piston"]
    if sim.floor_margin > 0:
        out.append(f"the speed-side floor is commanded at s_f {p.clamping.s_cmd:.4g}, "
                   f"{fmt(sim.floor_margin, '%', '.3g')} above the required "
                   f"{p.clamping.s_req:g} (the pressure loop's lag)")
    if cycle.load_power is None:
        out.append(f"the cycle's load is constant: {fmt(setup.load_power, 'kW', '.3g')} at the "
                   f"generator shaft ({setup.load_case})")
    if not sim.feedforward:
        out.append("no shift-force feedforward: F_σ is the steady value at the start + the PI")
    return out


def _ranges(u) -> list[str]:
    """The uncertainty ranges as given, for the report."""
    if u is None:
        return []
    units = {"kappa_error": "%", "valve_gain": "dB", "valve_delay": "ms"}
    out = []
    for name in ("plant_shift_scale", "kappa_error", "valve_gain", "valve_delay",
                 "traction_coefficient"):
        rng = getattr(u, name)
        if rng is None:
            continue
        unit = units.get(name, "-")
        lo, hi = ((x if unit == "dB" else num(x, unit, ".3g")) for x in rng)
        out.append(f"{name}: [{lo:g}, {hi:g}]" if unit == "dB" else
                   f"{name}: [{lo}, {hi}]" + ("" if unit == "-" else f" {unit}"))
    return out


def _series_kept(planned, outcomes, summaries) -> dict:
    """Time series for the figures: every envelope run of the nominal plant (by name), and
    any other plant's run with the largest deviation or the least s_f (by "name @ plant")."""
    from .corners import NOMINAL

    keep = {}
    env = [i for i, p in enumerate(planned) if p.kind != "cycle"]
    for i in env:
        if planned[i].corner.label == NOMINAL:
            keep[planned[i].name] = outcomes[i].series
    others = [i for i in env if planned[i].corner.label != NOMINAL]
    if others:
        for i in {max(others, key=lambda k: summaries[k].max_deviation),
                  min(others, key=lambda k: summaries[k].safety_min)}:
            keep[f"{planned[i].name} @ {planned[i].corner.label}"] = outcomes[i].series
    return keep


def build(spec, setup, cycle, runs, needs) -> SimulationResult:
    """The result from the verdict's runs: ``runs`` = (planned, outcomes, summaries)."""
    from ...sim.records import CHANNELS
    from .corners import NOMINAL

    planned, outcomes, summaries = runs
    sim, hyd = spec.simulation, needs.hydraulics
    k = next((i for i, p in enumerate(planned) if p.kind == "cycle"), 0)
    o, first = outcomes[k], summaries[k]
    m, T = o.metrics, o.duration
    nan = float("nan")
    base = hyd.baseline_power if hyd is not None else nan
    mean = m["energy"] / T if hyd is not None else nan
    labels = list(dict.fromkeys(s.corner for s in summaries))
    span, top = covered(summaries)
    p = setup.params
    return SimulationResult(
        cycle=cycle.source if planned[k].kind == "cycle" else "(not run)",
        valve=setup.valve_name, load_case=setup.load_case, feedforward=sim.feedforward,
        assumptions=assumptions(spec, setup, cycle), delay_steps=p.loops.delay_n,
        acceleration_sensor=sim.acceleration_sensor.kind,
        shift_fallback=setup.validity, uncertainty=_ranges(sim.uncertainty),
        step=setup.step, duration=T,
        output_interval=setup.step * max(1, round(sim.output_interval / setup.step)),
        load_power=setup.load_power if cycle.load_power is None else nan,
        load_speed=spec.load.speed, ud=p.variator.ud, od=p.variator.od,
        idle_speed=spec.engine.speeds.idle, overspeed=spec.engine.speeds.overspeed,
        max_deviation=m["max_dev"], max_deviation_time=first.max_deviation_time,
        rms_deviation=math.sqrt(m["sum_dev2"] / max(m["n_steps"], 1)),
        tolerance=spec.load.tolerance, time_outside=m["t_outside"],
        fraction_outside=m["t_outside"] / T, time_out_of_band=m["t_out_band"],
        fraction_out_of_band=m["t_out_band"] / T,
        safety_primary_min=m["sf_p_min"], safety_primary_min_time=m["t_sf_p_min"] + o.time[0],
        safety_secondary_min=m["sf_s_min"],
        safety_secondary_min_time=m["t_sf_s_min"] + o.time[0],
        required_safety_factor=spec.clamping.required_safety_factor,
        floor_command=p.clamping.s_cmd, time_below_required=m["t_below_req"],
        time_slipping=m["t_slip"], pressure_primary_max=m["p_p_max"],
        pressure_secondary_max=m["p_s_max"],
        line_pressure_max=m["line_max"] if hyd is not None else nan,
        pressure_limit=p.loops.p_cap, time_pressure_zero=m["t_p_zero"],
        time_pressure_line=m["t_p_line"], time_flow_limited=m["t_flow"],
        time_end_stop=m["t_stop"], time_model_invalid=m["t_invalid"],
        time_kappa_out=m["t_kappa_out"], time_outside_models=m["t_models_out"],
        actuation_energy=m["energy"] if hyd is not None else nan,
        actuation_power_mean=mean, baseline_power=base, saving_mean=base - mean,
        covered_engine_speed=span, covered_engine_acceleration=top,
        runs=[s for s in summaries if s.corner == NOMINAL],
        corners=[corner_summary(c, [s for s in summaries if s.corner == c])
                 for c in labels if c != NOMINAL],
        series=o.series, channels=CHANNELS,
        envelope_series=_series_kept(planned, outcomes, summaries), every_run=summaries)
