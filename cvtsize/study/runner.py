"""Running a study's designs: in chunks, on this machine's cores or a Dask cluster, each
chunk's rows handed back (and journaled) as it completes.

Where the designs run
---------------------
* ``scheduler`` given (``tcp://HOST:PORT``): on that Dask cluster (distributed.Client).
  Every worker needs cvtsize of the same version and the base spec's data files at the
  same path (the spec itself travels with the task).  A worker that dies takes its chunk
  to another (Dask retries it); a chunk that keeps killing workers, or that fails on a
  worker, becomes error rows.
* else on a pool of ``workers`` processes (default: every core this process may use),
  forked with the spec models and stages already imported: 0.07 s to start, where a
  ``distributed.LocalCluster`` of two processes took 5.2 s and 1.4 s to close (measured
  on this 2-core machine; importing distributed alone 1.9 s).  A process that dies breaks
  the pool: it is started again and the unfinished designs run one by one; a design that
  still kills its process (RETRIES times) is an error row.
* one worker, or a single chunk: in this process.

A process runs one chunk at a time (a lock): a Dask worker's threads would share the warning
state a run records, and the per-design evaluator holds the GIL anyway — start workers with
``--nthreads 1`` and as many processes as cores (``dask worker ADDRESS --nworkers N
--nthreads 1``).

The rows depend only on the study and the design's index and values, never on where or in
which order it ran.

run(plan, on_rows)   plan: Plan; ``on_rows(rows)`` called per finished chunk
run_chunk(task)      one chunk on a worker → its rows, a block.Block (the function a worker
                     imports)
"""
from __future__ import annotations

import math
import threading

import numpy as np

from ..machine import cores
from ..records import dataclass

#: designs per chunk: enough to amortize a task's overhead, few enough to spread the work
CHUNK_PER_DESIGN = 16      # the per-design evaluator (~0.1–0.3 s a static design)
CHUNK_ALL = 1              # stages: all (a drive-cycle simulation each)
#: the vectorized engine: the same chunks whatever the workers (engine.INVALID_MESSAGES is
#: a budget per chunk, so the rows depend on the chunks); 1e5 designs: 10, 5 a worker of 2
CHUNK_BATCH = 10_000
#: tries of a design whose process dies before it is recorded as an error row
RETRIES = 2


@dataclass(frozen=True)
class Task:
    """One chunk, as shipped to a worker (plain data: the base spec travels as its bytes)."""

    spec_path: str
    spec_bytes: bytes
    var_paths: tuple          # per input: the spec paths it sets
    units: tuple              # per input: its display unit (the rows' input columns)
    stages: str
    info: object              # rows.Info
    indices: tuple
    X: object                 # [n, d] SI
    version: str


@dataclass(frozen=True)
class Plan:
    study: object
    X: object                 # every design [N, d] SI
    todo: tuple               # the design indices to run
    workers: int | None = None
    scheduler: str | None = None
    progress: bool = False


_BASES: dict = {}
#: one chunk at a time per process: a Dask worker's threads share numpy's and Python's
#: warning state, which a run records (pipeline.run), and the evaluator holds the GIL anyway
_LOCK = threading.Lock()


def _base(task):
    """The base spec on this worker (loaded once per process and spec)."""
    import hashlib

    from ..spec import load_spec

    key = (task.spec_path, hashlib.sha256(task.spec_bytes).hexdigest())
    if key not in _BASES:
        _BASES[key] = load_spec(task.spec_path, raw=task.spec_bytes)
    return _BASES[key]


def _shown(task):
    from ..units import to_unit

    X = np.asarray(task.X, dtype=float)
    return np.stack([X[:, j] if u == "-" else to_unit(X[:, j], u)
                     for j, u in enumerate(task.units)], axis=1) if len(task.units) else X


def run_chunk(task: Task) -> list:
    """The rows of one chunk.  A worker of another cvtsize version, or one that cannot read
    the base spec, gives error rows saying so.  Chunks of one process run one at a time."""
    with _LOCK:
        return _chunk(task)


def _chunk(task: Task) -> list:
    from .. import __version__
    from . import rows
    from .engine import evaluate_chunk

    if task.version != __version__:
        return rows.error_rows(task.indices, _shown(task), task.info, f"the worker runs "
                               f"cvtsize {__version__}, the study {task.version}")
    try:
        base = _base(task)
    except Exception as exc:  # noqa: BLE001 - reported in the rows
        return rows.error_rows(task.indices, _shown(task), task.info,
                               f"the worker cannot read the base spec: {exc}")
    ev = evaluate_chunk(base, task.var_paths, np.asarray(task.X, dtype=float), task.stages)
    return rows.from_evaluation(ev, task.indices, _shown(task), task.info)


def chunk_size(stages: str, n: int, workers: int) -> int:
    from .engine import engine_name

    if stages == "all":
        return CHUNK_ALL
    if engine_name(stages) == "batch":
        return CHUNK_BATCH
    return max(1, min(CHUNK_PER_DESIGN, math.ceil(n / max(1, 4 * workers))))


