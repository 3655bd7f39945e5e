"""The journal of a sweep: its rows as they come, one frame per chunk, appended and flushed
to disk (fsync) as each chunk completes — an interrupted study loses nothing it finished,
and ``--resume`` reads back what is there.

A frame is a Block (block.py) column by column:

    {"cvtsize-journal": 1, "rows": n, "bytes": B, "columns": [[name, dtype, strings?], …]}\\n
    B bytes: each column's n values, little-endian, in the header's order\\n

``dtype`` is ``<f8`` (floats; 1/0/NaN for the true/false columns) or ``<i8`` (design), or
``str``: the column's distinct strings are listed in the header and its values are their
``<i4`` indices.  The values are the Block's bits, so a row read back is the row that was
written, to the last bit.  A frame cut short by a crash (the file ends inside it) and
anything after it are skipped.

Journal(path)   .append(block | [row dict]), .replace(block), .read() → Block, .remove()
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .block import Block, concat, factorize

MAGIC = "cvtsize-journal"
VERSION = 1


def encode(block: Block) -> list:
    """One frame of ``block``, as the buffers to write one after the other."""
    head, parts = [], []
    for c, a in block.cols.items():
        if a.dtype == object:
            values, codes = factorize(a)
            head.append([c, "str", values])
            parts.append(codes.astype("<i4", copy=False))
        else:
            dt = "<i8" if a.dtype.kind in "iu" else "<f8"
            head.append([c, dt])
            parts.append(np.ascontiguousarray(a, dtype=dt))
    header = {MAGIC: VERSION, "rows": block.n, "bytes": sum(p.nbytes for p in parts),
              "columns": head}
    return [json.dumps(header, ensure_ascii=False).encode("utf-8") + b"\n",
            *(memoryview(p).cast("B") for p in parts), b"\n"]


def _write(f, block: Block) -> None:
    for part in encode(block):
        f.write(part)
    f.flush()
    os.fsync(f.fileno())


def _decode(header: dict, payload: bytes) -> Block:
    n, cols, pos = int(header["rows"]), {}, 0
    for entry in header["columns"]:
        name, dt = entry[0], entry[1]
        size = n * (4 if dt == "str" else 8)
        raw = np.frombuffer(payload, dtype="<i4" if dt == "str" else dt, count=n, offset=pos)
        pos += size
        if dt == "str":
            cols[name] = np.array(entry[2], dtype=object)[raw] if n else np.zeros(0, object)
        else:
            cols[name] = raw.astype(np.int64 if dt == "<i8" else float)
    return Block(cols)


def decode(data: bytes) -> list[Block]:
    """The complete frames of a journal's bytes (a cut frame and what follows: skipped)."""
    out, pos = [], 0
    while pos < len(data):
        nl = data.find(b"\n", pos)
        if nl < 0:
            break
        try:
            header = json.loads(data[pos:nl])
            size = int(header["bytes"])
        except (ValueError, TypeError, KeyError):
            break
        end = nl + 1 + size
        if not isinstance(header, dict) or header.get(MAGIC) != VERSION or \
                data[end:end + 1] != b"\n":
            break
        try:
            out.append(_decode(header, data[nl + 1:end]))
        except (ValueError, TypeError, KeyError, IndexError):
            break
        pos = end + 1
    return out


class Journal:
    """The rows as they come, one frame per chunk (appended and flushed per chunk)."""

    def __init__(self, path):
        self.path = Path(path)

    def append(self, block) -> None:
        """Append a Block (or a list of row dicts) as one frame, on disk when it returns."""
        block = block if isinstance(block, Block) else Block.from_rows(block)
        with open(self.path, "ab") as f:
            _write(f, block)

    def replace(self, block: Block | None) -> None:
        """The journal holds ``block`` alone (none: it is removed), swapped in atomically."""
        if block is None or not block.n:
            self.remove()
            return
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        try:
            with open(tmp, "wb") as f:
                _write(f, block)
            os.replace(tmp, self.path)
        finally:
            tmp.unlink(missing_ok=True)

    def read(self) -> Block:
        """Every complete frame's rows, in the order written (none: an empty Block)."""
        if not self.path.is_file():
            return concat([])
        return concat(decode(self.path.read_bytes()))

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)
