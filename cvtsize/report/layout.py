"""Tables and prose laid out at a terminal's width (issue 24 item 5).

A table (report.tables.Table) must fit the width it is printed at, and no number, id or
word may be split across lines.  ``fit(table, width)`` chooses, in this order:

1. the table as it is, when its columns fit at a comfortable width (each at least
   ``PROSE`` characters, its longest word or its whole text);
2. column groups: the first column (the row's name; ``Table.keys`` columns when the name
   takes several) repeated, then as many of the other columns as fit, group after group,
   each headed ``(name and columns a–b of n)``;
3. stacked records, when not even the name and one column fit side by side: each row as
   ``name`` followed by ``header: value`` lines.

A table marked ``records`` (a list of checks: short fields and a message) is always a list:
each row's name, its short fields on one line, its last cell wrapped at the full width.

Within a table, a cell wraps between words only: every column is at least as wide as its
longest word, and a layout is chosen only when those widths fit.  Titles and notes are
printed as wrapped lines at the full width, not at the table's.

Functions
---------
fit(table, width)             → [Block]: what to print (a table and its widths, or lines)
wrap(text, width, indent)     text wrapped between words at ``width`` (never inside a word)
plain_table(table)            the table with every string in ASCII (a stream without UTF-8)
"""
from __future__ import annotations

import dataclasses
import textwrap

from ..records import dataclass

#: a column is comfortable at this many characters, or its longest word, or its whole text
#: (narrower, a prose cell wraps into a tall thin column: then column groups read better)
PROSE = 16
#: rich's box: 3 characters per column (a rule, one space either side) and one more
BOX_PER_COLUMN, BOX_EXTRA = 3, 1


@dataclass(frozen=True)
class Block:
    """One piece of a laid-out table: ``lines`` of text, or a ``table``: (the Table of its
    columns, their widths), drawn by report/boxtable.py or by rich (``rich_table``)."""

    lines: tuple = ()
    table: tuple | None = None
    style: str | None = None


def wrap(text: str, width: int, indent: str = "", subsequent: str | None = None) -> list[str]:
    """``text`` wrapped at spaces to ``width`` (a word longer than the width stays whole)."""
    sub = indent if subsequent is None else subsequent
    out = []
    for para in str(text).split("\n"):      # a range "0.5 … 2" stays on one line: a line that
        para = para.replace(" … ", "\xa0…\xa0")   # ended in "…" would read as cut
        out += [ln.replace("\xa0", " ") for ln in textwrap.wrap(
            para, width=max(width, len(indent) + 10), initial_indent=indent,
            subsequent_indent=sub, break_long_words=False, break_on_hyphens=False)
            or [indent.rstrip()]]
    return out


def _words(s: str) -> list[str]:
    return str(s).split() or [""]


def _measure(t):
    """(least, comfortable, natural) width of every column: the least is its longest word;
    at the comfortable width its cells wrap only beyond ``PROSE`` characters (a header may
    wrap between its words: "engine speed [rpm]" over two lines is still read at a glance);
    the natural width holds every cell and the header on one line."""
    least, comfort, natural, cells_whole = [], [], [], []
    for j in range(len(t.headers)):
        cells = [str(r[j]) for r in t.rows if j < len(r)] or [""]
        head = max(len(w) for w in _words(t.headers[j]))
        cell_least = max(max(len(w) for w in _words(c)) for c in cells)
        least.append(max(head, cell_least))
        comfort.append(max(head, min(max(len(c) for c in cells), max(cell_least, PROSE))))
        natural.append(max(len(t.headers[j]), max(len(c) for c in cells)))
        cells_whole.append(max(head, max(len(c) for c in cells)))
    return least, comfort, (natural, cells_whole)


def allocate(least, natural, width) -> list[int]:
    """Column widths within ``width`` (box included): each between its least and natural
    width, the widest cut first (one cap for all), never below the least.  ``natural`` is
    (every cell and header on one line, every cell on one line): headers wrap first."""
    natural, cells_whole = natural
    room = width - BOX_PER_COLUMN * len(least) - BOX_EXTRA
    if sum(cells_whole) <= room:
        return _cap(cells_whole, natural, room)
    return _cap(least, cells_whole, room)


def _cap(least, natural, room) -> list[int]:
    """Each column between ``least`` and ``natural``, one cap for all, within ``room``."""
    if sum(natural) <= room:
        return list(natural)
    lo, hi = 0, max(natural)
    while lo < hi:                   # the largest cap at which the columns still fit
        cap = (lo + hi + 1) // 2
        if sum(max(m, min(n, cap)) for m, n in zip(least, natural)) <= room:
            lo = cap
        else:
            hi = cap - 1
    return [max(m, min(n, lo)) for m, n in zip(least, natural)]


def _span(widths) -> int:
    return sum(widths) + BOX_PER_COLUMN * len(widths) + BOX_EXTRA


