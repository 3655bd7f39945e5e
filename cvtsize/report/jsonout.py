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


def _value(v, unit=None):
    if isinstance(v, np.ndarray):
        if v.dtype == bool:
            return [bool(b) for b in v.tolist()]
        v = to_unit(v, unit) if unit else v
        return [_num(x) for x in np.ravel(v)] if v.ndim <= 1 else [_value(r) for r in v]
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
    return json.dumps(document(run, strict), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
