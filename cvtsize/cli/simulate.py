"""``cvtsize simulate SPEC``: run the design through a drive cycle; exit 1 when a simulation
check fails."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from .common import EXIT_FAIL, EXIT_PASS, EXIT_SPEC, emit, format_choice, guard
from .params import Argument, Exit, Option, echo


def _with_cycle(loaded, cycle: str):
    """The loaded spec with its simulation's cycle replaced by ``cycle`` ('whtc' or a CSV path,
    relative to the current directory); a spec without a simulation section gets a default one."""
    import dataclasses

    from ..spec import SpecError, SpecErrors
    from ..spec.model import SimulationSpec

    spec = loaded.spec
    sim = spec.simulation or SimulationSpec()
    value = cycle if cycle == "whtc" else str(Path(cycle).resolve())
    if value != "whtc":
        from ..spec.cycle import read_cycle

        if not Path(value).is_file():
            raise SpecErrors([SpecError(cycle, 0, "--cycle", "file not found")])
        read_cycle(value)   # bad rows: exit 2 at the CSV's file:line
    elif sim.whtc is None:
        raise SpecErrors([SpecError(loaded.path, loaded.line(("simulation",)), "simulation.whtc",
                                    "the WHTC's denormalization needs simulation.whtc "
                                    "(low_speed, preferred_speed, high_speed)")])
    new = spec.model_copy(update={"simulation": sim.model_copy(update={"cycle": value})})
    return dataclasses.replace(loaded, spec=new)


def simulate(
    spec: Path = Argument(..., metavar="SPEC",
                          help="Spec YAML file (layout pto, with a control section)."),
    cycle: Optional[str] = Option(None, "--cycle", metavar="CYCLE",
                                  help="'whtc' or a CSV (time_s, engine_speed_rpm[, "
                                       "load_power_kw]); default: the spec's."),
    format: str = Option("text", "--format", "-f", metavar="FORMAT",
                         callback=format_choice("tables"), help="text, json or markdown."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="DIR",
                                    help="Folder for the time series (CSV) and the figure."),
):
    """Run the design through a drive cycle; exit 1 when a simulation check fails."""

    def go():
        from ..pipeline import run
        from ..spec import SpecError, SpecErrors, load_spec

        try:
            loaded = load_spec(spec)
            if cycle is not None:
                loaded = _with_cycle(loaded, cycle)
            if getattr(loaded.spec, "simulation", None) is None:
                raise SpecErrors([SpecError(str(spec), 1, "simulation", "the spec has no "
                                            "simulation section (or give --cycle)")])
            result = run(loaded)
        except SpecErrors as exc:
            emit(_failed(spec, exc.errors), format)
            raise Exit(EXIT_SPEC)
        stage = result.stage("simulation")
        if output is not None:
            _write_simulation(result, stage, output)
        failed = [c for c in stage.checks if not c.passed and c.severity == "error"]
        emit(_document(result, stage, EXIT_FAIL if failed else EXIT_PASS), format)
        raise Exit(EXIT_FAIL if failed else EXIT_PASS)

    guard(go)


def _document(result, stage, code):
    """The simulation stage of ``result`` as a document: its tables and its checks."""
    import dataclasses

    from ..report import jsonout, presenters
    from ..report.document import Document, Tables
    from ..report.tables import checks_table

    payload = {"spec": {"path": result.spec_path, "name": result.spec_name,
                        "sha256": result.spec_sha256, "cvtsize_version": result.version},
               "passed": code == EXIT_PASS,
               "checks": [dataclasses.asdict(c) for c in stage.checks],
               "results": {"simulation": jsonout.serialize(stage.result)}}
    checks = checks_table(dataclasses.replace(result, stages=[stage]))
    body = Tables(stage.title, presenters.tables(stage.result) + [checks],
                  verdict=_verdict(result, stage, code))
    return Document("simulate", "tables", body, code, payload=payload)


def _verdict(result, stage, code) -> str:
    """``PASSED  name (path): simulation, 9 checks: 0 failed, 1 warning`` (the first line)."""
    failed = [c for c in stage.checks if not c.passed and c.severity == "error"]
    warns = [c for c in stage.checks if not c.passed and c.severity == "warning"]
    return (f"{'PASSED' if code == EXIT_PASS else 'FAILED'}  {result.spec_name or result.spec_path}"
            f" ({result.spec_path}) · simulation: {len(stage.checks)} checks: {len(failed)} "
            f"failed, {len(warns)} warning{'' if len(warns) == 1 else 's'}"
            + "".join(f"\n  ✗ {c.id}: {c.message}" for c in failed))


def _failed(spec, errors):
    """The document of a spec that cannot be simulated: its errors."""
    from ..report.document import Document

    payload = {"spec": {"path": str(spec)}, "passed": False, "checks": [], "results": {}}
    return Document("simulate", "tables", None, EXIT_SPEC, tuple(errors), payload=payload)


def _write_simulation(result, stage, folder: Path):
    """The time series (CSV) and the figure into ``folder`` (the report's own writer)."""
    import dataclasses

    from ..report.plots import data_files, write_plots

    run = dataclasses.replace(result, stages=[stage])
    files = data_files(run)
    written = write_plots(run, folder, files=files)
    names = [n for _, n in written.get(stage.name, [])] + [n for n, _ in files[stage.name]]
    for name in names:
        echo(f"wrote {folder / name}", err=True)
