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


def write_outcomes(doc, opts, out) -> None:
    from .. import terminal
    from ..tables import totals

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
