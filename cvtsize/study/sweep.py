"""`cvtsize sweep`: every design of a study through its stages, one row each, and what the
rows say (failure probabilities, sensitivities, the Pareto front) as a SweepResult.

sweep(study, options) → results.SweepResult
    rows as they come go to ``<output>.journal`` (journal.py); the output file (CSV or parquet) is
    written when every design has its row, and the journal removed.  ``resume``: the rows
    of the output file and of the journal that belong to this study (its hash) are kept and
    only the missing designs run; rows of another study are an error (nothing is mixed).

StudyError   a usage problem (exit 2): results of another study, a journal that cannot be read
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..records import dataclass


class StudyError(Exception):
    """A problem with the study's output files (exit 2), one line for the user."""


@dataclass(frozen=True)
class Options:
    output: Path | None = None
    workers: int | None = None
    scheduler: str | None = None
    resume: bool = False
    progress: bool = False
    max_rows: int | None = None


def journal_path(output) -> Path:
    output = Path(output)
    return output.with_name(output.name + ".journal")


def info_of(study):
    from .headline import HEADLINE, keys
    from .rows import Info

    return Info(study.hash, tuple((v.name, v.unit) for v in study.vary),
                tuple((k, HEADLINE[k].unit) for k in keys(study.stages)))


def _kept(study, opts, n: int):
    """The rows already there for --resume (the output's, then the journal's): a Block with
    the first row of each design in 0 … n − 1, or None."""
    from . import rows
    from .block import concat, unique

    if not (opts.resume and opts.output):
        return None
    found = []
    if Path(opts.output).is_file():
        try:
            found.append(rows.read_block(opts.output))
        except Exception as exc:  # noqa: BLE001 - a file that is not ours
            raise StudyError(f"{opts.output}: --resume: cannot read it as results ({exc})") \
                from None
    found.append(rows.Journal(journal_path(opts.output)).read())
    every = concat(found)
    other = set(every.cols["study"].tolist()) - {study.hash}
    if other:
        raise StudyError(f"{opts.output}: --resume: it holds rows of another study (hash "
                         f"{sorted(map(str, other))[0]}, this one is {study.hash}: the study, "
                         "its base spec or cvtsize changed); remove it or run without --resume")
    d = every.cols["design"]
    return unique(every.take(np.flatnonzero((d >= 0) & (d < n))))


def run_rows(study, opts: Options, X):
    """Every design's row (resumed ones kept), in design order, as a Block; and how many
    were resumed."""
    from . import rows, runner
    from .block import concat, unique

    kept = _kept(study, opts, len(X))
    journal = rows.Journal(journal_path(opts.output)) if opts.output else None
    if journal is not None:   # a fresh run starts it empty; a resumed one holds what it keeps
        journal.replace(kept)
    new: list = []

    def on_rows(block):
        if journal is not None:
            journal.append(block)
        new.append(block)

    done = kept.cols["design"] if kept is not None else np.zeros(0, int)
    todo = tuple(np.setdiff1d(np.arange(len(X)), done).tolist())
    info = info_of(study)
    if todo:
        runner.run(runner.Plan(study, X, todo, opts.workers, opts.scheduler, opts.progress),
                   info, on_rows)
    new.sort(key=lambda b: int(b.cols["design"].min()) if b.n else -1)   # chunks: in order
    every = unique(concat(([kept] if kept is not None else []) + new))
    if opts.output:
        rows.write(opts.output, every, rows.columns(every, info))
        journal.remove()
    return every, len(done)


def sweep(study, opts: Options = Options()):
    """Run the study (see the module's doc); its SweepResult."""
    from .sampling import designs

    X = designs(study)
    every, resumed = run_rows(study, opts, X)
    return summarize(study, every, resumed, opts)


