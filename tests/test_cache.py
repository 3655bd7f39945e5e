"""`check -j N` and the result cache (issue 22, item 5).

Parallel: the same bytes as one spec after another, in the order of the arguments.  Cache:
a stored result is served only while nothing it depends on changed — the spec, a file it
names, the date (a waiver expires), --ignore, the code — and a broken or foreign entry is
never believed.  Whether a run happened is seen by counting calls of pipeline.run, the
results by what they must be (a doubled valve gain halves the feasible controller gains)."""
from __future__ import annotations

import hashlib
import json
import pickle
import re

import pytest

from conftest import SPEC, write_valve_frf

from cvtsize.cli import app


@pytest.fixture
def cached(monkeypatch, tmp_path):
    """The cache on, in a folder of its own; returns (folder, calls of pipeline.run)."""
    import cvtsize.pipeline as pl

    folder = tmp_path / "cache"
    monkeypatch.delenv("CVTSIZE_NO_CACHE", raising=False)
    monkeypatch.setenv("CVTSIZE_CACHE_DIR", str(folder))
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-06-01")
    calls = []
    real = pl.run

    def counted(*args, **kw):
        calls.append(args[0].path)
        return real(*args, **kw)

    monkeypatch.setattr(pl, "run", counted)
    return folder, calls


def _json(runner, *args):
    r = runner.invoke(app, ["check", *map(str, args), "-f", "json"])
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    return r, json.loads(r.stdout)


# --- -j --------------------------------------------------------------------------------------
def test_parallel_gives_the_bytes_of_serial_in_argument_order(runner, variant):
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    fail = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    specs = [str(fail), str(bad), str(SPEC)]
    serial = runner.invoke(app, ["check", *specs, "-f", "json", "-j", "1", "--no-cache"])
    both = runner.invoke(app, ["check", *specs, "-f", "json", "-j", "2", "--no-cache"])
    assert serial.exit_code == both.exit_code == 2
    assert serial.stdout == both.stdout and serial.stderr == both.stderr
    assert [d["spec"]["path"] for d in json.loads(both.stdout)["runs"]] == specs
    assert runner.invoke(app, ["check", str(SPEC), "-j", "0"]).exit_code == 2   # a usage error


def test_cvtsize_jobs_is_the_default_of_j(runner, variant, monkeypatch):
    """$CVTSIZE_JOBS sets -j when it is not given (the suite sets 1); -j wins; a bad value is
    a usage error."""
    from cvtsize.cli import runs

    fail = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    specs = [str(fail), str(SPEC)]
    seen = []
    real = runs._parallel
    monkeypatch.setattr(runs, "_parallel", lambda *a: seen.append(a[-1]) or real(*a))
    one = runner.invoke(app, ["check", *specs, "-f", "json", "--no-cache"])
    two = runner.invoke(app, ["check", *specs, "-f", "json", "--no-cache"],
                        env={"CVTSIZE_JOBS": "2"})
    assert seen == [2] and one.stdout == two.stdout and one.exit_code == two.exit_code == 1
    runner.invoke(app, ["check", *specs, "-j", "1", "--no-cache"], env={"CVTSIZE_JOBS": "2"})
    assert seen == [2]
    for bad in ("0", "two"):
        assert runner.invoke(app, ["check", str(SPEC)], env={"CVTSIZE_JOBS": bad}).exit_code == 2


# --- the cache serves an unchanged spec --------------------------------------------------------
def _fresh(o, fmt, verbosity=0):
    """``check SPEC -f fmt`` rendered from the outcome ``o`` of a run made now (what the
    cache must reproduce)."""
    import io

    from cvtsize.report import formats
    from cvtsize.report.document import Document

    out = io.StringIO()
    formats.write(Document("check", "outcomes", [o], o.code), fmt,
                  formats.Options(verbosity=verbosity, width=100), out)
    return out.getvalue()


def test_an_unchanged_spec_is_served_from_the_cache_byte_for_byte(runner, cached, variant,
                                                                   monkeypatch):
    folder, calls = cached
    monkeypatch.setenv("COLUMNS", "100")
    spec = variant("idle: 550 rpm", "idle: 560 rpm", name="spec.yaml")
    r1, doc1 = _json(runner, spec)
    assert calls == [str(spec)] and r1.exit_code == 0
    r2, _ = _json(runner, spec)
    assert calls == [str(spec)]                       # not run again
    assert r2.stdout == r1.stdout and r2.exit_code == 0
    from cvtsize.cli.runs import outcome

    now = outcome(spec)
    for fmt, verbosity in (("text", 0), ("text", -1), ("markdown", 0),
                           ("junit", 0), ("github", 0)):
        flag = ["-q"] if verbosity < 0 else []
        served = runner.invoke(app, ["check", str(spec), "-f", fmt, *flag]).stdout
        fresh = _fresh(now, fmt, verbosity)
        if fmt == "junit":                             # the stages' times are the stored run's
            fresh, served = (re.sub(r'time="[\d.]+"', "", x) for x in (fresh, served))
        assert served == fresh, (fmt, verbosity)
    assert calls.count(str(spec)) == 1 + 1            # only the fresh run ran
    assert (folder / ".gitignore").read_text().splitlines()[-1] == "*"
    assert (folder / "CACHEDIR.TAG").read_text().startswith(
        "Signature: 8a477f597d28d172789f06886806bc55")