def _groups(widths, width, keys=1):
    """Column groups that each fit ``width`` at ``widths``, the ``keys`` first columns (the
    row's name) in every one; None when even those and one other column do not fit."""
    key = list(range(keys))
    groups, cur = [], []
    for j in range(keys, len(widths)):
        if _span([widths[k] for k in key + cur + [j]]) <= width:
            cur.append(j)
            continue
        if not cur:
            return None
        groups.append(cur)
        cur = [j]
        if _span([widths[k] for k in key + [j]]) > width:
            return None
    if cur:
        groups.append(cur)
    return groups


def _sub(t, cols, title, keys=1):
    keep = list(range(keys)) + cols
    return dataclasses.replace(t, title=title, headers=[t.headers[j] for j in keep],
                               rows=[[r[j] if j < len(r) else "" for j in keep] for r in t.rows],
                               note="")


def fit(t, width: int) -> list[Block]:
    """The blocks that print table ``t`` within ``width`` columns (see the module's doc)."""
    least, comfort, natural = _measure(t)
    head = [Block(tuple(wrap(t.title, width)), style="bold")] if t.title else []
    tail = [Block(tuple(wrap(t.note, width)))] if t.note else []
    keys = min(max(getattr(t, "keys", 1), 1), max(len(t.headers) - 1, 1))
    every = list(range(keys, len(t.headers)))
    if getattr(t, "records", False):
        return head + [Block(tuple(_compact(t, width, keys)))] + tail
    if len(t.headers) <= 1 or _span(comfort) <= width:
        return head + [_block(t, every, keys, (least, natural), width)] + tail
    groups = _groups(comfort, width, keys)
    if groups is None and _span(least) <= width:
        return head + [_block(t, every, keys, (least, natural), width)] + tail
    groups = groups or _groups(least, width, keys)
    if groups is None:
        return head + [Block(tuple(_records(t, width, keys)))] + tail
    n = len(t.headers)
    name = " ".join(h.split(" [")[0] for h in t.headers[:keys]) or "row"
    out = list(head)
    for cols in groups:
        label = (f"columns {cols[0] + 1}–{cols[-1] + 1} of {n}" if len(cols) > 1
                 else f"column {cols[0] + 1} of {n}")
        out.append(Block((f"({name} and {label})",)))
        out.append(_block(t, cols, keys, (least, natural), width))
    return out + tail


def _block(t, cols, keys, measured, width) -> Block:
    """The block of the key columns and ``cols``: their sub-Table and its widths, allocated
    here (rich's own allocation may cut a column below its longest word)."""
    least, natural = measured
    keep = list(range(keys)) + cols
    widths = allocate([least[j] for j in keep],
                      tuple([n[j] for j in keep] for n in natural), width)
    return Block(table=(_sub(t, cols, "", keys), widths))


def rich_table(t, widths=None):
    """A rich Table of ``t`` without its title and note (report/layout.py prints those);
    ``widths``: each column's width (report/layout.py allocates them)."""
    from rich.table import Table as RTable
    from rich.text import Text

    # cells are plain text: "[rpm]" must not be read as rich markup
    rt = RTable(show_lines=False)
    for j, h in enumerate(t.headers):
        words = [w for row in t.rows if j < len(row) for w in str(row[j]).split()] + h.split()
        least = max((len(w) for w in words), default=1)
        rt.add_column(Text(h), min_width=least, overflow="fold",
                      width=widths[j] if widths else None)
    for i, row in enumerate(t.rows):
        style = "bold red" if (t.highlight and i < len(t.highlight) and t.highlight[i]) else None
        if row and row[0] in ("warn", "waived"):
            style = "yellow" if row[0] == "warn" else "cyan"
        rt.add_row(*(Text(str(c)) for c in row), style=style)
    return rt


def _records(t, width, keys=1) -> list[str]:
    """Each row as its name (its ``keys`` first cells), then ``header: value`` lines, wrapped
    at ``width``."""
    out = []
    for i, row in enumerate(t.rows):
        out += wrap("  ".join(str(c) for c in row[:keys]) or f"row {i + 1}", width)
        for h, c in zip(t.headers[keys:], row[keys:]):
            out += wrap(f"{h}: {c}", width, "  ", "    ")
    return out


def _compact(t, width, keys) -> list[str]:
    """Each row as its name, its short fields on one line, its last field (prose, a message)
    wrapped below: a table of checks read as a list (``Table.records``)."""
    out = []
    for row in t.rows:
        out += wrap("  ".join(str(c) for c in row[:keys]), width, "", "    ")
        fields = [f"{h}: {c}" for h, c in zip(t.headers[keys:-1], row[keys:-1])
                  if str(c) not in ("", "–")]
        if fields:
            out += wrap("   ".join(fields), width, "    ", "      ")
        if len(row) > keys:
            out += wrap(str(row[-1]), width, "    ", "    ")
    return out


def plain_table(t):
    """``t`` with its title, headers, cells and note in ASCII (report/safe_text.py)."""
    from .safe_text import transliterate as tr

    return dataclasses.replace(t, title=tr(t.title), headers=[tr(h) for h in t.headers],
                               rows=[[tr(str(c)) for c in r] for r in t.rows], note=tr(t.note))