def summarize(study, every, resumed: int, opts: Options):
    """The SweepResult of a study's rows (a Block in design order): the statistics on its
    columns."""
    from ..results import SweepResult
    from . import rows, stats
    from .engine import engine_name

    info = info_of(study)
    cols = rows.columns(every, info)
    table = dict(every.cols)
    for c in cols:   # a column no row has a value in (every design invalid …)
        table.setdefault(c, np.full(every.n, np.nan))
    checks = rows.check_columns(cols)
    who, least = stats.deciding(table, checks)
    summary = {
        "study": _study_record(study, engine_name(study.stages)),
        "counts": dict(_counts(table, resumed), shown=min(every.n, opts.max_rows)
                       if opts.max_rows is not None else every.n),
        "output": str(opts.output) if opts.output else None,
        "designs": _designs(study, every, opts.max_rows),
        "failure_probability": stats.failure_probability(table, checks),
        "sensitivity": stats.sensitivity(table, checks, study),
    }
    figures = {}
    if study.pareto:
        summary["pareto"], figures["pareto"] = _pareto(study, table, info)
    figures |= {"table": table, "checks": checks, "deciding": who, "least_margin": least,
               "inputs": [(v.name, v.unit, rows.label(f"input.{v.name}", v.unit))
                          for v in study.vary], "map": study.map}
    return SweepResult(summary, figures)


def _shown(var, x):
    from ..units import to_unit

    return float(x) if var.unit == "-" else float(to_unit(float(x), var.unit))


def _study_record(study, engine: str) -> dict:
    from .load import designs_of

    return {"path": study.path, "hash": study.hash, "spec": study.base.path,
            "method": study.method, "samples": study.samples, "seed": study.seed,
            "stages": study.stages, "engine": engine, "designs": designs_of(study),
            "inputs": [{"name": v.name, "paths": [f.path for f in v.fields], "unit": v.unit,
                        "how": v.how, "params": [_shown(v, p) for p in v.params],
                        **({"n": v.n} if v.n else {})} for v in study.vary]}


def _counts(table, resumed: int) -> dict:
    status, passed = table["status"], table["passed"]
    ok = status == "ok"
    return {"designs": int(len(status)), "ran": int(ok.sum()),
            "passed": int(np.sum(ok & (passed == 1))), "failed": int(np.sum(ok & (passed == 0))),
            "invalid": int(np.sum(status == "invalid")), "errors": int(np.sum(status == "error")),
            "resumed": int(resumed)}


def _designs(study, every, max_rows) -> list:
    """The JSON's designs (the first ``max_rows``), read from the columns they need."""
    from .rows import label

    part = slice(0, max_rows)
    c = every.cols
    inputs = [(v.name, [None if x != x else x for x in
                        c[label(f"input.{v.name}", v.unit)][part].tolist()]) for v in study.vary]
    passed = [None if x != x else x == 1 for x in c["passed"][part].tolist()]
    out: list = []
    for i, (design, status, failed, path, message) in enumerate(zip(
            *(c[k][part].tolist() for k in ("design", "status", "failed_checks", "path",
                                            "message")))):
        d = {"design": design, "inputs": {name: xs[i] for name, xs in inputs},
             "status": status, "passed": passed[i],
             "failed_checks": [f for f in failed.split(";") if f]}
        if status != "ok":
            d["path"], d["message"] = path or None, message
        out.append(d)
    return out


def _pareto(study, table, info) -> dict:
    from .headline import HEADLINE
    from .rows import label
    from .stats import pareto

    (ka, sa), (kb, sb) = study.pareto
    none = np.full(len(table["status"]), np.nan)
    a = table.get(label(f"result.{ka}", HEADLINE[ka].unit), none)
    b = table.get(label(f"result.{kb}", HEADLINE[kb].unit), none)
    ok = (table["status"] == "ok") & (table["passed"] == 1)
    front = pareto(np.where(ok, sa * a, np.nan), np.where(ok, sb * b, np.nan))
    ran = table["status"] == "ok"
    return {"axes": [{"result": k, "sense": "minimize" if s > 0 else "maximize",
                      "unit": HEADLINE[k].unit} for k, s in study.pareto],
            "designs": [int(table["design"][i]) for i in front],
            "points": [[float(a[i]), float(b[i])] for i in front],
            "note": "the passing designs no other passing design beats in both results"}, \
        (a[ran], b[ran], ok[ran])
