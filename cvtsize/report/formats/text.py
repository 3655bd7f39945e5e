"""``--format text``: check: the summary first (-q: failures only, -v: every table), and a
summary table for several specs; a tables document: its lead lines, then each table (never
narrower than its longest word)."""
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
    from ..tables import summary_table

    opts = dataclasses.replace(opts, strict=doc.strict)
    console = _console(opts, out)
    for i, o in enumerate(doc.body):
        if o.run is not None:
            if i and opts.verbosity >= 0:
                console.print()
            terminal.render(o.run, console=console, opts=opts)
    if len(doc.body) > 1:
        console.rule("Summary")
        terminal.print_table(console, summary_table(doc.body, doc.strict))


def write_tables(doc, opts, out) -> None:
    from .. import terminal

    if doc.body is None:
        return
    console = _console(opts, out)
    for line in doc.body.text_lead:
        console.print(line, markup=False, highlight=False)
    for t in doc.body.tables:
        terminal.print_table(console, t)


def reads_results(opts) -> bool:
    """The summary shows checks only; -v shows every stage's tables."""
    return opts.verbosity > 0


RENDERS = {"outcomes": write_outcomes, "tables": write_tables}
