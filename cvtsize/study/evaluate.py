"""The per-design evaluator: each design is the base spec with the study's values written
at their paths, validated as a spec is, run through the pipeline's stages and its checks
collected — one design after another.  It is the reference the vectorized engine
(study/batch.py) is compared with, and what runs ``stages: all`` (control and the
drive-cycle simulation, per design; the runner spreads the designs over processes).

evaluate(base, overrides, stages="static")  → Evaluation
    base       spec.LoadedSpec of the study's base spec
    overrides  {dotted spec path: array of N values in SI}
    stages     "static": every stage but control and simulation; "all": every stage

Evaluation (the shape study/batch.py returns too)
    n                      designs
    checks[id]             CheckArrays: severity, unit, stage, spec_path and per design
                           value[N], limit[N] (the check's display unit; NaN: none),
                           passed[N], waived[N], present[N] (the design has the check)
    results[key]           headline result per design (headline.py, display unit; NaN)
    units[key]             its unit
    valid[N]               the design is a valid spec; invalid[i] = (path, message) if not
    errors[i]              an internal error while running design i (None: none)
"""
from __future__ import annotations

import copy
import hashlib
import math
from dataclasses import field

import numpy as np

from ..records import dataclass
from .headline import DYNAMIC_STAGES, HEADLINE, headline, keys


@dataclass
class CheckArrays:
    id: str
    stage: str
    severity: str
    unit: str
    spec_path: str
    value: np.ndarray
    limit: np.ndarray
    passed: np.ndarray
    waived: np.ndarray
    present: np.ndarray

    @property
    def failed(self) -> np.ndarray:
        """Present, failed and not waived, per design."""
        return self.present & ~self.passed & ~self.waived


@dataclass
class Evaluation:
    n: int
    checks: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    valid: np.ndarray | None = None
    invalid: list = field(default_factory=list)
    errors: list = field(default_factory=list)

    def ok(self) -> np.ndarray:
        """Designs that ran: valid and without an internal error."""
        return self.valid & np.array([e is None for e in self.errors], dtype=bool)

    def passed(self) -> np.ndarray:
        """Designs that ran and fail no error check (a waived failure does not fail)."""
        out = self.ok().copy()
        for c in self.checks.values():
            if c.severity == "error":
                out &= ~c.failed
        return out

    def failed_checks(self, i: int) -> list[str]:
        return [c.id for c in self.checks.values() if c.severity == "error" and c.failed[i]]


@dataclass
class Design:
    """One design's outcome (the rows the Evaluation stacks)."""

    checks: list = field(default_factory=list)      # results.Check
    results: dict = field(default_factory=dict)
    invalid: tuple | None = None
    error: str | None = None


def _display(f, x_si: float) -> float:
    """An SI value as the bare number the spec reads in the field's unit, at 15 significant
    digits (the unit conversion's last-bit noise gone: 58.313 mm, not 58.31300000000001)."""
    from ..units import to_unit

    x = float(x_si) if f.unit == "-" else float(to_unit(float(x_si), f.unit))
    return float(f"{x:.15g}")


def design_spec(base, fields, values):
    """The LoadedSpec of one design: ``values`` (SI, one per paths.Field of ``fields``) written
    into the base spec's data as bare numbers in each field's display unit, then validated as
    a spec is.  SpecErrors when the design is not a valid spec."""
    import dataclasses

    from ..spec import validate_data
    from . import paths

    data = copy.deepcopy(base.data)
    for f, x in zip(fields, values):
        v = _display(f, x)
        paths.apply(data, f.parts, int(round(v)) if f.integer else v)
    spec = validate_data(data, base.lines, base.path)
    digest = hashlib.sha256(base.sha256.encode() + repr([float(x) for x in values]).encode())
    return dataclasses.replace(base, spec=spec, sha256=digest.hexdigest(), data=data)


def run_stages(loaded, stages: str = "static"):
    """The pipeline's stages on ``loaded`` (static: without control and simulation), the
    waivers applied and numeric warnings as the check numerics.runtime, as pipeline.run."""
    if stages == "all":
        from ..pipeline import run

        return run(loaded)
    import warnings

    from .. import pipeline, waivers
    from ..results import RunResult

    outputs = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for mod in pipeline.stages(loaded.spec.layout):
            applies = getattr(mod, "applies", None)
            if mod.NAME in DYNAMIC_STAGES or (applies is not None and not applies(loaded.spec)):
                continue
            outputs.append(mod.run(loaded, pipeline.needs_of(mod, [o.result for o in outputs])))
    outputs, extra = waivers.apply(outputs, waivers.collect(loaded), waivers.today())
    outputs += [extra] if extra else []
    if caught:
        outputs.append(_numerics(caught))
    return RunResult(loaded.path, loaded.spec.name, loaded.sha256, outputs)


def _numerics(caught):
    from ..results import NumericsResult, StageOutput, make_check

    parts = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    check = make_check("numerics.runtime", "numerics", passed=False, value=None, limit=None,
                       unit="-", severity="warning",
                       message="numeric trouble during the run — " + "; ".join(parts[:5]))
    return StageOutput("numerics", "Numerics", NumericsResult(parts), [check])


def evaluate_design(base, fields, values, stages: str = "static") -> Design:
    """One design's checks and headline results; an invalid spec or a crash is recorded,
    never raised."""
    import os

    from ..spec.errors import SpecErrors, SpecProblem

    try:
        loaded = design_spec(base, fields, values)
        run = run_stages(loaded, stages)
    except SpecErrors as exc:
        e = exc.errors[0]
        return Design(invalid=(e.path, e.message))
    except SpecProblem as exc:
        from ..spec.loader import dotted

        return Design(invalid=(dotted(exc.path), exc.message))
    except Exception as exc:  # noqa: BLE001 - a crashed design is an error row, never lost
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        return Design(error=f"{type(exc).__name__}: {exc}")
    return Design(run.checks, headline(run, stages))


def stack(designs: list, stages: str = "static") -> Evaluation:
    """Designs → one Evaluation (check ids in first-seen order)."""
    n = len(designs)
    ev = Evaluation(n, valid=np.array([d.invalid is None for d in designs], dtype=bool),
                    invalid=[d.invalid for d in designs], errors=[d.error for d in designs])
    for i, d in enumerate(designs):
        for c in d.checks:
            a = ev.checks.get(c.id)
            if a is None:
                a = ev.checks[c.id] = CheckArrays(
                    c.id, c.stage, c.severity, c.unit, c.spec_path, np.full(n, np.nan),
                    np.full(n, np.nan), np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool))
            a.value[i] = np.nan if c.value is None else c.value
            a.limit[i] = np.nan if c.limit is None else c.limit
            a.passed[i], a.waived[i], a.present[i] = c.passed, c.waived, True
    for key in keys(stages):
        ev.results[key] = np.array([d.results.get(key, math.nan) for d in designs], dtype=float)
        ev.units[key] = HEADLINE[key].unit
    return ev


def evaluate(base, overrides: dict, stages: str = "static") -> Evaluation:
    """Every design of ``overrides`` ({spec path: N SI values}), one after another."""
    from . import paths

    fields = [paths.resolve(p, base.data) for p in overrides]
    columns = [np.asarray(v, dtype=float) for v in overrides.values()]
    n = len(columns[0]) if columns else 1
    designs = [evaluate_design(base, fields, [c[i] for c in columns], stages) for i in range(n)]
    return stack(designs, stages)
