"""Where each input of a run came from: the spec, a default, or a marked assumption.

Functions
---------
defaults_used(spec)          → [Provenance]  every field the spec left to its default
assumptions(text, lines)     → [Provenance]  every value whose comment says ``ASSUMPTION``
built_in(spec)               → [Provenance]  the named numerical defaults of its sections
provenance(loaded)           → assumptions + defaults_used + built_in

A reviewer approves a design from the report; the report therefore lists each
default the run filled in (with its value and unit) and each spec value its
author marked ``# ASSUMPTION: …`` (with the comment, continued on the
comment-only lines right below it that are indented further than the value's key).
"""
from __future__ import annotations

import re

from .. import defaults
from ..records import dataclass
from ..units import pretty, to_unit
from ..fields import unit_of
from ..section import Section


@dataclass(frozen=True)
class Provenance:
    kind: str        # "default" | "assumption"
    path: str        # dotted spec path
    line: int        # line in the spec (0 for a default: it is not in the file)
    value: str       # as shown (with unit)
    note: str        # the assumption's comment, or the field's description


def _show(value, unit: str) -> str:
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, float) and unit:
        shown = to_unit(value, unit) if unit != "-" else value
        return f"{shown:.6g}" + ("" if unit == "-" else f" {pretty(unit)}")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v, unit) for v in value) + "]"
    return str(value)


def defaults_used(spec: Section, prefix: str = "") -> list[Provenance]:
    """Every leaf field of ``spec`` that the spec file did not set (recursing into sections)."""
    out: list[Provenance] = []
    for name, info in type(spec).model_fields.items():
        value = getattr(spec, name)
        path = f"{prefix}.{name}" if prefix else name
        if isinstance(value, Section):
            out.extend(defaults_used(value, path))
        elif isinstance(value, list) and value and isinstance(value[0], Section):
            for i, item in enumerate(value):
                out.extend(defaults_used(item, f"{path}[{i}]"))
        elif name not in spec.model_fields_set and value is not None:
            desc = (info.description or "").split(" [")[0]
            extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
            shown = extra.get("x-default-text") or _show(value, unit_of(info))
            out.append(Provenance("default", path, 0, shown, desc))
    return out


_MARK = re.compile(r"#\s*ASSUMPTION\b:?\s*(.*)$")
_COMMENT_ONLY = re.compile(r"^(\s*)#\s?(.*)$")


def assumptions(text: str, lines) -> list[Provenance]:
    """Spec values marked ``# ASSUMPTION`` in a trailing comment (header comments skipped)."""
    src = text.splitlines()
    out: list[Provenance] = []
    for i, line in enumerate(src):
        m = _MARK.search(line)
        if not m or _COMMENT_ONLY.match(line):
            continue
        note = [m.group(1).strip()]
        col = m.start()
        own = len(line) - len(line.lstrip())     # the value line's own indentation
        j = i + 1   # continuation: the comment-only lines right below, indented past the key
        while j < len(src):
            c = _COMMENT_ONLY.match(src[j])
            if not c or len(c.group(1)) <= own or _MARK.search(src[j]):
                break
            note.append(c.group(2).strip())
            j += 1
        code = line[:col].rstrip()
        value = code.split(":", 1)[1].strip() if ":" in code else ""
        path = lines.path_at(i + 1)
        out.append(Provenance("assumption", path, i + 1, value or "(section)",
                              " ".join(n for n in note if n)))
    return out


def built_in(spec) -> list[Provenance]:
    """The named numerical defaults (cvtsize/defaults.py) of every section the spec has: the
    spec cannot set them, the report shows them."""
    return [Provenance("default", f"{section} · {name}", 0, _show(getattr(defaults, name), unit),
                       "built in (cvtsize/defaults.py, not a spec field): " + note)
            for name, (section, unit, note) in defaults.ABOUT.items()
            if getattr(spec, section, None) is not None]


def provenance(loaded, text: str) -> list[Provenance]:
    return assumptions(text, loaded.lines) + defaults_used(loaded.spec) + built_in(loaded.spec)
