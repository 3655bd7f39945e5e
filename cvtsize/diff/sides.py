"""The two sides of a design diff: what a spec (or a saved document) holds, flattened —
its inputs as written, its results in their display units, its checks."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..records import dataclass
from ..units import json_suffix, to_unit, unit_of_json_key

LABEL_FIELDS = ("band", "label", "name", "side")   # what names a record in a list


# --- flattening ---------------------------------------------------------------------------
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


def labels(items, get) -> list[str]:
    """A label per record (its band, label, name or side, else its index); numbered when two
    share one (e.g. one row per model and point)."""
    labels = []
    for i, item in enumerate(items):
        lab = next((v for v in (get(item, n) for n in LABEL_FIELDS) if isinstance(v, str) and v),
                   str(i))
        labels.append(lab)
    if len(set(labels)) < len(labels):
        labels = [f"{lab}#{i}" for i, lab in enumerate(labels)]
    return labels


def extremes(key: str, values, unit: str, out: dict) -> None:
    finite = values[np.isfinite(values)]
    if finite.size:
        out[f"{key} (min)"] = (float(finite.min()), unit)
        out[f"{key} (max)"] = (float(finite.max()), unit)


def _unit(obj, f) -> str | None:
    """The display unit of field ``f`` of result ``obj``: its ``unit`` (results.quantity), or
    the unit the record itself names in the field that ``unit_field`` names (a controller's
    gain, in its ``gain_unit``); None: a plain number."""
    unit = f.metadata.get("unit")
    if unit is None and "unit_field" in f.metadata:
        unit = getattr(obj, f.metadata["unit_field"]) or None
    return unit


def _walk(obj, prefix: str, out: dict):
    for f in dataclasses.fields(obj):
        if f.metadata.get("json") is False:   # figure data
            continue
        v = getattr(obj, f.name)
        unit = _unit(obj, f)
        key = f"{prefix}.{f.name}"
        if dataclasses.is_dataclass(v):
            _walk(v, key, out)
        elif isinstance(v, list) and v and dataclasses.is_dataclass(v[0]):
            for lab, item in zip(labels(v, lambda o, n: getattr(o, n, None)), v):
                _walk(item, f"{prefix}.{f.name}[{lab}]", out)
        elif isinstance(v, np.ndarray) and v.dtype.kind == "f" and v.size:
            extremes(key, to_unit(v, unit) if unit else v, unit or "-", out)
        elif isinstance(v, (float, int, np.floating)) and not isinstance(v, bool):
            x = float(to_unit(float(v), unit) if unit else v)
            out[key] = (x, unit or "-")


def _json_units(obj, prefix: str, out: dict):
    """{JSON key: display unit} of every field of result ``obj`` the JSON writes, keyed as
    report.jsonout keys it."""
    from ..report.jsonout import json_key

    for f in dataclasses.fields(obj):
        if f.metadata.get("json") is False:
            continue
        v, key = getattr(obj, f.name), f"{prefix}.{json_key(f)}"
        if dataclasses.is_dataclass(v):
            _json_units(v, key, out)
        elif isinstance(v, list) and v and dataclasses.is_dataclass(v[0]):
            for lab, item in zip(labels(v, lambda o, n: getattr(o, n, None)), v):
                _json_units(item, f"{key}[{lab}]", out)
        else:
            out[key] = _unit(obj, f) or "-"


def document_units(run) -> dict[str, str]:
    """{key: display unit} of every result a run's JSON document holds, keyed as
    flatten_document keys them (an array's ``(min)``/``(max)`` rows: see ``unit_for``): the
    units a suffix cannot say — plain SI (N, N·m, m, W, s), dimensionless (-) and a unit the
    record names (a gain in its ``gain_unit``)."""
    out: dict[str, str] = {}
    for s in run.stages:
        _json_units(s.result, s.name, out)
    return out


def unit_for(key: str, units: dict[str, str]) -> str:
    """The unit of a flattened key in ``units`` (document_units): an array's ``(min)`` and
    ``(max)`` rows have its unit; '' when the key is not there."""
    return units.get(key[:-6] if key.endswith((" (min)", " (max)")) else key, "")


def drop_duplicates(out: dict) -> dict:
    """An array's min (max) row goes when its record has the scalar ``<name>_min`` (``_max``)
    itself — ``power (max)`` beside ``power_max`` — JSON keys with their unit suffix too."""
    for key in [k for k in out if k.endswith((" (min)", " (max)"))]:
        base, which = key[:-6], key[-4:-1]
        unit = unit_of_json_key(base)
        suffix = f"_{json_suffix(unit)}" if unit else ""
        stem = base[:-len(suffix)] if suffix else base
        if f"{base}_{which}" in out or (suffix and f"{stem}_{which}{suffix}" in out):
            del out[key]
    return out


def flatten_results(run) -> dict[str, tuple[float, str]]:
    out: dict[str, tuple[float, str]] = {}
    for s in run.stages:
        _walk(s.result, s.name, out)
    return drop_duplicates(out)


# --- the two sides ------------------------------------------------------------------------
@dataclass
class CheckView:
    stage: str
    status: str
    value: float | None
    limit: float | None
    unit: str
    message: str = ""

    @property
    def margin(self) -> float | None:
        """|value − limit| / |limit|, > 0 while the check passes, < 0 when it fails; None
        without a finite value and a non-zero limit."""
        v, lim = self.value, self.limit
        if v is None or lim is None or not (math.isfinite(v) and math.isfinite(lim)) or not lim:
            return None
        m = abs(v - lim) / abs(lim)
        return m if self.status in ("pass",) else -m


@dataclass
class Side:
    label: str
    layout: str | None
    results: dict                        # key → (value, unit)
    checks: dict | None                  # id → CheckView; None: the document holds none
    inputs: dict | None = None           # dotted spec path → value as written (a spec only)
    document: bool = False               # a saved document: compared on what it holds
    units: dict = dataclasses.field(default_factory=dict)   # JSON key → unit (a spec's run:
    #   document_units), for the keys of a saved document whose suffix names none


