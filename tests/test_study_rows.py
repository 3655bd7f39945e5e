"""A sweep's rows column by column (issue 21: 1e5 designs in seconds): the Block built from
an Evaluation's arrays against the rows built design by design as the README's columns say;
the same rows however the designs arrive in chunks; the journal bit for bit, a frame cut by
a crash skipped; the output files against the csv module's and pyarrow's own routes; the
statistics on the columns against the statistics of the row dicts; ranks against scipy."""
from __future__ import annotations

import copy
import csv
import io
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from studyfiles import base_spec

from cvtsize.study import rows
from cvtsize.study.block import Block, concat, unique


# --- the reference route: the rows of an Evaluation, design by design ------------------------
def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _row(ev, i, design, x, info):
    """Design ``i``'s row as the columns' documentation (rows.py) says, cell by cell."""
    row = {"design": int(design), "study": info.hash}
    if ev.errors[i] is not None:
        row.update(status="error", passed=None, failed_checks="", path="",
                   message=str(ev.errors[i]))
    elif not ev.valid[i]:
        path, msg = ev.invalid[i]
        row.update(status="invalid", passed=None, failed_checks="", path=path, message=msg)
    else:
        failed = [c.id for c in ev.checks.values() if c.severity == "error" and c.present[i]
                  and not c.passed[i] and not c.waived[i]]
        row.update(status="ok", passed=not failed, failed_checks=";".join(failed), path="",
                   message="")
    for (name, unit), v in zip(info.inputs, x):
        row[rows.label(f"input.{name}", unit)] = _num(v)
    if row["status"] == "ok":
        for key, unit in info.results:
            row[rows.label(f"result.{key}", unit)] = _num(ev.results[key][i])
        for c in ev.checks.values():
            if c.present[i]:
                pre = "check" if c.severity == "error" else "warning"
                row[rows.label(f"{pre}.{c.id}.value", c.unit)] = _num(c.value[i])
                row[rows.label(f"{pre}.{c.id}.limit", c.unit)] = _num(c.limit[i])
                row[f"{pre}.{c.id}.pass"] = bool(c.passed[i])
                if c.waived[i]:
                    row[f"{pre}.{c.id}.waived"] = True
    return row


def _columns(all_rows, info):
    """FIXED, inputs, results, then every other key in the order the designs (by index) first
    have it, each row's keys in their order."""
    cols = list(rows.FIXED) + [rows.label(f"input.{n}", u) for n, u in info.inputs] \
        + [rows.label(f"result.{k}", u) for k, u in info.results]
    for r in sorted(all_rows, key=lambda r: r["design"]):
        cols += [k for k in r if k not in cols]
    return cols


@pytest.fixture(scope="module")
def evaluation(tmp_path_factory):
    """Eight designs of the batch engine — a refused one (radius_min 80 mm), designs that fail
    clamping checks — made harder by hand: a crashed design, a waived failure, a check a
    design does not have, a NaN and an infinite value."""
    from cvtsize.spec import load_spec
    from cvtsize.study.batch import evaluate
    from cvtsize.study.engine import as_evaluation
    from cvtsize.study.headline import HEADLINE, keys

    base = load_spec(base_spec(tmp_path_factory.mktemp("rows"), "\ncontrol:"))
    X = np.array([[20e3, 0.03], [35e3, 0.03], [45e3, 0.03], [30e3, 0.08], [45e3, 0.029],
                  [25e3, 0.027], [42e3, 0.028], [38e3, 0.03]])
    ev = copy.deepcopy(as_evaluation(evaluate(
        base, {"load.power": X[:, 0], "variator.radius_min": X[:, 1]}), len(X)))
    assert not ev.valid[3] and not ev.passed()[[2, 4]].any()
    ev.errors[5] = "RuntimeError: injected, with a comma, and \"quotes\"\nand a new line"
    failing = next(c for c in ev.checks.values() if c.severity == "error" and not c.passed[2])
    failing.waived[2] = True
    some = next(c for c in ev.checks.values() if c.severity == "error"
                and c.present[[0, 1, 7]].all())
    some.present[1] = False
    some.value[0], some.limit[7] = np.nan, np.inf
    info = rows.Info("c0ffee", (("load.power", "kW"), ("radius_min", "mm")),
                     tuple((k, HEADLINE[k].unit) for k in keys("static")))
    shown = X * [1e-3, 1e3]
    return ev, np.arange(10, 18), shown, info


