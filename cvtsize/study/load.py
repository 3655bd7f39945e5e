"""Reading a study file: YAML with lines → a checked ``Study`` (SI values), or SpecErrors
``study.yaml:line: dotted.path: message`` (exit 2).

Checked at the key's line: the keys and types (study/model.py); every spec path (did you
mean …?), numeric, list items that the base spec has; every value in the field's units and
inside its physical range (the field's own bounds); distributions that are not degenerate
(sd > 0, lo < hi, lo ≤ mode ≤ hi, a normal's ±5 sd inside the field's range); linked paths
of one kind; integer fields given values; the number of designs (model.MAX_DESIGNS); sobol's
N a power of two; a ``design:`` variable with bounds or a catalogue; objectives and figure
axes that name a result (or a design variable).

load_study(path) → Study
"""
from __future__ import annotations

import difflib
import hashlib
import json
import math
from dataclasses import field
from pathlib import Path

from ..records import dataclass
from ..spec.errors import SpecError, SpecErrors
from . import paths as spec_paths
from .model import GRID_POINTS, MAX_DESIGNS

#: a normal (or lognormal) must keep this many standard deviations inside the field's range
SIGMAS_INSIDE = 5.0
DISTRIBUTIONS = ("values", "range", "uniform", "normal", "truncnormal", "lognormal",
                 "triangular")


@dataclass(frozen=True)
class Var:
    """One varied input or design variable: the spec fields it sets (linked: several), how
    it varies (``how``: one of DISTRIBUTIONS, or bounds / catalogue) and its parameters in SI."""

    name: str
    fields: tuple                    # paths.Field, one per linked spec path
    how: str
    params: tuple                    # SI: the values; (lo, hi); (mean, sd); (mean, sd, lo, hi) …
    n: int | None = None             # grid points of a range
    line: int = 0

    @property
    def unit(self) -> str:
        return self.fields[0].unit

    @property
    def label(self) -> str:
        from ..units import pretty

        return self.name if self.unit == "-" else f"{self.name} [{pretty(self.unit)}]"


@dataclass(frozen=True)
class Study:
    path: str
    base: object                     # spec.LoadedSpec
    method: str
    samples: int | None
    seed: int
    stages: str
    vary: tuple = ()
    design: tuple = ()
    objectives: tuple = ()           # (key, +1 minimize | -1 maximize)
    margin: dict = field(default_factory=dict)
    tolerance: float = 1e-4
    map: tuple = ()                  # two vary names
    pareto: tuple = ()               # ((key, sense), (key, sense))
    optimizer: object = None
    hash: str = ""
    lines: object = None             # the study file's LineMap

    def line(self, *path) -> int:
        return self.lines.line(path)


class _Errors:
    def __init__(self, file, lines):
        self.file, self.lines, self.items = file, lines, []

    def add(self, path: tuple, message: str) -> None:
        from ..spec.loader import dotted

        self.items.append(SpecError(self.file, self.lines.line(path), dotted(path), message))

    def raise_any(self) -> None:
        if self.items:
            raise SpecErrors(self.items)


def _validation_errors(exc, errors: _Errors) -> None:
    seen = set()
    for e in exc.errors(include_url=False):
        loc = tuple(p for p in e["loc"] if not (isinstance(p, str) and (
            p.startswith(("str", "float", "int", "list[", "function-")) or p == "literal")))
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "missing":
            msg = "required key is missing"
        if e["type"].startswith(("float", "int", "string")) and "input" in e:
            msg = f"{msg} (got {e['input']!r})"
        if loc in seen:   # a union's branches: its first message says it
            continue
        seen.add(loc)
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        errors.add(loc, msg)


def load_study(path) -> Study:
    """Read and check the study file at ``path`` and its base spec; SpecErrors otherwise."""
    from pydantic import ValidationError

    from ..spec import load_spec
    from ..spec.loader import load_yaml
    from .model import StudyFile

    file = str(path)
    data, lines, raw = load_yaml(path)
    errors = _Errors(file, lines)
    try:
        sf = StudyFile.model_validate(data)
    except ValidationError as exc:
        _validation_errors(exc, errors)
        errors.raise_any()
    base_path = Path(sf.spec) if Path(sf.spec).is_absolute() else Path(file).parent / sf.spec
    if not base_path.is_file():
        errors.add(("spec",), f"file not found: {base_path}")
        errors.raise_any()
    base = load_spec(base_path)
    vary = tuple(_variables(sf.vary or {}, "vary", base.data, errors))
    design = tuple(_variables(sf.design or {}, "design", base.data, errors))
    errors.raise_any()
    study = Study(file, base, sf.method, sf.samples, sf.seed, sf.stages, vary, design,
                  margin=dict(sf.margin), tolerance=float(sf.tolerance),
                  optimizer=sf.optimizer, lines=lines)
    study = _checked_counts(study, errors)
    study = _with_axes(study, sf, errors)
    errors.raise_any()
    digest = _digest(study, raw)
    import dataclasses

    return dataclasses.replace(study, hash=digest)


