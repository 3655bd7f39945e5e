"""JSON rendering of a RunResult.

Document: ``{"spec": {...}, "passed": bool, "checks": [...], "results": {stage: {...}}}``.
Keys are snake_case; a quantity whose display unit is not plain SI carries the
unit as a suffix (``engine_speed_rpm``, ``pressure_primary_bar``, see
units.json_suffix); plain-SI quantities (N, N·m, m, W, -) have none.
Numbers are rounded to 10 significant digits so that output is byte-stable.
"""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from ..units import json_suffix, to_unit


def _num(x):
    x = float(x)
    if not math.isfinite(x):
        return None
    return float(f"{x:.10g}")


def number(x):
    """A number as the JSON writes it (10 significant digits; null when undefined)."""
    return None if x is None else _num(x)


def _nums(v) -> list:
    """``[_num(x) for x in v]`` of a 1-D array, at once: one %-format of every element (the
    same 10 significant digits as ``_num``), read back as floats; null where undefined."""
    v = np.asarray(v, dtype=float).ravel()
    if not v.size:
        return []
    out = [float(s) for s in ("%.10g " * v.size % tuple(v.tolist())).split()]
    if not np.isfinite(v).all():
        out = [x if math.isfinite(x) else None for x in out]
    return out


def _value(v, unit=None):
    if isinstance(v, np.ndarray):
        if v.dtype == bool:
            return [bool(b) for b in v.tolist()]
        v = to_unit(v, unit) if unit else v
        return _nums(v) if v.ndim <= 1 else [_value(r) for r in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.floating, np.integer)):
        return _num(to_unit(float(v), unit) if unit else v)
    if dataclasses.is_dataclass(v):
        return serialize(v)
    if isinstance(v, (list, tuple)):
        return [_value(x, unit) for x in v]
    return v


def serialize(obj) -> dict:
    """A result dataclass → dict with unit-suffixed keys."""
    out = {}
    for f in dataclasses.fields(obj):
        if f.metadata.get("json") is False:   # figure data (frequency responses)
            continue
        unit = f.metadata.get("unit")
        key = f.name
        if unit and json_suffix(unit):
            key = f"{f.name}_{json_suffix(unit)}"
        out[key] = _value(getattr(obj, f.name), unit)
    return out


def document(run, strict: bool = False) -> dict:
    return {
        "spec": {"path": run.spec_path, "name": run.spec_name, "sha256": run.spec_sha256,
                 "cvtsize_version": run.version},
        "passed": run.passed(strict),
        "strict": strict,
        "checks": [dict(dataclasses.asdict(c), status=c.status) for c in run.checks],
        "results": {s.name: serialize(s.result) for s in run.stages},
    }


def render(run, strict: bool = False) -> str:
    return dumps(document(run, strict))


# --- one-line arrays --------------------------------------------------------------------
class OneLine:
    """An array written as one JSON array on one line by ``dumps`` (large per-line results:
    an identified FRF's 26 000 lines stay one line per quantity, not one line per number)."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=float).ravel()

    def text(self) -> str:
        v = self.values
        if not v.size:
            return "[]"
        body = ("%.10g, " * v.size % tuple(v.tolist()))[:-2]
        if not np.isfinite(v).all():               # %g writes nan, inf (no other letters
            body = (body.replace("-inf", "null").replace("inf", "null")   # but e): JSON null
                    .replace("nan", "null"))
        return "[" + body + "]"


_SCALARS = (float, int, bool, type(None))


def dumps(doc) -> str:
    """``doc`` as indented JSON (2 spaces, UTF-8, no NaN) with every array of numbers — a
    list of numbers, booleans and nulls, or a OneLine — on one line (``[1.5, 2.0, null]``):
    a quantity's values read as one row, and the document is written by json's C encoder
    but for its skeleton (the indented encoder is Python's, ~1 µs per element)."""
    arrays = []

    def hold(o):
        if isinstance(o, dict):
            return {k: hold(v) for k, v in o.items()}
        if isinstance(o, list):
            if o and all(type(x) in _SCALARS for x in o):
                arrays.append(json.dumps(o, allow_nan=False))
                return f"\ue000{len(arrays) - 1}\ue000"
            return [hold(v) for v in o]
        if isinstance(o, OneLine):
            arrays.append(o.text())
            return f"\ue000{len(arrays) - 1}\ue000"
        return o

    text = json.dumps(hold(doc), indent=2, ensure_ascii=False, allow_nan=False)
    parts = text.split('"\ue000')
    out = [parts[0]]
    for part in parts[1:]:
        n, rest = part.split('\ue000"', 1)
        out.append(arrays[int(n)] + rest)
    return "".join(out) + "\n"
