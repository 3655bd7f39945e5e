"""``cvtsize sweep STUDY``: every design of a study file through its stages, one row each;
the failure probabilities, sensitivities and figures through the output layer.  Exit 0
when every design was evaluated (passing or not: that is what a study measures), 2 for a
bad study file, spec or option, 3 when a design could not be run (its error row says why)."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

from .common import EXIT_INTERNAL, EXIT_PASS, EXIT_SPEC, emit, format_choice, guard, usage
from .params import Argument, Exit, Option, echo

OUTPUT_SUFFIXES = (".csv", ".parquet")


def check_output(cmd: str, output, resume: bool) -> None:
    """-o must be a CSV or parquet file in a writable folder; --resume needs it."""
    if output is None:
        if resume:
            usage(cmd, "--resume", "needs -o (the results file to complete)")
        return
    if output.suffix not in OUTPUT_SUFFIXES:
        usage(cmd, "-o", f"{output}: results are written as .csv or .parquet")
    from .files import ensure_writable

    ensure_writable(output)


def sweep(
    study: Path = Argument(..., metavar="STUDY", help="Study file (YAML)."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="FILE",
                                    help="Rows to write: results.csv or results.parquet."),
    format: str = Option("text", "--format", "-f", metavar="FORMAT",
                         callback=format_choice("tables"), help="text, json or markdown."),
    workers: Optional[int] = Option(None, "--workers", metavar="N", min=1,
                                    help="Local processes (default: every core)."),
    scheduler: Optional[str] = Option(None, "--scheduler", metavar="ADDRESS",
                                      help="A Dask scheduler (tcp://HOST:PORT) to run on."),
    resume: bool = Option(False, "--resume",
                          help="Keep the rows -o (and its journal) has; run the rest."),
    max_rows: Optional[int] = Option(None, "--max-rows", metavar="N", min=0,
                                     help="Designs listed in the output (the summary "
                                          "always covers all)."),
    figures: Optional[Path] = Option(None, "--figures", metavar="DIR",
                                     help="Draw the figures (PNG) into DIR; markdown "
                                          "links them."),
):
    """Run every design of STUDY; failure probabilities, sensitivities, figures."""

    def go():
        from ..study.sweep import Options, StudyError
        from ..study.sweep import sweep as run_sweep

        check_output("sweep", output, resume)
        if figures is not None:
            from .files import ensure_writable

            ensure_writable(figures, "--figures", folder=True)
        s = load_or_exit(study, "sweep", format, _needs_vary)
        opts = Options(output, workers, scheduler, resume, sys.stderr.isatty(), max_rows)
        try:
            result = run_sweep(s, opts)
        except StudyError as exc:
            echo(f"cvtsize sweep: {exc}", err=True)
            raise Exit(EXIT_SPEC)
        if output is not None:
            echo(f"wrote {output}", err=True)
        code = EXIT_INTERNAL if result.summary["counts"]["errors"] else EXIT_PASS
        emit(document("sweep", f"cvtsize sweep: {study}", result, code, figures), format)
        raise Exit(code)

    guard(go)


def _needs_vary(study) -> None:
    from ..spec import SpecError, SpecErrors

    if not study.vary:
        raise SpecErrors([SpecError(study.path, study.line("vary"), "vary", "cvtsize sweep "
                                    "needs a vary: section (the inputs, each with values, a "
                                    "range or a distribution)")])


def load_or_exit(study: Path, command: str, fmt: str, rule):
    """The study file, loaded and checked by ``rule`` (a function raising SpecErrors); a
    bad one is the failed document of ``command`` and exit 2."""
    from ..spec import SpecErrors
    from ..study.load import load_study

    try:
        s = load_study(study)
        rule(s)
    except SpecErrors as exc:
        emit(failed_document(command, exc.errors), fmt)
        raise Exit(EXIT_SPEC)
    return s


def failed_document(command: str, errors):
    from ..report.document import Document

    return Document(command, "tables", None, EXIT_SPEC, tuple(errors), payload={})


def document(command: str, title: str, result, code: int, figures):
    """The study's result as a tables document; with ``figures`` its PNGs drawn there and
    linked (markdown) in the lead."""
    from ..report import presenters
    from ..report.document import Document, Tables

    written = draw(result, figures) if figures is not None else []
    lead = tuple(f"![{t}]({figures / name})" for t, name in written)
    text_lead = tuple(f"figure: {figures / name}" for _, name in written)
    body = Tables(title, presenters.tables(result), lead=lead, text_lead=text_lead)
    return Document(command, "tables", body, code, payload=result.summary)


def draw(result, folder: Path):
    """The result's figures into ``folder`` (report.plots.write_plots): (title, file name)."""
    from ..report.plots import write_plots
    from ..results import RunResult, StageOutput

    from .files import UsageError

    run = RunResult(str(folder), "", "", [StageOutput("study", "Study", result)])
    try:
        written = write_plots(run, folder)
    except OSError as exc:
        raise UsageError(f"{folder}: --figures: cannot write ({exc.strerror or exc})") from None
    echo(f"wrote {len(written.get('study', []))} figures into {folder}", err=True)
    return written.get("study", [])
