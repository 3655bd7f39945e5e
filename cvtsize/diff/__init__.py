"""Design diff: what a change to a spec did to the inputs, the checks and the results.

Each side of a diff is a spec (run here) or a saved JSON document: the output of ``cvtsize
check -f json`` or a curated subset of it (a golden file: its checks and headline results).

Functions
---------
flatten_inputs(data)          → {dotted path: value as written}   the YAML as the author wrote it
flatten_results(run)          → {key: (value, unit)}   every scalar result in its display unit;
                                 an array result gives its min and max
side_of_run(label, data, run) → Side   (a saved document's: diff/document.py; sides: diff/sides.py)
design_diff(old, new)         → DesignDiff   (old, new: Side)
tables(d, compact)            → the diff's tables, the flipped checks first
summary(d)                    → the diff in one line
lead(d)                       → the lines before the tables (the summary, what was not compared)
(`cvtsize diff` renders them through report/formats/ as text, markdown or json.)

A result "moved" when |new − old| exceeds both REL_TOL · max(|old|, |new|) and ABS_TOL (in
its display unit): by default 1e-6 relative and 1e-9 absolute, which hides float noise
(2.2e-14 → 0) and the 10-digit rounding of the JSON, far below anything an engineer reads.
An undefined value (JSON ``null``) that becomes a number, or the reverse, moved. Checks
"flipped" when their status (pass, FAIL, warn, waived) changed, appeared or disappeared; a
check "moved" when its value or limit moved. Both come first. A check's *margin* is how far
it is from flipping: |value − limit| / |limit|, positive while it passes, negative when it
fails. ``compact`` ranks the checks and the results by that margin (a result is a check's when
it is the value that check compares), the closest to flipping first, groups the results per
stage and keeps the markdown under a budget (60 000 characters: a GitHub comment holds
65 536), saying how many rows it left out.

A saved document is compared on what it holds (OLD's, when both sides are documents): the
results it does not hold are not compared, a result it holds that the other side lacks is a
change; its checks are compared as a set.
Specs of different layouts (pto, scvt) share no inputs and few results: their diff says so and
lists the checks and the results both sides have, and counts the others per stage.
"""
from __future__ import annotations

import json
import math
from dataclasses import field

from ..records import dataclass
from ..units import pretty
from .sides import (CheckView, Side, document_units, flatten_inputs, flatten_results,
                    unit_for)

REL_TOL = 1e-6
ABS_TOL = 1e-9
BUDGET = 60_000          # characters of a compact markdown diff
ROWS_PER_STAGE = 12      # moved results shown per stage in compact mode


def side_of_run(label: str, data, run, as_document: bool = False) -> Side:
    """A spec's side: its inputs, results and checks. ``as_document``: its results keyed as
    in its JSON document (to compare with a saved one)."""
    if as_document:
        from .document import flatten_document
        from ..report.jsonout import document

        results = flatten_document(json.loads(json.dumps(document(run)["results"])))
        units = document_units(run)      # the units the keys' suffixes do not name
        results["exit_code"] = (0.0 if run.passed(False) else 1.0, "-")   # as `check` exits
    else:
        results, units = flatten_results(run), {}
    checks = {c.id: CheckView(c.stage, c.status, c.value, c.limit, c.unit, c.message)
              for c in run.checks}
    layout = data.get("layout", "pto") if isinstance(data, dict) else None
    return Side(label, layout, results, checks, flatten_inputs(data), units=units)


# --- the diff -----------------------------------------------------------------------------
@dataclass
class Moved:
    key: str
    old: float | None
    new: float | None
    unit: str
    margin: float | None = None          # the margin of the check this result is the value of

    @property
    def change(self) -> float | None:
        return None if self.old is None or self.new is None else self.new - self.old

    @property
    def change_pct(self) -> float | None:
        c = self.change
        return None if c is None or not self.old or math.isnan(c) else 100 * c / abs(self.old)


