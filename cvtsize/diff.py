"""Design diff: what a change to a spec did to the inputs, the results and the checks.

Functions
---------
flatten_inputs(data)          → {dotted path: value as written}   the YAML as the author wrote it
flatten_results(run)          → {key: (value, unit)}   every scalar result in its display unit;
                                 an array result gives its min and max
design_diff(old, new)         → DesignDiff   (old, new: RunResult with .inputs set by the caller)
render_text(d, console) / render_markdown(d)

A result "moved" when it differs by more than 1e-9 relative (well above the
10-digit rounding of the JSON output, far below anything an engineer reads).
Checks "flipped" when their verdict changed, appeared or disappeared.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .units import pretty, to_unit

REL_TOL = 1e-9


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


def _moved(a: float, b: float) -> bool:
    if math.isnan(a) and math.isnan(b):
        return False
    return abs(a - b) > REL_TOL * max(abs(a), abs(b), 1e-300)


def _status(c) -> str:
    return "pass" if c.passed else ("FAIL" if c.severity == "error" else "warn")


def design_diff(old_label, old_data, old_run, new_label, new_data, new_run) -> DesignDiff:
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
        elif _moved(va[0], vb[0]):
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


def tables(d: DesignDiff):
    from .report.tables import Table

    out = []
    if d.inputs:
        out.append(Table(f"Inputs changed ({len(d.inputs)})", ["spec path", "old", "new"],
                         [list(r) for r in d.inputs]))
    if d.results:
        rows = [[m.key, _num(m.old), _num(m.new), _num(m.change),
                 "–" if m.change_pct is None else f"{m.change_pct:+.3g} %", pretty(m.unit)]
                for m in d.results]
        out.append(Table(f"Results moved ({len(d.results)})",
                         ["result", "old", "new", "change", "change %", "unit"], rows,
                         note="An array result is shown by its min and max over the grid."))
    if d.checks:
        out.append(Table(f"Checks flipped ({len(d.checks)})", ["check", "old", "new", "message"],
                         [list(r) for r in d.checks],
                         highlight=[r[2] == "FAIL" for r in d.checks]))
    return out


def render_markdown(d: DesignDiff) -> str:
    if d.empty:
        return ""
    from .report.markdown import md_table

    parts = [f"## cvtsize diff: `{d.old_label}` → `{d.new_label}`\n"]
    for t in tables(d):
        parts.append(f"### {t.title}\n\n{md_table(t)}\n" + (f"\n{t.note}\n" if t.note else ""))
    return "\n".join(parts)


def render_text(d: DesignDiff, console) -> None:
    if d.empty:
        return
    from .report.terminal import rich_table

    console.print(f"cvtsize diff: {d.old_label} → {d.new_label}", markup=False)
    for t in tables(d):
        console.print(rich_table(t))
