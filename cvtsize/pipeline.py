"""The pipeline: an explicit ordered list of stages over a validated spec.

Each stage module (cvtsize/stages/) exposes ``NAME``, ``TITLE`` and
``run(loaded, previous) -> StageOutput``: typed result objects plus checks.
Renderers (cvtsize/report/) only read the ``RunResult``.

Objects
-------
Check        id, stage, severity, passed, value, limit, unit, message, spec_path
StageOutput  name, title, result (a dataclass), checks
RunResult    the spec's identity and every StageOutput, in order
Outcome      one spec of a command line: run or spec errors, and its exit code
quantity(unit, doc)  dataclass field metadata: SI value shown in ``unit``
run(loaded)  → RunResult

LAYOUT_STAGES names each layout's stages, in order (only those are imported). A
stage module may define ``applies(spec) -> bool``; it is skipped when False (e.g.
hydraulics without a ``hydraulics`` section).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from . import __version__
from .units import to_unit

Severity = Literal["error", "warning"]


def quantity(unit: str, doc: str = "", **kw):
    """A result field holding an SI value that is shown (and keyed in JSON) in ``unit``."""
    return field(metadata={"unit": unit, "doc": doc}, **kw)


@dataclass(frozen=True)
class Check:
    """One verdict.  ``value`` and ``limit`` are in ``unit`` (already converted)."""

    id: str
    stage: str
    severity: Severity
    passed: bool
    value: float | None
    limit: float | None
    unit: str
    message: str
    spec_path: str = ""   # the spec input this check depends on most
    spec_line: int = 0    # its line in the spec file (filled in by run())


def make_check(id, stage, *, passed, value, limit, unit, message, severity="error", spec_path=""):
    """Build a Check from SI ``value``/``limit``, converting them to ``unit``."""
    def conv(x):   # NaN / inf (no solution) is reported as "no value"
        return None if x is None or not math.isfinite(float(x)) else round(float(to_unit(x, unit)), 10)

    return Check(id, stage, severity, bool(passed), conv(value), conv(limit), unit, message,
                 spec_path)


@dataclass
class StageOutput:
    name: str
    title: str
    result: Any
    checks: list[Check] = field(default_factory=list)


@dataclass
class RunResult:
    spec_path: str
    spec_name: str
    spec_sha256: str
    stages: list[StageOutput]
    version: str = __version__
    provenance: list = field(default_factory=list)   # spec.provenance.Provenance items

    @property
    def checks(self) -> list[Check]:
        return [c for s in self.stages for c in s.checks]

    def failed(self, strict: bool = False) -> list[Check]:
        return [c for c in self.checks
                if not c.passed and (c.severity == "error" or strict)]

    def passed(self, strict: bool = False) -> bool:
        return not self.failed(strict)

    def stage(self, name: str) -> StageOutput:
        return next(s for s in self.stages if s.name == name)


@dataclass
class Outcome:
    """One spec of a command line: its run (None if it could not be read) and exit code."""

    path: str
    run: RunResult | None
    errors: list = field(default_factory=list)   # SpecError items (file:line: path: message)
    code: int = 0


#: the ordered stages of each layout (cvtsize/stages/<name>.py); only these are imported
LAYOUT_STAGES = {
    "pto": ("kinematics", "geometry", "clamping", "hydraulics", "control"),
    "scvt": ("series",),
}


def stages(layout: str = "pto"):
    """The ordered stage modules of ``layout``; a module's ``applies(spec)`` may still skip
    it (e.g. hydraulics without a ``hydraulics`` section)."""
    from importlib import import_module

    return [import_module(f".stages.{name}", __package__) for name in LAYOUT_STAGES[layout]]


def run(loaded) -> RunResult:
    """Run every stage in order on a LoadedSpec."""
    from dataclasses import replace

    from .spec.provenance import provenance

    previous: dict[str, StageOutput] = {}
    for mod in stages(loaded.spec.layout):
        if getattr(mod, "applies", None) is None or mod.applies(loaded.spec):
            out = mod.run(loaded, previous)
            out.checks = [replace(c, spec_line=loaded.line(c.spec_path) if c.spec_path else 1)
                          for c in out.checks]
            previous[mod.NAME] = out
    return RunResult(loaded.path, loaded.spec.name, loaded.sha256, list(previous.values()),
                     provenance=provenance(loaded, loaded.text))
