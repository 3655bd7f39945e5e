"""Terminal rendering with rich: summary first, the full tables on request.

* ``summary(run, console, opts)``: the verdict and counts, the failed checks (id, value
  against its limit with the unit, the message, ``file:line``), the waived ones with their
  reasons, the warnings grouped by check family (one line each; ``-v`` gives every message),
  a per-stage count. ``-q``: the verdict and the failures only.
* ``render(run, console, opts)``: with ``-v`` every stage's tables and the checks table,
  then the summary; otherwise the summary alone.

Width: the terminal's, or ``COLUMNS`` when the output is not a terminal (80 without it).
Text wraps at spaces only and table columns are never narrower than their longest word, so
a number or a check id is never broken (a table wider than the screen is printed at its own
width). Colour: ``--color auto|always|never``; auto follows NO_COLOR and whether the output
is a terminal.
"""
from __future__ import annotations

import textwrap

from .tables import check_value as _value, checks_table, stage_tables

MARK = {"FAIL": "✗", "warn": "!", "waived": "~", "pass": "✓"}


def make_console(color: str = "auto", file=None, width: int | None = None):
    """A rich Console on stdout (or ``file``): the real width (COLUMNS when piped) unless
    ``width`` is given, colour as asked.  A closed stdout raises BrokenPipeError (rich would
    exit 1 itself: the CLI exits with the run's own code)."""
    import os

    from rich.console import Console as _Rich

    class Console(_Rich):
        def on_broken_pipe(self) -> None:
            raise BrokenPipeError

    if color == "always":
        return Console(file=file, force_terminal=True, no_color=False, highlight=False,
                       width=width)
    if color == "never":
        return Console(file=file, no_color=True, highlight=False, color_system=None, width=width)
    return Console(file=file, no_color=bool(os.environ.get("NO_COLOR")) or None, highlight=False,
                   width=width)


def rich_table(t, console=None):
    from rich.table import Table as RTable
    from rich.text import Text

    # cells are plain text: "[rpm]" must not be read as rich markup
    rt = RTable(title=Text(t.title), title_justify="left",
                caption=Text(t.note) if t.note else None,
                caption_justify="left", show_lines=False)
    for j, h in enumerate(t.headers):
        words = [w for row in t.rows if j < len(row) for w in str(row[j]).split()] + h.split()
        rt.add_column(Text(h), min_width=max((len(w) for w in words), default=1),
                      overflow="fold")
    for i, row in enumerate(t.rows):
        style = "bold red" if (t.highlight and t.highlight[i]) else None
        if row and row[0] in ("warn", "waived"):
            style = "yellow" if row[0] == "warn" else "cyan"
        rt.add_row(*(Text(str(c)) for c in row), style=style)
    return rt


def print_table(console, t):
    """A table at the console's width, or at its own when its words need more room."""
    from rich.measure import Measurement

    rt = rich_table(t)
    need = Measurement.get(console, console.options, rt).minimum
    console.print(rt, width=max(console.width, need), crop=False)


def _wrap(text, width, indent):
    return textwrap.fill(text, width=max(width, 40), initial_indent=indent,
                         subsequent_indent=indent, break_long_words=False,
                         break_on_hyphens=False)


def _one_line(text, width):
    """``text`` cut at a space to fit ``width`` (an ellipsis when cut): never inside a word."""
    if len(text) <= width:
        return text
    cut = text[:max(width - 1, 10)].rsplit(" ", 1)[0]
    return cut + " …"


def _where(run, c):
    return f"{run.spec_path}:{c.spec_line}" if c.spec_line else run.spec_path


def _failed(console, run, failed):
    w = console.width
    console.print(f"[bold red]Failed ({len(failed)})[/bold red]", highlight=False)
    for c in failed:
        console.print(_wrap(f"{MARK['FAIL']} {c.id}   {_where(run, c)}", w, "  "), markup=False,
                      highlight=False, soft_wrap=True)
        if _value(c):
            console.print(_wrap(_value(c), w, "      "), markup=False, highlight=False)
        console.print(_wrap(c.message, w, "      "), markup=False, highlight=False)