def test_the_columns_hold_the_rows_built_design_by_design(evaluation):
    ev, designs, X, info = evaluation
    want = [_row(ev, i, d, X[i], info) for i, d in enumerate(designs)]
    block = rows.from_evaluation(ev, designs, X, info)
    assert block.rows() == want
    assert [r["status"] for r in want] == ["ok"] * 3 + ["invalid", "ok", "error", "ok", "ok"]
    assert any(k.endswith(".waived") for k in want[2]) and not want[2]["passed"] is None
    assert rows.columns(concat([block]), info) == _columns(want, info)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(1, 7), min_size=1, max_size=8), st.randoms(use_true_random=False))
def test_the_rows_are_the_same_however_the_designs_arrive(evaluation, cuts, rnd):
    """Chunks of any size, finished in any order (and a duplicate of one): the same rows and
    the same columns as one chunk, through the journal too."""
    ev, designs, X, info = evaluation
    whole = concat([rows.from_evaluation(ev, designs, X, info)])
    edges = sorted({0, len(designs), *[min(c, len(designs)) for c in cuts]})
    parts = [whole.take(slice(a, b)) for a, b in zip(edges, edges[1:])]
    parts = parts + [parts[0]]
    rnd.shuffle(parts)
    got = unique(concat(parts))
    assert list(got.cols) == list(whole.cols)
    assert got.rows() == whole.rows()


# --- the journal ----------------------------------------------------------------------------
def _same_bits(a: Block, b: Block):
    assert list(a.cols) == list(b.cols)
    for c in a.cols:
        x, y = a.cols[c], b.cols[c]
        if x.dtype == object:
            assert x.tolist() == y.tolist(), c
        else:
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), c


FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.sampled_from(
    [0.0, -0.0, 5e-324, 1e308, 0.1 + 0.2])
TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(FLOATS, FLOATS, TEXT, st.sampled_from([0.0, 1.0, np.nan])),
                min_size=1, max_size=9), st.integers(1, 3), st.data())
def test_the_journal_gives_back_every_bit_and_skips_a_cut_frame(tmp_path_factory, cells,
                                                                frames, data):
    from cvtsize.study.journal import Journal

    n = len(cells)
    block = Block({"design": np.arange(n, dtype=np.int64),
                   "study": np.array(["h"] * n, dtype=object),
                   "status": np.array(["ok"] * n, dtype=object),
                   "message": np.array([c[2] for c in cells], dtype=object),
                   "input.x [kW]": np.array([c[0] for c in cells]),
                   "check.a.value": np.array([c[1] for c in cells]),
                   "check.a.pass": np.array([c[3] for c in cells])})
    j = Journal(tmp_path_factory.mktemp("journal") / "r.csv.journal")
    for _ in range(frames):
        j.append(block)
    got = j.read()
    assert got.n == frames * n
    for k in range(frames):
        _same_bits(got.take(slice(k * n, (k + 1) * n)), concat([block]))
    whole = j.path.read_bytes()
    frame = len(whole) // frames
    cut = data.draw(st.integers(1, frame - 1))          # the crash: inside the last frame
    j.path.write_bytes(whole[:len(whole) - cut])
    assert j.read().n == (frames - 1) * n


