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

A command is a function whose parameters declare its options and arguments (cli/params.py:
``Option(…)``, ``Argument(…)``); cli/parse.py reads the command line by click's rules and
cli/help.py writes the help in click's layout — the standard library only, so nothing heavy
is imported before a command runs (issue 22).  What the commands share is in cli/common.py
(exit codes, the guard, the --format choice, handing a Document to the output layer),
cli/files.py (paths in and out) and cli/runs.py (running specs: in worker processes, through
the result cache of cli/cache.py).  Output of every command: report/document.py and
report/formats/.
Exit codes: 0 pass; 1 a design check failed (or a warning under --strict); 2 bad spec or
usage; 3 internal error; 5 nothing checked; 130 interrupted (Ctrl-C).
"""
from __future__ import annotations

import sys

from . import check, diff, excite, identify, init, report, schema, simulate
from . import size, sweep   # the study commands (issue 21)
from .params import Exit, Option

#: every command, in the order `cvtsize -h` lists them
COMMANDS = (check.check, report.report, diff.diff, simulate.simulate, schema.schema,
            init.init, excite.excite, identify.identify,
            sweep.sweep, size.size)   # the study commands (issue 21)

DOC = "Design sizing of pulley-type CVT systems from a YAML spec."


def group_options(version: bool = Option(False, "--version", help="Print the version and exit.")):
    """`cvtsize`'s own options, before a command's name (declared as a command's are)."""


def prog_name() -> str:
    """How the usage line names the tool: ``cvtsize``, or ``python -m cvtsize``."""
    import os

    base = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    return "python -m cvtsize" if base in ("__main__.py", "-m", "-c", "") else base


def _session() -> None:
    """What every command runs under."""
    import warnings

    from ..report import safe_text

    # a stream that cannot hold κ, ≥, … writes their plain spelling, never an encoding error
    for stream in (sys.stdout, sys.stderr):
        safe_text.install(stream)
    # numeric trouble never reaches stderr as a raw warning (its `file.py:line:` would read
    # like a spec error): a run records it as the check numerics.runtime; outside a run
    # (rendering an undefined value) it is the '–' the output shows
    warnings.filterwarnings("ignore", category=RuntimeWarning)


def _usage_error(prog: str, usage: str, message: str) -> int:
    print(f"{usage}\nTry '{prog} -h' for help.\n\nError: {message}", file=sys.stderr)
    return 2


def _write(text: str, err: bool = False) -> None:
    """Help or the version on stdout (a closed pipe: quiet, exit 1, as click)."""
    from .files import stdout_closed

    stream = sys.stderr if err else sys.stdout
    try:
        stream.write(text)
        stream.flush()
    except BrokenPipeError:
        stdout_closed(1)


def _group(argv, prog: str):
    """The command and its words, or the exit code of ``cvtsize`` alone, ``-h``,
    ``--version`` or a word that names no command.  The group's options end at the command's
    name (click's group parsing: ``cvtsize --version check`` prints the version)."""
    import difflib

    from . import help
    from .params import params_of
    from .parse import Usage, shown, split

    params = params_of(group_options)
    usage = help.usage_line(prog, help.GROUP_PIECES, help.width())
    try:
        given = split(params, argv, stop=True)
    except Usage as exc:
        return _usage_error(prog, usage, str(exc))
    # the eager options act in the order given, as click's
    first = next((n for n in given.order if n in ("help", "version")), None)
    if first == "version":
        from .. import __version__

        _write(f"cvtsize {__version__}\n")
        return 0
    if first == "help" or not argv:   # no words: click's no_args_is_help, a usage error
        _write(help.group_help(prog, COMMANDS, DOC, params), err=not argv)
        return 0 if argv else 2
    if not given.positional:
        return _usage_error(prog, usage, "Missing command.")
    name, words = given.positional[0], given.positional[1:]
    command = next((c for c in COMMANDS if c.__name__ == name), None)
    if command is None:
        close = difflib.get_close_matches(name, [c.__name__ for c in COMMANDS])
        hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        return _usage_error(prog, usage, f"No such command '{shown(name)}'.{hint}")
    return command, words


def _command(command, words, prog: str) -> int:
    from . import help
    from .params import params_of
    from .parse import Help, Usage, parse

    params = params_of(command)
    name = f"{prog} {command.__name__}"
    try:
        kwargs = parse(params, words)
    except Help:
        _write(help.command_help(prog, command.__name__, command, params))
        return 0
    except Usage as exc:
        return _usage_error(name, help.usage_line(name, help.pieces(params), help.width()),
                            str(exc))
    try:
        command(**kwargs)
    except Exit as exc:
        return exc.exit_code or 0
    return 0


def run(argv=None, prog: str | None = None) -> int:
    """The command line as a function: the exit code of ``cvtsize ARGV`` (sys.argv[1:] by
    default), with everything written to stdout and stderr; Ctrl-C is exit 130, quietly."""
    from .startup import without_pydantic_plugins

    without_pydantic_plugins()   # before any pydantic validator is built (startup.py)
    _session()
    prog = prog or prog_name()
    try:
        picked = _group(sys.argv[1:] if argv is None else list(argv), prog)
        return picked if isinstance(picked, int) else _command(*picked, prog)
    except KeyboardInterrupt:
        return 130
    except SystemExit as exc:    # sys.exit in a command: its code, or its message and 1
        code = exc.code
        if code is None or isinstance(code, int):
            return code or 0
        print(code, file=sys.stderr)
        return 1


#: the command line as one callable, ``app(argv, prog) → exit code`` (tests/conftest.py's
#: CliRunner invokes it)
app = run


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
