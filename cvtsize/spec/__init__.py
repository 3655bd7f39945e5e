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
from dataclasses import dataclass
from pathlib import Path

from typing import TYPE_CHECKING

from .errors import SpecError, SpecErrors
from .loader import LineMap, dotted, load_yaml

if TYPE_CHECKING:
    from .model import Spec

__all__ = ["LoadedSpec", "Spec", "SpecError", "SpecErrors", "data_files", "load_spec",
           "validate_data"]


def __getattr__(name):   # the pydantic models load on first use (model families import .fields)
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
    """The pydantic model class that owns the last element of ``loc``."""
    import typing

    from pydantic import BaseModel

    cur = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        if not (isinstance(cur, type) and issubclass(cur, BaseModel)) or part not in cur.model_fields:
            return None
        ann = cur.model_fields[part].annotation
        # unwrap Optional[...] / list[...]
        while True:
            args = [a for a in typing.get_args(ann) if a is not type(None)]
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                break
            sub = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
            if sub:
                ann = sub[0]
                break
            if args and typing.get_origin(ann) in (list, typing.Union):
                ann = args[0]
                continue
            return None
        cur = ann
    return cur if isinstance(cur, type) and issubclass(cur, BaseModel) else None


def _message(err: dict) -> str:
    t, msg = err["type"], err["msg"]
    if t == "extra_forbidden":
        return "unknown key"
    if t == "missing":
        return "required key is missing"
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if t in ("float_parsing", "float_type"):
        msg = f"expected a number or a quantity string like '3000 rpm', got {err.get('input')!r}"
    if t == "literal_error":
        msg = f"{msg}, got {err.get('input')!r}"
    return msg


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
    if err["type"] == "missing" and key in cls.REQUIRED:
        return f"layout {cls.model_fields['layout'].default!r} needs a '{key}' section"
    if err["type"] == "extra_forbidden":
        other = [n for n, c in layouts.items() if c is not cls and key in c.model_fields]
        if other:
            return f"'{key}' is not used by layout {cls.model_fields['layout'].default!r}"
    return None


def _errors(exc, cls, layouts, lines, file) -> list[SpecError]:
    errors, seen = [], set()
    for err in exc.errors(include_url=False):
        loc = _clean_loc(err["loc"])
        msg = _layout_message(err, loc, cls, layouts) or _message(err)
        if err["type"] == "extra_forbidden" and not msg.startswith("'"):
            owner = _model_at(cls, loc)
            if owner is not None:
                close = difflib.get_close_matches(str(loc[-1]), list(owner.model_fields), n=1)
                allowed = ", ".join(owner.model_fields)
                msg = f"unknown key {loc[-1]!r}" + (f" (did you mean {close[0]!r}?)" if close
                                                     else f" (allowed: {allowed})")
        key = (loc, msg)
        if key in seen:
            continue
        seen.add(key)
        errors.append(SpecError(file, lines.line(loc), dotted(loc), msg))
    return errors


def validate_data(data: dict, lines: LineMap, file: str):
    """Validate loaded YAML data into the spec model of its layout; raise SpecErrors with the
    line of each error."""
    from pydantic import ValidationError

    from . import model
    from .consistency import consistency

    ns = model.current()
    layout = model.layout_of(data)
    if not isinstance(layout, str) or layout not in ns.layouts:
        names = " or ".join(repr(n) for n in ns.layouts)
        raise SpecErrors([SpecError(file, lines.line(("layout",)), "layout",
                                    f"Input should be {names}, got {layout!r}")])
    cls = ns.layouts[layout]
    try:
        spec = cls.model_validate(data)
    except ValidationError as exc:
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
