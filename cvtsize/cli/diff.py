"""``cvtsize diff OLD NEW`` / ``cvtsize diff --base REF SPEC``: what a change did to the
design: checks flipped, inputs changed, results moved."""
from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Optional

from .common import EXIT_FAIL, EXIT_PASS, EXIT_SPEC, emit, format_choice, guard
from .params import Argument, Exit, Option, echo

#: the text diff written to a file (-o) is laid out at this width
DIFF_FILE_WIDTH = 120


def _git_show(ref: str, path: Path) -> bytes:
    """The bytes of ``path`` at git revision ``ref`` (exit 2 with the reason if unavailable)."""
    import subprocess

    path = Path(path).resolve()
    try:
        proc = subprocess.run(["git", "show", f"{ref}:./{path.name}"], cwd=path.parent,
                              capture_output=True, check=False)
    except FileNotFoundError:
        echo(f"{path}: --base: git is not installed", err=True)
        raise Exit(EXIT_SPEC)
    if proc.returncode != 0:
        msg = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        echo(f"{path}: --base {ref}: {msg[-1] if msg else 'git show failed'}", err=True)
        raise Exit(EXIT_SPEC)
    return proc.stdout


class FailOn(str, Enum):
    never = "never"
    new_failures = "new-failures"
    any_change = "any-change"


def diff(
    old: Path = Argument(..., metavar="OLD", help="The spec before the change (or the only "
                                               "spec, with --base), or a saved "
                                               "`check -f json` document (.json)."),
    new: Optional[Path] = Argument(None, metavar="[NEW]", help="The spec after the change."),
    base: Optional[str] = Option(None, "--base", metavar="REF",
                                 help="Take OLD from this git revision of the same file."),
    format: str = Option("text", "--format", "-f", metavar="FORMAT",
                         callback=format_choice("tables"),
                         help="text, markdown for a pull-request comment, or json."),
    compact: bool = Option(False, "--compact", help="Closest to flipping first (checked "
                                                   "margin), per stage; markdown under "
                                                   "60 000 characters."),
    rel_tol: float = Option(1e-6, "--rel-tol", metavar="X",
                            help="A result moved when it changed by more than this "
                                 "fraction …"),
    abs_tol: float = Option(1e-9, "--abs-tol", metavar="X",
                            help="… and by more than this, in its display unit."),
    fail_on: FailOn = Option(FailOn.never, "--fail-on", metavar="WHEN",
                             help="Exit 1 on new-failures (a check that now fails) or on "
                                  "any-change; default never."),
    exit_code: bool = Option(False, "--exit-code", help="The same as --fail-on any-change."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="FILE",
                                    help="Write the diff to FILE instead of stdout."),
):
    """What a change did to the design: checks flipped, inputs changed, results moved. OLD
    (or NEW) may be a saved `cvtsize check -f json` document, or a subset of it such as a golden
    file: then only what it holds is compared."""

    def go():
        from ..diff import design_diff, new_failures
        from ..report.formats import Options
        from .files import ensure_writable

        if output is not None:
            ensure_writable(output)
        sa, sb = _diff_sides(_diff_pair(old, new, base))
        d = design_diff(sa, sb, rel_tol, abs_tol)
        when = FailOn.any_change if exit_code else fail_on
        code = EXIT_FAIL if ((when is FailOn.any_change and not d.empty) or
                             (when is FailOn.new_failures and new_failures(d))) else EXIT_PASS
        if d.empty:
            echo(f"cvtsize diff: no changes ({sa.label} → {sb.label})", err=True)
            if format != "json":
                raise Exit(code)
        opts = Options(width=DIFF_FILE_WIDTH if output is not None else None)
        emit(_document(d, compact, code), format, opts, output)
        raise Exit(code)

    guard(go)


def _document(d, compact: bool, code: int):
    """The diff as a document: its tables (the checks flipped first) and its JSON payload."""
    from .. import diff as designs
    from ..report import jsonout
    from ..report.document import Document, Tables

    summary = designs.summary(d)
    lead = designs.lead(d)
    body = Tables(f"cvtsize diff: `{d.old_label}` → `{d.new_label}`", designs.tables(d, compact),
                  lead=lead, text_lead=(f"cvtsize diff: {d.old_label} → {d.new_label}",) + lead,
                  budget=designs.BUDGET if compact else None)
    n = jsonout.number
    payload = {"old": d.old_label, "new": d.new_label, "summary": summary,
               "checks": [{"id": i, "old": a, "new": b, "message": m} for i, a, b, m in d.checks],
               "inputs": [{"path": p, "old": a, "new": b} for p, a, b in d.inputs],
               "results": [{"key": m.key, "old": n(m.old), "new": n(m.new), "change": n(m.change),
                            "change_pct": n(m.change_pct), "unit": m.unit} for m in d.results]}
    return Document("diff", "tables", body, code, payload=payload)


def _diff_sides(pair):
    """The two sides of `diff`: a spec is run; next to a saved document its results are keyed
    as in its JSON document."""
    from ..diff import side_of_run
    from ..diff.document import side_of_document

    as_doc = any(isinstance(x, tuple) for x in pair)
    return [side_of_document(*x) if isinstance(x, tuple) else
            side_of_run(x.path, x.data, _run_loaded(x), as_doc) for x in pair]


def _run_loaded(loaded):
    from ..pipeline import run

    return run(loaded)


def _diff_pair(old, new, base):
    """The two loaded specs (or saved JSON documents: (label, document)) of `diff`; exit 2 with
    the errors when one cannot be read."""
    from ..diff.document import DocumentError, read_document
    from ..spec import SpecError, SpecErrors, load_spec

    if base is not None:
        if new is not None:
            echo("usage: give either OLD NEW or --base REF SPEC", err=True)
            raise Exit(EXIT_SPEC)
        pairs = [(f"{base}:{old}", _git_show(base, old)), (str(old), None)]
    else:
        if new is None:
            echo("usage: cvtsize diff OLD NEW (or --base REF SPEC)", err=True)
            raise Exit(EXIT_SPEC)
        pairs = [(str(old), None), (str(new), None)]
    loaded, bad = [], False
    for label, raw in pairs:
        try:
            if label.lower().endswith(".json"):
                raw = raw if raw is not None else _read_bytes(Path(label))
                loaded.append((label, read_document(raw)))
            else:
                loaded.append(load_spec(label if raw is not None else Path(label), raw))
        except DocumentError as exc:
            echo(str(SpecError(label, exc.line, "<document>", str(exc))), err=True)
            bad = True
        except SpecErrors as exc:
            for e in exc.errors:
                echo(str(e), err=True)
            bad = True
    if bad:
        raise Exit(EXIT_SPEC)
    return loaded


def _read_bytes(path: Path) -> bytes:
    from ..diff.document import DocumentError

    if not path.is_file():
        raise DocumentError("file not found" if not path.exists() else "not a regular file")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise DocumentError(f"cannot be read ({exc.strerror})")
