"""Design studies (issue 21): the designs, the evaluator against the pipeline, failure
probabilities with independently known answers, Sobol' indices of an additive function,
rows, resume, and crashed designs as error rows."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from studyfiles import base_spec, study_file

from cvtsize.cli import app

KW = 1e3


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    f = tmp_path_factory.mktemp("study")
    base_spec(f)
    base_spec(f, "\ncontrol:", "static.yaml")
    return f


def _load(folder, body, spec="base.yaml", name="study.yaml"):
    from cvtsize.study.load import load_study

    return load_study(study_file(folder, body, spec, name))


# --- the designs --------------------------------------------------------------------------
def test_a_grid_is_every_combination_first_input_slowest(folder):
    from cvtsize.study.sampling import designs

    s = _load(folder, """
        vary:
          load.power: {values: [20 kW, 30 kW]}
          actuation.max_pressure: {range: [40 bar, 80 bar], n: 3}
        """)
    X = designs(s)
    assert X.shape == (6, 2)
    assert X[:, 0].tolist() == [20 * KW] * 3 + [30 * KW] * 3
    assert X[:3, 1] == pytest.approx([40e5, 60e5, 80e5], rel=1e-12)


def test_latin_hypercube_puts_one_design_in_each_stratum(folder):
    """LHS: for each input, the n draws fall one into each of the n equal strata."""
    from cvtsize.study.sampling import designs

    s = _load(folder, """
        method: lhs
        samples: 20
        seed: 3
        vary:
          load.power: {uniform: [25 kW, 45 kW]}
          clamping.c_s: {uniform: [0.2, 0.4]}
        """)
    X = designs(s)
    for j, (lo, hi) in enumerate([(25 * KW, 45 * KW), (0.2, 0.4)]):
        strata = np.floor((X[:, j] - lo) / (hi - lo) * 20).astype(int)
        assert sorted(strata) == list(range(20))
    again = designs(_load(folder, "method: lhs\nsamples: 20\nseed: 3\nvary:\n  load.power: "
                          "{uniform: [25 kW, 45 kW]}\n  clamping.c_s: {uniform: [0.2, 0.4]}\n",
                          name="again.yaml"))
    assert np.array_equal(X, again)   # the same study and seed: the same designs


@pytest.mark.parametrize("dist, mean, sd", [
    ("normal: {mean: 0.3, sd: 0.01}", 0.3, 0.01),
    ("lognormal: {mean: 0.3, sd: 0.03}", 0.3, 0.03),
    ("triangular: {lo: 0.2, mode: 0.25, hi: 0.4}", (0.2 + 0.25 + 0.4) / 3,
     math.sqrt((0.2**2 + 0.25**2 + 0.4**2 - 0.2 * 0.25 - 0.2 * 0.4 - 0.25 * 0.4) / 18)),
    ("truncnormal: {mean: 0.3, sd: 0.05, lo: 0.3, hi: 10}", 0.3 + 0.05 * math.sqrt(2 / math.pi),
     0.05 * math.sqrt(1 - 2 / math.pi)),
])
def test_the_distributions_have_their_textbook_moments(folder, dist, mean, sd):
    """Mean and sd of 4096 LHS draws against the closed forms (a half-normal for the
    truncation at the mean)."""
    from cvtsize.study.sampling import designs

    s = _load(folder, f"method: lhs\nsamples: 4096\nseed: 1\nvary:\n  clamping.c_s: {{{dist}}}\n")
    x = designs(s)[:, 0]
    assert x.mean() == pytest.approx(mean, rel=2e-3)
    assert x.std() == pytest.approx(sd, rel=2e-2)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.5, 500.0))
def test_a_design_reads_back_the_value_written(value_kw):
    """The value a study writes into a design is the value the validated spec holds."""
    from conftest import SPEC

    from cvtsize.spec import load_spec
    from cvtsize.study import paths
    from cvtsize.study.evaluate import design_spec

    base = _BASE.setdefault("b", load_spec(SPEC))
    f = paths.resolve("load.power", base.data)
    spec = design_spec(base, [f], [value_kw * KW]).spec
    assert spec.load.power == pytest.approx(value_kw * KW, rel=1e-14)


_BASE: dict = {}


# --- the evaluator against the pipeline ---------------------------------------------------
def test_each_design_is_the_spec_cvtsize_check_runs(folder, tmp_path):
    """A design's checks and results equal pipeline.run on a spec file written by hand with
    the same values (the static base: no control, no simulation)."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec
    from cvtsize.study.evaluate import evaluate

    base = load_spec(folder / "static.yaml")
    ev = evaluate(base, {"load.power": np.array([27e3, 44e3])})
    for i, kw in enumerate((27, 44)):
        f = tmp_path / f"by-hand-{kw}.yaml"
        f.write_text((folder / "static.yaml").read_text().replace("power: 30 kW", f"power: {kw} kW"))
        ref = run(load_spec(f))
        assert {c.id for c in ref.checks} == {k for k, c in ev.checks.items() if c.present[i]}
        for c in ref.checks:
            a = ev.checks[c.id]
            assert bool(a.passed[i]) == c.passed, c.id
            for got, want in ((a.value[i], c.value), (a.limit[i], c.limit)):
                assert (math.isnan(got) and want is None) or got == want, c.id
        assert bool(ev.passed()[i]) == ref.passed()


