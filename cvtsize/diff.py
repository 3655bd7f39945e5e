"""Design diff: what a change to a spec did to the inputs, the results and the checks.

Functions
---------
flatten_inputs(data)          → {dotted path: value as written}   the YAML as the author wrote it
flatten_results(run)          → {key: (value, unit)}   every scalar result in its display unit;
                                 an array result gives its min and max
design_diff(old, new)         → DesignDiff   (old, new: RunResult with .inputs set by the caller)
tables(d, compact)            → the diff's tables, the flipped checks first
summary(d)                    → the diff in one line
(`cvtsize diff` renders them through report/formats/ as text, markdown or json.)

A result "moved" when |new − old| exceeds both REL_TOL · max(|old|, |new|) and ABS_TOL (in
its display unit): by default 1e-6 relative and 1e-9 absolute, which hides float noise
(2.2e-14 → 0) and the 10-digit rounding of the JSON, far below anything an engineer reads.
Checks "flipped" when their status (pass, FAIL, warn, waived) changed, appeared or
disappeared; they come first. ``compact`` groups the moved results per stage and keeps the
markdown under a budget (60 000 characters: a GitHub comment holds 65 536), saying how many
rows it left out.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .units import pretty, to_unit

REL_TOL = 1e-6
ABS_TOL = 1e-9
BUDGET = 60_000          # characters of a compact markdown diff
ROWS_PER_STAGE = 12      # moved results shown per stage in compact mode


def flatten_inputs(data, prefix: str = "") -> dict[str, str]:
    out: dict[str, str] = {}
    if isinstance(data, dict):
        for k, v in data.items():
            out.update(flatten_inputs(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(data, list):
        if data and all(not isinstance(v, (dict, list)) for v in data):
            out[prefix] = "[" + ", ".join(str(v) for v in data) + "]"
        else:
            for i, v in enumerate(data):
                out.update(flatten_inputs(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = str(data)
    return out


def _label(obj, i: int) -> str:
    for name in ("band", "label", "name", "side"):
        v = getattr(obj, name, None)
        if isinstance(v, str) and v:
            return v
    return str(i)


def _walk(obj, prefix: str, out: dict):
    for f in dataclasses.fields(obj):
        if f.metadata.get("json") is False:   # figure data
            continue
        v = getattr(obj, f.name)
        unit = f.metadata.get("unit")
        key = f"{prefix}.{f.name}"
        if dataclasses.is_dataclass(v):
            _walk(v, key, out)
        elif isinstance(v, list) and v and dataclasses.is_dataclass(v[0]):
            labels = [_label(item, i) for i, item in enumerate(v)]
            if len(set(labels)) < len(labels):   # e.g. one row per model and point: number them
                labels = [f"{lab}#{i}" for i, lab in enumerate(labels)]
            for lab, item in zip(labels, v):
                _walk(item, f"{prefix}.{f.name}[{lab}]", out)
        elif isinstance(v, np.ndarray) and v.dtype.kind == "f" and v.size:
            shown = to_unit(v, unit) if unit else v
            finite = shown[np.isfinite(shown)]
            if finite.size:
                out[f"{key} (min)"] = (float(finite.min()), unit or "-")
                out[f"{key} (max)"] = (float(finite.max()), unit or "-")
        elif isinstance(v, (float, int, np.floating)) and not isinstance(v, bool):
            x = float(to_unit(float(v), unit) if unit else v)
            out[key] = (x, unit or "-")


def flatten_results(run) -> dict[str, tuple[float, str]]:
    out: dict[str, tuple[float, str]] = {}
    for s in run.stages:
        _walk(s.result, s.name, out)
    return out


@dataclass
class Moved:
    key: str
    old: float | None
    new: float | None
    unit: str

    @property
    def change(self) -> float | None:
        return None if self.old is None or self.new is None else self.new - self.old

    @property
    def change_pct(self) -> float | None:
        c = self.change
        return None if c is None or not self.old else 100 * c / abs(self.old)


@dataclass
class DesignDiff:
    old_label: str
    new_label: str
    inputs: list[tuple[str, str, str]] = field(default_factory=list)   # path, old, new
    results: list[Moved] = field(default_factory=list)
    checks: list[tuple[str, str, str, str]] = field(default_factory=list)  # id, old, new, message

    @property
    def empty(self) -> bool:
        return not (self.inputs or self.results or self.checks)


def _moved(a: float, b: float, rel: float = REL_TOL, abs_: float = ABS_TOL) -> bool:
    if math.isnan(a) and math.isnan(b):
        return False
    if math.isnan(a) != math.isnan(b):
        return True
    d = abs(a - b)
    return d > rel * max(abs(a), abs(b)) and d > abs_


def _status(c) -> str:
    return c.status


def design_diff(old_label, old_data, old_run, new_label, new_data, new_run, rel_tol=REL_TOL,
                abs_tol=ABS_TOL) -> DesignDiff:
    d = DesignDiff(old_label, new_label)
    a, b = flatten_inputs(old_data), flatten_inputs(new_data)
    for k in list(a) + [k for k in b if k not in a]:
        if a.get(k) != b.get(k):
            d.inputs.append((k, a.get(k, "(absent)"), b.get(k, "(absent)")))
    ra, rb = flatten_results(old_run), flatten_results(new_run)
    for k in list(ra) + [k for k in rb if k not in ra]:
        va, vb = ra.get(k), rb.get(k)
        if va is None or vb is None:
            d.results.append(Moved(k, va and va[0], vb and vb[0], (va or vb)[1]))
        elif _moved(va[0], vb[0], rel_tol, abs_tol):
            d.results.append(Moved(k, va[0], vb[0], vb[1]))
    ca = {c.id: c for c in old_run.checks}
    cb = {c.id: c for c in new_run.checks}
    for k in list(ca) + [k for k in cb if k not in ca]:
        sa = _status(ca[k]) if k in ca else "(absent)"
        sb = _status(cb[k]) if k in cb else "(absent)"
        if sa != sb:
            d.checks.append((k, sa, sb, (cb.get(k) or ca[k]).message))
    return d


def _num(x) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.6g}"


def new_failures(d: DesignDiff) -> list:
    """Checks that fail now and did not before (pass, warn, waived or absent → FAIL)."""
    return [r for r in d.checks if r[2] == "FAIL" and r[1] != "FAIL"]


def _moved_rows(ms):
    return [[m.key, _num(m.old), _num(m.new), _num(m.change),
             "–" if m.change_pct is None else f"{m.change_pct:+.3g} %", pretty(m.unit)]
            for m in ms]


def _result_tables(d, compact):
    from .report.tables import Table

    head = ["result", "old", "new", "change", "change %", "unit"]
    note = "An array result is shown by its min and max over the grid."
    if not compact:
        return [Table(f"Results moved ({len(d.results)})", head, _moved_rows(d.results), note=note)]
    by_stage: dict = {}
    for m in d.results:
        by_stage.setdefault(m.key.split(".")[0], []).append(m)
    out = []
    for stage, ms in by_stage.items():
        ms = sorted(ms, key=lambda m: -abs(m.change_pct or 0.0))   # the largest moves first
        shown, rest = ms[:ROWS_PER_STAGE], len(ms) - ROWS_PER_STAGE
        out.append(Table(f"{stage}: {len(ms)} results moved", head, _moved_rows(shown),
                         note=(f"… {rest} more rows (the largest relative moves are shown; "
                               "`cvtsize diff` without --compact lists all)" if rest > 0 else note)))
    return out


def tables(d: DesignDiff, compact: bool = False):
    from .report.tables import Table

    out = []
    if d.checks:   # first: what a reviewer must see
        out.append(Table(f"Checks flipped ({len(d.checks)})", ["check", "old", "new", "message"],
                         [list(r) for r in d.checks],
                         highlight=[r[2] == "FAIL" for r in d.checks]))
    if d.inputs:
        out.append(Table(f"Inputs changed ({len(d.inputs)})", ["spec path", "old", "new"],
                         [list(r) for r in d.inputs]))
    if d.results:
        out += _result_tables(d, compact)
    return out


def summary(d: DesignDiff) -> str:
    """The diff in one line: what flipped, changed and moved."""
    return (f"{len(d.checks)} checks flipped ({len(new_failures(d))} new failures), "
            f"{len(d.inputs)} inputs changed, {len(d.results)} results moved.")
