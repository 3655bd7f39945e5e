"""Reading a spec: YAML → validated, SI-valued ``Spec`` with the line of every input.

Functions
---------
load_spec(path)        → LoadedSpec; raises SpecErrors (file:line: path: message)
validate_data(data, lines, file) → Spec (used by load_spec and tests)
consistency(spec)      → list of (path tuple, message) for values that contradict
"""
from __future__ import annotations

import difflib
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from typing import TYPE_CHECKING

from .errors import SpecError, SpecErrors
from .loader import LineMap, _dotted, load_yaml

if TYPE_CHECKING:
    from .model import Spec

__all__ = ["LoadedSpec", "Spec", "SpecError", "SpecErrors", "load_spec", "validate_data"]


def __getattr__(name):   # the pydantic models load on first use (model families import .fields)
    if name == "Spec":
        from .model import Spec

        return Spec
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


def validate_data(data: dict, lines: LineMap, file: str):
    """Validate loaded YAML data into a Spec; raise SpecErrors with the line of each error."""
    from pydantic import ValidationError

    from .model import Spec

    try:
        spec = Spec.model_validate(data)
    except ValidationError as exc:
        errors, seen = [], set()
        for err in exc.errors(include_url=False):
            loc = _clean_loc(err["loc"])
            msg = _message(err)
            if err["type"] == "extra_forbidden":
                owner = _model_at(Spec, loc)
                if owner is not None:
                    close = difflib.get_close_matches(str(loc[-1]), list(owner.model_fields), n=1)
                    allowed = ", ".join(owner.model_fields)
                    msg = f"unknown key {loc[-1]!r}" + (f" (did you mean {close[0]!r}?)" if close
                                                         else f" (allowed: {allowed})")
            key = (loc, msg)
            if key in seen:
                continue
            seen.add(key)
            errors.append(SpecError(file, lines.line(loc), _dotted(loc), msg))
        raise SpecErrors(errors) from None
    problems = consistency(spec)
    if problems:
        raise SpecErrors([SpecError(file, lines.line(p), _dotted(p), m) for p, m in problems])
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


# ---------------------------------------------------------------------------
def consistency(spec) -> list[tuple[tuple, str]]:
    """Values that are valid one by one but contradict each other."""
    out: list[tuple[tuple, str]] = []
    rpm = 60 / (2 * math.pi)

    # engine bands must be ordered (fig. 2.8)
    sp = spec.engine.speeds
    order = [(n, getattr(sp, n)) for n in ("idle", "cruise", "nominal", "overspeed", "peak", "misuse")
             if getattr(sp, n) is not None]
    for (n1, v1), (n2, v2) in zip(order, order[1:]):
        strict = n2 in ("cruise", "nominal", "overspeed")
        if (v1 >= v2) if strict else (v1 > v2):
            out.append((("engine", "speeds", n1),
                        f"{n1} ({v1 * rpm:.0f} rpm) must be {'below' if strict else 'at most'} "
                        f"{n2} ({v2 * rpm:.0f} rpm)"))

    for i, case in enumerate(spec.load_cases):
        p = ("load_cases", i)
        if (case.power is None) == (case.torque is None):
            out.append((p, "give either 'power' or 'torque' (with 'shaft'), not both or neither"))
        if case.torque is not None and case.shaft is None:
            out.append((p + ("torque",), "a torque needs 'shaft' (engine, primary, secondary, generator)"))
        if case.power is not None and case.shaft is not None:
            out.append((p + ("shaft",), "'shaft' applies to a torque; a power acts at the generator"))
    names = [c.name for c in spec.load_cases]
    for i, n in enumerate(names):
        if names.index(n) != i:
            out.append((("load_cases", i, "name"), f"load case name {n!r} is used twice"))

    out += _layout_consistency(spec)
    if spec.layout == "pto" and spec.variator is not None:
        out += _variator_consistency(spec.variator, ("variator",))
    if spec.layout == "scvt" and spec.variators is not None:
        out += _variator_consistency(spec.variators.A, ("variators", "A"))
        out += _variator_consistency(spec.variators.B, ("variators", "B"))

    c = spec.clamping
    if c.kappa_model == "table":
        t = c.kappa_table
        if t is None:
            out.append((("clamping", "kappa_model"), "kappa_model 'table' needs a 'kappa_table'"))
        else:
            if any(b <= a_ for a_, b in zip(t.ratio, t.ratio[1:])):
                out.append((("clamping", "kappa_table", "ratio"), "must be strictly increasing"))
            if any(b <= a_ for a_, b in zip(t.psi, t.psi[1:])):
                out.append((("clamping", "kappa_table", "psi"), "must be strictly increasing"))
            if len(t.kappa) != len(t.ratio) or any(len(row) != len(t.psi) for row in t.kappa):
                out.append((("clamping", "kappa_table", "kappa"),
                            f"must be {len(t.ratio)} rows (one per ratio) of {len(t.psi)} values "
                            "(one per psi)"))

    for side in ("primary", "secondary"):
        pa = getattr(spec.actuation, side)
        p = ("actuation", side)
        g = pa.piston_geometry
        if g is not None and g.inner_radius >= g.outer_radius:
            out.append((p + ("piston_geometry", "inner_radius"),
                        "inner_radius must be below outer_radius"))
            continue
        if pa.piston_area is None and g is None:
            out.append((p, "give piston_area or piston_geometry"))
        if pa.centrifugal_coefficient is None and g is None:
            out.append((p, "give centrifugal_coefficient or piston_geometry (appendix C.1)"))
        if pa.piston_area is not None and g is not None:
            ag = math.pi * (g.outer_radius ** 2 - g.inner_radius ** 2)
            if abs(ag - pa.piston_area) > 0.01 * pa.piston_area:
                out.append((p + ("piston_area",),
                            f"piston_area {pa.piston_area * 1e4:.1f} cm² differs from the "
                            f"{ag * 1e4:.1f} cm² of piston_geometry by more than 1 %"))
    out += _hydraulics_consistency(spec)
    out += _control_consistency(spec)
    return out


