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


def _fill(pending: list) -> None:
    """Fill each list of ``pending`` — (list, 1-D array) pairs — with ``_num`` of every
    element of its array (the same 10 significant digits; null where undefined), all the
    arrays of a document rounded at once (``_round10``)."""
    if not pending:
        return
    arrays = [np.asarray(v, dtype=float).ravel() for _, v in pending]
    flat = np.concatenate(arrays)
    rounded = _round10(flat).tolist()
    finite = bool(np.isfinite(flat).all())
    i = 0
    for (out, _), v in zip(pending, arrays):
        out[:] = rounded[i:i + v.size]
        i += v.size
        if not finite and not np.isfinite(v).all():
            out[:] = [x if math.isfinite(x) else None for x in out]


#: 10⁰ … 10²²: every one a double exactly
_P10 = 10.0 ** np.arange(23)
#: a scaled value within this of a half is rounded by "%.10g" instead (its product or
#: quotient is off by at most half an ulp of 10¹⁰, 1e-6)
_TIE = 1e-5


def _round10(v: np.ndarray) -> np.ndarray:
    """``float("%.10g" % x)`` of each element, vectorized: x scaled by 10^k to ten digits
    before the point (k = 9 − ⌊log₁₀|x|⌋, |k| ≤ 22, so that 10^k is exact and the one
    product or quotient is correctly rounded), rounded to the integer m, and m / 10^k,
    again one correctly rounded operation on exact operands: the double nearest the
    decimal m·10^−k, which is what float() of the 10-digit text gives.  An element
    whose scaled value lies within _TIE of a half (the rounding could go either way),
    whose m is not 10⁹ … 10¹⁰ (⌊log₁₀⌋ off by one at a power of ten), or outside
    1e-13 … 1e32 (0, NaN, ±inf too) is formatted and read back instead.  Both guards are
    margins: tests/test_jsonout.py compares the two routes on random doubles."""
    with np.errstate(all="ignore"):
        a = np.abs(v)
        k = 9 - np.floor(np.log10(a))
        ok = np.abs(k) <= 22          # False for 0, ±inf and NaN (their k is ±inf or NaN)
        k = np.where(ok, k, 0).astype(np.int64)
        p = _P10[np.abs(k)]
        up = k >= 0
        s = np.where(up, a * p, a / p)
        m = np.rint(s)
        ok &= (m >= 1e9) & (m <= 1e10) & (np.abs(s - np.floor(s) - 0.5) > _TIE)
        d = np.copysign(np.where(up, m / p, m * p), v)
    if not ok.all():
        bad = np.flatnonzero(~ok)
        d[bad] = [float(t) for t in ("%.10g " * bad.size % tuple(v[bad].tolist())).split()]
    return d


def _value(v, unit, pending: list):
    """``v`` as the JSON holds it; a float array's list is filled in by ``_fill(pending)``."""
    t = type(v)
    if t is float or t is np.float64 or t is int:           # the common cases first
        return _scalar(v, unit)
    if t is str or v is None:
        return v
    if isinstance(v, np.ndarray):
        if v.dtype.kind == "b":
            return [bool(b) for b in v.tolist()]
        v = to_unit(v, unit) if unit else v
        if v.ndim > 1:
            return [_value(r, None, pending) for r in v]
        out: list = []
        pending.append((out, v))
        return out
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.floating, np.integer)):
        return _scalar(v, unit)
    if dataclasses.is_dataclass(v):
        return _serialize(v, pending)
    if isinstance(v, (list, tuple)):
        return [_value(x, unit, pending) for x in v]
    return v


def _scalar(v, unit):
    """A number in its display ``unit`` (None: as it is), as _num writes it."""
    return _num(to_unit(float(v), unit) if unit else v)


_FIELDS: dict = {}


