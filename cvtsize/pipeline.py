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


def _pto():
    from .stages import clamping, control, geometry, hydraulics, kinematics, simulation

    return (kinematics, geometry, clamping, control, hydraulics, simulation)


def _scvt():
    from .stages import series

    return (series,)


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
    spec's ``waive:`` and the ``ignore`` patterns) mark the failed checks they accept."""
    from . import waivers
    from .spec.provenance import provenance

    outputs: list[StageOutput] = []
    for mod in stages(loaded.spec.layout):
        applies = getattr(mod, "applies", None)
        if applies is not None and not applies(loaded.spec):
            continue
        t0 = time.perf_counter()
        out = mod.run(loaded, needs_of(mod, [o.result for o in outputs]))
        out.seconds = time.perf_counter() - t0
        out.checks = [dataclasses.replace(c, spec_line=loaded.line(c.spec_path) if c.spec_path
                                          else 1) for c in out.checks]
        outputs.append(out)
    outputs, extra = waivers.apply(outputs, waivers.collect(loaded, ignore), waivers.today())
    return RunResult(loaded.path, loaded.spec.name, loaded.sha256,
                     outputs + ([extra] if extra else []),
                     provenance=provenance(loaded, loaded.text))
