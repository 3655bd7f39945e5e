"""Dotted spec paths of a batch of designs: ``load.power``, ``hydraulics.acceleration.
acceleration[1]``, ``actuation.primary.piston_geometry.outer_radius``.

A path names one numeric value of the base spec (a quantity field, or an item of a list of
them); its values over the designs are SI.  A path whose base value is not a number — a
section, ``auto``, ``rated``, a name, a flag, an integer setting, or a value the base spec
leaves out (``None``: give it in the base first) — is refused with a message.

Objects / functions
-------------------
PathError                    a path that cannot be varied (``.path``, ``.message``)
Varied                       one resolved path: its text, tuple, field, kind, Bounds, base value
resolve(spec, text)          → Varied
apply(spec, values)          the spec with the varied values ({tuple: array}) in place (arrays
                             of shape (n, 1) in the section tree, nothing validated)
si_text(x, kind)             a value as a spec string in SI that reads back bit for bit
"""
from __future__ import annotations

import re

from ..fields import Bounds, bounds_of, field_metadata
from ..records import dataclass
from ..section import Section

#: a kind's SI unit as a spec string (factor 1: the value reads back exactly)
SI_UNITS = {
    "angular_speed": "rad/s", "angular_acceleration": "rad/s^2", "angle": "rad",
    "dimensionless": "", "length": "m", "area": "m^2", "volume": "m^3", "force": "N",
    "torque": "N*m", "power": "W", "pressure": "Pa", "flow": "m^3/s", "velocity": "m/s",
    "stiffness": "N/m", "density": "kg/m^3", "centrifugal_coefficient": "N*s^2", "time": "s",
    "frequency": "rad/s", "level": "dB", "shift_constant": "1/(rad*N)", "inner_gain": "1/N",
    "speed_gain": "N*s/rad", "force_rate": "N/s", "rate": "1/s", "damping": "N*s/m",
    "compliance_rate": "rad/s/N",
}

_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


class PathError(ValueError):
    """A dotted path that names no numeric value of the base spec."""

    def __init__(self, path: str, message: str):
        self.path, self.message = path, message
        super().__init__(f"{path}: {message}")


@dataclass(frozen=True)
class Varied:
    text: str             # as given, e.g. "hydraulics.acceleration.acceleration[1]"
    path: tuple           # ("hydraulics", "acceleration", "acceleration", 1)
    field: str            # the field's dotted path (list index dropped): the plausibility id
    kind: str             # units.KINDS key
    bounds: Bounds        # its physically possible range
    base: float           # the base spec's value [SI]
    info: object          # the section.FieldInfo (usual range, unit)


def parse(text: str) -> tuple:
    """'a.b[1].c' → ('a', 'b', 1, 'c'); PathError if it is not a dotted path."""
    parts, pos = [], 0
    for i, m in enumerate(_PART.finditer(text)):
        sep = text[pos:m.start()]
        if sep not in (("",) if i == 0 or m.group(2) else (".",)):
            raise PathError(text, "not a dotted path (keys joined by '.', list items as [i])")
        parts.append(m.group(1) if m.group(1) else int(m.group(2)))
        pos = m.end()
    if not parts or pos != len(text) or isinstance(parts[0], int):
        raise PathError(text, "not a dotted path (keys joined by '.', list items as [i])")
    return tuple(parts)


def resolve(spec, text: str) -> Varied:
    """The numeric value ``text`` names in the base ``spec`` (PathError if none)."""
    path = parse(text)
    obj, info, field_path = spec, None, []
    for key in path:
        if isinstance(key, int):
            if not isinstance(obj, (list, tuple)) or not -len(obj) <= key < len(obj) or key < 0:
                raise PathError(text, f"no item [{key}] here (the base spec has "
                                      f"{len(obj) if isinstance(obj, (list, tuple)) else 'no'} "
                                      "items)")
            obj = obj[key]
            if isinstance(obj, Section):
                field_path.append(f"[{key}]")
            continue
        if obj is None:
            raise PathError(text, f"the base spec has no {''.join(field_path)!r} section: give "
                                  "it there first")
        if not isinstance(obj, Section) or key not in type(obj).model_fields:
            raise PathError(text, f"no key {key!r} here in the spec")
        info = type(obj).model_fields[key]
        obj = getattr(obj, key)
        field_path.append(("." if field_path else "") + key)
    if obj is None:
        raise PathError(text, "the base spec gives no value here: give one there first")
    if isinstance(obj, bool) or not isinstance(obj, float):
        what = ("a section" if isinstance(obj, Section) else "a list" if isinstance(obj, list)
                else f"{obj!r}, not a quantity")
        raise PathError(text, f"not a numeric value of the base spec ({what})")
    bounds = bounds_of(info)
    if bounds is None:
        raise PathError(text, "not a quantity field (no unit and range)")
    return Varied(text, path, "".join(field_path), bounds.kind, bounds, obj, info)


def apply(spec, values: dict):
    """``spec`` with ``values`` ({path tuple: array}) put in place by copies (model_copy: the
    section tree holds the arrays; nothing is validated — the batch checks the rules)."""
    for path, x in values.items():
        spec = _put(spec, path, x)
    return spec


def _put(obj, path, x):
    if not path:
        return x
    head, rest = path[0], path[1:]
    if isinstance(head, int):
        items = list(obj)
        items[head] = _put(items[head], rest, x)
        return items
    return obj.model_copy(update={head: _put(getattr(obj, head), rest, x)})


def si_text(x: float, kind: str):
    """``x`` [SI] as a spec value that reads back exactly: '0.0277 m' (a bare number for a
    dimensionless kind)."""
    unit = SI_UNITS[kind]
    return float(x) if not unit else f"{float(x)!r} {unit}"


def usual(info):
    """The field's usual range (fields.Usual) or None."""
    from ..fields import Usual

    return next((m for m in field_metadata(info) if isinstance(m, Usual)), None)
