"""Terminal rendering with rich: the verdict first, in every mode; everything at the width.

* ``summary(run, console, opts)``: the verdict and counts, the failed checks (id, value
  against its limit with the unit, the message, what would pass, ``file:line``), the
  warnings grouped by check family (one entry each; ``-v`` gives every message in full),
  the waived checks grouped by their waiver (its reason once; ``-v``: in full, with the ids it
  waives), a per-stage count.
  ``-q``: the verdict and the failures only.
* ``render(run, console, opts)``: the summary; with ``-v`` then every stage's tables and
  every check.
* ``tables_document(doc, console)``: a command's tables (simulate, identify, …): its
  verdict first, its lead lines, then each table.

Width: the terminal's, or ``COLUMNS`` when the output is not a terminal (80 without it), or
``Options.width``.  Every line fits it (report/layout.py: tables are stacked, split into
column groups or wrapped between words; a number, an id or a word is never split; only a
single word longer than the width — a long path — passes it).  A message is never cut
with "…" (which also writes a range): the summary shows a long message's first two lines
and says ``[more: -v]``.  A stream that cannot take UTF-8 gets every text in ASCII before
it is laid out (report/safe_text.py), so the widths hold there too.  Colour: ``--color
auto|always|never``; auto follows NO_COLOR and whether the output is a terminal.
"""
from __future__ import annotations

from .tables import check_value as _value, stage_tables

MARK = {"FAIL": "✗", "warn": "!", "waived": "~", "pass": "✓"}
#: lines of a warning's message the summary shows (the rest with -v)
SUMMARY_LINES = 2
MORE = "[more: -v]"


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


class Writer:
    """Lines at the console's width; text in ASCII when the stream cannot take UTF-8."""

    def __init__(self, console):
        self.console = console
        self.width = max(console.width, 40)
        self.plain = not console.encoding.lower().startswith("utf")

    def text(self, s) -> str:
        if not self.plain:
            return str(s)
        from .safe_text import transliterate

        return transliterate(str(s))

    def line(self, s, style=None) -> None:
        from rich.text import Text

        self.console.print(Text(s, style=style or ""), soft_wrap=True)

    def para(self, s, indent="", sub=None, style=None, limit=None) -> None:
        """``s`` wrapped at the width; ``limit`` lines at most (the last says MORE)."""
        from .layout import wrap

        lines = wrap(self.text(s), self.width, indent, sub)
        if limit is not None and len(lines) > limit:
            room = self.width - len(MORE) - 1
            keep = lines[:limit]
            last = keep[-1]
            while len(last) > room and " " in last.strip():
                last = last.rsplit(" ", 1)[0]
            keep[-1] = f"{last} {MORE}"
            lines = keep
        for ln in lines:
            self.line(ln, style)

    def head(self, word, style, rest="", sub="") -> None:
        """A section's head line: ``word`` in ``style``, then ``rest`` (wrapped; the next
        lines indented by ``sub``)."""
        from rich.text import Text

        from .layout import wrap

        lines = wrap(self.text(f"{word}{rest}"), self.width, "", sub)
        first = Text(lines[0][:len(word)], style=style) + Text(lines[0][len(word):])
        self.console.print(first, soft_wrap=True)
        for ln in lines[1:]:
            self.line(ln)

    def table(self, t) -> None:
        from .layout import fit, plain_table

        if self.plain:
            t = plain_table(t)
        for block in fit(t, self.width):
            if block.table is not None:
                self._table(*block.table)
            for ln in block.lines:
                self.line(ln, block.style)

    def _table(self, t, widths) -> None:
        """A laid-out table: its lines drawn here (report/boxtable.py) where rich would draw
        the same characters and nothing else — no colour or style, UTF-8 —, else by rich."""
        from rich.text import Text

        from .boxtable import lines
        from .layout import rich_table

        drawn = None
        if not self.plain and self.console.color_system is None:
            drawn = lines(t.headers, t.rows, widths, self.width)
        if drawn is not None:
            self.console.print(Text("\n".join(drawn)), soft_wrap=True)
        else:
            self.console.print(rich_table(t, widths), width=self.width)

    def rule(self, title) -> None:
        from rich.text import Text

        self.console.rule(Text(self.text(title)))