def test_a_journal_of_row_dicts_reads_back_as_the_rows(evaluation, tmp_path):
    from cvtsize.study.journal import Journal

    ev, designs, X, info = evaluation
    want = [_row(ev, i, d, X[i], info) for i, d in enumerate(designs)]
    j = Journal(tmp_path / "j")
    j.append(want[:3])
    j.append(want[3:])
    assert j.read().rows() == want


# --- the output files -----------------------------------------------------------------------
def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v) if isinstance(v, float) else str(v)


def test_the_csv_is_the_csv_module_s_text_of_the_rows(evaluation, tmp_path):
    """The CSV, column by column, is csv.writer's text of each row's cells (repr of a float,
    true/false, '' for none); read back, it is the rows to the last bit."""
    ev, designs, X, info = evaluation
    block = concat([rows.from_evaluation(ev, designs, X, info)])
    cols = rows.columns(block, info)
    rows.write(tmp_path / "r.csv", block, cols)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in block.rows():
        w.writerow([_cell(r.get(c)) for c in cols])
    assert (tmp_path / "r.csv").read_text(encoding="utf-8") == buf.getvalue()
    _same_bits(rows.read_block(tmp_path / "r.csv"), block)


def test_the_parquet_is_pyarrow_s_table_of_the_rows(evaluation, tmp_path):
    """The parquet file built from the columns' buffers holds pyarrow's own table of the row
    dicts (pyarrow.Table.from_pydict), and the same bytes written twice."""
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    ev, designs, X, info = evaluation
    block = concat([rows.from_evaluation(ev, designs, X, info)])
    cols = rows.columns(block, info)
    types = {"int": pa.int64(), "bool": pa.bool_(), "float": pa.float64(), "str": pa.string()}
    schema = pa.schema([(c, types[rows.kind(c)]) for c in cols])
    want = pa.Table.from_pydict({c: [r.get(c) for r in block.rows()] for c in cols},
                                schema=schema)
    rows.write(tmp_path / "a.parquet", block, cols)
    rows.write(tmp_path / "b.parquet", block, cols)
    assert pq.read_table(tmp_path / "a.parquet").equals(want)
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()
    assert rows.read(tmp_path / "a.parquet") == block.rows()


# --- the statistics -------------------------------------------------------------------------
def test_the_statistics_on_the_columns_are_those_of_the_row_dicts(evaluation):
    """Failure probabilities, the deciding check, the least margin and the sensitivities from
    the Block's arrays equal those from the columns stats.columns rebuilds out of the rows."""
    from cvtsize.study import stats

    ev, designs, X, info = evaluation
    block = concat([rows.from_evaluation(ev, designs, X, info)])
    fast, slow = dict(block.cols), stats.columns(block.rows())
    checks = rows.check_columns(rows.columns(block, info))
    study = SimpleNamespace(method="lhs", seed=1, vary=[SimpleNamespace(name=n, unit=u)
                                                        for n, u in info.inputs])
    assert stats.failure_probability(fast, checks) == stats.failure_probability(slow, checks)
    (who_f, least_f), (who_s, least_s) = stats.deciding(fast, checks), stats.deciding(slow, checks)
    assert who_f.tolist() == who_s.tolist() and any(who_f)
    assert np.array_equal(least_f, least_s, equal_nan=True)
    sens = stats.sensitivity(fast, checks, study)
    assert sens == stats.sensitivity(slow, checks, study) and sens["by_check"]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-3, 3) | st.floats(-1e3, 1e3, allow_nan=False), min_size=3,
                max_size=40), st.randoms(use_true_random=False))
def test_ranks_and_spearman_are_scipy_s(xs, rnd):
    from scipy.stats import rankdata, spearmanr

    from cvtsize.study.stats import ranks, spearman

    x = np.array(xs, dtype=float)
    assert np.allclose(ranks(x), rankdata(x, method="average"), rtol=0, atol=1e-12)
    y = np.array([rnd.choice([-1.0, 0.0, 2.5]) + 0.1 * v for v in xs])
    rho = spearman(x, y)
    if rho is None:
        assert np.ptp(x) == 0 or np.ptp(y) == 0
    else:
        assert rho == pytest.approx(spearmanr(x, y).statistic, abs=1e-12)


