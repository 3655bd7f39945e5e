"""Stage — simulation (layout pto, with a ``simulation`` section): the design in the time
domain, over the drive cycle and over the envelope, on the design's plant and on plants that
are not its model.

The CS-PTO closed loop (docs/models.md §11): the control stage's shift model and κ model (the
same code, compiled), the clamping stage's strategy with its arrangement switch and floors,
each pulley's valve with its exact delay, the designed (or as-built) PI controllers with
anti-windup, the chamber pressure within 0 … the line, the shift rate within what the pump
delivers, the ratio within UD … OD; the controller reads the engine acceleration through its
sensor (a filtered derivative of the sampled speed); where the shift model does not hold, the
fallback the spec chooses stands in (flagged).  The kernel is cvtsize/sim/kernel.py.

The verdict's runs: the drive cycle (the WHTC, bundled, or a CSV) on the nominal plant; the
envelope set (envelope.py: the served band up and down at the acceleration envelope for every
load case, a slow ramp, load steps) on the nominal plant, and its band runs and load steps on
every corner of ``simulation.uncertainty`` (corners.py) — all independent, on every core
(sim/run.py batch), numba loading on a thread while the Setup is built.
A saturation that happened is run again without its limit, to measure its effect.

Modules: runs (the verdict's runs: the cycle, the Setup, the plan, the batch), envelope (the
envelope set), corners (the plants), result (SimulationResult), checks (the checks, checks.py's
docstring lists them).  This module is what the pipeline reads of the stage (its name, needs,
``applies`` and ``run``); the others are imported when it runs, so that a spec without a
``simulation`` section does not import them (the names of ``__all__`` that they define
resolve on first use).
"""
from __future__ import annotations

import math
from typing import Optional

from ...records import dataclass
from ...results import StageOutput, StageResult, make_check
from ..clamping import ClampingResult
from ..control import ControlResult
from ..geometry import GeometryResult
from ..hydraulics import HydraulicsResult
from ..kinematics import KinematicsResult

NAME = "simulation"
TITLE = "Drive-cycle and envelope simulation: the closed loop in the time domain"
__all__ = ["NAME", "TITLE", "Needs", "SimulationResult", "SimulationNotRun", "applies",
           "load_cycle", "plan", "prepare", "run", "verdict"]

#: the names of ``__all__`` that live in the other modules, imported on first use (PEP 562)
_LAZY = {"SimulationResult": "result", "load_cycle": "runs", "plan": "runs",
         "prepare": "runs", "verdict": "runs"}


def __getattr__(name: str):
    import importlib

    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)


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
class SimulationNotRun(StageResult):
    """The simulation was not run: why (the controllers it would simulate do not exist)."""
    reason: str


def _controllers_missing(ctl) -> str:
    for loop in (ctl.inner, ctl.outer):
        if not (math.isfinite(loop.gain) and loop.gain > 0):
            return (f"the {loop.loop} loop has no gain to simulate ({loop.reason or 'not designed'})")
    return ""


def run(loaded, needs: Needs) -> StageOutput:
    missing = _controllers_missing(needs.control)
    if missing:
        return StageOutput(NAME, TITLE, SimulationNotRun(missing), [make_check(
            "simulation.controllers", NAME, passed=False, value=None, limit=None, unit="-",
            spec_path="control", message=f"not simulated: {missing}")])
    from .checks import checks
    from .runs import verdict

    res, effects = verdict(loaded, needs)
    return StageOutput(NAME, TITLE, res, checks(loaded.spec, res, effects))