def test_an_invalid_design_is_recorded_with_the_spec_rule(folder):
    """radius_min above radius_max is no variator: the design is invalid, at that path."""
    from cvtsize.spec import load_spec
    from cvtsize.study.evaluate import evaluate

    base = load_spec(folder / "base.yaml")
    ev = evaluate(base, {"variator.radius_min": np.array([20e-3, 80e-3])})
    assert ev.valid.tolist() == [True, False]
    path, message = ev.invalid[1]
    assert path.startswith("variator.radius") and message
    assert ev.passed().tolist()[1] is False


def test_stages_all_runs_the_control_stage_per_design(folder, tmp_path):
    """stages: all adds the control stage's checks (a spec with control, no simulation);
    stages: static leaves them out and keeps every other check as it is."""
    from cvtsize.spec import load_spec
    from cvtsize.study.evaluate import evaluate

    spec = base_spec(tmp_path, "\nsimulation:", "control.yaml")
    base = load_spec(spec)
    over = {"load.power": np.array([25e3])}
    full, static = evaluate(base, over, "all"), evaluate(base, over, "static")
    control = {k for k in full.checks if k.startswith("control.")}
    assert "control.inner.design" in control and not any(k.startswith("control.")
                                                        for k in static.checks)
    for k, c in static.checks.items():
        assert full.checks[k].value[0] == c.value[0] or (np.isnan(c.value[0])
                                                         and np.isnan(full.checks[k].value[0]))


def test_the_progress_bar_counts_every_design():


    from cvtsize.study import runner

    with runner.ProgressBar(False, 3) as advance:   # not a terminal: nothing shown
        advance(3)
    bar = runner.ProgressBar(True, 3)
    with bar as advance:
        advance(2)
        advance(1)
        assert bar.bar.tasks[0].completed == 3 and bar.bar.tasks[0].total == 3


# --- failure probability with an independently known answer ------------------------------
def wilson_defining_equation(p, k, n, z=1.959963984540054):
    """|k/n − p| − z sqrt(p(1 − p)/n): zero at both ends of Wilson's interval (its definition)."""
    return abs(k / n - p) - z * math.sqrt(p * (1 - p) / n)


@pytest.mark.parametrize("k, n", [(1, 10), (81, 263), (5, 20), (19, 20)])
def test_wilson_interval_solves_its_defining_equation(k, n):
    from cvtsize.study.stats import wilson

    lo, hi = wilson(k, n)
    assert lo < k / n < hi
    for end in (lo, hi):
        assert wilson_defining_equation(end, k, n) == pytest.approx(0, abs=1e-12)


