"""``--format text``: summary first (-q: failures only, -v: every table), and a summary
table for several specs."""
from __future__ import annotations

NAME = "text"
ORDER = 0
HELP = "terminal report: summary first (-v: every table, -q: failures only)"
SPEC_ERRORS_ON_STDERR = True


def write(outcomes, opts, out) -> None:
    from .. import terminal
    from ..tables import summary_table

    import sys

    console = terminal.make_console(opts.color, None if out is sys.stdout else out)
    for i, o in enumerate(outcomes):
        if o.run is not None:
            if i and opts.verbosity >= 0:
                console.print()
            terminal.render(o.run, console=console, opts=opts)
    if len(outcomes) > 1:
        console.rule("Summary")
        terminal.print_table(console, summary_table(outcomes, opts.strict))
