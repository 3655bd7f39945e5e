"""What a run produces: checks, stage outputs, the run, and one spec's outcome.

Objects
-------
Check         id, stage, severity, passed, value, limit, unit, message, spec_path, spec_line
make_check    build a Check from SI value/limit, converted to the check's display unit
StageResult   base of every stage's typed result (presented by report/presenters/)
StageOutput   name, title, result (a StageResult), checks
RunResult     the spec's identity and every StageOutput, in order
Outcome       one spec of a command line: run or spec errors, and its exit code
quantity(unit, doc)   dataclass field metadata: an SI value shown (and keyed in JSON) in ``unit``
NOJSON        field metadata for data that only figures use (not in JSON, not in diffs)
SweepResult, SizeResult   what a design study found (cvtsize.study)
slug(name)    a load-case or valve name as it appears in a check id
least / most  the smallest / largest finite value of an array and its index (NaN, 0 if none)
"""
from __future__ import annotations

import math
from dataclasses import field
from typing import Any, Literal

from . import __version__
from .records import dataclass

Severity = Literal["error", "warning"]

#: metadata of a result field that only the figures read (frequency responses, solvers)
NOJSON = {"json": False}


def quantity(unit: str, doc: str = "", **kw):
    """A result field holding an SI value that is shown (and keyed in JSON) in ``unit``."""
    return field(metadata={"unit": unit, "doc": doc}, **kw)


def least(x) -> tuple[float, int]:
    """(smallest finite value, its flat index) of ``x``; (NaN, 0) when nothing is finite."""
    import numpy as np

    a = np.asarray(x, dtype=float).ravel()
    ok = np.isfinite(a)
    if not ok.any():
        return float("nan"), 0
    i = int(np.argmin(np.where(ok, a, np.inf)))
    return float(a[i]), i


def most(x) -> tuple[float, int]:
    """(largest finite value, its flat index) of ``x``; (NaN, 0) when nothing is finite."""
    import numpy as np

    v, i = least(-np.asarray(x, dtype=float))
    return -v, i


def slug(name: str) -> str:
    """``name`` as it appears in a check id: lower case, non-alphanumerics as '_'."""
    return "".join(ch if ch.isalnum() else "_" for ch in name.lower()).strip("_")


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
    spec_line: int = 0    # its line in the spec file (filled in by pipeline.run)
    waiver: dict | None = None   # a failed check accepted by a waiver (cvtsize.waivers)

    @property
    def waived(self) -> bool:
        return self.waiver is not None

    @property
    def status(self) -> str:
        """pass, FAIL, warn or waived (what every output prints)."""
        if self.passed:
            return "pass"
        if self.waived:
            return "waived"
        return "FAIL" if self.severity == "error" else "warn"


def make_check(id, stage, *, passed, value, limit, unit, message, severity="error", spec_path="",
               fail=None):
    """Build a Check from SI ``value``/``limit``, converting them to ``unit``.  ``fail``: the
    message when the check fails (``message`` then states the pass), so that a failed check
    never reads like a passed one."""
    def conv(x):   # NaN / inf (no solution) is reported as "no value"
        if x is None or not math.isfinite(float(x)):
            return None
        from .units import to_unit   # here: a stored check loads without numpy (cli/cache.py)

        return round(float(to_unit(x, unit)), 10)

    text = message if passed or fail is None else fail
    return Check(id, stage, severity, bool(passed), conv(value), conv(limit), unit, text,
                 spec_path)


class StageResult:
    """Base of the stages' result dataclasses.  How a result is shown (its tables, figures and
    data files) is the business of its presenter in report/presenters/, registered by type."""


@dataclass
class NumericsResult(StageResult):
    """The numeric warnings a run raised (pipeline.run), grouped: what the check reports."""
    warnings: list = field(default_factory=list)


@dataclass
class SweepResult(StageResult):
    """A design study's designs and statistics (built by cvtsize.study, shown by
    report/presenters/study.py): ``summary`` as the JSON writes it; ``columns`` one numpy
    array per design quantity, for the figures (not in JSON)."""
    summary: dict
    columns: dict = field(default_factory=dict, metadata=NOJSON)


@dataclass
class SizeResult(StageResult):
    """A sizing's optimum (or Pareto set), its binding checks and the optimizer's tolerance
    (cvtsize.study.size; report/presenters/study.py): ``summary`` as the JSON writes it."""
    summary: dict
    columns: dict = field(default_factory=dict, metadata=NOJSON)


@dataclass
class StageOutput:
    name: str
    title: str
    result: Any
    checks: list[Check] = field(default_factory=list)
    seconds: float = 0.0          # the stage's wall time (JUnit's time; never in JSON/markdown)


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
        """The checks that fail the run: failed errors (and warnings under ``strict``), not
        those a waiver accepts."""
        return [c for c in self.checks
                if not c.passed and not c.waived and (c.severity == "error" or strict)]

    def warnings(self) -> list[Check]:
        return [c for c in self.checks if not c.passed and not c.waived and c.severity == "warning"]

    def waived(self) -> list[Check]:
        return [c for c in self.checks if c.waived]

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
