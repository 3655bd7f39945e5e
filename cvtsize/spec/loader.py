"""Safe YAML loading with a line number for every key and item.

Functions
---------
load_yaml(path)   → (data, LineMap, raw bytes); raises SpecErrors with file:line messages

Only ``yaml.SafeLoader`` is used: Python object tags (``!!python/object``…)
are refused, never constructed.  Duplicate keys, which YAML would silently
resolve to the last one, are reported as errors.  The file is only read.
"""
from __future__ import annotations

from dataclasses import field
from pathlib import Path

import yaml

from ..records import dataclass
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
        on_line = self._by_line().get(line, [])
        keys = [p for p in on_line if p and isinstance(p[-1], str)]
        best = max(keys or on_line, key=len, default=())
        return dotted(best)

    def _by_line(self) -> dict[int, list]:
        """Line → the paths on it, in the map's order; made once (again if paths were added
        since: the map only grows while the file is read)."""
        cached = self.__dict__.get("_index")
        if cached is None or cached[0] != len(self.lines):
            index: dict[int, list] = {}
            for p, ln in self.lines.items():
                index.setdefault(ln, []).append(p)
            cached = self.__dict__["_index"] = (len(self.lines), index)
        return cached[1]


# A spec is a few kilobytes of plain YAML; anything far beyond is a mistake or an attack.
MAX_BYTES = 1_000_000          # file size
MAX_NODES = 50_000             # nodes after alias expansion (a spec has ~1 000)
MAX_DEPTH = 40                 # nesting levels (a spec has ~6)


class _Budget:
    def __init__(self):
        self.nodes = 0


def _key_error(knode, path):
    """A key must be a plain name: not a mapping, list, date, number or null."""
    if not isinstance(knode, yaml.ScalarNode):
        return "a key must be a plain name, not a mapping or a list (a complex '? ' key)"
    if knode.tag != "tag:yaml.org,2002:str":
        kind = knode.tag.rsplit(":", 1)[-1]
        return (f"key {knode.value!r} is read by YAML as a {kind}, not a name: quote it or use "
                "a name")
    return None


def _walk(node, path, lines: LineMap, errors: list, file: str, *, budget=None, stack=()):
    """Record the line of every key and item; refuse what cannot be a spec: duplicate or
    non-name keys, recursive aliases, more than MAX_DEPTH levels, more than MAX_NODES nodes
    once aliases are expanded (an 'alias bomb')."""
    budget = budget or _Budget()
    budget.nodes += 1
    line = node.start_mark.line + 1
    if budget.nodes > MAX_NODES:
        raise SpecErrors([SpecError(file, line, dotted(path), f"the YAML expands to more than "
                                    f"{MAX_NODES} values (aliases repeated into themselves?): "
                                    "a spec has about a thousand")])
    if len(stack) > MAX_DEPTH:
        raise SpecErrors([SpecError(file, line, dotted(path), f"nested more than {MAX_DEPTH} "
                                    "levels deep: a spec has about six")])
    if any(node is n for n in stack):
        raise SpecErrors([SpecError(file, line, dotted(path), "a recursive alias (an anchor "
                                    "used inside itself) is not allowed")])
    lines.lines.setdefault(path, line)
    stack = stack + (node,)
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for knode, vnode in node.value:
            kline = knode.start_mark.line + 1
            bad = _key_error(knode, path)
            if bad:
                errors.append(SpecError(file, kline, dotted(path), bad))
                continue
            key = knode.value
            if key in seen:
                errors.append(SpecError(file, kline, dotted(path + (key,)),
                                        f"duplicate key (first given on line {seen[key]})"))
                continue
            seen[key] = kline
            lines.lines[path + (key,)] = kline
            _walk(vnode, path + (key,), lines, errors, file, budget=budget, stack=stack)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines.lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines, errors, file, budget=budget, stack=stack)


def dotted(path) -> str:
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
        if raw is None:
            p = Path(path)
            if p.exists() and not p.is_file():
                raise SpecErrors([SpecError(file, 0, "<document>", "not a regular file")])
            with open(p, "rb") as f:     # never more than the limit (and one byte)
                raw = f.read(MAX_BYTES + 1)
        if len(raw) > MAX_BYTES:
            raise SpecErrors([SpecError(file, 0, "<document>", f"more than {MAX_BYTES} bytes: a "
                                        f"spec is a few kB (limit {MAX_BYTES})")])
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise SpecErrors([SpecError(file, 0, "<document>", "file not found")]) from None
    except UnicodeDecodeError as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"not UTF-8 text ({exc.reason} at "
                                    f"byte {exc.start})")]) from None
    except OSError as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"cannot read: {exc.strerror or exc}")]) \
            from None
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