#: sections each layout needs, and the ones that belong to the other layout
LAYOUT_SECTIONS = {"pto": ("load", "variator"), "scvt": ("variators",)}


def _layout_consistency(spec) -> list[tuple[tuple, str]]:
    out = []
    for key in LAYOUT_SECTIONS[spec.layout]:
        if getattr(spec, key) is None:
            out.append(((key,), f"layout {spec.layout!r} needs a '{key}' section"))
    other = {"pto": ("variators", "driveline", "servo_pumps", "shift_models"),
             "scvt": ("variator", "hydraulics", "control")}[spec.layout]
    for key in other:
        if getattr(spec, key) is not None:
            out.append(((key,), f"'{key}' is not used by layout {spec.layout!r}"))
    if spec.layout == "scvt":
        if (spec.driveline is None) == (spec.load is None):
            out.append((("driveline",), "layout 'scvt' needs exactly one application: a "
                                        "'driveline' or a constant-speed 'load'"))
        for i, case in enumerate(spec.load_cases):
            if case.torque is not None and case.shaft != "engine":
                out.append((("load_cases", i, "shaft"), "an SCVT load case's torque acts on the "
                                                        "'engine' shaft"))
        sm = spec.shift_models
        if sm is not None and sm.load_case is not None and \
                sm.load_case not in [c.name for c in spec.load_cases]:
            out.append((("shift_models", "load_case"), f"no load case {sm.load_case!r}"))
    return out


def _variator_consistency(v, p: tuple) -> list[tuple[tuple, str]]:
    """Radii, centre distance and belt length of one variator (eq. 2.2, 2.3)."""
    from ..physics import geometry

    out = []
    a, rmin, rmax = v.centre_distance, v.radius_min, v.radius_max
    if rmin >= rmax:
        out.append((p + ("radius_min",),
                    f"radius_min ({rmin * 1e3:g} mm) must be below radius_max ({rmax * 1e3:g} mm)"))
    elif rmax - rmin >= a:
        out.append((p + ("centre_distance",),
                    f"a belt cannot wrap pulleys of {rmax * 1e3:g} and {rmin * 1e3:g} mm at "
                    f"{a * 1e3:g} mm centre distance (needs a > r_max - r_min, eq. 2.3)"))
    elif 2 * rmax >= a:
        out.append((p + ("centre_distance",),
                    f"sheaves of radius_max {rmax * 1e3:g} mm collide at {a * 1e3:g} mm centre "
                    f"distance (needs a > 2 r_max = {2 * rmax * 1e3:g} mm)"))
    elif v.belt_length is not None:
        lo = float(geometry.belt_length(a, rmin, rmin))
        hi = float(geometry.belt_length(a, rmax, rmax))
        if not lo < v.belt_length < hi:
            out.append((p + ("belt_length",),
                        f"no running radii within {rmin * 1e3:g} … {rmax * 1e3:g} mm give a "
                        f"{v.belt_length * 1e3:g} mm belt at {a * 1e3:g} mm centre distance "
                        f"(needs {lo * 1e3:.1f} < L < {hi * 1e3:.1f} mm, eq. 2.2)"))

    return out


def _increasing(xs) -> bool:
    return all(b > a for a, b in zip(xs, xs[1:]))


