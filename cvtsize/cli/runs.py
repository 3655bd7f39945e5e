"""Running specs for the commands: one spec's outcome (never raising), and many specs at
once, in worker processes and through the result cache (cli/cache.py).

Functions
---------
outcome(spec, strict, ignore, store)  → results.Outcome: the run, or the spec errors (code
                                        2), or an internal error (code 3); with a store, a
                                        completed run is stored
outcomes(paths, batch)                → [Outcome] in the order of ``paths``: stored results
                                        first, the others on ``batch.jobs`` processes
"""
from __future__ import annotations

import os
from pathlib import Path

from ..machine import cores
from ..records import dataclass
from .common import EXIT_FAIL, EXIT_INTERNAL, EXIT_PASS, EXIT_SPEC


@dataclass(frozen=True)
class Batch:
    """How `check` runs its specs."""

    strict: bool = False       # model-validity warnings fail a spec (its exit code)
    ignore: tuple = ()         # --ignore patterns (waive these checks)
    jobs: int | None = None    # worker processes; None: one per core; 1: one spec after another
    cache: bool = True         # read and write the result cache
    results: bool = True       # the format reads the stage results (False: a stored run's
                               # checks suffice, cache.Store.get)


def _code(run, strict: bool) -> int:
    return EXIT_PASS if run.passed(strict) else EXIT_FAIL


def outcome(spec: Path, strict: bool = False, ignore=(), store=None):
    """Load and run one spec; never raises (bad spec → code 2, a crash → code 3).  With a
    ``store`` (cache.Store) a completed run is stored under the inputs it was loaded from."""
    from ..pipeline import run
    from ..results import Outcome
    from ..spec import SpecError, SpecErrors, load_spec

    try:
        loaded = load_spec(spec)
    except SpecErrors as exc:
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    pending = _pending(store, spec, loaded, ignore)
    try:
        result = run(loaded, ignore)
    except SpecErrors as exc:   # a stage found the spec unrunnable (a derived size …)
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    except Exception as exc:  # noqa: BLE001 - reported per spec, the others still run
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        msg = f"internal error: {type(exc).__name__}: {exc} (set CVTSIZE_DEBUG=1 for the traceback)"
        return Outcome(str(spec), None, [SpecError(str(spec), 0, "<document>", msg)], EXIT_INTERNAL)
    if pending is not None:
        store.put(pending, result)
    return Outcome(str(spec), result, [], _code(result, strict))


def _pending(store, spec, loaded, ignore):
    """The cache entry to write after the run (None: no cache, or its key cannot be made)."""
    if store is None:
        return None
    try:
        return store.pending(spec, loaded, ignore)
    except Exception:  # noqa: BLE001 - the cache never fails a check
        return None


def outcomes(paths, batch: Batch = Batch()) -> list:
    """The outcome of every spec of ``paths``, in their order; the same objects whether run
    one after another, on several processes or read from the cache."""
    from ..results import Outcome
    from .cache import open_store

    store = open_store(batch.cache)
    done = {}
    for i, p in enumerate(paths):
        run = store.get(p, batch.ignore, batch.results) if store is not None else None
        if run is not None and not batch.results and run.failed(batch.strict):
            run = store.get(p, batch.ignore, True) or run    # what would pass reads results
        if run is not None:
            done[i] = Outcome(str(p), run, [], _code(run, batch.strict))
    todo = [i for i in range(len(paths)) if i not in done]
    jobs = min(cores() if batch.jobs is None else batch.jobs, len(todo))
    if jobs > 1:
        done.update(_parallel(paths, todo, batch, store, jobs))
    else:
        done.update({i: outcome(paths[i], batch.strict, batch.ignore, store) for i in todo})
    return [done[i] for i in range(len(paths))]


def _quiet() -> None:
    """A worker's start: numeric warnings stay off stderr, and pydantic loads no plugins, as
    in the main process; a Ctrl-C (the terminal signals every process of the command) ends it
    without its traceback — the main process reports the interruption, exit 130."""
    import signal
    import warnings

    from .startup import without_pydantic_plugins

    without_pydantic_plugins()
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    signal.signal(signal.SIGINT, _interrupted)


def _interrupted(signum, frame):
    """A worker's Ctrl-C: the KeyboardInterrupt that ends it, as Python's own handler raises,
    after its stderr is pointed at /dev/null (multiprocessing prints the traceback of a worker
    that ends on an exception)."""
    from .files import to_devnull

    to_devnull(2)
    raise KeyboardInterrupt


def _context():
    """fork when this process runs one thread (the worker starts with everything imported);
    else spawn (forking a threaded process can deadlock)."""
    import multiprocessing
    import threading

    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _parallel(paths, todo, batch: Batch, store, jobs: int) -> dict:
    """The outcomes of ``todo`` on ``jobs`` worker processes.  The spec models and every
    layout's stages are imported here first, so that forked workers share them instead of
    each importing them again (a good part of a light spec's cost)."""
    from concurrent.futures import ProcessPoolExecutor

    from .. import pipeline
    from ..spec import consistency, model  # noqa: F401

    for layout in pipeline.LAYOUT_STAGES:
        pipeline.stages(layout)

    with ProcessPoolExecutor(jobs, mp_context=_context(), initializer=_quiet) as pool:
        futures = {i: pool.submit(outcome, paths[i], batch.strict, batch.ignore, store)
                   for i in todo}
        return {i: f.result() for i, f in futures.items()}
