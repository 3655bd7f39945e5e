"""The sized spec: the base spec's text with the optimum's values written at their paths,
every other byte kept — comments, order, quoting, layout (ruamel.yaml's round-trip loader
says where each value is written; only those scalars are replaced).

A value is written in the unit its author used there ("64.2 mm" → "58.313 mm"; a bare
number stays bare, in the field's unit), at 12 significant digits.

sized_text(study, x)        → the sized spec's text
write(study, x, path)       write it atomically
verify(path, stages)        → (passed, failed check ids): the written spec loaded and run as
                              `cvtsize check` runs it (stages: static leaves out control and
                              the simulation, as the study did)
"""
from __future__ import annotations

import os
import re
from pathlib import Path

#: significant digits of a written value
DIGITS = 12


def _unit_written(old, field) -> str | None:
    """The unit the author wrote a value in ('mm' of '64.2 mm'; None for a bare number)."""
    import re

    if isinstance(old, str):
        m = re.match(r"^\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*(.*?)\s*$", old)
        if m and m.group(1):
            return m.group(1)
    return None


def _format(x_si: float, field, old):
    """The value to write: a bare number in the field's unit, or "<number> <unit>" in the
    unit the author wrote."""
    from ..units import si_factor

    if field.integer:
        return int(round(x_si))
    unit = _unit_written(old, field)
    shown = x_si / si_factor(unit or field.unit)
    number = float(f"{shown:.{DIGITS}g}")
    number = int(number) if number.is_integer() and abs(number) < 1e15 else number
    return number if unit is None else f"{number!r} {unit}"


def _get(doc, parts):
    node = doc
    for p in parts:
        try:
            node = node[p]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def _position(doc, parts):
    """(line, column), 0-based, where the value at ``parts`` starts in the text (ruamel)."""
    node = doc
    for p in parts[:-1]:
        node = node[p]
    last = parts[-1]
    return node.lc.item(last) if isinstance(last, int) else node.lc.value(last)


#: a scalar as written: quoted, or plain up to a comment, a flow separator or the line's end
SCALAR = re.compile(r"""'(?:[^']|'')*'|"(?:[^"\\]|\\.)*"|[^,\]}#\n]*?(?=\s+#|\s*[,\]}]|\s*$)""")


def sized_text(study, x) -> str:
    """The base spec's text with design variable j's value ``x[j]`` (SI) at its paths: only
    those scalars change; every other byte (comments, order, quoting, layout) is the
    author's.  ruamel.yaml's round-trip loader says where each value is written."""
    from ruamel.yaml import YAML

    text = study.base.text
    doc = YAML(typ="rt").load(text)
    lines = text.splitlines(keepends=True)
    edits = []
    for v, value in zip(study.design, x):
        for f in v.fields:
            line, col = _position(doc, f.parts)
            m = SCALAR.match(lines[line], col)
            new = _format(float(value), f, _get(doc, f.parts))
            edits.append((line, col, m.end() if m else col, str(new)))
    for line, start, end, new in sorted(edits, reverse=True):
        rest = lines[line][end:]
        gap = len(rest) - len(rest.lstrip(" "))
        if rest.lstrip(" ").startswith("#"):   # the comment keeps its column where it can
            rest = " " * max(1, gap - (len(new) - (end - start))) + rest.lstrip(" ")
        lines[line] = lines[line][:start] + new + rest
    return "".join(lines)


def write(study, x, path) -> None:
    path = Path(path)
    text = sized_text(study, x)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8", newline="\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def verify(path, stages: str = "static") -> tuple[bool, list[str]]:
    """Load the written spec and run it: (passed, the failed error checks)."""
    from ..spec import load_spec
    from .evaluate import run_stages

    run = run_stages(load_spec(path), stages)
    return run.passed(), [c.id for c in run.failed()]
