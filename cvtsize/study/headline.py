"""The headline results of a design: what a study tabulates and a sizing may minimize.

Each is keyed as the stages' JSON results are (``stage.field`` with the unit's JSON suffix,
report/jsonout.py) and read from the typed stage results of one run; a result the run did
not produce (no hydraulics section, a static study's simulation) is NaN.

HEADLINE   key → Headline(stage, unit, what, read(result) → SI float)
headline(run)          → {key: value in its display unit (NaN when undefined)}
from_batch(res)        → the same from the batch engine's BatchResult, for all its designs
keys(stages)           the keys a study of ``stages`` ("static" | "all") produces
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..records import dataclass

#: the stages a static study runs (the rest, control and simulation, run with ``stages: all``)
DYNAMIC_STAGES = ("control", "simulation")


@dataclass(frozen=True)
class Headline:
    stage: str
    unit: str            # display unit (units.py)
    what: str
    read: Callable | None     # the stage's typed result → SI value (None: from ``check``)
    check: str = ""           # a check whose value (in ``unit``) is the result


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
        "hydraulics", "bar", "the line's own pressure: fixed, or a regulated line's highest "
        "(every judged need, holding and shifting, + its margin) — what hydraulics.line_pressure "
        "compares with the ratings", None, check="hydraulics.line_pressure"),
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
    checks = {c.id: c for c in run.checks}
    out = {}
    for key in keys(stages):
        h = HEADLINE[key]
        if h.check:
            c = checks.get(h.check)
            out[key] = float(c.value) if c is not None and c.value is not None else math.nan
            continue
        r = results.get(h.stage)
        try:
            x = float(h.read(r)) if r is not None else math.nan
        except (AttributeError, TypeError, ValueError):   # a stage that did not run its sizing
            x = math.nan
        out[key] = float(to_unit(x, h.unit)) if math.isfinite(x) else math.nan
    return out



def _cases(res, pattern: str, reduce):
    """A reduction over the per-case results ``pattern % i`` of a BatchResult (NaN if none)."""
    cols = [res.results[k] for k in (pattern % i for i in range(64)) if k in res.results]
    if not cols:
        return np.full(res.n, math.nan)
    import warnings

    with warnings.catch_warnings():       # a refused design: every case NaN, the result NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return reduce(np.stack(cols), axis=0)


#: how each static headline reads the batch engine's results (JSON-keyed, display units)
_BATCH = {
    "kinematics.coverage_available": lambda b: b.results["kinematics.coverage_available"],
    "kinematics.coverage_margin_pct": lambda b: b.results["kinematics.coverage_margin_pct"],
    "clamping.safety_min": lambda b: b.results["clamping.safety_min"],
    "clamping.pressure_max_bar": lambda b: b.results["clamping.pressure_max_bar"],
    "clamping.piston_area_primary_cm2":
        lambda b: b.results["clamping.actuators[0].piston_area_cm2"],
    "clamping.piston_area_secondary_cm2":
        lambda b: b.results["clamping.actuators[1].piston_area_cm2"],
    "hydraulics.actuation_power_max": lambda b: _cases(b, "hydraulics.cases[%d].power_max",
                                                       np.nanmax),
    "hydraulics.saving_min": lambda b: _cases(b, "hydraulics.cases[%d].saving_min", np.nanmin),
    "hydraulics.displacement_cm3": lambda b: b.results["hydraulics.displacement_cm3"],
    "hydraulics.line_pressure_max_bar": lambda b: b.checks["hydraulics.line_pressure"].value,
    "hydraulics.axial_speed_peak_mm_s": lambda b: b.results["hydraulics.axial_speed_peak_mm_s"],
}


def from_batch(res) -> tuple[dict, dict]:
    """({key: [N] values in its display unit}, {key: unit}) of every static headline from a
    BatchResult (NaN where the design was refused or the spec has no such stage)."""
    out = {}
    for key in keys("static"):
        try:
            out[key] = np.asarray(_BATCH[key](res), dtype=float).reshape(res.n)
        except KeyError:           # the spec has no such stage (no hydraulics section)
            out[key] = np.full(res.n, math.nan)
    return out, {k: HEADLINE[k].unit for k in out}
