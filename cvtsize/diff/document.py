"""The saved-document side of `cvtsize diff`: a JSON document — the output of ``cvtsize check
SPEC -f json`` or a curated subset of it (a golden file) — read, checked and flattened into the
keys a diff compares (cvtsize/diff/).

Functions
---------
read_document(raw)            → the JSON document (DocumentError with its line when it is not)
flatten_document(results)     → {key: (value, unit)} from a document's ``results``: keys as in
                                 the JSON, the unit from the key's suffix (units.unit_of_json_key)
side_of_document(label, doc)  → diff.Side
"""
from __future__ import annotations

import json
import math

import numpy as np

from ..units import unit_of_json_key
from .sides import CheckView, Side, drop_duplicates, extremes, labels


class DocumentError(Exception):
    """A saved document that cannot be read: ``message`` at ``line`` (0: the whole file)."""

    def __init__(self, message: str, line: int = 0):
        super().__init__(message)
        self.line = line


def _walk_document(v, key: str, out: dict):
    if isinstance(v, dict):
        for k, x in v.items():
            _walk_document(x, f"{key}.{k}", out)
    elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
        for lab, item in zip(labels(v, lambda o, n: o.get(n)), v):
            _walk_document(item, f"{key}[{lab}]", out)
    elif isinstance(v, list):
        nums = [x for x in np.ravel(np.array(v, dtype=object))
                if isinstance(x, (int, float)) and not isinstance(x, bool)]
        if nums:
            extremes(key, np.array(nums, dtype=float), unit_of_json_key(key), out)
    elif v is None:
        out[key] = (math.nan, unit_of_json_key(key))        # an undefined value
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        out[key] = (float(v), unit_of_json_key(key))


def flatten_document(results: dict) -> dict[str, tuple[float, str]]:
    """A JSON document's ``results`` ({stage: {...}}) → {key: (value, unit)}: records in lists
    by their label, number arrays by min and max, ``null`` as NaN; text and flags left out."""
    out: dict[str, tuple[float, str]] = {}
    for stage, v in results.items():
        _walk_document(v, stage, out)
    return drop_duplicates(out)


def _layout_of(results: dict) -> str | None:
    from ..pipeline import LAYOUT_STAGES

    names = set(results) - {"plausibility"}
    for layout, stages in LAYOUT_STAGES.items():
        if names and names <= {m.NAME for m in stages()}:
            return layout
    return None


def side_of_document(label: str, doc: dict) -> Side:
    """A saved document's side (``cvtsize check -f json`` or a subset of it)."""
    results = doc.get("results") or {}
    checks = None
    if "checks" in doc:
        checks = {c["id"]: CheckView(c.get("stage") or c["id"].split(".")[0], c.get("status", ""),
                                     c.get("value"), c.get("limit"), c.get("unit", "-"),
                                     c.get("message", ""))
                  for c in doc["checks"]}
    flat = flatten_document(results)
    if _number(doc.get("exit_code")):
        flat["exit_code"] = (float(doc["exit_code"]), "-")
    return Side(label, _layout_of(results), flat, checks, document=True)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def read_document(raw: bytes) -> dict:
    """The JSON document in ``raw``: one spec's (``{"runs": [one]}`` too)."""
    try:
        doc = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise DocumentError("not UTF-8 text")
    except json.JSONDecodeError as exc:
        raise DocumentError(f"not JSON: {exc.msg}", exc.lineno)
    if isinstance(doc, dict) and isinstance(doc.get("runs"), list):
        if len(doc["runs"]) != 1:
            raise DocumentError(f"holds {len(doc['runs'])} runs; a diff compares one spec's "
                                "document (`cvtsize check SPEC -f json`)")
        doc = doc["runs"][0]
    ok = (isinstance(doc, dict) and isinstance(doc.get("results", {}), dict)
          and isinstance(doc.get("checks", []), list)
          and all(isinstance(c, dict) and isinstance(c.get("id"), str)
                  for c in doc.get("checks", [])))
    if not ok or not ({"results", "checks"} & set(doc)):
        raise DocumentError("not a cvtsize document: expected {\"checks\": [{\"id\": …}, …], "
                            "\"results\": {stage: {…}}} (`cvtsize check SPEC -f json`)")
    return doc
