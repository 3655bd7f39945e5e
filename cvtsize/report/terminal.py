"""Terminal rendering with rich: a table per stage, failed checks highlighted.

Colour follows rich's rules (NO_COLOR, a non-terminal output → plain text).
"""
from __future__ import annotations

from .tables import checks_table, stage_tables


def rich_table(t):
    from rich.table import Table as RTable
    from rich.text import Text

    # cells are plain text: "[rpm]" must not be read as rich markup

    rt = RTable(title=Text(t.title), title_justify="left",
                caption=Text(t.note) if t.note else None,
                caption_justify="left", show_lines=False)
    for h in t.headers:
        rt.add_column(Text(h), overflow="fold")
    for i, row in enumerate(t.rows):
        style = "bold red" if (t.highlight and t.highlight[i]) else None
        if row and row[0] == "warn":
            style = "yellow"
        rt.add_row(*(Text(c) for c in row), style=style)
    return rt


def make_console():
    """A rich Console: NO_COLOR (https://no-color.org) honoured, wide when not a terminal."""
    import os
    import sys

    from rich.console import Console

    # piped / CI output gets room for the wide clamping tables; a terminal keeps its width
    return Console(width=None if sys.stdout.isatty() else 200,
                   no_color=bool(os.environ.get("NO_COLOR")) or None)


def render(run, console=None, strict: bool = False) -> None:
    from rich.markup import escape

    console = console or make_console()

    console.print(f"[bold]cvtsize {run.version}[/bold] — {escape(run.spec_name or run.spec_path)} "
                  f"({escape(run.spec_path)})")
    for stage in run.stages:
        console.rule(escape(stage.title))
        for t in stage_tables(stage):
            console.print(rich_table(t))
    console.rule("Checks")
    console.print(rich_table(checks_table(run)))
    failed = run.failed(strict)
    warns = [c for c in run.checks if not c.passed and c.severity == "warning"]
    if failed:
        console.print(f"[bold red]FAILED[/bold red]: {len(failed)} check(s): "
                      + ", ".join(c.id for c in failed))
    else:
        console.print(f"[bold green]PASSED[/bold green]: {len(run.checks)} checks, "
                      f"{len(warns)} model-validity warning(s)"
                      + (" (not failing: run with --strict to fail on them)" if warns else ""))
