"""Reading a spec: YAML → validated, SI-valued ``Spec`` with the line of every input.

Functions
---------
load_spec(path)        → LoadedSpec; raises SpecErrors (file:line: path: message)
validate_data(data, lines, file) → Spec (used by load_spec and tests)
data_files(spec, path) → the files a spec names (FRF CSVs, a cycle CSV), resolved
(cross-field rules per layout: spec/consistency.py)
"""
from __future__ import annotations

import difflib
import hashlib
from pathlib import Path

from typing import TYPE_CHECKING

from ..records import dataclass
from .errors import SpecError, SpecErrors
from .loader import LineMap, dotted, load_yaml

if TYPE_CHECKING:
    from .model import Spec

__all__ = ["LoadedSpec", "Spec", "SpecError", "SpecErrors", "data_files", "load_spec",
           "validate_data"]


def __getattr__(name):   # the section models load on first use (model families import .fields)
    if name == "Spec":
        from . import model

        return model.current().Spec
    raise AttributeError(name)


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec with where it came from."""

    path: str
    spec: Spec
    lines: LineMap
    sha256: str
    text: str = ""     # the file as read (for the ASSUMPTION comments and `diff`)
    data: dict | None = None   # the YAML as written, before validation

    def line(self, dotted_or_tuple) -> int:
        if isinstance(dotted_or_tuple, str):
            parts = []
            for p in dotted_or_tuple.replace("]", "").replace("[", ".").split("."):
                parts.append(int(p) if p.isdigit() else p)
            dotted_or_tuple = parts
        return self.lines.line(tuple(dotted_or_tuple))


def _model_at(model, loc):
    """The section class that owns the last element of ``loc``."""
    import typing

    from ..section import Section

    cur = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        if not (isinstance(cur, type) and issubclass(cur, Section)) or part not in cur.model_fields:
            return None
        ann = cur.model_fields[part].annotation
        # unwrap Optional[...] / list[...]
        while True:
            args = [a for a in typing.get_args(ann) if a is not type(None)]
            if isinstance(ann, type) and issubclass(ann, Section):
                break
            sub = [a for a in args if isinstance(a, type) and issubclass(a, Section)]
            if sub:
                ann = sub[0]
                break
            if args and typing.get_origin(ann) in (list, typing.Union):
                ann = args[0]
                continue
            return None
        cur = ann
    return cur if isinstance(cur, type) and issubclass(cur, Section) else None


#: pydantic's wording → the spec's: what the value must be, in the words of a spec
_TYPE_WORDS = {
    "string_type": "text", "list_type": "a list ([a, b, …])", "tuple_type": "a list",
    "dict_type": "a section of keys (key: value lines)", "bool_type": "true or false",
    "bool_parsing": "true or false", "int_type": "a whole number", "int_parsing": "a whole number",
    "int_from_float": "a whole number", "date_type": "a date (YYYY-MM-DD)",
    "date_parsing": "a date (YYYY-MM-DD)", "date_from_datetime_parsing": "a date (YYYY-MM-DD)",
    "model_type": "a section of keys (key: value lines)",
    "model_attributes_type": "a section of keys (key: value lines)",
}


def _got(err) -> str:
    v = err.get("input")
    if isinstance(v, (dict, list)):
        return f"a {'section' if isinstance(v, dict) else 'list'}"
    return repr(v)


def _message(err: dict) -> str:
    """One pydantic error in the words of a spec: what the value must be and what it is —
    never pydantic's own 'Input should be …' or 'Value error, …'."""
    t, msg, ctx = err["type"], err["msg"], err.get("ctx") or {}
    if t == "extra_forbidden":
        return "unknown key"
    if t == "missing":
        return "required key is missing"
    if t in _TYPE_WORDS:
        return f"must be {_TYPE_WORDS[t]}, got {_got(err)}"
    if t == "literal_error":
        return f"must be {ctx.get('expected', msg)}, got {_got(err)}"
    if t in ("float_parsing", "float_type"):
        return f"expected a number or a quantity string like '3000 rpm', got {_got(err)}"
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            return msg[len(prefix):]
    if msg.startswith("Input should be "):
        return f"must be {msg[len('Input should be '):]}, got {_got(err)}"
    return msg


def _merge_branches(found: list) -> list:
    """Errors of one value from the branches of a union ('auto' or a quantity) as one: ``must
    be 'auto', or: cannot read '' as …``."""
    by_loc: dict = {}
    for loc, err, msg in found:
        by_loc.setdefault(loc, []).append((err, msg))
    out = []
    for loc, items in by_loc.items():
        literal = [m for e, m in items if e["type"] == "literal_error"]
        other = [m for e, m in items if e["type"] != "literal_error"]
        if literal and other and all(e["type"] not in ("missing", "extra_forbidden")
                                     for e, _ in items):
            head = literal[0].rsplit(", got ", 1)[0]
            out.append((loc, items[0][0], f"{head}, or: {other[0]}"))
            continue
        out += [(loc, e, m) for e, m in items]
    return out


def _clean_loc(loc) -> tuple:
    """Drop pydantic's union-branch tags ('literal['auto']', 'float', …) from a loc."""
    out = []
    for p in loc:
        if isinstance(p, str) and (p.startswith(("literal[", "function-")) or p == "float"):
            continue
        out.append(p)
    return tuple(out)


