"""``--format text``: the terminal report (rich), and a summary table for several specs."""
from __future__ import annotations

NAME = "text"
ORDER = 0
HELP = "terminal report"
SPEC_ERRORS_ON_STDERR = True


def write(outcomes, strict: bool, out) -> None:
    from .. import terminal
    from ..tables import summary_table

    console = terminal.make_console()
    for o in outcomes:
        if o.run is not None:
            terminal.render(o.run, console=console, strict=strict)
    if len(outcomes) > 1:
        console.rule("Summary")
        console.print(terminal.rich_table(summary_table(outcomes, strict)))