def print_table(console, t):
    """A table laid out at the console's width (report/layout.py)."""
    Writer(console).table(t)


def _where(run, c):
    if not c.spec_line and c.stage == "waivers":
        return "(not in the spec)"     # --ignore, [tool.cvtsize] ignore: the message says which
    return f"{run.spec_path}:{c.spec_line}" if c.spec_line else run.spec_path


def _failed(w, run, failed):
    from .hints import hint

    w.line(w.text(f"Failed ({len(failed)})"), "bold red")
    for c in failed:
        w.para(f"{MARK['FAIL']} {c.id}   {_where(run, c)}", "  ", "    ")
        if _value(c):
            w.para(_value(c), "      ")
        w.para(c.message, "      ")
        h = hint(c, run)
        if h:
            w.para(f"→ {h}", "      ", "        ")


def family(cid) -> str:
    """A check's family: its first two dotted parts (``clamping.kappa_range``)."""
    return ".".join(cid.split(".")[:2])


def _warnings(w, run, warns, verbose):
    w.head("Warnings", "yellow", f" ({len(warns)}): model validity; `--strict` fails on them")
    groups: dict = {}
    for c in warns:
        groups.setdefault(family(c.id) if not verbose else c.id, []).append(c)
    for fam, cs in groups.items():
        c = cs[0]
        extra = f" ({len(cs)} checks)" if len(cs) > 1 else ""
        w.para(f"{MARK['warn']} {fam}{extra}   {_where(run, c)}", "  ", "    ")
        whole = verbose or c.id.startswith("waive.")   # advice about a waiver: in full
        w.para(c.message, "      ", limit=None if whole else SUMMARY_LINES)


def _by_waiver(waived) -> dict:
    groups: dict = {}
    for c in waived:
        key = (c.waiver["pattern"], c.waiver["reason"], c.waiver.get("line"),
               c.waiver.get("source"))
        groups.setdefault(key, []).append(c)
    return groups


def _ids(cs) -> str:
    """``family: a, b, c`` for checks of one family; their ids otherwise."""
    fams = {family(c.id) for c in cs}
    if len(fams) == 1 and len(cs) > 1:
        fam = fams.pop()
        return f"{fam}: " + ", ".join(c.id[len(fam) + 1:] or c.id for c in cs)
    return ", ".join(c.id for c in cs)


def _waived(w, run, waived, verbose):
    """By waiver, its reason once (the summary: its first two lines; -v: in full, with the
    ids it waives)."""
    w.head("Waived", "cyan", f" ({len(waived)}): accepted findings, by waiver")
    for (pattern, reason, line, source), cs in _by_waiver(waived).items():
        where = f"{run.spec_path}:{line}" if line else (source or "")
        n = f" ({len(cs)} checks)" if len(cs) > 1 else ""
        w.para(f"{MARK['waived']} {pattern}{n}   {where}", "  ", "    ")
        w.para(f"reason: {reason}", "      ", "        ", limit=None if verbose else SUMMARY_LINES)
        if verbose and (len(cs) > 1 or cs[0].id != pattern):
            w.para(_ids(cs), "      ", "        ")


def _stages(w, run, strict):
    parts = []
    for s in run.stages:
        bad = sum(1 for c in s.checks if c.status == "FAIL" or (strict and c.status == "warn"))
        warn = sum(1 for c in s.checks if c.status == "warn")
        wv = sum(1 for c in s.checks if c.status == "waived")
        note = ", ".join(x for x in (f"{bad} failed" if bad else "", f"{warn} warn" if warn else "",
                                     f"{wv} waived" if wv else "") if x)
        parts.append(f"{s.name} {len(s.checks)}" + (f" ({note})" if note else f" {MARK['pass']}"))
    w.para("Stages: " + " · ".join(parts))