# --- the per-design fallback ------------------------------------------------------------------
def test_a_path_the_batch_refuses_runs_design_by_design(monkeypatch):
    """A static study over a control rule's value (BatchError in the batch engine) falls back
    to the per-design evaluator: its rows are that evaluator's."""
    from conftest import SPEC

    from cvtsize.spec import load_spec
    from cvtsize.study import engine

    base = load_spec(SPEC)
    X = np.array([[1e-3], [2e-3]])
    got = engine.evaluate_chunk(base, [("control.valve[0].delay",)], X)
    monkeypatch.setattr(engine, "_batch", lambda: None)
    want = engine.evaluate_chunk(base, [("control.valve[0].delay",)], X)
    info = rows.Info("h", (("delay", "-"),))
    assert got.ok().all()
    assert rows.from_evaluation(got, [0, 1], X, info).rows() == \
        rows.from_evaluation(want, [0, 1], X, info).rows()


def test_the_rows_do_not_depend_on_the_workers(tmp_path, monkeypatch):
    """The batch engine's chunks are the same whatever the workers (a refused design's loader
    message is asked within a budget per chunk): chunks of 5 designs, a budget of one message,
    24 designs of which some are refused — the same CSV bytes on 1 worker and on 3 (their
    chunks run here, the last first: the order a pool may finish them in)."""
    from studyfiles import study_file

    from cvtsize.study import engine, runner
    from cvtsize.study.load import load_study
    from cvtsize.study.sweep import Options, sweep

    monkeypatch.setattr(runner, "CHUNK_BATCH", 5)
    monkeypatch.setattr(engine, "INVALID_MESSAGES", 1)
    monkeypatch.setattr(runner, "_pool", lambda chunks, workers, done: [
        done(runner.run_chunk(t)) for t in reversed(chunks)])
    base_spec(tmp_path)
    study = load_study(study_file(tmp_path, """
        method: grid
        vary:
          load.power: {values: [20 kW, 30 kW, 40 kW, 45 kW]}
          variator.radius_min: {range: [27 mm, 90 mm], n: 6}
        """))
    texts = []
    for workers in (1, 3):
        sweep(study, Options(output=tmp_path / f"w{workers}.csv", workers=workers))
        texts.append((tmp_path / f"w{workers}.csv").read_text())
    assert texts[0] == texts[1]
    assert "breaks a spec rule here" in texts[0] and "must be below radius_max" in texts[0]


def test_the_readme_s_sweep_claims():
    """README: the journal's name, and in Performance the chunks of tests/benchmarks/sweep.py
    (of CHUNK_BATCH designs, whatever the workers; so many for its default 1e5 designs)."""
    import re

    from conftest import ROOT

    from cvtsize.study import runner
    from cvtsize.study.sweep import journal_path

    text = (ROOT / "README.md").read_text()
    assert f"written as they come to `{journal_path('rows.parquet').name}`" in text
    perf = text[text.index("## Performance"):text.index("## Development")].replace("\n", " ")
    para = perf[perf.index("tests/benchmarks/sweep.py"):]
    size = int(re.search(r"\(chunks of ([\d ]+) designs", para).group(1).replace(" ", ""))
    designs = float(re.search(r"of N designs \(default ([\de.]+)\)", para).group(1))
    chunks = int(re.search(r"1e5 designs: (\d+) chunks", para).group(1))
    bench = (ROOT / "tests" / "benchmarks" / "sweep.py").read_text()
    assert f"default={int(designs):_}" in bench and '"--max-rows", "20"' in bench
    assert "--max-rows 20" in para
    for workers in (1, 2, 8):
        assert runner.chunk_size("static", int(designs), workers) == size
    assert math.ceil(designs / size) == chunks
