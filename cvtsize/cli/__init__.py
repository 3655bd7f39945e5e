"""The command line: parse → build → run → exit code, one module per command.

    check     the pipeline on each spec, the verdict          cli/check.py
    report    the markdown design report with its figures     cli/report.py
    diff      what a change did to a design                   cli/diff.py
    simulate  the design through a drive cycle                cli/simulate.py
    schema    the spec's JSON Schema                          cli/schema.py
    init      a starter spec                                  cli/init.py
    excite    a multisine for an identification experiment    cli/excite.py
    identify  the BLA of measured data                        cli/identify.py
    sweep     a study's designs, failure probabilities    cli/sweep.py
    size      a study's optimum and its binding checks    cli/size.py

What the commands share is in cli/common.py (exit codes, the guard, the --format choice,
handing a Document to the output layer), cli/files.py (paths in and out), cli/runs.py
(running specs: in worker processes, through the result cache of cli/cache.py) and
cli/help.py (help as click writes it).  Output of every command: report/document.py and
report/formats/.
Exit codes: 0 pass; 1 a design check failed (or a warning under --strict); 2 bad spec or
usage; 3 internal error.
"""
from __future__ import annotations

import typer

from . import check, diff, excite, identify, init, report, schema, simulate
from . import size, sweep   # the study commands (issue 21)
from .help import PlainCommand

#: every command, in the order `cvtsize -h` lists them
COMMANDS = (check.check, report.report, diff.diff, simulate.simulate, schema.schema,
            init.init, excite.excite, identify.identify,
            sweep.sweep, size.size)   # the study commands (issue 21)


def _typer() -> typer.Typer:
    return typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                       context_settings={"help_option_names": ["-h", "--help"],
                                         "max_content_width": 100},
                       help="Design sizing of pulley-type CVT systems from a YAML spec.",
                       pretty_exceptions_enable=False)


app = _typer()


def _version(value: bool):
    if value:
        from .. import __version__

        typer.echo(f"cvtsize {__version__}")
        raise typer.Exit(0)


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                      help="Print the version and exit.")):
    """cvtsize: spec → kinematics, geometry, clamping, hydraulics → report and exit code."""
    import sys
    import warnings

    from ..report import safe_text

    # a stream that cannot hold κ, ≥, … writes their plain spelling, never an encoding error
    for stream in (sys.stdout, sys.stderr):
        safe_text.install(stream)
    # numeric trouble never reaches stderr as a raw warning (its `file.py:line:` would read
    # like a spec error): a run records it as the check numerics.runtime; outside a run
    # (rendering an undefined value) it is the '–' the output shows
    warnings.filterwarnings("ignore", category=RuntimeWarning)


for _command in COMMANDS:
    app.command(cls=PlainCommand)(_command)


def app_for(argv) -> typer.Typer:
    """The app that runs ``argv``: when its first word names a command, the app of that
    command alone — the same group, options and callback, so the same parsing, help and
    errors (tests/test_startup.py) — since typer builds the click command of every command
    an app holds, each one's parameters from its signature, at every call (~20 ms for the
    nine a `check` does not run, issue 22); otherwise (``-h``, ``--version``, a name that is
    no command) the whole app."""
    command = next((c for c in COMMANDS if argv and c.__name__ == argv[0]), None)
    if command is None:
        return app
    one = _typer()
    one.callback()(main)
    one.command(cls=PlainCommand)(command)
    return one


def run(argv=None) -> int:
    """The command line as a function: the exit code of ``cvtsize ARGV`` (sys.argv[1:] by
    default), with everything written to stdout and stderr."""
    import sys

    from .startup import without_pydantic_plugins

    without_pydantic_plugins()   # before typer builds its first validator (cli/startup.py)
    try:
        app_for(sys.argv[1:] if argv is None else list(argv))(args=argv)
    except SystemExit as exc:    # how typer ends every command
        code = exc.code
        if code is None or isinstance(code, int):
            return code or 0
        print(code, file=sys.stderr)    # a message instead of a code: as Python's own exit
        return 1
    return 0


def entry() -> None:
    """Console-script entry point (and ``python -m cvtsize``): ``run``, then the process ends
    at once, as mypy's does (``util.hard_exit``): stdout and stderr are flushed, and the
    interpreter's teardown — freeing every object, numba's and llvmlite's finalizers — is left
    to the operating system.  That teardown took ~0.3 s after a check with a simulation
    (~0.07 s without), a sixth of the whole check.  Nothing is left to it: every file the
    commands write is written, closed and renamed into place before they return, worker
    processes are joined, and no temporary file waits for a finalizer."""
    exit_now(run())


def exit_now(code: int) -> None:
    """Flush stdout and stderr, then end the process with ``code`` without the interpreter's
    teardown (``entry``; the test suite's xdist workers too)."""
    import os
    import sys

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # a closed pipe (cli/files.py stdout_closed): quiet
            pass
    os._exit(code)