def json_key(f) -> str:
    """The JSON key of result field ``f``: its name, with the suffix of its display unit
    when that is not plain SI (``engine_speed`` in rpm → ``engine_speed_rpm``)."""
    unit = f.metadata.get("unit")
    return f"{f.name}_{json_suffix(unit)}" if unit and json_suffix(unit) else f.name


def _fields(cls) -> tuple:
    """(attribute, JSON key, unit) of each field of result class ``cls`` that the JSON
    writes (figure data, ``json=False``, left out): worked out once per class."""
    plan = _FIELDS.get(cls)
    if plan is None:
        plan = _FIELDS[cls] = tuple((f.name, json_key(f), f.metadata.get("unit"))
                                    for f in dataclasses.fields(cls)
                                    if f.metadata.get("json") is not False)   # figure data
    return plan


def serialize(obj) -> dict:
    """A result dataclass → dict with unit-suffixed keys."""
    pending: list = []
    out = _serialize(obj, pending)
    _fill(pending)
    return out


def _serialize(obj, pending: list) -> dict:
    return {key: _value(getattr(obj, name), unit, pending)
            for name, key, unit in _fields(type(obj))}


def document(run, strict: bool = False) -> dict:
    pending: list = []
    doc = {
        "spec": {"path": run.spec_path, "name": run.spec_name, "sha256": run.spec_sha256,
                 "cvtsize_version": run.version},
        "passed": run.passed(strict),
        "strict": strict,
        "checks": [_check(c) for c in run.checks],
        "results": {s.name: _serialize(s.result, pending) for s in run.stages},
    }
    _fill(pending)
    return doc


#: the plain JSON values (exact types): what a check holds without a copy; the items of a
#: container ``dumps`` writes by one call of json's C encoder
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
_SCALARS = _ATOMS - {str}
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
    arrays: list = []
    _write(doc, "", out, arrays)
    if arrays:                  # one encoder call for all: its text split between arrays
        texts = _one_line([a for _, a in arrays])[2:-2].split("], [")
        for (i, _), text in zip(arrays, texts):
            out[i] = "[" + text + "]"
    out.append("\n")
    return "".join(out)


def _write(o, ind: str, out: list, arrays: list) -> None:
    """Append ``o`` to ``out`` as indented JSON, its lines after the first indented ``ind``;
    an array of numbers as a place in ``out`` that ``dumps`` fills: (index, list) in
    ``arrays`` (numbers, booleans and nulls only: no bracket in the text of any)."""
    if isinstance(o, dict):
        if not o:
            out.append("{}")
            return
        inner = ind + "  "
        if set(map(type, o.values())) <= _ATOMS:
            out.append("{\n" + inner + _flat(inner)(o)[1:-1] + "\n" + ind + "}")
            return
        leaves, sep = _LEAVES, "{\n" + inner
        for k, v in o.items():
            key = _string(k) if type(k) is str else _key(k)
            leaf = leaves.get(type(v))
            if leaf is None:
                out.append(f"{sep}{key}: ")
                _write(v, inner, out, arrays)
            else:
                out.append(f"{sep}{key}: {leaf(v)}")
            sep = ",\n" + inner
        out.append("\n" + ind + "}")
    elif isinstance(o, list):
        types = set(map(type, o))
        if o and types <= _SCALARS:
            arrays.append((len(out), o))
            out.append("")
            return
        if not o:
            out.append("[]")
            return
        inner = ind + "  "
        if types <= _ATOMS:
            out.append("[\n" + inner + _flat(inner)(o)[1:-1] + "\n" + ind + "]")
            return
        sep = "[\n" + inner
        for v in o:
            out.append(sep)
            _write(v, inner, out, arrays)
            sep = ",\n" + inner
        out.append("\n" + ind + "]")
    elif isinstance(o, OneLine):
        out.append(o.text())
    else:                       # a leaf of another type, a tuple, …: as the standard library
        leaf = _LEAVES.get(type(o))
        out.append(leaf(o) if leaf else _stdlib(o).replace("\n", "\n" + ind))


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
