"""The spec's JSON Schema, for editors (yaml-language-server) and other tools.

Functions
---------
json_schema()   → dict, JSON Schema draft-07, generated from the pydantic models

pydantic writes draft 2020-12 (``$defs``, ``$ref`` with sibling keywords).
yaml-language-server — the engine behind VS Code's and most editors' YAML
support — validates with draft-07 (redhat-developer/yaml-language-server
#856: newer drafts are not supported), where keywords next to a ``$ref`` are
ignored.  So the schema is rewritten to draft-07: ``$defs`` → ``definitions``
and a ``$ref`` with siblings wrapped in ``allOf``, so that descriptions,
units (``x-unit``) and defaults survive.  A bare number must lie in the field's
range (in its default unit); a string with a unit is checked by cvtsize itself.
"""
from __future__ import annotations

SCHEMA_URL = "http://json-schema.org/draft-07/schema#"



def _draft7(node):
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            k = "definitions" if k == "$defs" else k
            out[k] = _draft7(v)
        ref = out.get("$ref")
        if isinstance(ref, str):
            out["$ref"] = ref.replace("#/$defs/", "#/definitions/")
            if len(out) > 1:
                siblings = {k: v for k, v in out.items() if k != "$ref"}
                return {**siblings, "allOf": [{"$ref": out["$ref"]}]}
        return out
    if isinstance(node, list):
        return [_draft7(v) for v in node]
    return node


def json_schema() -> dict:
    """The spec's JSON Schema (draft-07), with descriptions, units and ranges.

    The layouts are a union on ``layout``; draft-07 has no discriminator, so each layout's
    model applies through ``if``/``then`` on the value of ``layout`` (absent: 'pto'), which
    keeps an editor's messages on the right layout's keys.
    """
    from pydantic import TypeAdapter

    from .. import __version__
    from .model import current

    ns = current()
    union = _draft7(TypeAdapter(ns.Spec).json_schema(mode="validation"))
    branches = []
    for name, cls in ns.layouts.items():
        cond = {"properties": {"layout": {"const": name}}}
        if cls.model_fields["layout"].is_required():
            cond["required"] = ["layout"]
        branches.append({"if": cond, "then": {"$ref": f"#/definitions/{cls.__name__}"}})
    return {
        "$schema": SCHEMA_URL,
        "title": f"cvtsize spec (cvtsize {__version__})",
        "description": "A cvtsize design spec; ``layout`` chooses the system (default 'pto').",
        "type": "object",
        "properties": {"layout": {"enum": list(ns.layouts), "default": "pto",
                                  "description": "pto: engine → belt → variator → belt → "
                                                 "generator; scvt: a series CVT"}},
        "required": ["engine"],
        "allOf": branches,
        "definitions": union["definitions"],
    }
