"""``cvtsize check [SPEC...]``: run the pipeline on each spec and print the verdict.  Without
SPEC, the specs of ``[tool.cvtsize]`` in pyproject.toml (cli/config.py)."""
from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Optional

from ..records import dataclass
from .common import (EXIT_FAIL, EXIT_NOTHING, EXIT_PASS, check_ignore, emit, format_choice,
                     guard, jobs_of, jobs_option, spec_paths, usage)
from .params import Argument, Exit, Option, echo


class Color(str, Enum):
    auto = "auto"
    always = "always"
    never = "never"


@dataclass(frozen=True)
class Request:
    """What the command line and the project's configuration ask `check` for."""

    specs: tuple
    fmt: str
    strict: bool
    ignore: tuple          # patterns (--ignore) and (pattern, source) pairs (the config's)
    hook: bool             # --only-specs: the pre-commit hook
    output: Optional[Path]
    roots: tuple = ()      # [tool.cvtsize] specs: where the hook looks for specs reading data


def check(
    specs: Optional[list[str]] = Argument(
        None, metavar="[SPEC]...",
        help="Spec YAML files, or folders (their specs); default: [tool.cvtsize] specs."),
    format: Optional[str] = Option(
        None, "--format", "-f", metavar="FORMAT", callback=format_choice("outcomes"),
        help="text (default), json, markdown, junit, github (default when GITHUB_ACTIONS is "
             "set)."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="FILE",
                                    help="Write the output to FILE instead of stdout."),
    quiet: bool = Option(False, "--quiet", "-q", help="Only the verdict and the failures."),
    verbose: bool = Option(False, "--details", "-v", "--verbose",
                           help="Every stage's tables and every check (text)."),
    summary: bool = Option(False, "--summary",
                           help="markdown: the verdict, failures, warnings and waivers "
                                "only, under 60 000 characters (a PR comment)."),
    strict: Optional[bool] = Option(None, "--strict/--no-strict",
                                    help="Fail on model-validity warnings too (default: "
                                         "[tool.cvtsize] strict, else no)."),
    ignore: list[str] = Option([], "--ignore", metavar="ID",
                               help="Waive a check (id or pattern; repeatable)."),
    exit_zero: bool = Option(False, "--exit-zero",
                             help="Exit 0 even if a design check fails (report-only runs); "
                                  "bad specs still exit 2."),
    only_specs: bool = Option(False, "--only-specs",
                              help="The pre-commit hook: check the specs among the files "
                                   "and those that read a changed data file; skip the "
                                   "rest."),
    color: Color = Option(Color.auto, "--color", metavar="WHEN",
                          help="auto (default), always or never."),
    jobs: Optional[int] = jobs_option("Check N specs at a time, each in its own process "
                                      "(default: $CVTSIZE_JOBS, else one per core; 1: one "
                                      "after another)."),
    no_cache: bool = Option(False, "--no-cache",
                            help="Neither read nor write the result cache (.cvtsize_cache/; "
                                 "also CVTSIZE_NO_CACHE=1)."),
):
    """Run the pipeline on each SPEC and print the verdict.

    Exit codes: 0 every check passed (or was waived); 1 a design check failed (with --strict
    also a model-validity warning); 2 a bad spec, file or option; 3 an internal error; 5
    nothing checked (no spec in the arguments or their folders). With several specs, the
    worst of them.

    Without SPEC, the specs listed in [tool.cvtsize] of the nearest pyproject.toml (from this
    folder up), which may also set ignore, strict and format.

    A spec whose inputs (the spec, the files it names, cvtsize itself, --ignore, today's date)
    did not change since its last check is not run again: its result comes from the cache.
    """

    def go():
        from ..report.formats import Options

        if quiet and verbose:
            usage("check", "-q/-v", "choose one: -q (the verdict and the failures) or -v "
                  "(every table and check)")
        req = _request(specs, format, strict, ignore, only_specs, output)
        opts = Options(req.strict, -1 if quiet else (1 if verbose else 0), color.value,
                       summary=summary)
        raise Exit(_run(req, opts, jobs_of("check", jobs), not no_cache, exit_zero))

    guard(go)


def _request(specs, fmt, strict, ignore, hook, output) -> Request:
    """The command line over the project's configuration (cli/config.py)."""
    from ..report.formats import names
    from . import config

    conf = config.find()
    if not specs and not conf.specs:
        usage("check", "SPEC", "give a spec or a folder, or list them in pyproject.toml: "
              "[tool.cvtsize] specs = [\"specs\"] (searched from this folder up)")
    if conf.format is not None and conf.format not in names("outcomes"):
        usage("check", f"{conf.path} [tool.cvtsize] format",
              f"{conf.format!r} is not one of " + ", ".join(names("outcomes")))
    check_ignore("check", ignore)
    check_ignore("check", conf.ignore)
    fmt = fmt or conf.format or ("github" if os.environ.get("GITHUB_ACTIONS") == "true"
                                 else "text")
    where = f"{Path(conf.path).name} [tool.cvtsize]" if conf.path else ""
    return Request(tuple(specs or conf.specs), fmt,
                   bool(conf.strict) if strict is None else strict,
                   tuple((p, where) for p in conf.ignore) + tuple(ignore), hook, output,
                   conf.specs)


def _run(req: Request, opts, jobs, cache: bool, exit_zero: bool) -> int:
    """Check the request's specs; the exit code."""
    from ..report.document import Document
    from ..report.formats import reads_results
    from .files import ensure_writable, specs_reading
    from .runs import Batch, outcomes

    if req.output is not None:
        ensure_writable(req.output)
    notes: list = []
    paths = spec_paths(req.specs, req.hook, notes)
    if req.hook:                      # a changed data file: the specs that read it
        paths += [p for p in specs_reading(req.specs, req.roots) if p not in paths]
        notes = [n for n in notes if "not a YAML file" not in n]
    if not paths:
        return nothing(req.fmt, notes, req.hook, req.output)
    for n in notes:                   # what was skipped, beside what is checked
        echo(n, err=True)
    batch = Batch(req.strict, req.ignore, jobs, cache, reads_results(req.fmt, opts))
    done = outcomes(paths, batch)
    code = max(o.code for o in done)
    if exit_zero and code == EXIT_FAIL:
        code = EXIT_PASS
    errors = tuple(e for o in done for e in o.errors)
    emit(Document("check", "outcomes", done, code, errors, req.strict), req.fmt, opts,
         req.output)
    return code


def nothing(fmt, notes, hook: bool, output) -> int:
    """No spec to check: exit 5 (EXIT_NOTHING) with what was looked at, in the format's own
    form (JSON: a document without runs; GitHub: an error annotation); the pre-commit hook
    (--only-specs) exits 0 — a commit of files that are no specs has nothing to check."""
    from ..report.document import Document
    from ..spec import SpecError

    if hook:
        return EXIT_PASS
    why = notes or ["no SPEC given"]
    errors = tuple(SpecError(n.split(": ", 1)[0], 0, "SPEC", "nothing checked: "
                             + n.split(": ", 1)[-1]) for n in why)
    emit(Document("check", "outcomes", [], EXIT_NOTHING, errors), fmt, None, output)
    return EXIT_NOTHING

