"""Result rows: one per design, keyed by its index and the study's hash.

Columns (CSV and parquet alike; a quantity's unit in brackets, none for plain numbers):

    design                  the design's index (the order of study/sampling.py)
    study                   the study's hash (study/load.py: base spec, cvtsize, method, seed,
                            stages, the variables); rows of another hash are not this study's
    status                  ok | invalid (the design is no valid spec: ``message`` says why,
                            at which ``path``) | error (it crashed: ``message``)
    passed                  every error check passes (or is waived); empty unless ok
    failed_checks           the failed error checks, ';'-separated
    path, message           the spec rule an invalid design breaks; a crash's message
    input.<name> [unit]     each varied input, in the spec's display unit
    result.<key> [unit]     each headline result (study/headline.py)
    check.<id>.value [unit], check.<id>.limit [unit], check.<id>.pass, check.<id>.waived
                            every error-severity check the designs have (empty where a
                            design has not; waived: true where a waiver accepts its failure);
                            ``warning.<id>.…`` the same for model-validity warnings

Rows are held column by column (block.Block): one numpy array per column, a chunk at a time.
The journal (``<output>.journal``, study/journal.py) holds the chunks as they come, so that
an interrupted study loses nothing and ``--resume`` runs only what is missing; the output
file is written (atomically) when every design has a row.

Functions
---------
from_evaluation(ev, indices, X, info) → Block (one row per design, built column by column)
error_rows(indices, X, info, message) → Block of error rows
columns(block, info)         the output's columns, in a fixed order
write(path, block, cols)     CSV or parquet (by the file's suffix)
read_block(path)             → Block of a CSV or parquet written by ``write``
read(path)                   → [row dict] of the same (``Block.rows``)
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..records import dataclass
from .block import (FIXED, Block, check_columns, empty, factorize, kind,  # noqa: F401
                    label, prefix)
from .journal import Journal  # noqa: F401 (rows.Journal: where the rows go as they come)


#: CSV lines joined in memory at a time
CSV_LINES = 10_000


@dataclass(frozen=True)
class Info:
    """What the rows of a study need to know: its hash, its inputs and units."""

    hash: str
    inputs: tuple          # (name, unit) per varied input
    results: tuple = ()    # (key, unit) per headline result


def _finite(x) -> np.ndarray:
    """Floats, NaN where not finite (an undefined value's cell is empty)."""
    x = np.asarray(x, dtype=float)
    return np.where(np.isfinite(x), x, np.nan)


def _fixed(indices, info: Info, n: int) -> dict:
    return {"design": np.asarray(indices, dtype=np.int64).reshape(n),
            "study": np.full(n, info.hash, dtype=object),
            "status": np.full(n, "ok", dtype=object), "passed": np.full(n, np.nan),
            "failed_checks": np.full(n, "", dtype=object),
            "path": np.full(n, "", dtype=object), "message": np.full(n, "", dtype=object)}


def _inputs(cols, X, info: Info) -> None:
    X = np.asarray(X, dtype=float).reshape(len(cols["design"]), len(info.inputs))
    for j, (name, unit) in enumerate(info.inputs):
        cols[label(f"input.{name}", unit)] = _finite(X[:, j])


def _failed(ev, ok) -> np.ndarray:
    """Per design the failed error checks (not waived), ';'-joined in the Evaluation's order:
    one string per distinct set of failures, not per design."""
    n = ev.n
    errs = [c for c in ev.checks.values() if c.severity == "error"]
    out = np.full(n, "", dtype=object)
    if not errs or not n:
        return out
    F = np.stack([np.asarray(c.failed, bool) for c in errs], axis=1)
    F &= np.asarray(ok, bool)[:, None]
    hit = np.flatnonzero(F.any(axis=1))
    if not hit.size:
        return out
    packed = np.packbits(F[hit], axis=1)
    keys, inv = np.unique(packed, axis=0, return_inverse=True)
    ids = np.array([c.id for c in errs], dtype=object)
    names = [";".join(ids[np.unpackbits(k, count=len(errs)).astype(bool)]) for k in keys]
    out[hit] = np.array(names, dtype=object)[np.asarray(inv).reshape(-1)]
    return out


def from_evaluation(ev, indices, X, info: Info) -> Block:
    """One row per design of an Evaluation (``indices``: the designs' numbers; ``X``: their
    inputs in display units, [n, d]), built column by column."""
    n = ev.n
    cols = _fixed(indices, info, n)
    ok = ev.ok()
    cols["passed"] = np.where(ok, ev.passed().astype(float), np.nan)
    status, path, message = cols["status"], cols["path"], cols["message"]
    for i in np.flatnonzero(~ok):
        if ev.errors[i] is not None:
            status[i], message[i] = "error", str(ev.errors[i])
        else:
            status[i] = "invalid"
            path[i], message[i] = ev.invalid[i]
    cols["failed_checks"] = _failed(ev, ok)
    _inputs(cols, X, info)
    for key, unit in info.results:
        cols[label(f"result.{key}", unit)] = np.where(ok, _finite(ev.results[key]), np.nan)
    for c in ev.checks.values():
        have = ok & np.asarray(c.present, bool)
        if not have.any():
            continue
        pre = prefix(c.severity)
        cols[label(f"{pre}.{c.id}.value", c.unit)] = np.where(have, _finite(c.value), np.nan)
        cols[label(f"{pre}.{c.id}.limit", c.unit)] = np.where(have, _finite(c.limit), np.nan)
        cols[f"{pre}.{c.id}.pass"] = np.where(have, np.asarray(c.passed, float), np.nan)
        waived = have & np.asarray(c.waived, bool)
        if waived.any():
            cols[f"{pre}.{c.id}.waived"] = np.where(waived, 1.0, np.nan)
    return Block(cols)


def error_rows(indices, X, info: Info, message: str) -> Block:
    """Rows of designs that could not be run (a worker that died on them …)."""
    n = len(indices)
    cols = _fixed(indices, info, n)
    cols["status"][:] = "error"
    cols["message"][:] = message
    _inputs(cols, X, info)
    return Block(cols)


def columns(block: Block, info: Info) -> list[str]:
    """FIXED, the inputs, the results, then the checks in the order the designs (by index)
    first have them (block.concat orders a Block's columns so): the same columns however the
    rows arrived."""
    cols = list(FIXED) + [label(f"input.{n}", u) for n, u in info.inputs] \
        + [label(f"result.{k}", u) for k, u in info.results]
    seen = set(cols)
    return cols + [c for c in block.cols if c not in seen]


# --- the output file ------------------------------------------------------------------------
def _quoted(cells: list) -> list:
    """String cells as the csv module writes them: the few with a delimiter, a quote or a line
    break through csv.writer itself, the others as they are."""
    import csv
    import io

    special = [i for i, s in enumerate(cells) if any(ch in s for ch in ',"\r\n')]
    for i in special:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([cells[i]])
        cells[i] = buf.getvalue()[:-1]
    return cells


def _text(col: str, a) -> list:
    """A column's CSV cells: '' empty, true/false, repr of a float (each distinct value
    formatted once where the column holds few), a string as the csv module quotes it."""
    k = kind(col)
    if k == "str":
        values, codes = factorize(a)        # each distinct string quoted once
        return np.array(_quoted(values), dtype=object)[codes].tolist() if len(a) else []
    if k == "int":
        return [str(v) for v in a.tolist()]
    if k == "bool":
        return np.array(["false", "true", ""], dtype=object)[
            np.where(np.isnan(a), 2, a == 1).astype(int)].tolist()
    good = ~np.isnan(a)
    if not good.any():
        return [""] * len(a)
    if good.all() and a.min() == a.max():         # one value (a limit that does not move)
        return [repr(float(a[0]))] * len(a)
    vals, inv = np.unique(a[good], return_inverse=True)
    if vals.size * 4 < good.sum():
        shown = np.array([repr(v) for v in vals.tolist()], dtype=object)[inv.reshape(-1)]
    else:                               # ~1 µs a value: CPython's shortest repr
        shown = np.array(list(map(repr, a[good].tolist())), dtype=object)
    out = np.full(len(a), "", dtype=object)
    out[good] = shown
    return out.tolist()


def _write_csv(tmp, block: Block, cols) -> None:
    """The header and one line a design, joined column by column (no cell but a string one
    needs quoting: numbers and true/false hold no delimiter)."""
    n = block.n
    cells = [_text(c, block.cols[c]) if c in block.cols else [""] * n for c in cols]
    with open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(_quoted(list(cols))) + "\n")
        for k in range(0, n, CSV_LINES):
            f.write("\n".join(map(",".join, zip(*(c[k:k + CSV_LINES] for c in cells))))
                    + "\n")