@dataclass
class DesignDiff:
    old_label: str
    new_label: str
    inputs: list[tuple[str, str, str]] = field(default_factory=list)   # path, old, new
    results: list[Moved] = field(default_factory=list)
    checks: list[tuple[str, str, str, str]] = field(default_factory=list)  # id, old, new, message
    checks_moved: list[tuple[str, CheckView, CheckView]] = field(default_factory=list)
    layouts: tuple[str, str] | None = None     # (old, new) when they differ
    only: dict = field(default_factory=dict)   # layouts differ: stage → (old n, new n) checks
    results_left_out: int = 0                  # layouts differ: results on one side only

    @property
    def empty(self) -> bool:
        return not (self.inputs or self.results or self.checks or self.checks_moved
                    or self.layouts)


def _moved(a, b, rel: float = REL_TOL, abs_: float = ABS_TOL) -> bool:
    a = math.nan if a is None else a
    b = math.nan if b is None else b
    if math.isnan(a) and math.isnan(b):
        return False
    if math.isnan(a) != math.isnan(b):
        return True
    d = abs(a - b)
    return d > rel * max(abs(a), abs(b)) and d > abs_


def _keys(old: Side, new: Side, cross: bool) -> list[str]:
    """The result keys compared: both sides'; a saved document's own only (OLD's when both
    are); the common ones when the layouts differ."""
    a, b = old.results, new.results
    if cross:
        return [k for k in a if k in b]
    if old.document:
        return list(a)
    if new.document:
        return list(b)
    return list(a) + [k for k in b if k not in a]


def _results(d: DesignDiff, old: Side, new: Side, tol, cross: bool):
    for k in _keys(old, new, cross):
        va, vb = old.results.get(k), new.results.get(k)
        unit = (next((x[1] for x in (vb, va) if x and x[1]), "")      # NEW's, else OLD's,
                or unit_for(k, new.units) or unit_for(k, old.units))   # else a run's field's
        if va is None or vb is None:
            d.results.append(Moved(k, va and va[0], vb and vb[0], unit))
        elif _moved(va[0], vb[0], *tol):
            d.results.append(Moved(k, va[0], vb[0], unit))
    if cross:
        d.results_left_out = len(set(old.results) ^ set(new.results))


def _checks(d: DesignDiff, old: Side, new: Side, tol, cross: bool):
    ca, cb = old.checks, new.checks
    ids = list(ca) + [k for k in cb if k not in ca]
    for k in ids:
        a, b = ca.get(k), cb.get(k)
        if cross and (a is None or b is None):
            n = d.only.setdefault((a or b).stage, [0, 0])
            n[a is None] += 1
        elif a is None or b is None or a.status != b.status:
            d.checks.append((k, a.status if a else "(absent)", b.status if b else "(absent)",
                             (b or a).message))
        elif _moved(a.value, b.value, *tol) or _moved(a.limit, b.limit, *tol):
            d.checks_moved.append((k, a, b))
    d.checks_moved.sort(key=lambda r: _rank(r[2].margin))


def _rank(margin):
    """Closest to flipping first; no margin last."""
    return (margin is None, abs(margin) if margin is not None else 0.0)


def _result_margins(d: DesignDiff, new: Side):
    """A moved result that is the value a check of its stage compares gets that margin."""
    by_stage: dict = {}
    for c in (new.checks or {}).values():
        if c.value is not None and math.isfinite(c.value) and c.margin is not None:
            by_stage.setdefault(c.stage, []).append(c)
    for m in d.results:
        if m.new is None or math.isnan(m.new):
            continue
        near = [c.margin for c in by_stage.get(m.key.split(".")[0].split("[")[0], [])
                if not _moved(c.value, m.new, 1e-9, 1e-12)]
        if near:
            m.margin = min(near, key=abs)


def design_diff(old: Side, new: Side, rel_tol: float = REL_TOL,
                abs_tol: float = ABS_TOL) -> DesignDiff:
    d = DesignDiff(old.label, new.label)
    cross = bool(old.layout and new.layout and old.layout != new.layout)
    if cross:
        d.layouts = (old.layout, new.layout)
    if old.inputs is not None and new.inputs is not None and not cross:
        a, b = old.inputs, new.inputs
        for k in list(a) + [k for k in b if k not in a]:
            if a.get(k) != b.get(k):
                d.inputs.append((k, a.get(k, "(absent)"), b.get(k, "(absent)")))
    if old.checks is not None and new.checks is not None:
        _checks(d, old, new, (rel_tol, abs_tol), cross)
    _results(d, old, new, (rel_tol, abs_tol), cross)
    _result_margins(d, new)
    return d


