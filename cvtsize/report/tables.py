"""Tables: the one view of a RunResult that the terminal and markdown renderers share.

Functions
---------
stage_tables(stage_output) → list[Table]   the stage result's own tables (report/presenters/)
checks_table(run), summary_table(outcomes), provenance_table(run) → Table
totals(outcomes, strict)   "3 specs: 2 passed, 1 failed; 180 checks: …" (several specs)
fmt(x, decimals)           fixed-point formatting, "–" for NaN / None
shown(x, unit, d)          an SI value in a display unit, formatted
header(label, unit)        "label [unit]"
sig5(x)                    5 significant digits, "–" for none
"""
from __future__ import annotations

import math
from dataclasses import field

from ..records import dataclass
from ..unit_grammar import pretty


@dataclass
class Table:
    title: str
    headers: list[str]
    rows: list[list[str]]
    note: str = ""
    highlight: list[bool] = field(default_factory=list)   # rows to highlight (failures)
    keys: int = 1            # leading columns that name a row (repeated in every column group)
    records: bool = False    # text: a list (name, short fields, the last cell as prose below)


def fmt(x, decimals: int = 3) -> str:
    if isinstance(x, float):     # the common cases first (numpy's float64 is a float)
        return "%.*f" % (decimals, x) if math.isfinite(x) else "–"
    if x is None:
        return "–"
    if isinstance(x, bool) or type(x).__name__ in ("bool", "bool_"):   # numpy's bool too
        return "yes" if x else "no"
    x = float(x)
    if not math.isfinite(x):
        return "–"
    return f"{x:.{decimals}f}"


def sig5(x) -> str:
    """Check values: 5 significant digits, '–' when there is none."""
    return "–" if x is None or not math.isfinite(x) else f"{x:.5g}"


def header(label: str, unit: str) -> str:
    return f"{label} [{pretty(unit)}]"


def shown(x, unit, d):
    """SI value x in ``unit`` with ``d`` decimals (\u2013 for none)."""
    return fmt(_to_unit()(x, unit), d)


def _to_unit():
    """units.to_unit, imported at the first conversion (units imports numpy, which a cached
    ``check -q`` does not need)."""
    global _TO_UNIT
    if _TO_UNIT is None:
        from ..units import to_unit as _TO_UNIT
    return _TO_UNIT


_TO_UNIT = None


def stage_tables(stage) -> list[Table]:
    """The tables of one StageOutput (its result's presenter)."""
    from . import presenters

    return presenters.tables(stage.result)


def check_value(c) -> str:
    """"45 kW against the limit 40 kW" ("" when the check has neither)."""
    if c.value is None and c.limit is None:
        return ""
    unit = "" if c.unit in ("-", "") else f" {pretty(c.unit)}"
    if c.limit is None:
        return f"value {sig5(c.value)}{unit}"
    if c.value is None:
        return f"no value (limit {sig5(c.limit)}{unit})"
    return f"{sig5(c.value)}{unit} against the limit {sig5(c.limit)}{unit}"


def check_message(c) -> str:
    """A check's message, with the waiver's reason in front when a waiver accepts it."""
    if c.waived:
        return f"waived ({c.waiver['reason']}): {c.message}"
    return c.message


def checks_table(run) -> Table:
    rows, hl = [], []
    for c in run.checks:
        rows.append([c.status, c.id, sig5(c.value), sig5(c.limit), pretty(c.unit),
                     str(c.spec_line) if c.spec_line else "–", check_message(c)])
        hl.append(c.status == "FAIL")
    return Table("Checks", ["status", "check", "value", "limit", "unit", "line", "message"], rows,
                 highlight=hl, keys=2, records=True)


def summary_table(outcomes, strict: bool = False) -> Table:
    """One row per spec of a many-spec run: verdict, counts and exit code."""
    rows, hl = [], []
    for o in outcomes:
        if o.run is None:
            verdict = "SPEC-ERROR" if o.code == 2 else "INTERNAL-ERROR"   # one word: never wrapped
            rows.append([str(o.path), verdict, "–", "–", "–", "–", str(len(o.errors)), str(o.code)])
        else:
            r = o.run
            failed = r.failed(strict)
            rows.append([str(o.path), "FAILED" if failed else "PASSED", str(len(r.checks)),
                         str(len(failed)), str(len(r.warnings())), str(len(r.waived())), "0",
                         str(o.code)])
        hl.append(o.code != 0)
    return Table("Summary", ["spec", "verdict", "checks", "failed", "warnings", "waived",
                             "spec errors", "exit code"], rows, highlight=hl, keys=2)


def totals(outcomes, strict: bool, checks: bool = True) -> str:
    """``3 specs: 2 passed, 1 failed[, 1 spec error][; 180 checks: 1 failed, 2 warnings, 0
    waived]`` (a kind of error only when there is one)."""
    runs = [o.run for o in outcomes if o.run is not None]
    passed = sum(1 for r in runs if r.passed(strict))
    parts = [f"{passed} passed", f"{len(runs) - passed} failed"]
    spec_err = sum(1 for o in outcomes if o.run is None and o.code == 2)
    internal = sum(1 for o in outcomes if o.run is None and o.code != 2)
    parts += [f"{spec_err} with spec errors"] if spec_err else []
    parts += [f"{internal} with internal errors"] if internal else []
    text = f"{len(outcomes)} specs: " + ", ".join(parts)
    if not checks:
        return text
    n = sum(len(r.checks) for r in runs)
    failed = sum(len(r.failed(strict)) for r in runs)
    warns = sum(len(r.warnings()) for r in runs)
    waived = sum(len(r.waived()) for r in runs)
    return text + f"; {n} checks: {failed} failed, {warns} warnings, {waived} waived"


def provenance_table(run) -> Table:
    """Every default the run filled in and every value the spec marks as an ASSUMPTION."""
    rows = [[p.kind, p.path, str(p.line) if p.line else "–", p.value, p.note]
            for p in run.provenance]
    return Table("Defaults and assumptions", ["kind", "spec path", "line", "value", "note"], rows,
                 note="`default`: not in the spec, filled in by cvtsize. `assumption`: in the "
                      "spec, marked `# ASSUMPTION` by its author (not from the source).")
