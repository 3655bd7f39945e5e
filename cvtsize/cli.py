"""The command line: parse → build → run → exit code.

Exit codes: 0 every error-severity check passed; 1 a design check failed (or a
warning under --strict); 2 bad spec or usage; 3 internal error.
"""
from __future__ import annotations

import os
import sys
import tempfile
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

EXIT_PASS, EXIT_FAIL, EXIT_SPEC, EXIT_INTERNAL = 0, 1, 2, 3

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Design sizing of pulley-type CVT systems from a YAML spec.",
                  pretty_exceptions_enable=False)


class Format(str, Enum):
    text = "text"
    json = "json"
    markdown = "markdown"


def _version(value: bool):
    if value:
        from . import __version__

        typer.echo(f"cvtsize {__version__}")
        raise typer.Exit(0)


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                      help="Print the version and exit.")):
    """cvtsize: spec → kinematics, geometry, clamping → report and exit code."""


def _load_and_run(spec: Path):
    """(RunResult, None) or (None, exit code) with errors printed."""
    from .spec import SpecErrors, load_spec

    try:
        loaded = load_spec(spec)
    except SpecErrors as exc:
        for e in exc.errors:
            typer.echo(str(e), err=True)
        return None, EXIT_SPEC
    from .pipeline import run

    return run(loaded), None


def _guard(fn):
    """Map unexpected exceptions to exit 3 with one line (CVTSIZE_DEBUG=1 shows the trace)."""
    try:
        return fn()
    except (typer.Exit, SystemExit):
        raise
    except Exception as exc:  # noqa: BLE001 - the CLI boundary
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        typer.echo(f"cvtsize: internal error: {type(exc).__name__}: {exc} "
                   "(set CVTSIZE_DEBUG=1 for the traceback)", err=True)
        raise typer.Exit(EXIT_INTERNAL)


def _code(run, strict):
    return EXIT_PASS if run.passed(strict) else EXIT_FAIL


@app.command()
def check(
    spec: Path = typer.Argument(..., help="Spec YAML file."),
    format: Format = typer.Option(Format.text, "--format", "-f", help="Output format."),
    strict: bool = typer.Option(False, "--strict", help="Fail on model-validity warnings too."),
):
    """Run the pipeline on SPEC and exit 0 (pass), 1 (a check failed) or 2 (bad spec)."""

    def go():
        run, code = _load_and_run(spec)
        if run is None:
            raise typer.Exit(code)
        if format is Format.json:
            from .report import jsonout

            sys.stdout.write(jsonout.render(run, strict))
        elif format is Format.markdown:
            from .report import markdown

            sys.stdout.write(markdown.render(run, strict=strict))
        else:
            from .report import terminal

            terminal.render(run, strict=strict)
        raise typer.Exit(_code(run, strict))

    _guard(go)


@app.command()
def report(
    spec: Path = typer.Argument(..., help="Spec YAML file."),
    output: Optional[Path] = typer.Option(None, "--output", "-o",
                                          help="Markdown file to write (default: stdout)."),
    template: Optional[Path] = typer.Option(None, "--template",
                                            help="A jinja2 template of your own (sandboxed)."),
    strict: bool = typer.Option(False, "--strict", help="Fail on model-validity warnings too."),
):
    """Write the markdown design report of SPEC; the exit code is that of `check`."""

    def go():
        if template is not None and not template.is_file():
            typer.echo(f"{template}:0: --template: file not found", err=True)
            raise typer.Exit(EXIT_SPEC)
        run, code = _load_and_run(spec)
        if run is None:
            raise typer.Exit(code)
        from .report import markdown

        try:
            text = markdown.render(run, template=str(template) if template else None,
                                   strict=strict)
        except Exception as exc:  # a user's template error is a usage error
            if template is None:
                raise
            line = getattr(exc, "lineno", 0) or 0
            typer.echo(f"{template}:{line}: template: {type(exc).__name__}: {exc}", err=True)
            raise typer.Exit(EXIT_SPEC)
        if output is None:
            sys.stdout.write(text)
        else:
            _write_atomic(output, text)
        raise typer.Exit(_code(run, strict))

    _guard(go)


def _write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same folder: no partial report is ever left."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def entry() -> None:
    """Console-script entry point."""
    app()
