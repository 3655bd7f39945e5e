"""Safe YAML loading with a line number for every key and item.

Functions
---------
load_yaml(path)   → (data, LineMap, raw bytes); raises SpecErrors with file:line messages

Only ``yaml.SafeLoader`` is used: Python object tags (``!!python/object``…)
are refused, never constructed.  Duplicate keys, which YAML would silently
resolve to the last one, are reported as errors.  The file is only read.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .errors import SpecError, SpecErrors

try:  # the C loader is ~10× faster; its safe variant refuses object tags too
    _Loader = yaml.CSafeLoader
except AttributeError:  # pragma: no cover - pyyaml without libyaml
    _Loader = yaml.SafeLoader


@dataclass
class LineMap:
    """Path (tuple of keys / indices) → 1-based line of that key or item."""

    lines: dict[tuple, int] = field(default_factory=dict)

    def line(self, path) -> int:
        """Line of ``path``, or of its nearest ancestor that is in the file."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), 1)


    def path_at(self, line: int) -> str:
        """Dotted path of the deepest key or item that starts on ``line``."""
        on_line = [p for p, ln in self.lines.items() if ln == line]
        keys = [p for p in on_line if p and isinstance(p[-1], str)]
        best = max(keys or on_line, key=len, default=())
        return _dotted(best)


def _walk(node, path, lines: LineMap, errors: list, file: str):
    lines.lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for knode, vnode in node.value:
            key = knode.value if isinstance(knode, yaml.ScalarNode) else None
            kline = knode.start_mark.line + 1
            if key in seen:
                errors.append(SpecError(file, kline, _dotted(path + (key,)),
                                        f"duplicate key (first given on line {seen[key]})"))
                continue
            seen[key] = kline
            lines.lines[path + (key,)] = kline
            _walk(vnode, path + (key,), lines, errors, file)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines.lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines, errors, file)


def _dotted(path) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out or "<document>"


def load_yaml(path: str | Path, raw: bytes | None = None):
    """Read ``path`` once, safely; return (data, LineMap, raw bytes).  Raises SpecErrors.

    ``raw``: the file's bytes when they do not come from disk (e.g. ``git show``);
    ``path`` then only names it in messages.
    """
    file = str(path)
    try:
        raw = Path(path).read_bytes() if raw is None else raw
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise SpecErrors([SpecError(file, 0, "<document>", "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"cannot read: {exc}")]) from None
    lines = LineMap()
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                raise SpecErrors([SpecError(file, 1, "<document>", "the spec is empty")])
            errors: list[SpecError] = []
            _walk(node, (), lines, errors, file)
            if errors:
                raise SpecErrors(errors)
            data = loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 1
        msg = " ".join(str(p) for p in (exc.context, exc.problem) if p)
        if "python/" in msg or "could not determine a constructor" in msg:
            msg = f"tag not allowed (only plain YAML is read): {exc.problem}"
        raise SpecErrors([SpecError(file, line, lines.path_at(line), f"YAML: {msg}")]) from None
    except yaml.YAMLError as exc:
        raise SpecErrors([SpecError(file, 1, "<document>", f"YAML: {exc}")]) from None
    if not isinstance(data, dict):
        raise SpecErrors([SpecError(file, 1, "<document>",
                                    f"the spec must be a mapping of sections, got {type(data).__name__}")])
    return data, lines, raw