# --- variables ----------------------------------------------------------------------------
def _variables(entries: dict, section: str, base_data: dict, errors: _Errors):
    for name, entry in entries.items():
        where = (section, name)
        try:
            yield _variable(name, entry, section, base_data, errors.lines.line(where))
        except spec_paths.PathError as exc:
            errors.add(where, str(exc))
        except _At as exc:
            errors.add(where + exc.path, exc.message)


class _At(Exception):
    """A problem at a key below the variable's."""

    def __init__(self, path, message):
        self.path, self.message = tuple(path), message
        super().__init__(message)


def _variable(name, entry, section, base_data, line) -> Var:
    names = entry.paths or [name]
    fields = []
    for i, p in enumerate(names):
        try:
            fields.append(spec_paths.resolve(p, base_data))
        except spec_paths.PathError as exc:
            if entry.paths:
                raise _At(("paths", i), str(exc)) from None
            raise
    kinds = {f.kind for f in fields}
    if len(kinds) > 1:
        raise _At(("paths",), "linked paths must be of one kind (one value sets them all): "
                  + ", ".join(f"{f.path} is a {f.kind.replace('_', ' ')}" for f in fields))
    given = [k for k in (DISTRIBUTIONS if section == "vary" else ("bounds", "catalogue"))
             if getattr(entry, k) is not None]
    if len(given) != 1:
        want = ("values, range, uniform, normal, truncnormal, lognormal or triangular"
                if section == "vary" else "bounds: [lo, hi] or catalogue: [values]")
        raise _At((), f"give exactly one of {want}" + (f" (got {', '.join(given)})" if given
                                                        else ""))
    how = given[0]
    if section == "vary" and entry.n is not None and how != "range":
        raise _At(("n",), "n (grid points) goes with range: [lo, hi]")
    if any(f.integer for f in fields) and how not in ("values", "catalogue"):
        raise _At((how,), "an integer field takes values: [...] (or catalogue:), not a "
                          "continuous range or distribution")
    params = _params(how, getattr(entry, how), fields)
    n = (entry.n or GRID_POINTS) if how == "range" else None
    return Var(name, tuple(fields), how, params, n, line)


def _read(fields, value, where):
    """``value`` as written → SI, checked against every linked field's range."""
    out = None
    for f in fields:
        try:
            x = f.read(value)
        except ValueError as exc:
            raise _At(where, f"{f.path}: {exc}" if len(fields) > 1 else str(exc)) from None
        if f.integer and x != int(x):
            raise _At(where, f"{f.path} is an integer: {value!r} is not whole")
        out = x
    return out


def _in_range(fields, x_si, where, what):
    """An SI value (a distribution's 5 sd point) inside every linked field's range."""
    from ..units import to_unit

    shown = float(to_unit(x_si, fields[0].unit)) if fields[0].unit != "-" else x_si
    try:
        _read(fields, shown, where)
    except _At as exc:
        raise _At(where, f"{what} reaches {shown:.6g}, outside the field's range ({exc.message});"
                         " narrow it or use truncnormal") from None


def _params(how, spec, fields) -> tuple:
    if how in ("values", "catalogue"):
        return tuple(_read(fields, v, (how, i)) for i, v in enumerate(spec))
    if how in ("range", "uniform", "bounds"):
        lo, hi = (_read(fields, v, (how, i)) for i, v in enumerate(spec))
        if not lo < hi:
            raise _At((how,), f"lo must be below hi (got [{spec[0]}, {spec[1]}])")
        return lo, hi
    if how == "triangular":
        lo, mode, hi = (_read(fields, getattr(spec, k), (how, k)) for k in ("lo", "mode", "hi"))
        if not lo < hi or not lo <= mode <= hi:
            raise _At((how,), "needs lo < hi and lo ≤ mode ≤ hi")
        return lo, mode, hi
    return _normal_params(how, spec, fields)


def _normal_params(how, spec, fields) -> tuple:
    mean = _read(fields, spec.mean, (how, "mean"))
    sd = _sd(fields, spec.sd, (how, "sd"))
    if how == "truncnormal":
        lo, hi = (_read(fields, getattr(spec, k), (how, k)) for k in ("lo", "hi"))
        if not lo < hi:
            raise _At((how,), "lo must be below hi")
        return mean, sd, lo, hi
    if how == "lognormal":
        if mean <= 0:
            raise _At((how, "mean"), "a lognormal's mean must be positive")
        s2 = math.log1p((sd / mean) ** 2)
        mu = math.log(mean) - s2 / 2
        for z, what in ((-SIGMAS_INSIDE, "its 5 sd low point"), (SIGMAS_INSIDE, "its 5 sd high point")):
            _in_range(fields, math.exp(mu + z * math.sqrt(s2)), (how,), what)
        return mean, sd
    for z, what in ((-SIGMAS_INSIDE, "mean − 5 sd"), (SIGMAS_INSIDE, "mean + 5 sd")):
        _in_range(fields, mean + z * sd, (how,), what)
    return mean, sd