def test_strict_is_a_verdict_on_the_stored_result(runner, cached):
    _, calls = cached
    assert runner.invoke(app, ["check", str(SPEC)]).exit_code == 0
    r, doc = _json(runner, SPEC, "--strict")
    assert r.exit_code == 1 and doc["passed"] is False and doc["strict"] is True
    assert len(calls) == 1


# --- ... and never a stale one -------------------------------------------------------------------
def test_a_changed_data_file_is_run_again(runner, cached, variant, tmp_path):
    _, calls = cached
    spec = variant("      gain: 1e5 N\n", "      frf_file: valve.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles [5 Hz]\n",
                   "      delay: 2 ms\n", "      # delay 2 ms\n", name="measured.yaml")
    write_valve_frf(tmp_path / "valve.csv", 1e5)
    _, a = _json(runner, spec)
    _, again = _json(runner, spec)
    assert len(calls) == 1 and again == a
    write_valve_frf(tmp_path / "valve.csv", 2e5)        # the same file name, twice the gain
    _, b = _json(runner, spec)
    assert len(calls) == 2
    lo_a, hi_a = a["results"]["control"]["inner"]["intervals"][0]
    lo_b, hi_b = b["results"]["control"]["inner"]["intervals"][0]
    # the loop sees C_h·G_h only: twice G_h, half the feasible C_h (both bounds)
    assert (lo_b, hi_b) == (pytest.approx(lo_a / 2, rel=1e-3), pytest.approx(hi_a / 2, rel=1e-3))
    (tmp_path / "valve.csv").unlink()                # gone: a spec error, not the old result
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2 and "frf_file: file not found" in r.stderr


def test_the_date_past_a_waivers_expiry_is_run_again(runner, cached, variant, monkeypatch):
    _, calls = cached
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="waived.yaml")
    spec.write_text(spec.read_text() + "\nwaive:\n  - check: clamping.rated_power\n"
                    "    reason: a derated variator\n    expires: 2030-06-30\n")
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-06-30")
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 0
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 0 and len(calls) == 1
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-07-01")   # the waiver has expired
    r, doc = _json(runner, spec)
    assert len(calls) == 2 and r.exit_code == 1
    assert {c["id"]: c["status"] for c in doc["checks"]}["waive.0.in_force"] == "FAIL"


def test_ignore_an_edit_and_another_path_are_other_entries(runner, cached, variant, tmp_path):
    _, calls = cached
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 1
    assert runner.invoke(app, ["check", str(spec), "--ignore", "clamping.rated_power"]).exit_code == 0
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 1 and len(calls) == 2
    spec.write_text(spec.read_text().replace("rated_power: 25 kW", "rated_power: 40 kW"))
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 0 and len(calls) == 3
    other = tmp_path / "elsewhere" / "fail.yaml"      # the same bytes under another name
    other.parent.mkdir()
    other.write_bytes(spec.read_bytes())
    _, doc = _json(runner, other)
    assert len(calls) == 4 and doc["spec"]["path"] == str(other)


def test_edited_code_is_another_key(runner, cached, monkeypatch, tmp_path):
    from cvtsize.cli import cache

    _, calls = cached
    tree = tmp_path / "pkg"
    (tree / "sub").mkdir(parents=True)
    (tree / "a.py").write_text("x = 1\n")
    (tree / "sub" / "b.csv").write_text("1,2\n")
    (tree / "sub" / "__pycache__").mkdir()
    (tree / "sub" / "__pycache__" / "b.pyc").write_bytes(b"compiled")
    before = cache.code_hash(tree)
    (tree / "sub" / "__pycache__" / "b.pyc").write_bytes(b"recompiled")
    assert cache.code_hash(tree) == before            # compiled files do not count
    (tree / "sub" / "b.csv").write_text("1,3\n")
    assert cache.code_hash(tree) != before            # a data file of the package does
    import cvtsize

    assert cache.code_hash() == cache.code_hash(
        __import__("pathlib").Path(cvtsize.__file__).parent)
    assert runner.invoke(app, ["check", str(SPEC)]).exit_code == 0
    monkeypatch.setattr(cache, "_CODE", "an edited checkout")
    assert runner.invoke(app, ["check", str(SPEC)]).exit_code == 0 and len(calls) == 2