def test_uniform_load_power_fails_the_rated_power_as_often_as_it_exceeds_it(folder, runner):
    """load.power uniform on [a, b] against the variator's rated P_r = 40 kW: P(fail
    clamping.rated_power) = (b − P_r)/(b − a).  With a Latin hypercube of n draws the count
    is exact (one draw per stratum of width (b − a)/n, and P_r sits on a stratum edge);
    the reported interval holds it, and every design fails exactly when its P > P_r."""
    import json

    a, b, n, rated = 25.0, 45.0, 20, 40.0
    study = study_file(folder, f"""
        method: lhs
        samples: {n}
        seed: 11
        vary:
          load.power: {{uniform: [{a} kW, {b} kW]}}
        """, name="power.yaml")
    r = runner.invoke(app, ["sweep", str(study), "-f", "json", "--workers", "2"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    rec = doc["failure_probability"]["by_check"]["clamping.rated_power"]
    exact = (b - rated) / (b - a)
    assert rec["n"] == n and rec["p"] == pytest.approx(exact, abs=1e-12)
    assert rec["ci95"][0] < exact < rec["ci95"][1]
    for d in doc["designs"]:
        assert ("clamping.rated_power" in d["failed_checks"]) == (d["inputs"]["load.power"] > rated)
    assert doc["command"] == "sweep" and doc["exit_code"] == 0 and doc["errors"] == []


def test_spearman_is_scipys_and_ranks_share_ties():
    """The study's rank correlation (numpy ranks, ties averaged) against scipy.stats."""
    from scipy.stats import rankdata, spearmanr

    from cvtsize.study import stats

    rng = np.random.default_rng(0)
    x = np.round(rng.normal(size=200), 1)           # ties
    y = x ** 3 + rng.normal(scale=0.5, size=200)
    assert np.array_equal(stats.ranks(x), rankdata(x))
    assert stats.spearman(x, y) == pytest.approx(spearmanr(x, y).statistic, abs=1e-12)


# --- Sobol' indices of an additive function ------------------------------------------------
def test_sobol_indices_of_an_additive_function_are_its_variance_shares():
    """Y = 2 u1 + u2 + 0 u3 with u_i uniform: S_i = a_i² / Σ a_j² (= 0.8, 0.2, 0), first order
    and total alike (no interaction) — through the study's own Saltelli designs and SALib."""
    from cvtsize.study import sampling, stats

    vary = tuple(SimpleNamespace(name=n, how="uniform", params=(0.0, 1.0), unit="-")
                 for n in ("u1", "u2", "u3"))
    study = SimpleNamespace(method="sobol", samples=1024, seed=5, vary=vary)
    X = sampling.designs(study)
    assert X.shape == (1024 * 5, 3)
    y = 2 * X[:, 0] + X[:, 1]
    table = {"status": np.array(["ok"] * len(y), dtype=object), "passed": np.ones(len(y)),
             "check.toy.value": y, "check.toy.limit": np.full(len(y), -1.0),
             "check.toy.pass": np.ones(len(y)),
             **{f"input.{v.name}": X[:, j] for j, v in enumerate(vary)}}
    checks = {"toy": {"severity": "error", "unit": "-", "value": "check.toy.value",
                      "limit": "check.toy.limit", "pass": "check.toy.pass", "waived": None}}
    sens = stats.sensitivity(table, checks, study)
    assert sens["method"] == "sobol"
    got = {r["input"]: r for r in sens["by_check"]["toy"]}
    for name, share in (("u1", 0.8), ("u2", 0.2), ("u3", 0.0)):
        assert got[name]["S1"] == pytest.approx(share, abs=0.03)
        assert got[name]["ST"] == pytest.approx(share, abs=0.03)
    assert [r["input"] for r in sens["by_check"]["toy"]] == ["u1", "u2", "u3"]


def test_sobol_on_the_pipeline_finds_an_input_that_does_not_move_a_check(folder):
    """clamping.rated_power compares the load power with the rated power: the oil density
    has no part in it, so its total index is exactly 0 (f(A_B) = f(A) in every pair)."""
    from cvtsize.study.sweep import sweep

    s = _load(folder, """
        method: sobol
        samples: 4
        seed: 2
        vary:
          load.power: {uniform: [25 kW, 45 kW]}
          actuation.oil_density: {uniform: [800 kg/m^3, 900 kg/m^3]}
        """, name="sobol.yaml")
    res = sweep(s)
    rows = {r["input"]: r for r in res.summary["sensitivity"]["by_check"]["clamping.rated_power"]}
    assert rows["actuation.oil_density"]["ST"] == pytest.approx(0.0, abs=1e-12)
    assert rows["actuation.oil_density"]["S1"] == pytest.approx(0.0, abs=1e-12)
    assert rows["load.power"]["ST"] > 0   # N = 4: an estimate, ranked first
    assert res.summary["sensitivity"]["by_check"]["clamping.rated_power"][0]["input"] == "load.power"
    assert res.summary["counts"]["designs"] == 4 * (2 + 2)


# --- rows, resume, crashes ------------------------------------------------------------------
SMALL = """
    method: grid
    vary:
      load.power: {values: [20 kW, 35 kW, 45 kW]}
      clamping.c_s: {values: [0.25, 0.35]}
    """


def _rows(path):
    from cvtsize.study import rows

    return rows.read(path)


def test_resume_runs_only_the_missing_designs_and_never_duplicates(folder, monkeypatch):
    """An interrupted sweep (the journal holds 2 of 6 rows, no output yet) resumed: only 4
    designs run, the 6 rows equal a fresh run's, each design once; a second --resume runs
    none; results of another study are refused."""
    from cvtsize.study import rows, runner
    from cvtsize.study.sweep import Options, StudyError, journal_path, sweep

    s = _load(folder, SMALL, name="small.yaml")
    fresh = folder / "fresh.csv"
    sweep(s, Options(output=fresh, workers=1))
    want = _rows(fresh)
    assert [r["design"] for r in want] == list(range(6))
    out = folder / "resumed.csv"
    rows.Journal(journal_path(out)).append(want[:2] + [want[0]])   # a duplicate, too
    with open(journal_path(out), "a") as f:
        f.write('{"design": 3, "stu')   # a line cut by the crash
    ran = []
    real = runner.run_chunk
    monkeypatch.setattr(runner, "run_chunk", lambda t: ran.extend(t.indices) or real(t))
    res = sweep(s, Options(output=out, workers=1, resume=True))
    assert sorted(ran) == [2, 3, 4, 5] and res.summary["counts"]["resumed"] == 2
    assert _rows(out) == want and not journal_path(out).exists()
    ran.clear()
    sweep(s, Options(output=out, workers=1, resume=True))
    assert ran == [] and _rows(out) == want
    other = _load(folder, SMALL.replace("0.35", "0.36"), name="other.yaml")
    with pytest.raises(StudyError, match="rows of another study"):
        sweep(other, Options(output=out, workers=1, resume=True))


def test_parquet_holds_the_same_rows_as_csv(folder):
    from cvtsize.study.sweep import Options, sweep

    s = _load(folder, SMALL, name="small.yaml")
    sweep(s, Options(output=folder / "r.parquet", workers=1))
    sweep(s, Options(output=folder / "r.csv", workers=1))
    assert _rows(folder / "r.parquet") == _rows(folder / "r.csv")


def test_a_crashing_design_is_an_error_row_and_a_dying_worker_loses_nothing(folder, monkeypatch):
    """A design whose run raises is an error row with the message; a design that kills its
    worker process breaks the pool: the pool starts again, the others complete, and that
    design becomes an error row after its tries.  No design is lost."""
    import os

    from cvtsize.study import evaluate
    from cvtsize.study.sweep import Options, sweep

    real = evaluate.run_stages

    def flaky(loaded, stages="static"):
        p = loaded.spec.load.power
        if abs(p - 35e3) < 1 and loaded.spec.clamping.c_s == 0.25:
            raise RuntimeError("injected failure")
        if abs(p - 45e3) < 1 and loaded.spec.clamping.c_s == 0.35:
            os._exit(7)   # the worker process dies
        return real(loaded, stages)

    from cvtsize.study.runner import start_method

    if start_method() != "fork":
        pytest.skip("the injected crash reaches the workers only through fork")
    monkeypatch.setattr(evaluate, "run_stages", flaky)
    from cvtsize.study import engine

    monkeypatch.setattr(engine, "_batch", lambda: None)   # the per-design evaluator's runs
    s = _load(folder, SMALL, name="small.yaml")
    res = sweep(s, Options(output=folder / "crash.csv", workers=2))
    got = {r["design"]: r for r in _rows(folder / "crash.csv")}
    assert sorted(got) == list(range(6))
    assert got[2]["status"] == "error" and "injected failure" in got[2]["message"]
    assert got[5]["status"] == "error" and "worker process died" in got[5]["message"]
    assert all(got[i]["status"] == "ok" for i in (0, 1, 3, 4))
    assert res.summary["counts"]["errors"] == 2


def test_the_vectorized_engine_agrees_with_the_per_design_evaluator(folder):
    """study/batch.py (when it is installed) against the reference: the same checks, the same
    verdicts, values and headline results to 1e-9, the same invalid designs."""
    batch = pytest.importorskip("cvtsize.study.batch")
    from cvtsize.spec import load_spec
    from cvtsize.study.engine import as_evaluation
    from cvtsize.study.evaluate import evaluate

    base = load_spec(folder / "static.yaml")
    rng = np.random.default_rng(8)
    over = {"load.power": rng.uniform(15e3, 50e3, 12), "clamping.c_s": rng.uniform(0.1, 0.5, 12),
            "variator.radius_min": np.r_[rng.uniform(25e-3, 30e-3, 11), 80e-3]}
    ref = evaluate(base, over, "static")
    got = as_evaluation(batch.evaluate(base, over, stages="static"), 12)
    assert got.valid.tolist() == ref.valid.tolist()
    ok = ref.valid
    for cid, c in ref.checks.items():
        g = got.checks[cid]
        assert (g.severity, g.unit) == (c.severity, c.unit), cid
        have = ok & c.present
        assert g.passed[have].tolist() == c.passed[have].tolist(), cid
        for a, b in ((g.value, c.value), (g.limit, c.limit)):
            assert np.allclose(a[have], b[have], rtol=1e-9, atol=1e-12, equal_nan=True), cid
    for key, v in got.results.items():
        assert np.allclose(v[ok], ref.results[key][ok], rtol=1e-9, equal_nan=True), key
