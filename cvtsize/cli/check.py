"""``cvtsize check SPEC...``: run the pipeline on each spec and print the verdict."""
from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

from .common import EXIT_FAIL, EXIT_PASS, emit, format_choice, guard, spec_paths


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
):
    """Run the pipeline on each SPEC and print the verdict.

    Exit codes: 0 every check passed (or was waived); 1 a design check failed (with --strict
    also a model-validity warning); 2 a bad spec, file or option; 3 an internal error. With
    several specs, the worst of them.
    """

    def go():
        from ..report.document import Document
        from ..report.formats import Options
        from .files import ensure_writable
        from .runs import outcome

        fmt = format or ("github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text")
        if output is not None:
            ensure_writable(output)
        paths = spec_paths(specs, only_specs)
        if not paths:
            raise typer.Exit(EXIT_PASS)
        opts = Options(strict, -1 if quiet else (1 if verbose else 0), color.value)
        outcomes = [outcome(p, strict, tuple(ignore)) for p in paths]
        code = max(o.code for o in outcomes)
        if exit_zero and code == EXIT_FAIL:
            code = EXIT_PASS
        errors = tuple(e for o in outcomes for e in o.errors)
        emit(Document("check", "outcomes", outcomes, code, errors, strict), fmt, opts, output)
        raise typer.Exit(code)

    guard(go)
