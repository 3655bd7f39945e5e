"""The kernel in a process of its own, loaded while this one builds what it runs (issue 22).

numba's import and a kernel's load from numba's cache cost ~0.6 s of CPU before the first
run of a process (tests/benchmarks/simulation.py --verdict), all of it Python holding the
GIL: a thread cannot overlap it with the stages before the simulation, which hold the GIL
too.  A second process can.  ``start(form, model_name)`` forks one that imports numba and
loads the form's kernel at once, while this process runs the static stages and builds the
Setup, the κ tables and the plan; ``Server.batch(jobs, threads)`` then sends it the jobs
and receives their Outcomes: sim/run.py ``batch`` there, on the same compiled kernel (the
same machine code from the same cache), so the Outcomes are those this process would have
computed.  This process never imports numba.

Only where forking is safe and pays: a Linux process running one thread (forking a threaded
process can deadlock), for its first simulation, before it has loaded numba (a study that
simulates many designs in one process, or a test session, loads the kernel once and runs
every later batch in process, without pickling), and unless ``CVTSIZE_SIM_PROCESS=0``.
Whatever goes wrong with the server (it died, a job cannot be pickled, the kernel failed to
load there), ``batch`` returns None and the caller runs the batch in this process, as
before: the server may only make a result come sooner, never change or lose it.

Functions
---------
start(form, model_name) → Server | None   fork the server (None: in process, see above)
Server.batch(jobs, threads) → [Outcome] | None
Server.close()                            the server exits (also when this process does)
"""
from __future__ import annotations

import dataclasses
import os
import sys
import threading

#: the environment switch: "0" runs every batch in process
ENV = "CVTSIZE_SIM_PROCESS"
#: whether this process has started a server (only its first simulation may)
_STARTED = [False]


def _serve(conn, form, model_name: str) -> None:
    """The server: load the kernel, then run each batch received until told to stop (None)
    or until the parent is gone (EOF)."""
    from . import run

    try:
        run.preload(form, model_name, 1)
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which runs in process
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        jobs, threads = msg
        try:
            for j in jobs:                # the form this process loaded (functools.cache key)
                j.setup = dataclasses.replace(j.setup, form=form)
            outs = run.batch(jobs, threads)
            conn.send(("ok", [o if j.inputs is None else dataclasses.replace(o, time=None)
                              for o, j in zip(outs, jobs)]))
        except BaseException as exc:  # noqa: BLE001 - reported to the parent
            conn.send(("error", f"{type(exc).__name__}: {exc}"))


def _worthwhile() -> bool:
    import multiprocessing

    return (os.environ.get(ENV, "1") != "0" and not _STARTED[0]
            and "numba" not in sys.modules and threading.active_count() == 1
            and "fork" in multiprocessing.get_all_start_methods())


class Server:
    """A forked process holding a loaded kernel (``start``)."""

    def __init__(self, form, model_name: str):
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, form, model_name), daemon=True,
                                 name="cvtsize-kernel")
        self._proc.start()
        child.close()

    def batch(self, jobs: list, threads: int):
        """The Outcomes of ``jobs`` run by the server (as sim/run.py batch), or None: the
        server cannot run them (the caller runs them in process)."""
        if self._conn is None:
            return None
        try:
            self._conn.send(([_portable(j) for j in jobs], threads))
            status, outs = self._conn.recv()
        except Exception:  # noqa: BLE001 - any failure: the batch runs in process
            self.close()
            return None
        if status != "ok":
            self.close()
            return None
        return [o if o.time is not None else dataclasses.replace(o, time=j.inputs[0])
                for o, j in zip(outs, jobs)]

    def close(self) -> None:
        if self._conn is None:
            return
        try:
            self._conn.send(None)
        except Exception:  # noqa: BLE001 - gone already
            pass
        self._conn.close()
        self._conn = None
        self._proc.join(timeout=5)
        if self._proc.is_alive():
            self._proc.kill()


def _portable(job):
    """The job as the server needs it: its Setup without the κ-table function of μ (a
    closure, which does not pickle, and which no run reads).  An Outcome's ``time`` is its
    job's inputs' first column (sim/run.py _run): of a job sent with its inputs it is not
    sent back, but taken from them here."""
    return dataclasses.replace(job, setup=dataclasses.replace(job.setup, kappa_at=None))


def start(form, model_name: str):
    """A Server loading ``form``'s kernel, or None where one is not worthwhile (see the
    module's docstring) or cannot be started."""
    if not _worthwhile():
        return None
    _STARTED[0] = True
    try:
        return Server(form, model_name)
    except Exception:  # noqa: BLE001 - no server: in process
        return None
