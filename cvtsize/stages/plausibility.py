"""Stage — plausibility (both layouts, first): every spec value against its usual range.

Each quantity field declares two ranges next to its definition (fields.py: Q): the
physically possible one, enforced when the spec is read (outside: a spec error, exit 2), and
the usual engineering range with its source — a value outside that is possible but unusual
(a μ of 0.9, a pump efficiency of 1e-9, a 2 km centre distance) and gets a model-validity
warning here, naming the range and where it comes from, at the value's spec line.

Checks: plausibility.<dotted.path> (warning) for each value outside its usual range, or
plausibility.usual_ranges (passed) when there is none.
"""
from __future__ import annotations

from dataclasses import field

from ..records import dataclass
from ..results import StageOutput, StageResult, make_check
from ..fields import Usual, unit_of, usual_of
from ..section import Section

NAME = "plausibility"
TITLE = "Plausibility: spec values against their usual ranges"


def _values(value):
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, (int, float)):
        return [float(value)]
    if isinstance(value, (list, tuple)):
        return [x for v in value for x in _values(v)]
    return []


#: (model class, field name) → (its usual range or None, its unit or "-"): a class's fields
#: do not change, so each is looked up once per process
_USUAL: dict = {}


def _usual(cls, name, info):
    key = (cls, name)
    if key not in _USUAL:
        u = usual_of(info)
        _USUAL[key] = (u, (unit_of(info) or "-") if u is not None else "-")
    return _USUAL[key]


def outside(spec: Section, prefix: str = "", seen: list | None = None
            ) -> list[tuple[str, float, Usual, str]]:
    """(dotted path, value, its usual range, unit) of every value outside its usual range;
    `seen`, when given, collects the path of every value compared."""
    out = []
    for name, info in type(spec).model_fields.items():
        value = getattr(spec, name)
        path = f"{prefix}.{name}" if prefix else name
        if isinstance(value, Section):
            out += outside(value, path, seen)
            continue
        if isinstance(value, list) and value and isinstance(value[0], Section):
            for i, item in enumerate(value):
                out += outside(item, f"{path}[{i}]", seen)
            continue
        u, unit = _usual(type(spec), name, info)
        if u is None:
            continue
        if seen is not None and _values(value):
            seen.append(path)
        for x in _values(value):
            if (u.lo is not None and x < u.lo) or (u.hi is not None and x > u.hi):
                out.append((path, x, u, unit))
                break
    return out


@dataclass
class PlausibilityResult(StageResult):
    rows: list = field(default_factory=list)   # (path, value, range, source)
    compared: int = 0                          # spec values that have a usual range



def _shown(x, unit):
    from ..units import fmt

    return "–" if x is None else fmt(x, unit, ".4g")


def run(loaded, needs=None) -> StageOutput:
    rows, checks, seen = [], [], []
    for path, x, u, unit in outside(loaded.spec, seen=seen):
        rng = f"{_shown(u.lo, unit)} … {_shown(u.hi, unit)}"
        rows.append((path, _shown(x, unit), rng, u.source))
        checks.append(make_check(
            f"plausibility.{path}", NAME, passed=False, value=None, limit=None, unit="-",
            severity="warning", spec_path=path,
            message=f"{path} = {_shown(x, unit)} is outside the usual range {rng} "
                    f"({u.source}): possible, but check it"))
    if not checks:   # one passing check says the stage looked
        checks.append(make_check("plausibility.usual_ranges", NAME, passed=True, value=None,
                                 limit=None, unit="-", severity="warning",
                                 message=f"all {len(seen)} spec values that have a usual "
                                         "engineering range are inside it"))
    return StageOutput(NAME, TITLE, PlausibilityResult(rows, len(seen)), checks)
