"""A laid-out table's lines as rich draws them, without rich (``check -v`` and every text
table on a stream without colour).

rich's Table renders each cell through its console (segments, styles, measurement): ~0.1 s
per table of 40 rows here, ~1 s of a `check -v`.  The tables report/layout.py hands over
are one kind only — rich's default box (HEAVY_HEAD), one space of padding either side, every
column of a fixed width (layout.allocate chose it), cells left-aligned at the top (the
header's at the bottom), words
longer than the column folded — so their lines can be written directly: the same
characters, the same breaks (rich's own rule: words with the whitespace after them, a line
broken before the word that does not fit, a word longer than the column cut at it), every
width in terminal cells (rich.cells).

Where that would not be exact, ``lines`` returns None and rich draws the table: colour or
styles on (the row styles, the bold header), a stream without UTF-8 (rich's ASCII box),
a character two cells wide, tabs, a table wider than the width (rich would shrink it), a
table without rows.  Combining characters (ω̇: no cell of their own) are measured as rich
measures them (rich.cells).  tests/test_boxtable.py compares both on every table of
the bundled specs at several widths and on random tables.

Functions
---------
lines(headers, rows, widths, width)   → [str] | None   the table's lines (no newline)
"""
from __future__ import annotations

import re

#: rich.box.HEAVY_HEAD: top, header row, under the header, rows, bottom (left, fill, cross,
#: right; a row's fill is its cells)
TOP, HEAD, UNDER, ROW, BOTTOM = "┏━┳┓", "┃ ┃┃", "┡━╇┩", "│ ││", "└─┴┘"
_WORD = re.compile(r"\s*\S+\s*")
_TRAILING = re.compile(r"\s+$")


def _breaks(text: str, width: int) -> list[int]:
    """Where rich's divide_line breaks ``text`` at ``width`` cells: a word with the
    whitespace after it goes on the line if its visible part fits; else on the next line,
    or — longer than a line — cut into pieces of ``width`` cells."""
    from rich.cells import cell_len, chop_cells

    out, offset = [], 0
    for m in _WORD.finditer(text):
        start, word = m.start(), m.group(0)
        visible = cell_len(word.rstrip())
        if width - offset >= visible:
            offset += cell_len(word)
        elif visible > width:
            pieces = chop_cells(word, width)
            for k, piece in enumerate(pieces):
                if start:
                    out.append(start)
                if k == len(pieces) - 1:
                    offset = cell_len(piece)
                else:
                    start += len(piece)
        elif offset and start:
            out.append(start)
            offset = cell_len(word)
    return out


def _cell(text: str, width: int) -> list[str]:
    """The lines of one cell, each exactly ``width`` cells wide."""
    from rich.cells import cell_len, set_cell_size

    out = []
    for part in text.split("\n"):
        cuts = [0] + _breaks(part, width) + [len(part)]
        for a, b in zip(cuts, cuts[1:]):
            s = part[a:b]
            if len(s) > width:          # rich: trailing whitespace beyond the width goes
                m = _TRAILING.search(s)
                if m:
                    s = s[:len(s) - min(len(m.group(0)), len(s) - width)]
            if cell_len(s) > width:
                s = set_cell_size(s, width)
            out.append(s + " " * (width - cell_len(s)))
    return out


def _rule(edge: str, widths: list[int]) -> str:
    left, fill, cross, right = edge
    return left + cross.join(fill * (w + 2) for w in widths) + right


def _row(edge: str, cells: list[str], widths: list[int]) -> list[str]:
    """A row's lines: its cells at the top (the header's at the bottom, as rich aligns it)."""
    left, _, cross, right = edge
    stacked = [_cell(c, w) for c, w in zip(cells, widths)]
    height = max(len(s) for s in stacked)
    if edge == HEAD:
        stacked = [[" " * w] * (height - len(s)) + s for s, w in zip(stacked, widths)]
    else:
        stacked = [s + [" " * w] * (height - len(s)) for s, w in zip(stacked, widths)]
    return [left + cross.join(f" {s[i]} " for s in stacked) + right for i in range(height)]


def _exact(texts, width: int, widths: list[int]) -> bool:
    """Whether these cells are drawn here as rich draws them (see the module's doc)."""
    from rich.cells import get_character_cell_size

    if not widths or sum(w + 3 for w in widths) + 1 > width or min(widths) < 1:
        return False
    return all("\t" not in s and "\r" not in s and
               all(c == "\n" or get_character_cell_size(c) <= 1 for c in s) for s in texts)


def lines(headers, rows, widths, width: int) -> list[str] | None:
    """The lines of a table with these headers, rows (cells as text) and column widths
    (without padding), printed at ``width`` — as rich's Table draws them — or None where
    rich must draw it (see the module's doc)."""
    if any(len(r) > len(headers) for r in rows):
        return None
    rows = [[str(c) for c in r] + [""] * (len(headers) - len(r)) for r in rows]
    widths = list(widths)
    if not rows or len(widths) != len(headers) or not _exact(
            [str(h) for h in headers] + [c for r in rows for c in r], width, widths):
        return None
    out = [_rule(TOP, widths)] + _row(HEAD, [str(h) for h in headers], widths)
    out.append(_rule(UNDER, widths))
    for r in rows:
        out += _row(ROW, r, widths)
    return out + [_rule(BOTTOM, widths)]
