"""Spec paths a study varies: ``load.power``, ``hydraulics.acceleration.acceleration[1]``.

A path names one numeric field of the base spec's layout model (a quantity field ``Q`` or a
plain number); list items go by index.  The field's own validator reads a value written in
the spec's units ("20 kW", or a bare number in the field's default unit) into SI and refuses
one outside the field's physical range, with the field's own message.

Functions
---------
parse(path)            → parts: ("hydraulics", "acceleration", "acceleration", 1)
resolve(path, base)    → Field (kind, display unit, SI reader); raises PathError
apply(data, parts, v)  write the display-unit number ``v`` at ``parts`` of a spec's data
"""
from __future__ import annotations

import difflib
import re
import typing
from typing import Callable

from ..records import dataclass

_PATH = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*|\[\d+\])*$")
_PART = re.compile(r"([A-Za-z_]\w*)|\[(\d+)\]")


class PathError(ValueError):
    """A path the study cannot vary (message for the user)."""


@dataclass(frozen=True)
class Field:
    """A numeric spec field at ``path``: values are read by ``read`` (spec units → SI) and
    shown in ``unit`` (the unit a bare number of the field is read in)."""

    path: str
    parts: tuple
    kind: str            # units.KINDS key ("dimensionless" for plain numbers)
    unit: str            # display unit ("-" when none)
    integer: bool        # an int field (a count): only whole values
    read: Callable       # value as written (number or "20 kW") → SI float; ValueError
    description: str = ""


def parse(path: str) -> tuple:
    """``a.b[1].c`` → ("a", "b", 1, "c"); PathError when it is not a dotted path."""
    if not isinstance(path, str) or not _PATH.match(path):
        raise PathError(f"{path!r} is not a spec path like 'load.power' or "
                        "'hydraulics.acceleration.acceleration[1]'")
    return tuple(int(i) if i else k for k, i in _PART.findall(path))


def _branches(annotation) -> list:
    """The alternatives of an annotation: Optional/Union split, None dropped."""
    if typing.get_origin(annotation) is typing.Union:
        return [a for a in typing.get_args(annotation) if a is not type(None)]
    return [annotation]


def _model(annotation):
    from ..section import Section

    for a in _branches(annotation):
        if isinstance(a, type) and issubclass(a, Section):
            return a
    return None


def _list_item(annotation):
    for a in _branches(annotation):
        if typing.get_origin(a) is list:
            return typing.get_args(a)[0]
    return None


def _metadata(annotation) -> list:
    return list(getattr(annotation, "__metadata__", ())) if typing.get_origin(annotation) \
        is typing.Annotated else []


def _leaf(annotation, metadata, description):
    """(kind, unit, integer, read) of a numeric annotation, or None (not a number)."""
    from ..section import quantity_of

    for a in _branches(annotation):
        meta = list(metadata) + _metadata(a)
        base = typing.get_args(a)[0] if typing.get_origin(a) is typing.Annotated else a
        if base not in (float, int) or base is bool:
            continue
        schema = next((m.json_schema for m in meta if isinstance(getattr(m, "json_schema", None),
                                                                 dict)), {})
        q = quantity_of(meta)
        if q is not None and "x-kind" in schema:
            return schema["x-kind"], schema.get("x-unit", "-"), False, q.func
        from ..section.twin import adapter as pydantic_adapter

        adapter = pydantic_adapter(typing.Annotated[(base, *meta)] if meta else base)

        def read(v, adapter=adapter):
            from pydantic import ValidationError

            try:
                return float(adapter.validate_python(v))
            except ValidationError as exc:
                raise ValueError(exc.errors(include_url=False)[0]["msg"]) from None

        return "dimensionless", "-", base is int, read
    return None


def _step_field(cls, part, done):
    fields = cls.model_fields
    if part not in fields:
        close = difflib.get_close_matches(part, list(fields), n=1)
        hint = (f" (did you mean {'.'.join(map(str, done + (close[0],)))!r}?)" if close
                else f" (keys there: {', '.join(fields)})")
        raise PathError(f"{_dotted(done + (part,))!r} is not in the spec{hint}")
    info = fields[part]
    from ..section import Field as constrained

    own = [constrained(**info.constraints)] if info.constraints else []
    return info.annotation, list(info.metadata) + own, info.description or ""


def _step_index(annotation, node, part, done):
    item = _list_item(annotation)
    if item is None:
        raise PathError(f"{_dotted(done)!r} is not a list: [{part}] names no item")
    if not isinstance(node, list):
        raise PathError(f"{_dotted(done)!r} is not in the base spec: an item [{part}] can only "
                        "be varied where the base spec lists it")
    if part >= len(node):
        raise PathError(f"{_dotted(done)!r} has {len(node)} items in the base spec: "
                        f"[{part}] is beyond them (the first is [0])")
    return item


def resolve(path: str, base_data: dict) -> Field:
    """The numeric field at ``path`` of the base spec (its data as written: the layout and
    the lists it has); PathError with a did-you-mean when there is none."""
    from ..spec import model

    parts = parse(path)
    ns = model.current()
    layout = model.layout_of(base_data)
    cls = ns.layouts.get(layout) if isinstance(layout, str) else None
    if cls is None:
        raise PathError(f"the base spec's layout {layout!r} is not known")
    annotation, metadata, description, node, done = cls, [], "", base_data, ()
    for part in parts:
        if isinstance(part, int):
            annotation, metadata = _step_index(annotation, node, part, done), []
            node = node[part]
        else:
            sub = _model(annotation)
            if sub is None:
                raise PathError(f"{_dotted(done)!r} is a value, not a section: "
                                f"{_dotted(done + (part,))!r} names nothing in it")
            annotation, metadata, description = _step_field(sub, part, done)
            node = node.get(part) if isinstance(node, dict) else None
        done = done + (part,)
    if _model(annotation) is not None or _list_item(annotation) is not None:
        what = "a section" if _model(annotation) is not None else "a list (name an item: [0])"
        raise PathError(f"{path!r} is {what}, not a number")
    leaf = _leaf(annotation, metadata, description)
    if leaf is None:
        raise PathError(f"{path!r} is not numeric (a name, a choice or a switch): a study varies "
                        "numbers")
    kind, unit, integer, read = leaf
    return Field(path, parts, kind, unit, integer, read, description)


def _dotted(parts) -> str:
    from ..spec.loader import dotted

    return dotted(parts)


def apply(data: dict, parts: tuple, value) -> None:
    """Write ``value`` (a bare number in the field's display unit) at ``parts`` of ``data``,
    creating missing sections (dicts) on the way; list items must exist."""
    node = data
    for here, nxt in zip(parts[:-1], parts[1:]):
        if isinstance(here, int):
            node = node[here]
            continue
        if not isinstance(node.get(here), (dict, list)):
            node[here] = [] if isinstance(nxt, int) else {}
        node = node[here]
    node[parts[-1]] = value
