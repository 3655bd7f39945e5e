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

The journal (``<output>.journal.jsonl``) holds the rows as they come, one JSON object a
line, so that an interrupted study loses nothing and ``--resume`` runs only what is
missing; the output file is written (atomically) when every design has a row.

Functions
---------
from_evaluation(ev, indices, X, study_info) → [row]
columns(rows, study_info)    the output's columns, in a fixed order
Journal(path)                .append(rows), .read(hash)
write(path, rows, cols)      CSV or parquet (by the file's suffix)
read(path)                   → [row] of a CSV or parquet written by ``write``
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

FIXED = ("design", "study", "status", "passed", "failed_checks", "path", "message")


@dataclass(frozen=True)
class Info:
    """What the rows of a study need to know: its hash, its inputs and units."""

    hash: str
    inputs: tuple          # (name, unit) per varied input
    results: tuple = ()    # (key, unit) per headline result


def label(name: str, unit: str) -> str:
    return name if unit in ("-", "") else f"{name} [{unit}]"


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _check_cells(ev, i):
    out = {}
    for c in ev.checks.values():
        if not c.present[i]:
            continue
        pre = prefix(c.severity)
        out[label(f"{pre}.{c.id}.value", c.unit)] = _num(c.value[i])
        out[label(f"{pre}.{c.id}.limit", c.unit)] = _num(c.limit[i])
        out[f"{pre}.{c.id}.pass"] = bool(c.passed[i])
        if c.waived[i]:
            out[f"{pre}.{c.id}.waived"] = True
    return out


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


def from_evaluation(ev, indices, X, info: Info) -> list[dict]:
    """One row per design of an Evaluation (``indices``: the designs' numbers; ``X``: their
    inputs in display units, [n, d])."""
    passed = ev.passed()
    rows = []
    for i, design in enumerate(indices):
        row = {"design": int(design), "study": info.hash}
        if ev.errors[i] is not None:
            row.update(status="error", passed=None, failed_checks="", path="",
                       message=str(ev.errors[i]))
        elif not ev.valid[i]:
            path, msg = ev.invalid[i]
            row.update(status="invalid", passed=None, failed_checks="", path=path, message=msg)
        else:
            row.update(status="ok", passed=bool(passed[i]),
                       failed_checks=";".join(ev.failed_checks(i)), path="", message="")
        for (name, unit), x in zip(info.inputs, X[i]):
            row[label(f"input.{name}", unit)] = _num(x)
        if row["status"] == "ok":
            for key, unit in info.results:
                row[label(f"result.{key}", unit)] = _num(ev.results[key][i])
            row.update(_check_cells(ev, i))
        rows.append(row)
    return rows


def error_rows(indices, X, info: Info, message: str) -> list[dict]:
    """Rows of designs that could not be run (a worker that died on them …)."""
    rows = []
    for i, design in enumerate(indices):
        row = {"design": int(design), "study": info.hash, "status": "error", "passed": None,
               "failed_checks": "", "path": "", "message": message}
        for (name, unit), x in zip(info.inputs, X[i]):
            row[label(f"input.{name}", unit)] = _num(x)
        rows.append(row)
    return rows


def columns(rows, info: Info) -> list[str]:
    """FIXED, the inputs, the results, then the checks in the order the designs (by index)
    first have them: the same columns however the rows arrived."""
    cols = list(FIXED) + [label(f"input.{n}", u) for n, u in info.inputs] \
        + [label(f"result.{k}", u) for k, u in info.results]
    seen = set(cols)
    for r in sorted(rows, key=lambda r: r["design"]):
        for k in r:
            if k not in seen:
                seen.add(k)
                cols.append(k)
    return cols


class Journal:
    """The rows as they come, one JSON line each (appended and flushed per chunk)."""

    def __init__(self, path):
        self.path = Path(path)

    def append(self, rows) -> None:
        with open(self.path, "a", encoding="utf-8", newline="\n") as f:
            for r in rows:
                f.write(json.dumps(r, ensure_ascii=False, allow_nan=False) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def read(self) -> list[dict]:
        """Every complete row (a line cut by a crash is skipped)."""
        if not self.path.is_file():
            return []
        out = []
        for line in self.path.read_text(encoding="utf-8").splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and "design" in row:
                out.append(row)
        return out

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _csv_text(rows, cols) -> str:
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in cols])
    return buf.getvalue()


def _arrow_table(rows, cols):
    import pyarrow as pa

    def kind(c):
        if c == "design":
            return pa.int64()
        if c == "passed" or c.endswith((".pass", ".waived")):
            return pa.bool_()
        if c.startswith(("input.", "result.", "check.", "warning.")):
            return pa.float64()
        return pa.string()

    schema = pa.schema([(c, kind(c)) for c in cols])
    return pa.Table.from_pydict({c: [r.get(c) for r in rows] for c in cols}, schema=schema)


def write(path, rows, cols) -> None:
    """``rows`` sorted by design into ``path`` (CSV, or parquet for .parquet), atomically."""
    path = Path(path)
    rows = sorted(rows, key=lambda r: r["design"])
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        if path.suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.write_table(_arrow_table(rows, cols), tmp)
        else:
            tmp.write_text(_csv_text(rows, cols), encoding="utf-8", newline="\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _from_csv(path) -> list[dict]:
    import csv

    def value(col, s):
        if s == "":
            return "" if col in FIXED and col not in ("design", "passed") else None
        if col == "design":
            return int(s)
        if col == "passed" or col.endswith((".pass", ".waived")):
            return s == "true"
        if col.startswith(("input.", "result.", "check.", "warning.")):
            return float(s)
        return s

    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        head = next(reader, [])
        return [{c: value(c, s) for c, s in zip(head, line) if s != "" or c in FIXED}
                for line in reader]


def read(path) -> list[dict]:
    """The rows of an output file ``write`` made (cells that are empty are left out)."""
    path = Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path).to_pylist()
        return [{k: v for k, v in r.items() if v is not None or k in FIXED} for r in table]
    return _from_csv(path)
