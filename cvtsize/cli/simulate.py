"""``cvtsize simulate SPEC``: run the design through a drive cycle; exit 1 when a simulation
check fails."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import (EXIT_FAIL, EXIT_PASS, EXIT_SPEC, echo_errors, format_choice, guard,
                     render_tables)


def _formats():
    return ("text", "json", "markdown")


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
    spec: Path = typer.Argument(..., metavar="SPEC",
                                help="Spec YAML file (layout pto, with a control section)."),
    cycle: Optional[str] = typer.Option(None, "--cycle", metavar="CYCLE",
                                        help="'whtc' or a CSV (time_s, engine_speed_rpm[, "
                                             "load_power_kw]); default: the spec's."),
    format: str = typer.Option("text", "--format", "-f", metavar="FORMAT",
                               callback=format_choice(_formats), help="text, json or markdown."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="DIR",
                                          help="Folder for the time series (CSV) and the figure."),
):
    """Run the design through a drive cycle; exit 1 when a simulation check fails."""

    def go():
        from ..pipeline import run
        from ..spec import SpecErrors, load_spec

        try:
            loaded = load_spec(spec)
            if cycle is not None:
                loaded = _with_cycle(loaded, cycle)
            if getattr(loaded.spec, "simulation", None) is None:
                typer.echo(f"{spec}:1: simulation: the spec has no simulation section (or give "
                           "--cycle)", err=True)
                raise typer.Exit(EXIT_SPEC)
            result = run(loaded)
        except SpecErrors as exc:
            echo_errors(exc.errors)
            raise typer.Exit(EXIT_SPEC)
        stage = result.stage("simulation")
        _render_simulation(result, stage, format)
        if output is not None:
            _write_simulation(result, stage, output)
        failed = [c for c in stage.checks if not c.passed and c.severity == "error"]
        raise typer.Exit(EXIT_FAIL if failed else EXIT_PASS)

    guard(go)


def _render_simulation(result, stage, format):
    import dataclasses

    from ..report import jsonout, presenters
    from ..report.tables import checks_table

    doc = {"spec": {"path": result.spec_path, "name": result.spec_name,
                    "sha256": result.spec_sha256, "cvtsize_version": result.version},
           "passed": not [c for c in stage.checks if not c.passed and c.severity == "error"],
           "checks": [dataclasses.asdict(c) for c in stage.checks],
           "results": {"simulation": jsonout.serialize(stage.result)}}
    checks = checks_table(dataclasses.replace(result, stages=[stage]))
    render_tables(presenters.tables(stage.result) + [checks], format, doc, stage.title)


def _write_simulation(result, stage, folder: Path):
    """The time series (CSV) and the figure into ``folder`` (the report's own writer)."""
    import dataclasses

    from ..report import presenters
    from ..report.plots import write_plots

    written = write_plots(dataclasses.replace(result, stages=[stage]), folder)
    names = [n for _, n in written.get(stage.name, [])] + [n for n, _ in presenters.files(stage.result)]
    for name in names:
        typer.echo(f"wrote {folder / name}", err=True)