def _family(cid):
    return ".".join(cid.split(".")[:2])


def _warnings(console, run, warns, verbose):
    w = console.width
    console.print(f"[yellow]Warnings ({len(warns)})[/yellow]: model validity; "
                  "`--strict` fails on them", highlight=False)
    groups: dict = {}
    for c in warns:
        groups.setdefault(_family(c.id) if not verbose else c.id, []).append(c)
    for fam, cs in groups.items():
        c = cs[0]
        extra = f" ({len(cs)} checks)" if len(cs) > 1 else ""
        console.print(_wrap(f"{MARK['warn']} {fam}{extra}   {_where(run, c)}", w, "  "),
                      markup=False, highlight=False, soft_wrap=True)
        text = c.message if verbose else _one_line(c.message, w - 6)
        console.print(_wrap(text, w, "      "), markup=False, highlight=False)


def _waived(console, run, waived):
    w = console.width
    console.print(f"[cyan]Waived ({len(waived)})[/cyan]: accepted findings", highlight=False)
    for c in waived:
        console.print(_wrap(f"{MARK['waived']} {c.id}   {_where(run, c)}", w, "  "),
                      markup=False, highlight=False, soft_wrap=True)
        console.print(_wrap(f"reason: {c.waiver['reason']}", w, "      "), markup=False,
                      highlight=False)


def _stages(console, run, strict):
    parts = []
    for s in run.stages:
        bad = sum(1 for c in s.checks if c.status == "FAIL" or (strict and c.status == "warn"))
        warn = sum(1 for c in s.checks if c.status == "warn")
        wv = sum(1 for c in s.checks if c.status == "waived")
        note = ", ".join(x for x in (f"{bad} failed" if bad else "", f"{warn} warn" if warn else "",
                                     f"{wv} waived" if wv else "") if x)
        parts.append(f"{s.name} {len(s.checks)}" + (f" ({note})" if note else " ✓"))
    console.print(_wrap("Stages: " + " · ".join(parts), console.width, ""), markup=False,
                  highlight=False)


def summary(run, console, opts) -> None:
    failed, warns, waived = run.failed(opts.strict), run.warnings(), run.waived()
    ok = not failed
    verdict = "[bold green]PASSED[/bold green]" if ok else "[bold red]FAILED[/bold red]"
    from rich.markup import escape

    head = _wrap(f"{run.spec_name or run.spec_path} ({run.spec_path}) · cvtsize {run.version}",
                 console.width - 8, "").split("\n")
    console.print(f"{verdict}  {escape(head[0])}", highlight=False, soft_wrap=True)
    for more in head[1:]:
        console.print(f"        {escape(more)}", highlight=False, soft_wrap=True)
    console.print(f"  {len(run.checks)} checks: {len(failed)} failed, {len(warns)} warnings"
                  f"{' (failing: --strict)' if opts.strict and warns else ''}, "
                  f"{len(waived)} waived", highlight=False)
    if failed:
        _failed(console, run, failed)
    if opts.verbosity < 0:
        return
    if warns and not opts.strict:      # under --strict they are in the failed list
        _warnings(console, run, warns, opts.verbosity > 0)
    if waived:
        _waived(console, run, waived)
    _stages(console, run, opts.strict)
    if opts.verbosity == 0:
        console.print(f"Details: cvtsize check {run.spec_path} -v (every table), or "
                      "cvtsize report", markup=False, highlight=False)


def render(run, console=None, opts=None) -> None:
    from ..report.formats import Options

    opts = opts or Options()
    console = console or make_console(opts.color)
    if opts.verbosity > 0:
        from rich.markup import escape

        console.print(f"[bold]cvtsize {run.version}[/bold] — {escape(run.spec_name or run.spec_path)}"
                      f" ({escape(run.spec_path)})")
        for stage in run.stages:
            console.rule(escape(stage.title))
            for t in stage_tables(stage):
                print_table(console, t)
        console.rule("Checks")
        print_table(console, checks_table(run))
        console.rule("Summary")
    summary(run, console, opts)
