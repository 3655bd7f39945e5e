"""A GitHub pipe table: what ``tabulate(rows, headers, tablefmt="github",
disable_numparse=True)`` prints, written directly (issue 22: tabulate's per-cell type inference
was most of a markdown report's time).

With number parsing off, tabulate aligns every column left (a column's type can only be str,
bool or empty, never a number), strips each cell's surrounding whitespace (not the headers'),
and makes a column as wide as its widest cell, at least its header's width plus MIN_PADDING (2);
each cell gets one space either side:

    | a    | bb   |
    |------|------|
    | text | more |

tests/test_pipetable.py compares this writer with tabulate itself, on every table of the
bundled specs and on random tables.  Where an assumption of this writer does not hold it
returns None and md_table calls tabulate: no rows, a row longer than the headers, or no row
as long (a shorter row is filled with empty cells, as tabulate does), a cell with a line break (tabulate's multi-line cells), an ANSI escape (its invisible
characters), or tabulate's separating-line marker ``\\x01``.

Widths are ``len`` unless the ``wcwidth`` package is installed: tabulate then measures
display width with ``wcwidth.wcswidth`` (a wide CJK character is two columns), and so does
this writer; a cell wcswidth cannot measure (a control character: -1) goes to tabulate.

Functions
---------
pipe_table(headers, rows)   → the table (lines joined by "\\n", no final newline), or None
"""
from __future__ import annotations

#: tabulate's MIN_PADDING: a column is at least its header's width plus this
MIN_PADDING = 2
#: characters that tabulate treats specially in a cell (see the module's doc): fall back
_SPECIAL = ("\n", "\r", "\x1b", "\x01")


def _wcswidth():
    """tabulate's width function with wide-character support (None without wcwidth)."""
    try:
        from wcwidth import wcswidth
    except ImportError:
        return None
    return wcswidth


#: the width of a cell: None for ``len``, else wcwidth's wcswidth (as tabulate measures)
WIDTH = _wcswidth()


def pipe_table(headers: list[str], rows: list[list[str]]) -> str | None:
    """``headers`` and ``rows`` (strings, pipes already escaped) as tabulate's "github"
    table with number parsing off, or None where tabulate must draw it (module's doc)."""
    rows = _filled(headers, rows)
    if rows is None:
        return None
    cols = [[s.strip() for s in col] for col in zip(*rows)]
    measured = _measured(headers, cols)
    if measured is None:
        return None
    hw, cw = measured
    widths = [max(h + MIN_PADDING, max(c)) for h, c in zip(hw, cw)]
    padded = [[s + " " * (w - sw) for s, sw in zip(col, c)]
              for col, c, w in zip(cols, cw, widths)]
    lines = ["| " + " | ".join([h + " " * (w - x) for h, x, w in zip(headers, hw, widths)])
             + " |",
             "|" + "|".join(["-" * (w + 2) for w in widths]) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in zip(*padded)]
    return "\n".join(lines)


def _filled(headers, rows):
    """The rows, a short one filled with empty cells; None where tabulate must draw them."""
    n = len(headers)
    lengths = set(map(len, rows))
    if not n or not rows or max(lengths) != n:
        return None
    if len(lengths) > 1:             # tabulate fills a short row with empty cells
        rows = [r if len(r) == n else list(r) + [""] * (n - len(r)) for r in rows]
    text = "\t".join(headers) + "\t" + "\t".join(["\t".join(r) for r in rows])
    if any(c in text for c in _SPECIAL):
        return None
    return rows


def _measured(headers, cols):
    """(header widths, cell widths per column) as tabulate measures them; None where a
    width cannot be measured (wcswidth's -1)."""
    width = WIDTH
    if width is None:
        return [len(h) for h in headers], [[len(s) for s in col] for col in cols]
    hw = [width(h) for h in headers]
    cw = [[width(s) for s in col] for col in cols]
    if min(hw) < 0 or min(min(c) for c in cw) < 0:
        return None
    return hw, cw
