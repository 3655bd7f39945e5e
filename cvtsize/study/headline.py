"""The headline results of a design: what a study tabulates and a sizing may minimize.

Each is keyed as the stages' JSON results are (``stage.field`` with the unit's JSON suffix,
report/jsonout.py) and read from the typed stage results of one run; a result the run did
not produce (no hydraulics section, a static study's simulation) is NaN.

HEADLINE   key → Headline(stage, unit, what, read(result) → SI float)
headline(run)          → {key: value in its display unit (NaN when undefined)}
keys(stages)           the keys a study of ``stages`` ("static" | "all") produces
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

#: the stages a static study runs (the rest, control and simulation, run with ``stages: all``)
DYNAMIC_STAGES = ("control", "simulation")


@dataclass(frozen=True)
class Headline:
    stage: str
    unit: str            # display unit (units.py)
    what: str
    read: Callable       # the stage's typed result → SI value


def _max(xs):
    xs = [float(x) for x in xs if x is not None and math.isfinite(float(x))]
    return max(xs) if xs else math.nan


def _min(xs):
    xs = [float(x) for x in xs if x is not None and math.isfinite(float(x))]
    return min(xs) if xs else math.nan


def _arrangements(r):
    return [a for c in r.cases for a in c.arrangements]


def _area(side):
    return lambda r: next((a.piston_area for a in r.actuators if a.side == side), math.nan)


HEADLINE: dict[str, Headline] = {
    "kinematics.coverage_available": Headline(
        "kinematics", "-", "ratio coverage OD/UD the variator offers",
        lambda r: r.coverage_available),
    "kinematics.coverage_margin_pct": Headline(
        "kinematics", "%", "available / required coverage − 1", lambda r: r.coverage_margin),
    "clamping.safety_min": Headline(
        "clamping", "-", "least safety factor s_f over every load case and arrangement",
        lambda r: _min(a.safety_min for a in _arrangements(r))),
    "clamping.pressure_max_bar": Headline(
        "clamping", "bar", "highest pulley pressure over every load case and arrangement",
        lambda r: _max(a.pressure_max for a in _arrangements(r))),
    "clamping.piston_area_primary_cm2": Headline(
        "clamping", "cm^2", "primary piston area", _area("primary")),
    "clamping.piston_area_secondary_cm2": Headline(
        "clamping", "cm^2", "secondary piston area", _area("secondary")),
    "hydraulics.actuation_power_max": Headline(
        "hydraulics", "W", "largest actuation power P = p_line Q_pump / η_pump over the load "
        "cases and the served band", lambda r: _max(c.power_max for c in r.cases)),
    "hydraulics.saving_min": Headline(
        "hydraulics", "W", "least saving against the baseline system",
        lambda r: _min(c.saving_min for c in r.cases)),
    "hydraulics.displacement_cm3": Headline(
        "hydraulics", "cm^3", "pump displacement per revolution", lambda r: r.displacement),
    "hydraulics.line_pressure_max_bar": Headline(
        "hydraulics", "bar", "highest line pressure over the load cases",
        lambda r: _max(float(x) for c in r.cases for x in c.line_pressure)),
    "hydraulics.axial_speed_peak_mm_s": Headline(
        "hydraulics", "mm/s", "largest axial sheave speed", lambda r: r.axial_speed_peak),
    "simulation.actuation_energy_kj": Headline(
        "simulation", "kJ", "actuation energy over the drive cycle (WHTC)",
        lambda r: r.actuation_energy),
    "simulation.actuation_power_mean": Headline(
        "simulation", "W", "mean actuation power over the drive cycle",
        lambda r: r.actuation_power_mean),
    "simulation.safety_min": Headline(
        "simulation", "-", "least safety factor over the drive cycle",
        lambda r: _min([r.safety_primary_min, r.safety_secondary_min])),
    "simulation.max_deviation_pct": Headline(
        "simulation", "%", "largest generator-speed deviation over the drive cycle",
        lambda r: r.max_deviation),
}


def keys(stages: str = "static") -> list[str]:
    """The headline keys a study of ``stages`` can produce, in table order."""
    return [k for k, h in HEADLINE.items() if stages == "all" or h.stage not in DYNAMIC_STAGES]


def headline(run, stages: str = "static") -> dict[str, float]:
    """Every headline result of ``run`` (a RunResult) in its display unit; NaN when the run
    has no such stage or the value is undefined."""
    from ..units import to_unit

    results = {s.name: s.result for s in run.stages}
    out = {}
    for key in keys(stages):
        h = HEADLINE[key]
        r = results.get(h.stage)
        try:
            x = float(h.read(r)) if r is not None else math.nan
        except (AttributeError, TypeError, ValueError):   # a stage that did not run its sizing
            x = math.nan
        out[key] = float(to_unit(x, h.unit)) if math.isfinite(x) else math.nan
    return out
