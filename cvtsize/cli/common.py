"""What every command of the command line shares: the exit codes, the guard at the CLI
boundary, writing to stdout or a file, the spec arguments, errors on stderr, the --format
choice and the hand-over of a command's Document to the output layer (``emit``).

Exit codes: 0 every error-severity check passed; 1 a design check failed (or a warning under
--strict); 2 bad spec or usage; 3 internal error; 5 nothing checked (no spec found).
"""
from __future__ import annotations

import os
import sys

from .params import BadParameter, Exit, Option, echo

EXIT_PASS, EXIT_FAIL, EXIT_SPEC, EXIT_INTERNAL = 0, 1, 2, 3
#: nothing was checked: no spec among the arguments or in the folders (as pytest's 5, "no
#: tests collected"), so that a renamed specs/ folder never turns CI green
EXIT_NOTHING = 5

#: errors of a path the user gave (too long, a loop of links, not a folder …): exit 2
_PATH_ERRNOS = ("ENAMETOOLONG", "ELOOP", "ENOTDIR", "EISDIR", "EACCES", "EPERM", "EROFS",
                "ENOENT", "EINVAL")


def path_error(exc: OSError) -> str | None:
    """``path: message`` for an OSError about a path the user gave; None for another."""
    import errno

    names = {getattr(errno, n) for n in _PATH_ERRNOS if hasattr(errno, n)}
    if exc.errno not in names or not exc.filename:
        return None
    name = str(exc.filename)
    shown = name if len(name) <= 120 else f"{name[:60]}[{len(name) - 100} characters]{name[-40:]}"
    return f"{shown}: {exc.strerror or exc}"


def guard(fn):
    """Map unexpected exceptions to exit 3 with one line (CVTSIZE_DEBUG=1 shows the trace); a
    path the command line cannot use to exit 2; a closed stdout to a quiet exit."""
    from .files import UsageError, stdout_closed

    try:
        return fn()
    except (Exit, SystemExit):
        raise
    except UsageError as exc:
        echo(str(exc), err=True)
        raise Exit(EXIT_SPEC)
    except BrokenPipeError:
        stdout_closed(EXIT_PASS)
    except OSError as exc:
        msg = path_error(exc)
        if msg is None:
            internal(exc)
        echo(msg, err=True)
        raise Exit(EXIT_SPEC)
    except Exception as exc:  # noqa: BLE001 - the CLI boundary
        internal(exc)


def internal(exc):
    """One line for an unexpected exception, exit 3 (CVTSIZE_DEBUG=1 re-raises it)."""
    if os.environ.get("CVTSIZE_DEBUG"):
        raise exc
    echo(f"cvtsize: internal error: {type(exc).__name__}: {exc} "
               "(set CVTSIZE_DEBUG=1 for the traceback)", err=True)
    raise Exit(EXIT_INTERNAL)


def usage(cmd: str, option: str, message: str):
    """``cvtsize CMD: OPTION: message`` on stderr, exit 2."""
    echo(f"cvtsize {cmd}: {option}: {message}", err=True)
    raise Exit(EXIT_SPEC)


def jobs_option(help: str):
    """``-j/--jobs N``: processes at a time (the default: $CVTSIZE_JOBS, see ``jobs_of``)."""
    return Option(None, "--jobs", "-j", metavar="N", min=1, help=help)


def jobs_of(cmd: str, jobs: int | None) -> int | None:
    """The processes ``cmd`` runs on: ``-j N``, else ``CVTSIZE_JOBS`` (a whole number ≥ 1:
    anything else is a usage error that names the variable), else None (one per core)."""
    if jobs is not None:
        return jobs
    value = os.environ.get("CVTSIZE_JOBS", "").strip()
    if not value:
        return None
    if not (value.isascii() and value.isdigit() and int(value) >= 1):
        usage(cmd, "CVTSIZE_JOBS", f"{value!r} is not a number of processes (a whole number "
              "≥ 1; unset it for one per core)")
    return int(value)


def echo_errors(errors) -> None:
    """Spec errors on stderr, one ``file:line: path: message`` line each."""
    for e in errors:
        echo(str(e), err=True)


def write_output(output, render, code):
    """Render to ``output`` (atomically) or to stdout; a closed stdout exits quietly."""
    import io

    from .files import stdout_closed, write_atomic

    if output is None:
        try:
            render(sys.stdout)
            sys.stdout.flush()
        except BrokenPipeError:
            stdout_closed(code)
        return
    buf = io.StringIO()
    render(buf)
    write_atomic(output, buf.getvalue())
    echo(f"wrote {output}", err=True)


def check_ignore(cmd: str, patterns) -> None:
    """Each ``--ignore`` pattern must name a check or a family (waivers.pattern_problem):
    else a usage error, exit 2, before anything runs."""
    from ..waivers import pattern_problem

    for p in patterns:
        bad = pattern_problem(p)
        if bad:
            usage(cmd, "--ignore", bad)


def spec_paths(paths, only_specs, notes_out=None):
    """The spec files of the SPEC arguments (folders expanded), notes on stderr (or into the
    list ``notes_out``)."""
    from .files import expand_specs

    specs, notes = expand_specs(paths, only_specs)
    for n in notes:
        if notes_out is not None:
            notes_out.append(n)
        else:
            echo(n, err=True)
    return specs


def format_choice(kind: str):
    """A ``--format`` callback: the value must name a format that renders documents of
    ``kind`` (report/formats/, read when the command runs)."""

    def check(value):
        if value is None:
            return value
        from ..report.formats import names

        known = names(kind)
        if value not in known:
            raise BadParameter(f"{value!r} is not one of "
                                     + ", ".join(repr(n) for n in known) + ".")
        return value

    return check


def emit(doc, fmt: str, opts=None, output=None) -> None:
    """A command's Document in format ``fmt`` to ``output`` (atomically) or stdout; its spec
    errors on stderr first, unless the format carries them."""
    from ..report import formats

    if formats.get(fmt).SPEC_ERRORS_ON_STDERR:
        echo_errors(doc.errors)
    opts = opts or formats.Options(strict=doc.strict)
    write_output(output, lambda out: formats.write(doc, fmt, opts, out), doc.exit_code)
