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
    out = list(map(float, ("%.10g " * v.size % tuple(v.tolist())).split()))
    if not np.isfinite(v).all():
        out = [x if math.isfinite(x) else None for x in out]
    return out


def _value(v, unit=None):
    t = type(v)
    if t is float or t is np.float64 or t is int:           # the common cases first: _num
        x = to_unit(float(v), unit) if unit else float(v)
        return float(f"{x:.10g}") if math.isfinite(x) else None
    if t is str or v is None:
        return v
    if isinstance(v, np.ndarray):
        if v.dtype.kind == "b":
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


_FIELDS: dict = {}


def _fields(cls) -> tuple:
    """(attribute, JSON key, unit) of each field of result class ``cls`` that the JSON
    writes (figure data, ``json=False``, left out): worked out once per class."""
    plan = _FIELDS.get(cls)
    if plan is None:
        plan = []
        for f in dataclasses.fields(cls):
            if f.metadata.get("json") is False:   # figure data (frequency responses)
                continue
            unit = f.metadata.get("unit")
            key = f"{f.name}_{json_suffix(unit)}" if unit and json_suffix(unit) else f.name
            plan.append((f.name, key, unit))
        plan = _FIELDS[cls] = tuple(plan)
    return plan


def serialize(obj) -> dict:
    """A result dataclass → dict with unit-suffixed keys."""
    return {key: _value(getattr(obj, name), unit) for name, key, unit in _fields(type(obj))}


def document(run, strict: bool = False) -> dict:
    return {
        "spec": {"path": run.spec_path, "name": run.spec_name, "sha256": run.spec_sha256,
                 "cvtsize_version": run.version},
        "passed": run.passed(strict),
        "strict": strict,
        "checks": [_check(c) for c in run.checks],
        "results": {s.name: serialize(s.result) for s in run.stages},
    }


_ATOMS = frozenset((str, float, int, bool, type(None)))


def _check(c) -> dict:
    """``dict(dataclasses.asdict(c), status=c.status)``: a check's fields and its status (the
    fields as they are when every one is a str, number, bool or None: asdict's copy is they)."""
    d = {f.name: getattr(c, f.name) for f in dataclasses.fields(c)}
    if not set(map(type, d.values())) <= _ATOMS:
        d = dataclasses.asdict(c)
    d["status"] = c.status
    return d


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


#: the element types of an array that ``dumps`` writes on one line (exact types)
_SCALARS = frozenset((float, int, bool, type(None)))
#: a one-line array: json's C encoder, as ``json.dumps(o, allow_nan=False)``
_one_line = json.JSONEncoder(allow_nan=False).encode
_string = json.encoder.encode_basestring          # a string as json writes it (UTF-8)


def _float(x: float) -> str:
    if x - x == 0:                                  # finite (NaN and ±inf are not JSON)
        return float.__repr__(x)
    raise ValueError(f"Out of range float values are not JSON compliant: {x!r}")


#: the text of a value of exactly these types (any other goes through ``_write``)
_LEAVES = {str: _string, float: _float, int: int.__repr__, type(None): lambda _: "null",
           bool: lambda b: "true" if b else "false"}


def dumps(doc) -> str:
    """``doc`` as indented JSON (2 spaces, UTF-8, no NaN) with every array of numbers — a
    list of numbers, booleans and nulls, or a OneLine — on one line (``[1.5, 2.0, null]``):
    a quantity's values read as one row.  The text is what ``json.dumps(doc, indent=2,
    ensure_ascii=False, allow_nan=False)`` writes with those arrays on one line
    (tests/test_jsonout.py): the arrays by json's C encoder, the skeleton here (the standard
    library's indented encoder is Python's, ~1 µs per element)."""
    out: list[str] = []
    _write(doc, "", out)
    out.append("\n")
    return "".join(out)


def _write(o, ind: str, out: list) -> None:
    """Append ``o`` to ``out`` as indented JSON, its lines after the first indented ``ind``."""
    if isinstance(o, dict):
        if not o:
            out.append("{}")
            return
        inner = ind + "  "
        if set(map(type, o.values())) <= _FLAT:
            out.append("{\n" + inner + _flat(inner)(o)[1:-1] + "\n" + ind + "}")
            return
        leaves, sep = _LEAVES, "{\n" + inner
        for k, v in o.items():
            key = _string(k) if type(k) is str else _key(k)
            leaf = leaves.get(type(v))
            if leaf is None:
                out.append(f"{sep}{key}: ")
                _write(v, inner, out)
            else:
                out.append(f"{sep}{key}: {leaf(v)}")
            sep = ",\n" + inner
        out.append("\n" + ind + "}")
    elif isinstance(o, list):
        types = set(map(type, o))
        if o and types <= _SCALARS:
            out.append(_one_line(o))
            return
        if not o:
            out.append("[]")
            return
        inner = ind + "  "
        if types <= _FLAT:
            out.append("[\n" + inner + _flat(inner)(o)[1:-1] + "\n" + ind + "]")
            return
        sep = "[\n" + inner
        for v in o:
            out.append(sep)
            _write(v, inner, out)
            sep = ",\n" + inner
        out.append("\n" + ind + "]")
    elif isinstance(o, OneLine):
        out.append(o.text())
    else:                       # a leaf of another type, a tuple, …: as the standard library
        leaf = _LEAVES.get(type(o))
        out.append(leaf(o) if leaf else _stdlib(o).replace("\n", "\n" + ind))


#: the exact types of the items of a container written by one call of json's C encoder
_FLAT = frozenset(_LEAVES)
_FLATS: dict = {}


def _flat(inner: str):
    """json's C encoder with the items of a container on lines of their own at ``inner``
    (its item separator is ",\n" + inner): for a container of leaves only."""
    enc = _FLATS.get(inner)
    if enc is None:
        enc = _FLATS[inner] = json.JSONEncoder(ensure_ascii=False, allow_nan=False,
                                               separators=(",\n" + inner, ": ")).encode
    return enc


def _stdlib(o) -> str:
    """``o`` as the standard library's indented encoder writes it (its errors too)."""
    return json.dumps(o, indent=2, ensure_ascii=False, allow_nan=False)


def _key(k) -> str:
    """A key that is not a str, as the standard library writes it (1.5 → "1.5", True →
    "true"; a TypeError for a key JSON cannot hold)."""
    return _stdlib({k: None})[4:-8]