def new_failures(d: DesignDiff) -> list:
    """Checks that fail now and did not before (pass, warn, waived or absent → FAIL)."""
    return [r for r in d.checks if r[2] == "FAIL" and r[1] != "FAIL"]


# --- rendering ----------------------------------------------------------------------------
def _num(x) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.6g}"


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:+.3g} %"


def summary(d: DesignDiff) -> str:
    """The diff in one line (first in every format)."""
    head = (f"The layouts differ ({d.layouts[0]} → {d.layouts[1]}): only the checks and the "
            "results both have are compared. " if d.layouts else "")
    return (f"{head}{len(d.checks)} checks flipped ({len(new_failures(d))} new failures), "
            f"{len(d.checks_moved)} checks moved, {len(d.inputs)} inputs changed, "
            f"{len(d.results)} results moved.")


def _moved_rows(ms, compact):
    return [[m.key, _num(m.old), _num(m.new), _num(m.change),
             "–" if m.change_pct is None else f"{m.change_pct:+.3g} %", pretty(m.unit)]
            + ([_pct(m.margin)] if compact else []) for m in ms]


def _result_tables(d, compact):
    from ..report.tables import Table

    head = ["result", "old", "new", "change", "change %", "unit"]
    note = "An array result is shown by its min and max over the grid."
    if not compact:
        return [Table(f"Results moved ({len(d.results)})", head, _moved_rows(d.results, False),
                      note=note)]
    by_stage: dict = {}
    for m in d.results:
        by_stage.setdefault(m.key.split(".")[0], []).append(m)
    out = []
    for stage, ms in by_stage.items():
        # a check's value first, the closest to flipping first; then the largest moves
        ms = sorted(ms, key=lambda m: (*_rank(m.margin), -abs(m.change_pct or 0.0)))
        shown, rest = ms[:ROWS_PER_STAGE], len(ms) - ROWS_PER_STAGE
        out.append(Table(f"{stage}: {len(ms)} results moved", head + ["check margin"],
                         _moved_rows(shown, True),
                         note=(f"… {rest} more rows (a check's value first, the closest to "
                               "flipping first, then the largest relative moves; `cvtsize diff` "
                               "without --compact lists all)" if rest > 0 else note)))
    return out


def _check_tables(d):
    from ..report.tables import Table

    out = []
    if d.checks:   # first: what a reviewer must see
        out.append(Table(f"Checks flipped ({len(d.checks)})", ["check", "old", "new", "message"],
                         [list(r) for r in d.checks],
                         highlight=[r[2] == "FAIL" for r in d.checks]))
    if d.checks_moved:
        out.append(Table(
            f"Checks moved ({len(d.checks_moved)}), the closest to flipping first",
            ["check", "old value", "new value", "old limit", "new limit", "unit", "margin old",
             "margin new"],
            [[k, _num(a.value), _num(b.value), _num(a.limit), _num(b.limit), pretty(b.unit),
              _pct(a.margin), _pct(b.margin)] for k, a, b in d.checks_moved],
            note="margin: |value − limit| / |limit|, negative when the check fails."))
    if d.only:
        rows = [[stage, str(n[0]), str(n[1])] for stage, n in d.only.items()]
        out.append(Table("Checks on one side only (another layout)", ["stage", "old", "new"],
                         rows))
    return out


def tables(d: DesignDiff, compact: bool = False):
    from ..report.tables import Table

    out = _check_tables(d)
    if d.inputs:
        out.append(Table(f"Inputs changed ({len(d.inputs)})", ["spec path", "old", "new"],
                         [list(r) for r in d.inputs]))
    if d.results:
        out += _result_tables(d, compact)
    return out


def lead(d: DesignDiff) -> tuple[str, ...]:
    """The lines that open the diff in every format: the summary, and what was not compared."""
    left = (f"{d.results_left_out} results are on one side only and not compared.",)
    return (summary(d),) + (left if d.results_left_out else ())