def tasks(plan: Plan, info, size: int) -> list:
    import hashlib

    from .. import __version__

    s = plan.study
    base = s.base
    raw = base.text.encode("utf-8")
    # this process has the base loaded already (its bytes are these): no second validation
    _BASES.setdefault((base.path, hashlib.sha256(raw).hexdigest()), base)
    var_paths = tuple(tuple(f.path for f in v.fields) for v in s.vary)
    units = tuple(v.unit for v in s.vary)
    todo = list(plan.todo)
    return [Task(base.path, raw, var_paths, units, s.stages, info, tuple(todo[k:k + size]),
                 plan.X[todo[k:k + size]], __version__) for k in range(0, len(todo), size)]


def run(plan: Plan, info, on_rows) -> None:
    """Every design of ``plan.todo``; ``on_rows(rows)`` per finished chunk."""
    workers = plan.workers or cores()
    size = chunk_size(plan.study.stages, len(plan.todo), workers)
    chunks = tasks(plan, info, size)
    with ProgressBar(plan.progress, len(plan.todo)) as advance:
        def done(rows):
            on_rows(rows)
            advance(len(rows))

        if plan.scheduler:
            _dask(plan.scheduler, chunks, done)
        elif workers <= 1 or len(chunks) <= 1:
            for t in chunks:
                done(run_chunk(t))
        else:
            _pool(chunks, min(workers, len(chunks)), done)


# --- local processes ------------------------------------------------------------------------
def _start():
    import warnings

    warnings.filterwarnings("ignore", category=RuntimeWarning)


def start_method() -> str:
    """fork when this process runs one thread (everything imported is shared), else spawn
    (forking a threaded process can deadlock)."""
    import multiprocessing
    import threading

    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return "fork"
    return "spawn"


def _context():
    import multiprocessing

    return multiprocessing.get_context(start_method())


def _warm(chunks) -> None:
    """Import the spec models and the stages (and load the base) before forking."""
    from .. import pipeline
    from ..spec import consistency, model  # noqa: F401

    for layout in pipeline.LAYOUT_STAGES:
        pipeline.stages(layout)
    if chunks:
        _base(chunks[0])


def _split(task) -> list:
    import dataclasses

    X = np.asarray(task.X)
    return [dataclasses.replace(task, indices=(i,), X=X[k:k + 1])
            for k, i in enumerate(task.indices)]


def _pool(chunks, workers: int, done) -> None:
    """Chunks on a process pool; a broken pool is started again, its unfinished chunks then
    run design by design, a design that kills its process RETRIES times is an error row.  A
    try is counted only where it is known whose it was: the one design whose run the pool
    lost, else each design of the next round in a pool of its own."""
    from . import rows

    _warm(chunks)
    pending, tries, alone = list(chunks), {}, False
    while pending:
        broken = []
        for group in ([[t] for t in pending] if alone else [pending]):
            broken += _pool_round(group, 1 if alone else workers, done)
        known = alone or len(broken) == 1
        alone, pending = not known, []
        for t in broken:
            if len(t.indices) > 1:
                pending += _split(t)
                continue
            if known:
                tries[t.indices[0]] = tries.get(t.indices[0], 0) + 1
            if tries.get(t.indices[0], 0) >= RETRIES:
                done(rows.error_rows(t.indices, _shown(t), t.info, f"its worker process died "
                                     f"while running it ({RETRIES} tries)"))
            else:
                pending.append(t)


def _pool_round(chunks, workers: int, done) -> list:
    """One process pool over ``chunks``: each result to ``done``; the chunks it lost."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    broken = []
    with ProcessPoolExecutor(workers, mp_context=_context(), initializer=_start) as pool:
        futures = {pool.submit(run_chunk, t): t for t in chunks}
        for f in as_completed(futures):
            try:
                done(f.result())
            except BrokenProcessPool:
                broken.append(futures[f])
    return broken


# --- a Dask cluster -------------------------------------------------------------------------
def _dask(address: str, chunks, done) -> None:
    from distributed import Client, as_completed

    from . import rows

    with Client(address, set_as_default=False) as client:
        futures = {client.submit(run_chunk, t, key=f"cvtsize-{t.info.hash}-{t.indices[0]}",
                                 pure=False): t for t in chunks}
        for f in as_completed(list(futures), loop=client.loop):
            t = futures[f]
            try:
                done(f.result())
            except Exception as exc:  # noqa: BLE001 - KilledWorker, a worker's error …
                done(rows.error_rows(t.indices, _shown(t), t.info,
                                     f"the cluster could not run it: {type(exc).__name__}: {exc}"))
            f.release()


class ProgressBar:
    """A rich progress bar on stderr for a terminal (else nothing); ``advance(n)``."""

    def __init__(self, on: bool, total: int):
        self.on, self.total, self.bar = on, total, None

    def __enter__(self):
        if not self.on:
            return lambda n: None
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeRemainingColumn)

        self.bar = Progress(TextColumn("designs"), BarColumn(), MofNCompleteColumn(),
                            TimeRemainingColumn(), console=Console(stderr=True), transient=True)
        self.bar.__enter__()
        job = self.bar.add_task("designs", total=self.total)
        return lambda n: self.bar.advance(job, n)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False