def _sd(fields, value, where) -> float:
    """A standard deviation: a positive amount of the field's kind (its range not applied)."""
    from ..units import UnitError, parse_quantity

    try:
        sd = parse_quantity(value, fields[0].kind)
    except UnitError as exc:
        raise _At(where, str(exc)) from None
    if not sd > 0:
        raise _At(where, f"a standard deviation must be positive (got {value!r}): sd ≤ 0 is "
                         "no distribution (use values: [x] for a fixed value)")
    return sd


# --- counts, objectives, figure axes --------------------------------------------------------
def designs_of(study) -> int:
    """How many designs the sweep runs."""
    if study.method == "grid":
        n = 1
        for v in study.vary:
            n *= len(v.params) if v.how == "values" else v.n
        return n
    if study.method == "sobol":
        return (study.samples or 0) * (len(study.vary) + 2)
    return study.samples or 0


def _checked_counts(study, errors: _Errors):
    if not study.vary:
        return study
    if study.method == "grid":
        for v in study.vary:
            if v.how not in ("values", "range"):
                errors.add(("vary", v.name, v.how), "a grid takes values: or range:; a "
                           "distribution needs method lhs, sobol or montecarlo")
        if errors.items:
            return study
    elif study.samples is None:
        errors.add(("method",), f"method {study.method} needs samples: N")
        return study
    if study.method == "sobol" and study.samples & (study.samples - 1):
        errors.add(("samples",), f"sobol needs a power of two (Saltelli's scheme; got "
                   f"{study.samples}, e.g. {1 << study.samples.bit_length()})")
    n = designs_of(study)
    if n > MAX_DESIGNS:
        where = ("samples",) if study.method != "grid" else ("vary",)
        errors.add(where, f"{n} designs are more than a study may run ({MAX_DESIGNS}): fewer "
                   "samples or grid points")
    return study


def result_keys(study) -> list[str]:
    from .headline import keys

    return keys(study.stages)


def _named(name, study, errors, where, allow_design=True):
    """A result key (or a design variable) an objective or axis names; None after an error."""
    from .headline import HEADLINE

    known = result_keys(study) + ([v.name for v in study.design] if allow_design else [])
    if name in known:
        return name
    if name in HEADLINE:
        errors.add(where, f"{name!r} is a result of the simulation: it needs stages: all")
        return None
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    errors.add(where, f"{name!r} names no result" + (f" (did you mean {close[0]!r}?)" if close
               else "; results: " + ", ".join(known)))
    return None


def _with_axes(study, sf, errors: _Errors):
    import dataclasses

    objectives = []
    for key, sense in (("minimize", 1), ("maximize", -1)):
        given = getattr(sf, key)
        names = [given] if isinstance(given, str) else list(given or [])
        for i, name in enumerate(names):
            where = (key,) if isinstance(given, str) else (key, i)
            if _named(name, study, errors, where):
                objectives.append((name, sense))
    if len(objectives) > 2:
        errors.add(("minimize",), "at most two objectives (two give a Pareto set)")
    if study.design and not (sf.minimize or sf.maximize):
        errors.add(("design",), "a design: section needs minimize: (or maximize:) a result")
    names = [v.name for v in study.vary]
    axes = tuple(sf.map or names[:2])
    for i, a in enumerate(sf.map or []):
        if a not in names:
            close = difflib.get_close_matches(a, names, n=1)
            errors.add(("map", i), f"{a!r} is not a vary input" + (f" (did you mean "
                                                                   f"{close[0]!r}?)" if close else ""))
    pareto = []
    for i, ax in enumerate(sf.pareto or []):
        if (ax.minimize is None) == (ax.maximize is None):
            errors.add(("pareto", i), "give minimize: or maximize: (one)")
            continue
        key = ax.minimize or ax.maximize
        if _named(key, study, errors, ("pareto", i), allow_design=False):
            pareto.append((key, 1 if ax.minimize else -1))
    return dataclasses.replace(study, objectives=tuple(objectives), map=axes,
                               pareto=tuple(pareto))


def _digest(study, raw: bytes) -> str:
    """The study's identity: what its rows depend on (base spec bytes, cvtsize version, the
    method, seed, stages and every variable in SI); 16 hex digits."""
    from .. import __version__

    def var(v):
        return [v.name, [f.path for f in v.fields], v.how, [repr(float(p)) for p in v.params],
                v.n]

    doc = {"version": __version__, "spec": study.base.sha256, "method": study.method,
           "samples": study.samples, "seed": study.seed, "stages": study.stages,
           "vary": [var(v) for v in study.vary]}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]