def _bits(mask) -> object:
    import pyarrow as pa

    return pa.py_buffer(np.packbits(np.asarray(mask, bool), bitorder="little"))


def _arrow_array(col: str, a):
    """A column as an Arrow array, built from its buffers (pyarrow.array would import pandas:
    half a second of a sweep)."""
    import pyarrow as pa

    k, n = kind(col), len(a)
    if k == "str":
        values, codes = factorize(a)
        data = [s.encode("utf-8") for s in values]
        offsets = np.zeros(n + 1, dtype=np.int32)
        np.cumsum(np.array([len(b) for b in data], dtype=np.int32)[codes], dtype=np.int32,
                  out=offsets[1:])
        return pa.Array.from_buffers(pa.string(), n, [None, pa.py_buffer(offsets), pa.py_buffer(
            b"".join([data[c] for c in codes.tolist()]))])
    if k == "int":
        return pa.Array.from_buffers(pa.int64(), n, [None, pa.py_buffer(
            np.ascontiguousarray(a, dtype=np.int64))])
    miss = np.isnan(a)
    valid = _bits(~miss) if miss.any() else None
    data = _bits(a == 1) if k == "bool" else pa.py_buffer(np.where(miss, 0.0, a))
    return pa.Array.from_buffers(pa.bool_() if k == "bool" else pa.float64(), n,
                                 [valid, data], null_count=int(miss.sum()))