def _control_consistency(spec) -> list[tuple[tuple, str]]:
    c = spec.control
    if c is None:
        return []
    out = []
    s, p = c.sigma_ide, ("control", "sigma_ide")
    if s.kind == "piecewise":
        n = len(s.breaks) + 1
        if not s.c_m or len(s.c_m) != n or len(s.c_n) != n:
            out.append((p + ("c_m",), f"piecewise σ needs {n} c_m and {n} c_n values "
                                      f"({len(s.breaks)} breaks → {n} segments)"))
        if not _increasing(s.breaks):
            out.append((p + ("breaks",), "must be strictly increasing"))
        if s.ratio or s.sigma:
            out.append((p + ("ratio",), "'ratio'/'sigma' are for kind 'table'"))
    else:
        if len(s.ratio) < 2 or len(s.ratio) != len(s.sigma):
            out.append((p + ("sigma",), "a σ table needs ≥ 2 ratios and one sigma per ratio"))
        elif not _increasing(s.ratio):
            out.append((p + ("ratio",), "must be strictly increasing"))
        if s.breaks or s.c_m or s.c_n:
            out.append((p + ("breaks",), "'breaks'/'c_m'/'c_n' are for kind 'piecewise'"))
    names = [lc.name for lc in spec.load_cases]
    if c.grid.load_case is not None and c.grid.load_case not in names:
        out.append((("control", "grid", "load_case"),
                    f"no load case {c.grid.load_case!r} (have: {', '.join(names)})"))
    if c.grid.load_case is None and not any(lc.kind == "continuous" for lc in spec.load_cases):
        out.append((("control", "grid", "load_case"), "name the load case (none is continuous)"))
    seen = set()
    for i, v in enumerate(c.valve):
        vp = ("control", "valve", i)
        if v.name in seen:
            out.append((vp + ("name",), f"duplicate valve name {v.name!r}"))
        seen.add(v.name)
        given = [k for k in ("gain", "integrator_gain", "frf_file") if getattr(v, k) is not None]
        if len(given) != 1:
            out.append((vp, "give exactly one of gain, integrator_gain (parametric) or "
                            f"frf_file (measured){'; got ' + ', '.join(given) if given else ''}"))
        if v.frf_file is not None and (v.zeros or v.poles or v.resonances or v.delay):
            out.append((vp + ("frf_file",), "measured data already contain the dynamics and "
                                            "delay; drop zeros/poles/resonances/delay"))
    if c.inner.structure == "PI":
        for i, v in enumerate(c.valve):
            if v.integrator_gain is not None:
                out.append((("control", "inner", "structure"),
                            f"valve {v.name!r} integrates; a PI inner controller would put a "
                            "double pole at s = 0 (not supported: use 'P')"))
    for side in ("inner", "outer"):
        ctl = getattr(c, side)
        if ctl.structure == "P" and ctl.integral_times:
            out.append((("control", side, "integral_times"), "only for structure 'PI'"))
        g = c.gains
        if g is not None:
            ti = getattr(g, f"{side}_integral_time")
            if (ti is not None) != (ctl.structure == "PI"):
                out.append((("control", "gains", f"{side}_integral_time"),
                            f"give it exactly when control.{side}.structure is 'PI'"))
    return out


def _files(spec, path: str, lines: LineMap) -> list[SpecError]:
    """Errors in the files a spec names (valve FRF CSVs): a missing file at the spec's line,
    a bad row at the CSV's own file:line."""
    errors: list[SpecError] = []
    if spec.control is None:
        return errors
    from .frf import read_frf

    for i, v in enumerate(spec.control.valve):
        if v.frf_file is None:
            continue
        f = Path(path).parent / v.frf_file
        if not f.is_file():
            errors.append(SpecError(path, lines.line(("control", "valve", i, "frf_file")),
                                    f"control.valve[{i}].frf_file", f"file not found: {f}"))
            continue
        try:
            read_frf(f, v.frf_magnitude)
        except SpecErrors as exc:
            errors += exc.errors
    return errors


#: shafts of each layout that can drive a pump
LAYOUT_SHAFTS = {"pto": ("engine", "primary", "secondary", "generator", "electric")}


def _hydraulics_consistency(spec) -> list[tuple[tuple, str]]:
    h = spec.hydraulics
    if h is None:
        return []
    out = []
    shafts = LAYOUT_SHAFTS[spec.layout]
    if h.pump.drive not in shafts:
        out.append((("hydraulics", "pump", "drive"),
                    f"layout {spec.layout!r} has no shaft {h.pump.drive!r} to drive the pump "
                    f"(choose {', '.join(shafts)})"))
    if h.pump.drive == "electric" and h.pump.speed is None:
        out.append((("hydraulics", "pump", "speed"), "an electric pump drive needs 'speed'"))
    if h.pump.drive != "electric" and h.pump.speed is not None:
        out.append((("hydraulics", "pump", "speed"),
                    "'speed' is for an electric drive; a shaft drive uses speed_ratio"))
    lp = h.line_pressure
    if lp.strategy == "fixed" and lp.value is None:
        out.append((("hydraulics", "line_pressure", "value"), "a 'fixed' line pressure needs 'value'"))
    if lp.strategy == "regulated" and lp.value is not None:
        out.append((("hydraulics", "line_pressure", "value"),
                    "'value' is for strategy 'fixed'; 'regulated' follows the highest need"))
    t = h.acceleration
    if t is not None:
        n = len(t.engine_speed)
        for key in ("acceleration", "deceleration"):
            if len(getattr(t, key)) != n:
                out.append((("hydraulics", "acceleration", key),
                            f"needs {n} values, one per engine_speed"))
        if any(b <= a for a, b in zip(t.engine_speed, t.engine_speed[1:])):
            out.append((("hydraulics", "acceleration", "engine_speed"), "must be strictly increasing"))
        sp = spec.engine.speeds
        if t.engine_speed[0] > sp.idle or t.engine_speed[-1] < sp.overspeed:
            out.append((("hydraulics", "acceleration", "engine_speed"),
                        "must span the served band idle … overspeed"))
    return out
