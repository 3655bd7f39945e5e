"""``--format text``: check: the verdict first (several specs: the overall verdict, then each
spec's summary; -q: failures only, -v: every table after the summary), and a summary table
with a totals line for several specs; a tables document: its verdict, its lead lines, then
each table.  Everything at the width (report/terminal.py, report/layout.py)."""
from __future__ import annotations

import dataclasses
import sys

NAME = "text"
ORDER = 0
HELP = "terminal report: summary first (-v: every table, -q: failures only)"
SPEC_ERRORS_ON_STDERR = True


def _console(opts, out):
    from .. import terminal

    return terminal.make_console(opts.color, None if out is sys.stdout else out, opts.width)


def totals(outcomes, strict: bool, checks: bool = True) -> str:
    """``3 specs: 2 passed, 1 failed[, 1 spec error][; 180 checks: 1 failed, 2 warnings, 0
    waived]`` (a kind of error only when there is one)."""
    runs = [o.run for o in outcomes if o.run is not None]
    passed = sum(1 for r in runs if r.passed(strict))
    parts = [f"{passed} passed", f"{len(runs) - passed} failed"]
    spec_err = sum(1 for o in outcomes if o.run is None and o.code == 2)
    internal = sum(1 for o in outcomes if o.run is None and o.code != 2)
    parts += [f"{spec_err} with spec errors"] if spec_err else []
    parts += [f"{internal} with internal errors"] if internal else []
    text = f"{len(outcomes)} specs: " + ", ".join(parts)
    if not checks:
        return text
    n = sum(len(r.checks) for r in runs)
    failed = sum(len(r.failed(strict)) for r in runs)
    warns = sum(len(r.warnings()) for r in runs)
    waived = sum(len(r.waived()) for r in runs)
    return text + f"; {n} checks: {failed} failed, {warns} warnings, {waived} waived"


def write_outcomes(doc, opts, out) -> None:
    from .. import terminal

    opts = dataclasses.replace(opts, strict=doc.strict)
    console = _console(opts, out)
    several = len(doc.body) > 1
    w = terminal.Writer(console)
    if several:
        ok = doc.exit_code == 0
        w.head("PASSED" if ok else "FAILED", "bold green" if ok else "bold red",
               f"  {totals(doc.body, doc.strict, checks=False)}")
    for i, o in enumerate(doc.body):
        if o.run is not None:
            if (i or several) and opts.verbosity >= 0:
                console.print()
            terminal.render(o.run, console=console, opts=opts)
    if several:
        w.rule("Summary")
        terminal.spec_lines(w, doc.body, doc.strict)
        w.para(f"Total: {totals(doc.body, doc.strict)}; exit code {doc.exit_code}")


def write_tables(doc, opts, out) -> None:
    from .. import terminal

    if doc.body is None:
        return
    terminal.tables_document(doc.body, _console(opts, out))


def reads_results(opts) -> bool:
    """The summary shows checks only; -v shows every stage's tables."""
    return opts.verbosity > 0


RENDERS = {"outcomes": write_outcomes, "tables": write_tables}