def _arrow_table(block: Block, cols):
    import pyarrow as pa

    arrays = [_arrow_array(c, block.cols[c] if c in block.cols else empty(c, block.n))
              for c in cols]
    types = {"int": pa.int64(), "bool": pa.bool_(), "float": pa.float64(), "str": pa.string()}
    return pa.Table.from_arrays(arrays, schema=pa.schema([(c, types[kind(c)]) for c in cols]))


def write(path, block: Block, cols) -> None:
    """``block``'s rows sorted by design into ``path`` (CSV, or parquet for .parquet),
    atomically."""
    path = Path(path)
    d = block.cols["design"]
    if np.any(d[1:] < d[:-1]):
        block = block.take(np.argsort(d, kind="stable"))
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        if path.suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.write_table(_arrow_table(block, cols), tmp)
        else:
            _write_csv(tmp, block, cols)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _csv_block(path) -> Block:
    import csv

    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        head = next(reader, [])
        lines = list(reader)
    cells = list(zip(*lines)) if lines else [() for _ in head]
    cols = {}
    for c, vals in zip(head, cells):
        k = kind(c)
        s = np.array(vals, dtype=object)
        if k == "str":
            cols[c] = s
        elif k == "int":
            cols[c] = np.array([int(v) for v in vals], dtype=np.int64)
        elif k == "bool":
            cols[c] = np.where(s == "", np.nan, (s == "true").astype(float))
        else:
            cols[c] = np.where(s == "", "nan", s).astype(float) if len(s) else np.zeros(0)
    return Block(cols)


def _parquet_block(path) -> Block:
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    cols = {}
    for c in table.column_names:
        k, col = kind(c), table.column(c)
        if k == "str":
            cols[c] = np.array(["" if v is None else v for v in col.to_pylist()], dtype=object)
        elif k == "int":
            cols[c] = np.asarray(col.to_numpy(), dtype=np.int64)
        elif k == "bool":
            cols[c] = np.array([np.nan if v is None else float(v) for v in col.to_pylist()])
        else:
            cols[c] = np.asarray(col.to_numpy(zero_copy_only=False), dtype=float)
    return Block(cols)


def read_block(path) -> Block:
    """The rows of an output file ``write`` made, as a Block."""
    path = Path(path)
    return _parquet_block(path) if path.suffix == ".parquet" else _csv_block(path)


def read(path) -> list[dict]:
    """The rows of an output file ``write`` made, one dict per design (Block.rows)."""
    return read_block(path).rows()
