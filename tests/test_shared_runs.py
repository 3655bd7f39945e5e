"""The tests' shared pipeline runs (tests/shared_runs.py): a shared run is the run the
pipeline gives, a copy each time, and anything the run reads that changed runs it anew."""
from __future__ import annotations

import pytest

import shared_runs
from conftest import SPEC, write_valve_frf

pytestmark = pytest.mark.skipif(
    not getattr(__import__("cvtsize.pipeline", fromlist=["run"]).run, "shared_runs", False),
    reason="the shared runs are off (CVTSIZE_TEST_FRESH_RUNS)")


def _json(result) -> str:
    from cvtsize.report import jsonout

    return jsonout.dumps(jsonout.document(result))


def _calls():
    return dict(shared_runs.counts)


def test_a_shared_run_is_a_fresh_runs_copy():
    import cvtsize.pipeline as pl
    from cvtsize.spec import load_spec

    first = pl.run(load_spec(SPEC))
    before = _calls()
    again = pl.run(load_spec(SPEC))
    assert _calls()["hits"] == before["hits"] + 1           # shared, not run
    with shared_runs.fresh():
        fresh = pl.run(load_spec(SPEC))
    assert _calls()["runs"] == before["runs"] + 1           # run
    assert again is not first and again.stages[0] is not first.stages[0]
    assert _json(again) == _json(fresh) == _json(first)
    again.stages.clear()                                     # the next caller's run is whole
    assert len(pl.run(load_spec(SPEC)).stages) == len(first.stages)


def test_what_the_run_reads_is_in_the_key(variant, tmp_path):
    import cvtsize.pipeline as pl
    from cvtsize.spec import load_spec

    spec = variant("      gain: 1e5 N\n", "      frf_file: valve.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles [5 Hz]\n",
                   "      delay: 2 ms\n", "      # delay 2 ms\n", name="measured.yaml")
    write_valve_frf(tmp_path / "valve.csv", 1e5)
    a = pl.run(load_spec(spec))
    write_valve_frf(tmp_path / "valve.csv", 2e5)             # the same name, another valve
    before = _calls()
    b = pl.run(load_spec(spec))
    assert _calls()["runs"] == before["runs"] + 1
    assert _json(a) != _json(b)
    assert pl.run(load_spec(spec), ignore=("control.*",)) is not None
    assert _calls()["runs"] == before["runs"] + 2           # other --ignore patterns: a run


def test_a_patched_attribute_makes_every_run_fresh(monkeypatch):
    import cvtsize.pipeline as pl
    from cvtsize.spec import load_spec

    pl.run(load_spec(SPEC))
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-01-01")        # in the key: still shared
    pl.run(load_spec(SPEC))
    before = _calls()
    pl.run(load_spec(SPEC))
    assert _calls()["hits"] == before["hits"] + 1
    monkeypatch.setattr("cvtsize.waivers.today", lambda: __import__("datetime").date(2031, 1, 1))
    pl.run(load_spec(SPEC))
    pl.run(load_spec(SPEC))
    assert _calls()["runs"] == before["runs"] + 2 and _calls()["hits"] == before["hits"] + 1


def test_a_forked_child_runs_afresh():
    """`check -j`'s workers and a study's pool fork: a child's run is a run, not a copy of
    one its parent stored."""
    import os

    import cvtsize.pipeline as pl
    from cvtsize.spec import load_spec

    pl.run(load_spec(SPEC))                                    # stored here
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:                                               # the child
        try:
            before = dict(shared_runs.counts)
            pl.run(load_spec(SPEC))
            pl.run(load_spec(SPEC))
            ran = shared_runs.counts["runs"] - before["runs"]
            os.write(write, str(ran).encode())
        finally:
            os._exit(0)
    os.close(write)
    ran = os.read(read, 16)
    os.waitpid(pid, 0)
    assert ran == b"2"
    before = dict(shared_runs.counts)
    pl.run(load_spec(SPEC))
    assert shared_runs.counts["hits"] == before["hits"] + 1   # the parent still shares


def test_a_changed_model_registry_runs_again():
    """A model registered or removed (the registry's version) may change a run whose spec
    does not name it (the series CVT's shift stage walks every shift model)."""
    import cvtsize.pipeline as pl
    from cvtsize.models import shift
    from cvtsize.spec import load_spec

    pl.run(load_spec(SPEC))
    before = dict(shared_runs.counts)
    shift.REGISTRY.version += 1            # as register() and unregister() count a change
    try:
        pl.run(load_spec(SPEC))
    finally:
        shift.REGISTRY.version -= 1
    assert shared_runs.counts["runs"] == before["runs"] + 1
