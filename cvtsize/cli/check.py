"""``cvtsize check SPEC...``: run the pipeline on each spec and print the verdict."""
from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

from .common import (EXIT_FAIL, EXIT_NOTHING, EXIT_PASS, check_ignore, emit, format_choice, guard,
                     spec_paths, usage)


class Color(str, Enum):
    auto = "auto"
    always = "always"
    never = "never"


def check(
    specs: list[str] = typer.Argument(..., metavar="SPEC...",
                                      help="Spec YAML files, or folders (their specs)."),
    format: Optional[str] = typer.Option(
        None, "--format", "-f", metavar="FORMAT", callback=format_choice("outcomes"),
        help="text (default), json, markdown, junit, github (default when GITHUB_ACTIONS is "
             "set)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FILE",
                                          help="Write the output to FILE instead of stdout."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Only the verdict and the failures."),
    verbose: bool = typer.Option(False, "--details", "-v", "--verbose",
                                 help="Every stage's tables and every check (text)."),
    strict: bool = typer.Option(False, "--strict", help="Fail on model-validity warnings too."),
    ignore: list[str] = typer.Option([], "--ignore", metavar="ID",
                                     help="Waive a check (id or pattern; repeatable)."),
    exit_zero: bool = typer.Option(False, "--exit-zero",
                                   help="Exit 0 even if a design check fails (report-only runs); "
                                        "bad specs still exit 2."),
    only_specs: bool = typer.Option(False, "--only-specs",
                                    help="Skip YAML files that do not declare themselves cvtsize "
                                         "specs (pre-commit)."),
    color: Color = typer.Option(Color.auto, "--color", metavar="WHEN",
                                help="auto (default), always or never."),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", metavar="N", min=1,
                                       help="Check N specs at a time, each in its own process "
                                            "(default: one per core; 1: one after another)."),
    no_cache: bool = typer.Option(False, "--no-cache",
                                  help="Neither read nor write the result cache (.cvtsize_cache/; "
                                       "also CVTSIZE_NO_CACHE=1)."),
):
    """Run the pipeline on each SPEC and print the verdict.

    Exit codes: 0 every check passed (or was waived); 1 a design check failed (with --strict
    also a model-validity warning); 2 a bad spec, file or option; 3 an internal error; 5
    nothing checked (no spec in the arguments or their folders). With several specs, the
    worst of them.

    A spec whose inputs (the spec, the files it names, cvtsize itself, --ignore, today's date)
    did not change since its last check is not run again: its result comes from the cache.
    """

    def go():
        from ..report.document import Document

        if quiet and verbose:
            usage("check", "-q/-v", "choose one: -q (the verdict and the failures) or -v "
                  "(every table and check)")
        from ..report.formats import Options, reads_results
        from .files import ensure_writable
        from .runs import Batch, outcomes

        check_ignore("check", ignore)
        fmt = format or ("github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text")
        if output is not None:
            ensure_writable(output)
        notes: list = []
        paths = spec_paths(specs, only_specs, notes)
        if not paths:
            nothing(fmt, notes, only_specs, output)
        for n in notes:                   # what was skipped, beside what is checked
            typer.echo(n, err=True)
        opts = Options(strict, -1 if quiet else (1 if verbose else 0), color.value)
        batch = Batch(strict, tuple(ignore), jobs, not no_cache, reads_results(fmt, opts))
        done = outcomes(paths, batch)
        code = max(o.code for o in done)
        if exit_zero and code == EXIT_FAIL:
            code = EXIT_PASS
        errors = tuple(e for o in done for e in o.errors)
        emit(Document("check", "outcomes", done, code, errors, strict), fmt, opts, output)
        raise typer.Exit(code)

    guard(go)


def nothing(fmt, notes, hook: bool, output) -> None:
    """No spec to check: exit 5 (EXIT_NOTHING) with what was looked at, in the format's own
    form (JSON: a document without runs; GitHub: an error annotation); the pre-commit hook
    (--only-specs) exits 0 — a commit of files that are no specs has nothing to check."""
    import typer

    from ..report.document import Document
    from ..spec import SpecError

    if hook:
        raise typer.Exit(EXIT_PASS)
    why = notes or ["no SPEC given"]
    errors = tuple(SpecError(n.split(": ", 1)[0], 0, "SPEC", "nothing checked: "
                             + n.split(": ", 1)[-1]) for n in why)
    emit(Document("check", "outcomes", [], EXIT_NOTHING, errors), fmt, None, output)
    raise typer.Exit(EXIT_NOTHING)
