"""The kernel's process (cvtsize/sim/server.py): when it is started, and that a server which
cannot run a batch hands it back (None) instead of losing or changing it.  Each case runs in
a fresh single-threaded Python process (a test worker runs threads: forking it is what the
server refuses to do).  That the server's Outcomes are those of the kernel run in process is
tests/test_ci.py's (the reference check's document, both ways)."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from conftest import ROOT

#: a Job the server can be sent (its Setup's fields are never read before the kernel runs)
_JOB = textwrap.dedent("""
    import dataclasses, os, sys, time
    from cvtsize.sim import run, server
    job = run.Job(run.Setup(*([None] * 10)), None)
""")


def _python(code: str, **env) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", _JOB + textwrap.dedent(code)], cwd=ROOT,
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, **env})


def test_a_server_whose_kernel_does_not_load_hands_the_batch_back():
    r = _python("""
        def broken(form, name, k):
            raise RuntimeError("no kernel")
        run.preload = broken                 # the forked server inherits it
        s = server.Server(object(), "none")
        assert s.batch([job], 2) is None     # the caller runs it in process
        assert s.batch([job], 2) is None     # … and every later batch: the server is gone
        assert not s._proc.is_alive()
        assert "numba" not in sys.modules
        print("ok")
    """)
    assert r.stdout.strip() == "ok", r.stderr


def test_a_server_that_died_hands_the_batch_back():
    r = _python("""
        run.preload = lambda form, name, k: None
        s = server.Server(object(), "none")
        s._proc.kill()
        s._proc.join()
        assert s.batch([job], 2) is None
        s.close()
        print("ok")
    """)
    assert r.stdout.strip() == "ok", r.stderr


def test_a_batch_that_fails_in_the_server_is_handed_back():
    r = _python("""
        run.preload = lambda form, name, k: None
        def failing(jobs, threads):
            raise ValueError("a run failed")
        run.batch = failing
        s = server.Server(object(), "none")
        assert s.batch([job], 2) is None
        print("ok")
    """)
    assert r.stdout.strip() == "ok", r.stderr


@pytest.mark.parametrize("case, expected", [
    ("", "Server"),                                          # one thread, no numba yet
    ("import threading; threading.Thread(target=time.sleep, args=(2,)).start()", "None"),
    ("import numba", "None"),                                # its kernels load here anyway
])
def test_a_server_starts_only_where_forking_is_safe_and_pays(case, expected):
    r = _python(case + "\ns = server.start(object(), 'none')\nprint(type(s).__name__ if s "
                "else None)\nif s: s.close()\n")
    assert r.stdout.strip().splitlines()[-1:] == [expected], r.stderr


def test_only_a_process_s_first_simulation_starts_one():
    """A study simulating many designs in one process loads the kernel once, in process,
    after its first design's server (no fork and numba load per design)."""
    r = _python("""
        a = server.start(object(), 'none')
        b = server.start(object(), 'none')
        print(type(a).__name__, b)
        a.close()
    """)
    assert r.stdout.strip() == "Server None", r.stderr


def test_the_environment_turns_the_server_off():
    r = _python("print(server.start(object(), 'none'))", CVTSIZE_SIM_PROCESS="0")
    assert r.stdout.strip() == "None", r.stderr


def test_the_pipeline_closes_what_a_stage_started_when_a_stage_fails(monkeypatch):
    """A stage's ``start`` handle is closed after the last stage, also when an earlier stage
    raises (the kernel's process never outlives its check)."""
    from types import SimpleNamespace

    from cvtsize import pipeline

    closed = []
    handle = SimpleNamespace(close=lambda: closed.append(True))

    def boom(loaded, needs):
        raise RuntimeError("a stage failed")

    first = SimpleNamespace(NAME="first", run=boom)
    late = SimpleNamespace(NAME="late", start=lambda loaded: handle,
                           run=lambda loaded, needs, h: pytest.fail("not reached"))
    monkeypatch.setitem(pipeline.LAYOUT_STAGES, "pto", lambda: (first, late))
    loaded = SimpleNamespace(spec=SimpleNamespace(layout="pto"))
    with pytest.raises(RuntimeError, match="a stage failed"):
        pipeline._stages(loaded)
    assert closed == [True]