# --- a broken or foreign entry is never believed -------------------------------------------------
def _entry(folder):
    (entry,) = folder.glob("*.entry")
    return entry


def test_a_corrupt_entry_is_ignored_and_rewritten(runner, cached):
    folder, calls = cached
    r1, _ = _json(runner, SPEC)
    entry = _entry(folder)
    good = entry.read_bytes()
    head = good.split(b"\n", 1)[0]
    for broken in (head + b"\n" + b"\x80garbage", good[:len(good) // 2]):
        entry.write_bytes(broken)
        r, _ = _json(runner, SPEC)
        assert r.exit_code == 0 and r.stdout == r1.stdout
    entry.write_bytes(b"not json\n")                 # a broken header: a miss, too
    assert runner.invoke(app, ["check", str(SPEC), "-q"]).exit_code == 0
    assert len(calls) == 1 + 3 and entry.read_bytes().split(b"\n", 1)[0] == head


class _Evil:
    def __reduce__(self):
        import os

        return (os.system, ("touch pwned",))


def test_an_entry_that_holds_code_is_refused(runner, cached, tmp_path, monkeypatch):
    folder, calls = cached
    monkeypatch.chdir(tmp_path)
    _json(runner, SPEC)
    entry = _entry(folder)
    head, _ = entry.read_bytes().split(b"\n", 1)
    evil = pickle.dumps(_Evil())
    meta = json.loads(head)
    meta["checks_only"] = len(evil)
    entry.write_bytes(json.dumps(meta).encode() + b"\n" + evil + evil)   # the right key
    r, doc = _json(runner, SPEC)
    assert r.exit_code == 0 and doc["passed"] and len(calls) == 2
    assert not (tmp_path / "pwned").exists()


# --- where, and off -------------------------------------------------------------------------------
def test_the_cache_lives_in_the_current_folder_and_no_cache_writes_nothing(runner, monkeypatch,
                                                                             tmp_path):
    monkeypatch.delenv("CVTSIZE_NO_CACHE", raising=False)
    monkeypatch.delenv("CVTSIZE_CACHE_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    assert runner.invoke(app, ["check", str(SPEC), "--no-cache"]).exit_code == 0
    monkeypatch.setenv("CVTSIZE_NO_CACHE", "1")
    assert runner.invoke(app, ["check", str(SPEC)]).exit_code == 0
    assert list(tmp_path.iterdir()) == []
    monkeypatch.delenv("CVTSIZE_NO_CACHE")
    assert runner.invoke(app, ["check", str(SPEC)]).exit_code == 0
    names = {p.name for p in (tmp_path / ".cvtsize_cache").iterdir()}
    assert {".gitignore", "CACHEDIR.TAG"} < names and list(tmp_path.iterdir()) == [
        tmp_path / ".cvtsize_cache"]
    entry = next((tmp_path / ".cvtsize_cache").glob("*.entry"))
    head = json.loads(entry.read_bytes().split(b"\n", 1)[0])
    assert head["files"] == [] and len(head["key"]) == len(hashlib.sha256().hexdigest())


def test_a_hit_of_the_pre_commit_hooks_form_loads_no_spec_model_stage_or_numpy(tmp_path):
    """`check -q` served from the cache reads the stored checks alone: a new process imports
    neither the spec models (pydantic, PyYAML) nor a stage nor numpy, and prints what the run
    that stored it printed (README Performance: the hook's cached check)."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, CVTSIZE_CACHE_DIR=str(tmp_path / "cache"),
               CVTSIZE_TODAY="2030-06-01")
    env.pop("CVTSIZE_NO_CACHE", None)
    spec = tmp_path / "hook.yaml"
    spec.write_text(SPEC.read_text())
    heavy = ("numpy", "pydantic", "yaml", "cvtsize.spec.model", "cvtsize.stages",
             "cvtsize.pipeline")
    code = ("import sys\nfrom cvtsize.cli import run\n"
            f"code = run(['check', {str(spec)!r}, '-q'], 'cvtsize')\n"
            f"print('imported:', [m for m in {heavy!r} if m in sys.modules], code)\n")
    first, hit = (subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=env) for _ in range(2))
    assert "'numpy'" in first.stdout and "'cvtsize.stages'" in first.stdout, first.stdout
    assert hit.stdout.splitlines()[-1] == "imported: [] 0", hit.stdout + hit.stderr
    assert hit.stdout.splitlines()[:-1] == first.stdout.splitlines()[:-1]
