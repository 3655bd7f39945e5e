"""Rows of designs, column by column: a Block — what a chunk of a study hands back, the
journal holds and the output files are written from (rows.py names the columns).

A Block holds n rows as one numpy array per column:

    design                               int64
    study, status, failed_checks, path, message       object arrays of str ("": empty)
    passed, <check>.pass, <check>.waived float64: 1 true, 0 false, NaN empty
    every other column (inputs, results, check values and limits)   float64, NaN empty

Which cells a row has (``Block.rows``: one dict per design, as a row is read back): the fixed
columns and the inputs always; the results where the design ran (status ok); a check's
value, limit and pass where the design has the check (its pass is not empty); waived where
it is true.  A cell it has may be None (a NaN value: undefined).

Column order (``concat``): the fixed columns, then the others in the order the designs (by
index) first have them, each design's in its own order — the same however the designs
arrived, in chunks, from a journal or a resumed file.

Functions
---------
FIXED, label(name, unit), prefix(severity), check_columns(cols), kind(col), factorize(a)
Block(cols)          .n, len(), .take(idx), .rows(), .present(col), Block.from_rows(rows)
concat(blocks)       → one Block, columns in the order above (rows as given)
unique(block)        → its first row of each design, in design order
"""
from __future__ import annotations

import math
import re
from dataclasses import field

import numpy as np

from ..records import dataclass

FIXED = ("design", "study", "status", "passed", "failed_checks", "path", "message")
STRINGS = ("study", "status", "failed_checks", "path", "message")


def label(name: str, unit: str) -> str:
    return name if unit in ("-", "") else f"{name} [{unit}]"


def prefix(severity: str) -> str:
    """The column prefix of a check: 'check' (error severity) or 'warning'."""
    return "check" if severity == "error" else "warning"


_CHECK = re.compile(r"^(check|warning)\.(.+)\.(value|limit|pass|waived)(?: \[(.+)\])?$")


def check_columns(cols) -> dict:
    """{check id: {"severity", "unit", "value", "limit", "pass", "waived"}} from the column
    names (the last four: the column's name, or None)."""
    out: dict = {}
    for c in cols:
        m = _CHECK.match(c)
        if not m:
            continue
        pre, cid, what, unit = m.groups()
        d = out.setdefault(cid, {"severity": "error" if pre == "check" else "warning",
                                 "unit": "-", "value": None, "limit": None, "pass": None,
                                 "waived": None})
        d[what] = c
        if unit:
            d["unit"] = unit
    return out


def kind(col: str) -> str:
    """'int' (design), 'str', 'bool' (passed, pass, waived: stored as 1/0/NaN) or 'float'."""
    if col == "design":
        return "int"
    if col in STRINGS:
        return "str"
    if col == "passed" or col.endswith((".pass", ".waived")):
        return "bool"
    return "float"


def empty(col: str, n: int) -> np.ndarray:
    """A column of n empty cells."""
    k = kind(col)
    if k == "str":
        return np.full(n, "", dtype=object)
    if k == "int":
        return np.full(n, -1, dtype=np.int64)
    return np.full(n, np.nan)


def column(col: str, values) -> np.ndarray:
    """A list of cells (None: empty) as the column's array."""
    k = kind(col)
    if k == "str":
        return np.array(["" if v is None else str(v) for v in values], dtype=object)
    if k == "int":
        return np.array([int(v) for v in values], dtype=np.int64)
    return np.array([math.nan if v is None else float(v) for v in values], dtype=float)


def factorize(a) -> tuple[list, np.ndarray]:
    """A column of strings as (its distinct strings in first-seen order, int32 codes): dict
    look-ups at C speed, where sorting the strings (numpy.unique) took ten times longer."""
    cells = a.tolist()
    values = list(dict.fromkeys(cells))
    index = {v: i for i, v in enumerate(values)}
    return values, np.fromiter(map(index.__getitem__, cells), dtype=np.int32, count=len(cells))


@dataclass
class Block:
    """n rows as {column: array [n]} (the module's doc says how each kind is held)."""

    cols: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.cols["design"]) if "design" in self.cols else 0

    def __len__(self) -> int:
        return self.n

    def take(self, idx) -> "Block":
        return Block({c: a[idx] for c, a in self.cols.items()})

    def _pass_of(self) -> dict:
        out = {}
        for meta in check_columns(self.cols).values():
            for what in ("value", "limit"):
                if meta[what] is not None and meta["pass"] is not None:
                    out[meta[what]] = meta["pass"]
        return out

    def present(self, col: str, pass_of: dict | None = None) -> np.ndarray:
        """The rows that have a cell in ``col`` (the module's doc says which)."""
        a = self.cols[col]
        if col in FIXED or col.startswith("input."):
            return np.ones(len(a), bool)
        if col.startswith("result."):
            return self.cols["status"] == "ok"
        owner = (self._pass_of() if pass_of is None else pass_of).get(col)
        if owner is not None:
            return ~np.isnan(self.cols[owner])
        return a != "" if a.dtype == object else ~np.isnan(a)

    def rows(self) -> list[dict]:
        """One dict per design: its cells (None for an empty one it has)."""
        pass_of = self._pass_of()
        cells = []
        for c, a in self.cols.items():
            k = kind(c)
            vals = a.tolist()
            if k == "bool":
                vals = [None if v != v else v == 1 for v in vals]
            elif k == "float":
                vals = [None if v != v else v for v in vals]
            cells.append((c, vals, self.present(c, pass_of).tolist()))
        return [{c: vals[i] for c, vals, have in cells if have[i]} for i in range(self.n)]

    @classmethod
    def from_rows(cls, rows) -> "Block":
        """Row dicts (missing cells: empty) as a Block, columns in first-seen order."""
        names: dict = dict.fromkeys(FIXED)
        for r in rows:
            names.update(dict.fromkeys(r))
        return cls({c: column(c, [r.get(c) for r in rows]) for c in names})


def concat(blocks) -> Block:
    """The rows of ``blocks`` as one Block (in the order given), its columns in the order of
    the module's doc."""
    blocks = [b for b in blocks if b is not None and b.n]
    if not blocks:
        return Block({c: empty(c, 0) for c in FIXED})
    first: dict = {}
    for b in blocks:
        pass_of, design = b._pass_of(), b.cols["design"]
        for pos, c in enumerate(b.cols):
            have = b.present(c, pass_of)
            if c not in FIXED and have.any():
                key = (int(design[have].min()), pos)
                first[c] = min(first.get(c, key), key)
            else:
                first.setdefault(c, (math.inf, pos))
    order = list(FIXED) + sorted((c for c in first if c not in FIXED), key=lambda c: first[c])
    out = {}
    for c in order:
        parts = [b.cols[c] if c in b.cols else empty(c, b.n) for b in blocks]
        out[c] = np.concatenate(parts) if len(parts) > 1 else parts[0]
    return Block(out)


def unique(block: Block) -> Block:
    """The first row of each design, in design order (the block itself when it is so)."""
    d = block.cols["design"]
    if np.all(d[1:] > d[:-1]):
        return block
    _, idx = np.unique(d, return_index=True)
    return block.take(idx)
