"""Stage — simulation (layout pto, with a ``simulation`` section): the design through a cycle.

The CS-PTO closed loop in the time domain over the WHTC (bundled, UN GTR No. 4) or a measured
cycle: the control stage's shift model and κ model (the same code, compiled), the clamping
stage's strategy with its arrangement switch and floors, each pulley's valve with its exact
delay, the designed (or as-built) PI controllers with anti-windup, the chamber pressure
within 0 … the line, the shift rate within what the pump delivers, the ratio within UD … OD.
ω_g follows eq. 2.1 (no slip); where the forces give s_f < 1 the run records slip.  The
kernel is cvtsize/sim/kernel.py (one per shift model, from its time-domain form);
docs/models.md §11 states the model and its assumptions.

Checks: simulation.tolerance (generator speed within load.tolerance), simulation.safety
(s_f ≥ the required factor on both pulleys), simulation.no_slip (s_f ≥ 1: physics);
warnings: simulation.saturation.{pressure_zero, pressure_line, flow, end_stop},
simulation.served_band, simulation.model_validity.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from ..results import NOJSON, StageOutput, StageResult, make_check, quantity
from ..units import fmt
from .clamping import ClampingResult
from .control import ControlResult, speed_loop
from .geometry import GeometryResult
from .hydraulics import HydraulicsResult
from .kinematics import KinematicsResult

NAME = "simulation"
TITLE = "Drive-cycle simulation: the closed loop in the time domain"


def applies(spec) -> bool:
    return getattr(spec, "simulation", None) is not None


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult
    clamping: ClampingResult
    control: ControlResult
    hydraulics: Optional[HydraulicsResult] = None


@dataclass
class SimulationResult(StageResult):
    cycle: str
    valve: str
    load_case: str
    feedforward: bool
    assumptions: list[str]
    delay_steps: int                                       # the valve delay in whole steps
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
    time_below_required: float = quantity("s", "a pulley below the required safety factor")
    time_slipping: float = quantity("s", "a pulley below s_f = 1, or no κ equilibrium")
    pressure_primary_max: float = quantity("bar")
    pressure_secondary_max: float = quantity("bar")
    line_pressure_max: float = quantity("bar")
    time_pressure_zero: float = quantity("s", "a valve asking for p < 0 (the chamber at 0)")
    time_pressure_line: float = quantity("s", "a valve asking for more than the line gives")
    time_flow_limited: float = quantity("s", "the shift rate limited by the pump's flow")
    time_end_stop: float = quantity("s", "the ratio at UD or OD")
    time_model_invalid: float = quantity("s", "the shift model not physical (σ ≤ 0): ratio held")
    time_kappa_out: float = quantity("s", "κ outside the range its model was fitted on")
    actuation_energy: float = quantity("kJ", "∫ p_line Q_pump / η_pump dt")
    actuation_power_mean: float = quantity("W")
    baseline_power: float = quantity("W", "the constant-flow system compared against")
    saving_mean: float = quantity("W", "baseline − mean actuation power over the cycle")
    series: np.ndarray = field(default=None, metadata=NOJSON)   # sim.records.CHANNELS columns
    channels: tuple = field(default=(), metadata=NOJSON)


def load_cycle(sim, engine, base: Path):
    """The cycle the section names: the bundled WHTC, denormalized with the spec's engine
    speeds (UN GTR No. 4), or a CSV relative to the spec.  Raises SpecErrors for a bad file."""
    from ..spec.cycle import Cycle, read_cycle, whtc, whtc_engine_speed

    if sim.cycle == "whtc":
        t, norm = whtc()
        w = sim.whtc
        n = whtc_engine_speed(norm, engine.speeds.idle, w.low_speed, w.preferred_speed,
                              w.high_speed)
        return Cycle("WHTC (UN GTR No. 4), denormalized with idle "
                     f"{fmt(engine.speeds.idle, 'rpm', '.0f')}, n_lo {fmt(w.low_speed, 'rpm', '.0f')}, "
                     f"n_pref {fmt(w.preferred_speed, 'rpm', '.0f')}, n_hi {fmt(w.high_speed, 'rpm', '.0f')}",
                     t, n)
    path = Path(sim.cycle)
    return read_cycle(path if path.is_absolute() else base / path)


def _assumptions(sim, setup, cycle) -> list[str]:
    out = ["the cycle's samples are joined by a monotone cubic (PCHIP); ω̇_e is its derivative",
           f"the valve delay is exactly {setup.params.loops.delay_n:.0f} steps of "
           f"{fmt(setup.step, 'ms', '.4g')} (a delay line, no Padé)",
           "the arrangement changes with the sign of the engine acceleration beyond "
           f"±{fmt(sim.shift_deadband, 'rpm/s', '.3g')} (up-shift / hold below, down-shift above)",
           "where the shift model is not physical (σ ≤ 0) the ratio is held (ṙ = 0)",
           "the shift rate is limited by the pump's net flow into the filling piston"]
    if cycle.load_power is None:
        out.append(f"the load is constant: {fmt(setup.load_power, 'kW', '.3g')} at the generator "
                   f"shaft ({setup.load_case})")
    if not sim.feedforward:
        out.append("no shift-force feedforward: F_σ is the steady value at the start + the PI")
    return out


def _result(sim, spec, setup, cycle, o, hyd) -> SimulationResult:
    from ..sim.records import CHANNELS

    m, T, t0 = o.metrics, o.duration, o.time[0]
    n = max(m["n_steps"], 1)
    nan = float("nan")
    base = hyd.baseline_power if hyd is not None else nan
    mean = m["energy"] / T if hyd is not None else nan
    return SimulationResult(
        cycle=cycle.source, valve=setup.valve_name, load_case=setup.load_case,
        feedforward=sim.feedforward, assumptions=_assumptions(sim, setup, cycle),
        delay_steps=setup.params.loops.delay_n, step=setup.step, duration=T,
        output_interval=setup.step * max(1, round(sim.output_interval / setup.step)),
        load_power=setup.load_power if cycle.load_power is None else nan,
        load_speed=spec.load.speed, ud=setup.params.variator.ud, od=setup.params.variator.od,
        idle_speed=spec.engine.speeds.idle, overspeed=spec.engine.speeds.overspeed,
        max_deviation=m["max_dev"], max_deviation_time=m["t_max_dev"] + t0,
        rms_deviation=math.sqrt(m["sum_dev2"] / n), tolerance=spec.load.tolerance,
        time_outside=m["t_outside"], fraction_outside=m["t_outside"] / T,
        time_out_of_band=m["t_out_band"], fraction_out_of_band=m["t_out_band"] / T,
        safety_primary_min=m["sf_p_min"], safety_primary_min_time=m["t_sf_p_min"] + t0,
        safety_secondary_min=m["sf_s_min"], safety_secondary_min_time=m["t_sf_s_min"] + t0,
        required_safety_factor=spec.clamping.required_safety_factor,
        time_below_required=m["t_below_req"], time_slipping=m["t_slip"],
        pressure_primary_max=m["p_p_max"], pressure_secondary_max=m["p_s_max"],
        line_pressure_max=m["line_max"] if hyd is not None else nan,
        time_pressure_zero=m["t_p_zero"], time_pressure_line=m["t_p_line"],
        time_flow_limited=m["t_flow"], time_end_stop=m["t_stop"],
        time_model_invalid=m["t_invalid"], time_kappa_out=m["t_kappa_out"],
        actuation_energy=m["energy"] if hyd is not None else nan,
        actuation_power_mean=mean, baseline_power=base, saving_mean=base - mean,
        series=o.series, channels=CHANNELS)


def _secs(t: float) -> str:
    """A duration for a message: 0.1 s resolution from 1 s on, three digits below."""
    return fmt(t, "s", ".1f" if abs(t) >= 1 else ".3g")


def _warning(cid, time, total, path, what):
    return make_check(f"simulation.{cid}", NAME, passed=time <= 0, value=time, limit=0.0,
                      unit="s", severity="warning", spec_path=path,
                      message=(f"no time {what}" if time <= 0 else
                               f"{_secs(time)} ({fmt(time / total, '%', '.1f')} of the run) "
                               f"{what}"))


def _checks(spec, res: SimulationResult) -> list:
    sim, T = spec.simulation, res.duration
    least = min(res.safety_primary_min, res.safety_secondary_min)
    side = "primary" if res.safety_primary_min <= res.safety_secondary_min else "secondary"
    when = res.safety_primary_min_time if side == "primary" else res.safety_secondary_min_time
    return [
        make_check(
            "simulation.tolerance", NAME, passed=res.time_outside <= sim.allowed_time_outside,
            value=res.time_outside, limit=sim.allowed_time_outside, unit="s",
            spec_path="load.tolerance",
            message=f"generator speed: largest deviation {fmt(res.max_deviation, '%', '.3g')} at "
                    f"{fmt(res.max_deviation_time, 's', '.1f')} (RMS {fmt(res.rms_deviation, '%', '.2g')}); "
                    f"{_secs(res.time_outside)} outside ±{fmt(res.tolerance, '%', '.3g')} "
                    f"({fmt(res.fraction_outside, '%', '.2g')} of the run; allowed "
                    f"{fmt(sim.allowed_time_outside, 's', '.3g')})"),
        make_check(
            "simulation.no_slip", NAME, passed=res.time_slipping <= 0, value=res.time_slipping,
            limit=0.0, unit="s", spec_path="clamping.required_safety_factor",
            message=("both pulleys hold the torque (s_f ≥ 1) at every step" if res.time_slipping <= 0
                     else f"a pulley slips (s_f < 1 or no κ equilibrium) for "
                          f"{_secs(res.time_slipping)}")),
        make_check(
            "simulation.safety", NAME, passed=least >= res.required_safety_factor * (1 - 1e-3),
            value=least, limit=res.required_safety_factor, unit="-",
            spec_path="clamping.required_safety_factor",
            message=f"least safety factor {least:.4g} ({side} pulley, at {fmt(when, 's', '.1f')}); "
                    f"{_secs(res.time_below_required)} below the required "
                    f"{res.required_safety_factor:g} by more than the 0.1 % a pressure loop "
                    "tracks a held force to"),
        _warning("saturation.pressure_zero", res.time_pressure_zero, T, "actuation",
                 "with a valve asking for a negative chamber pressure (held at 0)"),
        _warning("saturation.pressure_line", res.time_pressure_line, T,
                 "hydraulics.line_pressure", "with a valve asking for more than the line gives"),
        _warning("saturation.flow", res.time_flow_limited, T, "hydraulics.pump.displacement",
                 "with the shift rate limited by the pump's flow"),
        _warning("saturation.end_stop", res.time_end_stop, T, "variator", "at a ratio end stop"),
        _warning("served_band", res.time_out_of_band, T, "engine.speeds",
                 "with the engine outside idle … long-term over-speed"),
        _warning("model_validity", res.time_model_invalid + res.time_kappa_out, T,
                 "clamping.kappa_model",
                 f"outside the models' range (σ ≤ 0, ratio held: {_secs(res.time_model_invalid)}; "
                 "κ outside its fitted range, the model extrapolated: "
                 f"{_secs(res.time_kappa_out)})"),
    ]


def prepare(spec, needs: Needs):
    """The cycle-independent part of a run (sim.run.Setup): models, tables, controllers.  One
    Setup runs any number of cycles (the batch benchmark, the tests' own cycles)."""
    from ..sim import run as sim_run

    loop, _, kmodel = speed_loop(spec, needs.kinematics, needs.geometry.solved)
    return sim_run.setup(spec, needs, loop, kmodel)


@dataclass
class SimulationNotRun(StageResult):
    """The simulation was not run: why (the controllers it would simulate do not exist)."""
    reason: str


def _controllers_missing(ctl) -> str:
    for loop in (ctl.inner, ctl.outer):
        if not (np.isfinite(loop.gain) and loop.gain > 0):
            return (f"the {loop.loop} loop has no gain to simulate ({loop.reason or 'not designed'})")
    return ""


def _defined(o) -> bool:
    """Every metric and the time series finite where they must be (a run that turned
    undefined — a division by zero on the way — must not read as a pass)."""
    keys = ("max_dev", "sum_dev2", "sf_p_min", "sf_s_min", "energy")
    return all(np.isfinite(o.metrics[k]) for k in keys) and bool(
        np.all(np.isfinite(o.series[:, 1:6])))


def _bounded_run(sim, setup, cycle):
    """The run must have at least two steps and at most MAX_SIM_STEPS (the spec's own step is
    checked on reading; the automatic one, from the loops' dynamics, only here)."""
    from ..sim.build import span
    from ..spec.consistency import MAX_SIM_STEPS
    from ..spec.errors import SpecProblem

    t0, t1 = span(cycle, sim.start, sim.duration)
    if t1 - t0 < 2 * setup.step:
        raise SpecProblem(("simulation", "start"), (
            f"starts at {sim.start:g} s into a cycle of {cycle.time[-1] - cycle.time[0]:g} s: "
            "nothing left to simulate"))
    n = (t1 - t0) / setup.step
    if n > MAX_SIM_STEPS:
        where = ("simulation", "step") if sim.step is not None else ("simulation",)
        raise SpecProblem(where, (
            f"{t1 - t0:g} s at a step of {setup.step:.3g} s is {n:.3g} steps (limit "
            f"{MAX_SIM_STEPS:g}): a longer step or a shorter duration"))


def run(loaded, needs: Needs) -> StageOutput:
    from ..sim import run as sim_run

    spec = loaded.spec
    sim = spec.simulation
    missing = _controllers_missing(needs.control)
    if missing:
        return StageOutput(NAME, TITLE, SimulationNotRun(missing), [make_check(
            "simulation.controllers", NAME, passed=False, value=None, limit=None, unit="-",
            spec_path="control", message=f"not simulated: {missing}")])
    cycle = load_cycle(sim, spec.engine, Path(loaded.path).parent)
    setup = prepare(spec, needs)
    _bounded_run(sim, setup, cycle)
    o = sim_run.run(setup, cycle, sim.start, sim.duration, sim.output_interval)
    res = _result(sim, spec, setup, cycle, o, needs.hydraulics)
    checks = _checks(spec, res)
    if not _defined(o):
        checks.insert(0, make_check(
            "simulation.defined", NAME, passed=False, value=None, limit=None, unit="-",
            spec_path="simulation", message="the run became undefined (a division by zero or "
            "an overflow on the way: NaN or infinite values): its other checks mean nothing"))
    return StageOutput(NAME, TITLE, res, checks)