def summary(run, console, opts) -> None:
    w = Writer(console)
    failed, warns, waived = run.failed(opts.strict), run.warnings(), run.waived()
    verdict = "PASSED" if not failed else "FAILED"
    w.head(verdict, "bold green" if not failed else "bold red",
           f"  {run.spec_name or run.spec_path} ({run.spec_path}) · cvtsize {run.version}")
    w.para(f"{len(run.checks)} checks: {len(failed)} failed, {len(warns)} warnings"
           f"{' (failing: --strict)' if opts.strict and warns else ''}, {len(waived)} waived",
           "  ")
    if failed:
        _failed(w, run, failed)
    if opts.verbosity < 0:
        return
    if warns and not opts.strict:      # under --strict they are in the failed list
        _warnings(w, run, warns, opts.verbosity > 0)
    if waived:
        _waived(w, run, waived, opts.verbosity > 0)
    _stages(w, run, opts.strict)
    if opts.verbosity == 0:
        w.para(f"Details: cvtsize check {run.spec_path} -v (every table), or cvtsize report")


def _checks(w, run) -> None:
    """Every check as a record: status, id, value against limit, line; then its message."""
    w.line(w.text(f"Checks ({len(run.checks)})"), "bold")
    for c in run.checks:
        style = {"FAIL": "bold red", "warn": "yellow", "waived": "cyan"}.get(c.status)
        w.para(f"{MARK[c.status]} {c.status} {c.id}   {_where(run, c)}", "  ", "    ", style)
        if _value(c):
            w.para(_value(c), "      ")
        w.para(c.message if not c.waived else f"waived ({c.waiver['reason']}): {c.message}",
               "      ")


def details(run, console) -> None:
    """Every stage's tables, then every check (``-v``, after the summary)."""
    w = Writer(console)
    for stage in run.stages:
        w.rule(stage.title)
        for t in stage_tables(stage):
            w.table(t)
    w.rule("Checks")
    _checks(w, run)


def render(run, console=None, opts=None) -> None:
    from ..report.formats import Options

    opts = opts or Options()
    console = console or make_console(opts.color)
    summary(run, console, opts)
    if opts.verbosity > 0:
        details(run, console)


def spec_lines(w, outcomes, strict) -> None:
    """One entry per spec of a many-spec run: its verdict, path, counts and exit code."""
    styles = {"PASSED": "bold green", "FAILED": "bold red"}
    for o in outcomes:
        if o.run is None:
            verdict = "SPEC-ERROR" if o.code == 2 else "INTERNAL-ERROR"
            n = len(o.errors)
            rest = f"{n} {'spec' if o.code == 2 else 'internal'} error{'s' if n != 1 else ''}"
        else:
            r = o.run
            verdict = "FAILED" if r.failed(strict) else "PASSED"
            rest = (f"{len(r.checks)} checks: {len(r.failed(strict))} failed, "
                    f"{len(r.warnings())} warnings, {len(r.waived())} waived")
        w.head(f"{verdict:<10}", styles.get(verdict, "bold red"),
               f"  {o.path}   {rest}; exit {o.code}", sub="    ")


def tables_document(body, console) -> None:
    """A tables document: its verdict first, its lead lines, then each table."""
    w = Writer(console)
    if body.verdict:
        first, *more = body.verdict.split("\n")
        word, _, rest = first.partition(" ")
        style = {"PASSED": "bold green", "FAILED": "bold red"}.get(word)
        w.head(word, style, " " + rest if rest else "", sub="  ")
        for ln in more:
            w.para(ln.strip(), "  ", "      ")
    for line in body.text_lead:
        w.para(line)
    for t in body.tables:
        w.table(t)
