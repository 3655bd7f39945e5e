"""The static stages over a batch of designs: one base spec, N designs, numpy arrays.

    from cvtsize.spec import load_spec
    from cvtsize.study.batch import evaluate

    res = evaluate(load_spec("specs/cs-pto.yaml"),
                   {"load.power": p, "actuation.max_pressure": pmax}, stages="static")
    res.checks["clamping.safety.rated.up"].passed      # bool [N]
    res.results["hydraulics.displacement_cm3"]         # float [N]
    res.passed                                         # bool [N]: every error check passes

``overrides`` maps dotted paths of the base spec (any numeric value: a quantity field, a list
item ``[i]``; paths.resolve) to N values each, in SI.  The stages are the per-spec ones —
plausibility, kinematics, geometry, clamping, hydraulics (with its pressure needs) — run with
the varied values as (n, 1) arrays (stages/build.py: over designs), chunk by chunk
(``chunk`` designs at a time: memory stays bounded); values that depend on no varied path are
computed once.  A check whose presence depends on the design (``clamping.kappa_solved.*``,
``hydraulics.shift_model``, ``hydraulics.clutch_pressure``, ``plausibility.*``) carries
``present[N]``; the ids are the base spec's structure (its load cases and arrangements).

Designs that break a spec rule (validity.refused) are not computed: ``valid[N]`` False, the
first error's path in ``invalid_path[N]``, the loader's messages by ``errors(i)``.

Not in a batch: the waivers stage's own checks and ``numerics.runtime`` (numeric trouble shows
as NaN values); layout 'scvt' (per design).  ``value``/``limit`` are in the check's unit and
rounded as results.make_check rounds them (10 decimals; NaN where a check has none).
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import field

import numpy as np

from . import batch_paths as P
from . import validity
from ..records import dataclass
from .evaluate import CheckArrays
from .validity import BatchError

#: designs per chunk: the clamping grid is ~45 points × 12 force series, so a chunk of 2000
#: keeps the stages' arrays at a few hundred MB at most (the benchmark prints the peak)
CHUNK = 2000
#: the grid width CHUNK is sized for (the clamping grid), and how much larger a chunk may grow
#: where the stages hold fewer numbers per design (a study that moves no force: one or two)
GRID_WIDTH = 45
GROW = 16

STAGES = ("plausibility", "kinematics", "geometry", "clamping", "hydraulics")

__all__ = ["BatchError", "BatchResult", "evaluate"]


@dataclass
class BatchResult:
    n: int
    inputs: dict                     # path text → SI values [N]
    valid: np.ndarray                # bool [N]: the design passes the spec's rules
    invalid_path: np.ndarray         # object [N]: the first error's dotted path ("": valid)
    checks: dict                     # id → evaluate.CheckArrays, in the per-spec order
    results: dict                    # JSON-style name → values [N] in its display unit
    units: dict                      # result name → display unit
    seconds: dict                    # stage → CPU time [s] of this process (rules: "validity")
    _loaded: object = field(default=None, repr=False)
    _varied: tuple = field(default=(), repr=False)

    @property
    def passed(self) -> np.ndarray:
        """Valid, and every present error check passes (or is waived) — the per-spec
        verdict of the static stages."""
        ok = self.valid.copy()
        for c in self.checks.values():
            if c.severity == "error":
                ok &= ~c.failed
        return ok

    def failed_checks(self, i: int) -> list[str]:
        """The ids of the error checks design ``i`` fails (not waived)."""
        return [c.id for c in self.checks.values() if c.severity == "error" and c.failed[i]]

    def errors(self, i: int) -> list[tuple[str, str]]:
        """(path, message) of design ``i``'s spec errors as load_spec reports them ([] if it
        is valid); one validation of the design: ~40 ms."""
        if self.valid[i]:
            return []
        return validity.errors(self._loaded, self._varied,
                               {v: float(self.inputs[v.text][i]) for v in self._varied})


def evaluate(loaded, overrides: dict, stages: str = "static", chunk: int = CHUNK,
             results=None) -> BatchResult:
    """The static stages over N designs: ``loaded`` the base spec (spec.load_spec), ``overrides``
    {dotted path: N values in SI}; ``results``: the names of the headline results to keep
    (default: all, ~160 for the reference spec — 8 bytes each per design).  BatchError for what
    the engine cannot do (module docstring); paths.PathError for a path that names no numeric
    value of the base spec."""
    if stages != "static":
        raise BatchError(f"stages {stages!r}: the batch engine runs the static stages "
                         "(kinematics … hydraulics); the others run per design")
    if loaded.spec.layout != "pto":
        raise BatchError(f"layout {loaded.spec.layout!r}: the batch engine runs layout 'pto'")
    varied = tuple(P.resolve(loaded.spec, text) for text in overrides)
    if len({v.path for v in varied}) != len(varied):
        raise BatchError("a path is given twice")
    values = {v: np.asarray(overrides[v.text], dtype=float).reshape(-1) for v in varied}
    n = {x.size for x in values.values()}
    if not varied:
        raise BatchError("no path to vary: give at least one (the base alone is `cvtsize check`)")
    if len(n) != 1:
        raise BatchError(f"every path needs the same number of values, got {sorted(n)}")
    n = n.pop()
    seconds = dict.fromkeys(("validity",) + STAGES, 0.0)
    t0 = time.process_time()
    refused, first = validity.refused(loaded, varied, {v: x[:, None] for v, x in values.items()})
    valid = ~refused
    seconds["validity"] = time.process_time() - t0
    columns, kept, seen = {}, {}, set()
    want = None if results is None else set(results)
    _chunks(loaded, varied, values, np.flatnonzero(valid), chunk,
            (columns, (kept, want, seen), seconds))
    if not columns:             # no valid design: the ids of the base, all NaN / False
        outs = _run(loaded.spec, loaded, (), 1, {k: 0.0 for k in seconds})
        _gather(outs, np.array([], int), n, columns, (kept, want, seen))
    _waive(loaded, columns)
    if want is not None and want - seen:
        raise BatchError(f"no headline result named {sorted(want - seen)[0]!r} (the stages' "
                         f"results are named as their JSON keys, e.g. {', '.join(sorted(seen)[:3])})")
    units = {name: unit for name, (_, unit) in kept.items()}
    return BatchResult(n, {v.text: values[v] for v in varied}, valid, first, columns,
                       {name: x for name, (x, _) in kept.items()}, units, seconds,
                       loaded, varied)


def _chunks(loaded, varied, values, idx, chunk, into):
    """The valid designs ``idx`` through the stages, ``chunk`` at a time — more at a time when
    the stages hold few numbers per design (memory stays at a chunk's worth of grid arrays)."""
    columns, kept, seconds = into
    n = values[varied[0]].size
    cache, lo, size = {}, 0, chunk
    while lo < idx.size:
        part = idx[lo:lo + size]
        lo += part.size
        first = lo == part.size
        if part[-1] - part[0] + 1 == part.size:
            part = slice(int(part[0]), int(part[-1]) + 1)      # all valid here: a slice
        m = len(values[varied[0]][part])
        spec = P.apply(loaded.spec, {v.path: values[v][part][:, None] for v in varied})
        try:
            outs = _run(spec, loaded, varied, m, seconds, cache)
        except (TypeError, ValueError) as exc:     # a model that takes no arrays of these
            raise BatchError(f"{', '.join(v.text for v in varied)}: the static stages cannot "
                             f"take these over a batch ({type(exc).__name__}: {exc}); vary "
                             "them one design at a time") from None
        _gather(outs, part, n, columns, kept)
        if first:                  # after the first chunk: how many numbers per design
            width = max((_width(res, m) for _, _, res in outs if res is not None), default=1)
            size = int(chunk * min(GROW, max(1.0, GRID_WIDTH / max(width, 1))))


def _width(x, m, depth=0) -> int:
    """The most numbers per design any array of a stage result holds (its last axis where it
    has a design axis of ``m``; 0 where it has none)."""
    if isinstance(x, np.ndarray):
        return x.size // m if x.ndim >= 2 and x.shape[0] == m else 0
    if depth > 4 or x is None or isinstance(x, (str, bytes, int, float, bool)):
        return 0
    if dataclasses.is_dataclass(x):
        items = [getattr(x, f.name) for f in dataclasses.fields(x)]
    elif isinstance(x, (list, tuple)):
        items = x
    elif isinstance(x, dict):
        items = list(x.values())
    else:
        items = list(getattr(x, "__dict__", {}).values())
    return max((_width(v, m, depth + 1) for v in items), default=0)


def _run(spec, loaded, varied, m, seconds, cache=None):
    """The static stages on ``spec`` (m designs): [(stage name, verdicts, result)].  ``cache``:
    the results of the stages that came out the same for every design in an earlier chunk
    (they read no varied value), reused; their verdicts are made again (a limit may vary)."""
    from ..stages import clamping, geometry, hydraulics, kinematics

    cache = {} if cache is None else cache
    steps = [("kinematics", kinematics, lambda r: kinematics.solve(spec)),
             ("geometry", geometry, lambda r: geometry.solve(spec, r["kinematics"])),
             ("clamping", clamping, lambda r: clamping.solve(spec, r["kinematics"],
                                                              r["geometry"])[0])]
    if hydraulics.applies(spec):
        steps.append(("hydraulics", hydraulics, lambda r: hydraulics.solve(
            spec, r["kinematics"], r["geometry"], r["clamping"])))
    out, results = [], {}
    with np.errstate(all="ignore"):
        t = time.process_time()
        out.append(("plausibility", _plausibility(loaded, spec, varied, m), None))
        seconds["plausibility"] += time.process_time() - t
        same = True
        for name, mod, solve in steps:
            t = time.process_time()
            res = cache.get(name) if same else None
            if res is None:
                res = solve(results)
                same = same and not _per_design(res)
                if same:
                    cache[name] = res
            results[name] = res
            out.append((name, mod.verdicts(spec, res), res))
            seconds[name] += time.process_time() - t
    return out


def _per_design(x, depth=0) -> bool:
    """Whether a stage result holds a value per design (an array with a design axis)."""
    if isinstance(x, np.ndarray):
        return x.ndim >= 2
    if depth > 4 or x is None or isinstance(x, (str, bytes, int, float, bool)):
        return False
    if dataclasses.is_dataclass(x):
        return any(_per_design(getattr(x, f.name), depth + 1) for f in dataclasses.fields(x))
    if isinstance(x, (list, tuple)):
        return any(_per_design(v, depth + 1) for v in x)
    if isinstance(x, dict):
        return any(_per_design(v, depth + 1) for v in x.values())
    return any(_per_design(v, depth + 1) for v in getattr(x, "__dict__", {}).values())


def _plausibility(loaded, spec, varied, m):
    """The plausibility stage's warnings: the base's for the values not varied, each varied
    field's where a design is outside its usual range, usual_ranges where there is none."""
    from ..stages.build import Verdict

    fields = {v.field: v for v in varied}
    out, any_out = [], np.zeros((m, 1), bool)
    for path in _outside_base(loaded):
        if path not in fields:
            out.append(Verdict(f"plausibility.{path}", False, None, None, "-", path, "warning"))
            any_out[:] = True
    for path, v in fields.items():
        u = P.usual(v.info)
        if u is None:
            continue
        values = _field_values(spec, v)
        outside = np.zeros((m, 1), bool)
        for x in values:
            outside = outside | ((u.lo is not None) & (x < (u.lo if u.lo is not None else 0)))
            outside = outside | ((u.hi is not None) & (x > (u.hi if u.hi is not None else 0)))
        out.append(Verdict(f"plausibility.{path}", False, None, None, "-", path, "warning",
                           present=outside))
        any_out = any_out | outside
    out.insert(0, Verdict("plausibility.usual_ranges", True, None, None, "-", "", "warning",
                          present=~any_out))
    return out


_OUTSIDE: dict = {}


def _outside_base(loaded):
    """The base spec's values outside their usual range (their paths), found once."""
    from ..stages import plausibility

    hit = _OUTSIDE.get(id(loaded))
    if hit is None or hit[0] is not loaded:
        hit = _OUTSIDE[id(loaded)] = (loaded, [p for p, *_ in plausibility.outside(loaded.spec)])
        if len(_OUTSIDE) > 8:
            _OUTSIDE.pop(next(iter(_OUTSIDE)))
    return hit[1]


def _field_values(spec, v):
    """The values of the varied value's field in ``spec``: [x] or a list's items."""
    obj = spec
    for key in v.path[:-1] if isinstance(v.path[-1], int) else v.path:
        obj = obj[key] if isinstance(key, int) else getattr(obj, key)
    return list(obj) if isinstance(obj, list) else [obj]


def _gather(outs, part, n, columns, kept):
    """Write one chunk's verdicts and headline results into the [N] columns (``part``: the
    chunk's designs, an index array or a slice; ``kept``: (results, the names wanted or None))."""
    from ..units import to_unit

    results, want, seen = kept
    m = part.stop - part.start if isinstance(part, slice) else part.size
    for stage, verdicts, result in outs:
        for v in verdicts:
            col = columns.get(v.id)
            if col is None:
                col = columns[v.id] = CheckArrays(
                    v.id, stage, v.severity, v.unit, v.spec_path, value=np.full(n, np.nan),
                    limit=np.full(n, np.nan), passed=np.zeros(n, bool),
                    waived=np.zeros(n, bool), present=np.zeros(n, bool))
            col.value[part] = _shown(v.value, v.unit, m)
            col.limit[part] = _shown(v.limit, v.unit, m)
            col.passed[part] = _design(v.passed, m, bool)
            col.present[part] = _design(v.present, m, bool)
        if result is not None:
            for name, x, unit in _headline(stage, result):
                seen.add(name)
                if want is None or name in want:
                    _slot(results, name, unit, n)[part] = _design(to_unit(x, unit), m, float)
    for name, x, unit in _aggregates(outs):
        seen.add(name)
        if want is None or name in want:
            _slot(results, name, unit, n)[part] = _design(to_unit(x, unit), m, float)


def _slot(results, name, unit, n):
    if name not in results:
        results[name] = (np.full(n, np.nan), unit)
    return results[name][0]


def _design(x, m, dtype):
    """A design value (scalar or (m, 1)) as m values (a scalar as itself: assigned to all)."""
    if np.ndim(x) == 0:
        return dtype(x)
    return np.broadcast_to(np.asarray(x, dtype=dtype).reshape(-1), (m,))


def _shown(x, unit, m):
    """A check's value as make_check shows it: in its unit, 10 decimals, NaN for none."""
    from ..units import to_unit

    if x is None:
        return np.nan
    y = _design(to_unit(np.asarray(x, dtype=float), unit), m, float)
    return np.where(np.isfinite(y), np.round(y, 10), np.nan)


_HEADLINE_CACHE: dict = {}


def _headline(stage, result):
    """(name, value, unit) of every design-level number of a stage result — a float, or (n, 1)
    — named as its JSON key (report/jsonout: the unit suffix, list items as [i]); the same
    list again for a result reused from an earlier chunk."""
    key = id(result)
    hit = _HEADLINE_CACHE.get(key)
    if hit is None or hit[0] is not result:
        hit = _HEADLINE_CACHE[key] = (result, list(_walk(stage, result)))
        if len(_HEADLINE_CACHE) > 16:
            _HEADLINE_CACHE.pop(next(iter(_HEADLINE_CACHE)))
    return hit[1]


def _walk(stage, result, prefix=None):
    from ..units import json_suffix

    prefix = prefix or stage
    for f in dataclasses.fields(result):
        if f.metadata.get("json") is False:
            continue
        x, unit = getattr(result, f.name), f.metadata.get("unit")
        if dataclasses.is_dataclass(x):
            yield from _walk(stage, x, f"{prefix}.{f.name}")
        elif isinstance(x, list) and x and dataclasses.is_dataclass(x[0]):
            for i, item in enumerate(x):
                yield from _walk(stage, item, f"{prefix}.{f.name}[{i}]")
        elif unit and not isinstance(x, (bool, np.bool_, str)) and x is not None and (
                np.ndim(x) == 0 or (np.ndim(x) == 2 and np.shape(x)[1] == 1)):
            suffix = json_suffix(unit)
            yield f"{prefix}.{f.name}{'_' + suffix if suffix else ''}", x, unit


def _aggregates(outs):
    """The numbers a study minimizes or bounds, over the load cases and arrangements:
    clamping.safety_min (least s_f), clamping.pressure_max_bar (highest pulley pressure),
    hydraulics.power_max (highest actuation power of a continuous case, W),
    hydraulics.line_pressure_bar (the line's own pressure: a fixed value, or the regulated
    line's highest need + margin)."""
    by = {stage: (vs, res) for stage, vs, res in outs}
    clamp = by["clamping"][1]
    arrs = [a for c in clamp.cases for a in c.arrangements]
    sf = np.broadcast_arrays(*(a.safety_min for a in arrs))
    yield "clamping.safety_min", np.fmin.reduce(sf), "-"           # NaN: none defined
    pmax = np.broadcast_arrays(*(a.pressure_max for a in arrs))
    yield "clamping.pressure_max_bar", np.maximum.reduce(pmax), "bar"
    if "hydraulics" in by:
        vs, hyd = by["hydraulics"]
        cont = [c.power_max for c in hyd.cases if c.kind == "continuous"] or \
            [c.power_max for c in hyd.cases]
        yield "hydraulics.power_max", np.maximum.reduce(np.broadcast_arrays(*cont)), "W"
        line = next(v for v in vs if v.id == "hydraulics.line_pressure")
        yield "hydraulics.line_pressure_bar", line.value, "bar"


def _waive(loaded, columns):
    """Mark the check ids a live waiver of the spec matches (waivers.collect)."""
    from .. import waivers

    live = [w for w in waivers.collect(loaded)
            if w.expires is None or w.expires >= waivers.today()]
    for col in columns.values():
        col.waived[:] = any(w.matches(col.id) for w in live)
