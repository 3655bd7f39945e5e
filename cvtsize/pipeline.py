"""The pipeline: an explicit, ordered table of stages per layout over a validated spec.

A stage module (cvtsize/stages/) declares

    NAME, TITLE                      its name (check-id prefix) and report title
    Needs                            a dataclass whose fields are the typed results it reads,
                                     e.g. ``kinematics: KinematicsResult``; ``Optional[...]``
                                     for a stage that may be absent
    run(loaded, needs) -> StageOutput
    applies(spec) -> bool            optional: skipped when False (a section not in the spec)

and receives exactly the results it declares, by type — never another stage's output by
name or position.  Renderers (cvtsize/report/) only read the RunResult.

Functions
---------
stages(layout)   the layout's stage modules, in order (only those are imported)
needs_of(mod, results)  the Needs of a stage from earlier results (by type)
run(loaded)      → RunResult
"""
from __future__ import annotations

import dataclasses
import time
import typing

from .results import RunResult, StageOutput
from .spec.errors import SpecError, SpecErrors, SpecProblem


def _pto():
    from .stages import (clamping, control, geometry, hydraulics, kinematics, plausibility,
                         simulation)

    return (plausibility, kinematics, geometry, clamping, control, hydraulics, simulation)


def _scvt():
    from .stages import plausibility, series

    return (plausibility, series)


#: the ordered stages of each layout; a layout's modules are imported only when it runs
LAYOUT_STAGES = {"pto": _pto, "scvt": _scvt}


def stages(layout: str = "pto"):
    """The ordered stage modules of ``layout``."""
    return LAYOUT_STAGES[layout]()


def needs_of(mod, produced: list) -> object | None:
    """The ``Needs`` of a stage, filled with the produced results of the declared types."""
    needs = getattr(mod, "Needs", None)
    if needs is None:
        return None
    hints = typing.get_type_hints(needs)
    values = {}
    for f in dataclasses.fields(needs):
        hint = hints[f.name]
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        optional = typing.get_origin(hint) is typing.Union and type(None) in typing.get_args(hint)
        want = args[0] if optional else hint
        found = next((r for r in produced if isinstance(r, want)), None)
        if found is None and not optional:
            raise RuntimeError(f"stage {mod.NAME!r} needs a {want.__name__}, which no earlier "
                               "stage produced (pipeline order)")
        values[f.name] = found
    return needs(**values)


def run(loaded, ignore=()) -> RunResult:
    """Run every stage of the spec's layout in order on a LoadedSpec; then the waivers (the
    spec's ``waive:`` and the ``ignore`` patterns) mark the failed checks they accept.
    Numeric trouble (numpy's and Python's RuntimeWarnings) never reaches stderr: it becomes
    the warning check ``numerics.runtime`` of a last stage."""
    import warnings

    from . import waivers
    from .spec.provenance import provenance

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outputs = _stages(loaded)
    outputs, extra = waivers.apply(outputs, waivers.collect(loaded, ignore), waivers.today())
    extras = ([extra] if extra else []) + _numerics(caught)
    return RunResult(loaded.path, loaded.spec.name, loaded.sha256, outputs + extras,
                     provenance=provenance(loaded, loaded.text))


def _stages(loaded) -> list:
    outputs: list[StageOutput] = []
    for mod in stages(loaded.spec.layout):
        applies = getattr(mod, "applies", None)
        if applies is not None and not applies(loaded.spec):
            continue
        t0 = time.perf_counter()
        try:
            out = mod.run(loaded, needs_of(mod, [o.result for o in outputs]))
        except SpecProblem as exc:
            from .spec.loader import dotted

            raise SpecErrors([SpecError(loaded.path, loaded.line(exc.path), dotted(exc.path),
                                        exc.message)]) from None
        out.seconds = time.perf_counter() - t0
        out.checks = [dataclasses.replace(c, spec_line=loaded.line(c.spec_path) if c.spec_path
                                          else 1) for c in out.checks]
        outputs.append(out)
    return outputs


def _numerics(caught) -> list:
    """The warnings a run raised, grouped, as one model-validity check (none: no stage)."""
    if not caught:
        return []
    from .results import NumericsResult, make_check

    seen: dict = {}
    for w in caught:
        mod = w.filename.replace("\\", "/").split("/cvtsize/")[-1].removesuffix(".py")
        key = (w.category.__name__, str(w.message), mod.replace("/", "."))
        seen[key] = seen.get(key, 0) + 1
    parts = [f"{cat}: {msg} in cvtsize.{mod} ({n}×)" for (cat, msg, mod), n in seen.items()]
    check = make_check("numerics.runtime", "numerics", passed=False, value=None, limit=None,
                       unit="-", severity="warning",
                       message="numeric trouble during the run — " + "; ".join(parts[:5])
                               + (f"; … {len(parts) - 5} more" if len(parts) > 5 else "")
                               + ": results that depend on it may be undefined (shown as –)")
    return [StageOutput("numerics", "Numerics", NumericsResult(parts),
                        [dataclasses.replace(check, spec_line=1)])]