def _layout_message(err, loc, cls, layouts) -> str | None:
    """The message for a top-level section that the layout needs or does not have."""
    if len(loc) != 1:
        return None
    key = loc[0]
    name = next(n for n, c in layouts.items() if c is cls)
    if err["type"] == "missing" and key in cls.REQUIRED:
        return f"layout {name!r} needs a '{key}' section"
    if err["type"] == "extra_forbidden":
        other = [n for n, c in layouts.items() if c is not cls and key in c.model_fields]
        if other:
            return f"'{key}' is not used by layout {name!r}"
    return None


def _errors(exc, cls, layouts, lines, file) -> list[SpecError]:
    """The validation errors as spec errors, one per cause: a mistyped key and the required
    key it misses are one error at the typo's line (the root cause), not two."""
    found = []
    for err in exc.errors(include_url=False):
        loc = _clean_loc(err["loc"])
        found.append((loc, err, _layout_message(err, loc, cls, layouts) or _message(err)))
    found = _merge_branches(found)
    missing = {loc for loc, err, _ in found if err["type"] == "missing"}
    errors, seen, dropped = [], set(), set()
    for loc, err, msg in found:
        if err["type"] == "extra_forbidden" and not msg.startswith("'"):
            msg, meant = _unknown_key(cls, loc, missing)
            if meant is not None:
                dropped.add(meant)
        key = (loc, msg)
        if key not in seen:
            seen.add(key)
            errors.append((loc, msg))
    return [SpecError(file, lines.line(loc), dotted(loc), msg) for loc, msg in errors
            if loc not in dropped]


def _unknown_key(cls, loc, missing):
    """(message, the missing key the typo meant or None) for an unknown key at ``loc``."""
    owner = _model_at(cls, loc)
    if owner is None:
        return f"unknown key {loc[-1]!r}", None
    close = difflib.get_close_matches(str(loc[-1]), list(owner.model_fields), n=1)
    if not close:
        return (f"unknown key {loc[-1]!r} (allowed: {', '.join(owner.model_fields)})", None)
    meant = loc[:-1] + (close[0],)
    if meant in missing:
        return (f"unknown key {loc[-1]!r} (did you mean {close[0]!r}? it is required, and "
                "missing)", meant)
    return f"unknown key {loc[-1]!r} (did you mean {close[0]!r}?)", None


def validate_data(data: dict, lines: LineMap, file: str):
    """Validate loaded YAML data into the spec model of its layout; raise SpecErrors with the
    line of each error."""
    from . import model
    from .consistency import consistency

    ns = model.current()
    layout = model.layout_of(data)
    if not isinstance(layout, str) or layout not in ns.layouts:
        names = " or ".join(repr(n) for n in ns.layouts)
        raise SpecErrors([SpecError(file, lines.line(("layout",)), "layout",
                                    f"must be {names}, got {layout!r}")])
    cls = ns.layouts[layout]
    try:
        spec = cls.model_validate(data)
    except ValueError as exc:    # pydantic's ValidationError, from the section's twin
        from pydantic import ValidationError

        if not isinstance(exc, ValidationError):
            raise
        raise SpecErrors(_errors(exc, cls, ns.layouts, lines, file)) from None
    problems = consistency(spec)
    if problems:
        raise SpecErrors([SpecError(file, lines.line(p), dotted(p), m) for p, m in problems])
    return spec


def load_spec(path: str | Path, raw: bytes | None = None) -> LoadedSpec:
    """Load, validate and check a spec file (or ``raw`` bytes named ``path``).  Never writes."""
    data, lines, raw = load_yaml(path, raw)
    spec = validate_data(data, lines, str(path))
    problems = _files(spec, str(path), lines)
    if problems:
        raise SpecErrors(problems)
    digest = hashlib.sha256(raw).hexdigest()
    return LoadedSpec(str(path), spec, lines, digest, raw.decode("utf-8"), data)


def data_files(spec, path: str) -> list[Path]:
    """The files a spec names (valve FRF CSVs, a cycle CSV), as the stages read them: an
    absolute name as it is, a relative one from the spec's folder."""
    return [f for _, f, _ in _named_files(spec, path)]


def _named_files(spec, path: str) -> list:
    """(spec path, file, reader) of every file the spec names."""
    from .frf import read_frf

    named = []
    control = getattr(spec, "control", None)
    for i, v in enumerate(control.valve if control is not None else []):
        if v.frf_file is not None:
            named.append((("control", "valve", i, "frf_file"), v.frf_file,
                          lambda f, v=v: read_frf(f, v.frf_magnitude)))
    sim = getattr(spec, "simulation", None)
    if sim is not None and sim.cycle != "whtc":
        from .cycle import read_cycle

        named.append((("simulation", "cycle"), sim.cycle, read_cycle))
    return [(where, Path(name) if Path(name).is_absolute() else Path(path).parent / name, reader)
            for where, name, reader in named]


def _files(spec, path: str, lines: LineMap) -> list[SpecError]:
    """Errors in the files a spec names (valve FRF CSVs, a cycle CSV): a missing file at the
    spec's line, a bad row at the data file's own file:line."""
    errors: list[SpecError] = []
    for where, f, reader in _named_files(spec, path):
        if not f.is_file():
            errors.append(SpecError(path, lines.line(where), dotted(where), f"file not found: {f}"))
            continue
        try:
            reader(f)
        except SpecErrors as exc:
            errors += exc.errors
    return errors
