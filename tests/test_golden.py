"""Goldens (issue 22): each bundled spec and starter against its golden file, through the tool's
own diff, and its outputs byte-stable from run to run.

A golden (tests/golden/<name>.json, written by tests/goldens.py) holds the exit code, every
check (status, value, limit, unit) and the headline results of `cvtsize check SPEC -f json`.
`cvtsize diff GOLDEN NEW --fail-on any-change` fails on any check that flipped, appeared or
disappeared and on any value that moved by more than 1e-6 relative and 1e-9 absolute (float
noise passes). A refactoring keeps these green; a deliberate change of results regenerates
them in its own commit, with the reason, and the reviewer reads the few changed lines:

    python -m pytest tests/test_golden.py --update-goldens

The thesis's published numbers are pinned elsewhere, with their tolerances (tests/
test_published.py lists them); a golden only says that nothing moved unnoticed.
"""
from __future__ import annotations

import json

import pytest
from conftest import CliRunner

import goldens
import shared_runs
from conftest import ROOT
from cvtsize.cli import app

GOLDEN = ROOT / "tests" / "golden"
SPECS = ["cs-pto", "cs-pto-thesis-gains", "scvt-truck"]
STARTERS = ["pto", "scvt"]
NAMES = SPECS + [f"starter-{s}" for s in STARTERS]
MAX_LINES = 400        # a golden a reviewer reads (README "Development")


def _outputs(spec: str) -> tuple[str, str]:
    """One run of ``spec``: its JSON document and markdown report, as `cvtsize check -f json`
    and `-f markdown` write them (the format modules, on one run)."""
    import io

    from cvtsize.pipeline import run
    from cvtsize.report import formats
    from cvtsize.report.document import Document
    from cvtsize.results import Outcome
    from cvtsize.spec import load_spec

    result = run(load_spec(spec))
    outcome = Outcome(spec, result, [], 0 if result.passed(False) else 1)
    doc = Document("check", "outcomes", [outcome], outcome.code)
    texts = []
    for fmt in ("json", "markdown"):
        buf = io.StringIO()
        formats.write(doc, fmt, formats.Options(), buf)
        texts.append(buf.getvalue())
    return texts[0], texts[1]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each spec run twice, from the folder its path in the outputs is relative to:
    name → (cwd, spec, [json, json], [markdown, markdown])."""
    runner, starters = CliRunner(), tmp_path_factory.mktemp("starters")
    out = {}
    with pytest.MonkeyPatch.context() as mp, shared_runs.fresh():   # each run a run of its own
        for name in NAMES:
            cwd, spec = (ROOT, f"specs/{name}.yaml") if name in SPECS else (starters, f"{name}.yaml")
            mp.chdir(cwd)
            if name not in SPECS:
                layout = name.split("-", 1)[1]
                assert runner.invoke(app, ["init", spec, "--layout", layout]).exit_code == 0
            (j0, m0), (j1, m1) = _outputs(spec), _outputs(spec)
            out[name] = (cwd, spec, [j0, j1], [m0, m1])
    return out


@pytest.mark.parametrize("name", NAMES)
def test_json_and_markdown_are_byte_identical_run_to_run(runs, name):
    _, _, js, md = runs[name]
    assert js[0] and md[0]
    assert js[0] == js[1], f"{name}: two runs of the same spec gave different JSON"
    assert md[0] == md[1], f"{name}: two runs of the same spec gave different markdown"


@pytest.mark.parametrize("name", NAMES)
def test_the_spec_matches_its_golden(request, runs, tmp_path, name):
    """`cvtsize diff GOLDEN <this run's JSON> --fail-on any-change`: exit 0, no change."""
    golden = GOLDEN / f"{name}.json"
    doc = json.loads(runs[name][2][0])
    if request.config.getoption("--update-goldens"):
        golden.write_text(goldens.dumps(goldens.reduce(doc)), encoding="utf-8")
    assert golden.is_file(), f"{golden} missing: run with --update-goldens"
    now = tmp_path / f"{name}.json"
    now.write_text(runs[name][2][0], encoding="utf-8")
    r = CliRunner().invoke(app, ["diff", str(golden), str(now), "--fail-on", "any-change",
                                 "-f", "markdown"])
    assert r.exit_code == 0, (f"{name} moved from its golden (a deliberate change: "
                              f"--update-goldens, in its own commit):\n{r.stdout}{r.stderr}")
    assert r.stdout == "" and "no changes" in r.stderr


def test_a_golden_is_what_the_reducer_writes(runs):
    """Goldens are written by tests/goldens.py and nothing else: the file parses, rewrites to
    the same bytes, holds every check of the run and stays small enough to review."""
    for name in NAMES:
        text = (GOLDEN / f"{name}.json").read_text(encoding="utf-8")
        golden = json.loads(text)
        assert goldens.dumps(golden) == text, name
        ids = [c["id"] for c in json.loads(runs[name][2][0])["checks"]]
        assert [c["id"] for c in golden["checks"]] == ids, name
        assert len(text.splitlines()) <= MAX_LINES, (name, len(text.splitlines()))
    assert sorted(p.stem for p in GOLDEN.iterdir()) == sorted(NAMES)   # no stale file


def test_the_golden_diff_runs_a_spec_and_fails_on_a_moved_result(runs, tmp_path, monkeypatch):
    """The route a reviewer types — `cvtsize diff tests/golden/X.json specs/X.yaml` — and that it
    can fail: a starter whose load changed flips nothing but moves results (exit 1 with
    --fail-on any-change, the moved rows named), and a golden whose check status is edited is a
    flipped check."""
    cwd, spec, _, _ = runs["starter-pto"]
    monkeypatch.chdir(cwd)
    golden = GOLDEN / "starter-pto.json"
    r = CliRunner().invoke(app, ["diff", str(golden), spec, "--fail-on", "any-change"])
    assert r.exit_code == 0 and r.stdout == "", r.stdout
    text = (cwd / spec).read_text()
    moved = tmp_path / "moved.yaml"
    assert "  power: 20 kW " in text
    moved.write_text(text.replace("  power: 20 kW ", "  power: 15 kW ", 1))
    r = CliRunner().invoke(app, ["diff", str(golden), str(moved), "--fail-on", "any-change",
                                 "-f", "markdown"])
    assert r.exit_code == 1 and "### Results moved" in r.stdout
    assert "| kinematics." not in r.stdout      # the speeds do not depend on the power
    doc = json.loads(golden.read_text())
    doc["checks"][-1]["status"] = "FAIL" if doc["checks"][-1]["status"] != "FAIL" else "pass"
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    r = CliRunner().invoke(app, ["diff", str(edited), spec, "--fail-on", "any-change",
                                 "-f", "markdown"])
    assert r.exit_code == 1 and "### Checks flipped (1)" in r.stdout
    assert doc["checks"][-1]["id"] in r.stdout


def test_the_reducer_keeps_headlines_and_leaves_arrays_out(runs):
    doc = json.loads(runs["cs-pto"][2][0])
    g = goldens.reduce(doc)
    assert set(g["results"]) == set(doc["results"])
    k = g["results"]["kinematics"]
    assert k["initial_belt_ratio"] == doc["results"]["kinematics"]["initial_belt_ratio"]
    assert [b["band"] for b in k["bands"]] == [b["band"] for b in doc["results"]["kinematics"]["bands"]]
    ctl = g["results"]["control"]
    assert "points" not in ctl and len(doc["results"]["control"]["points"]) > goldens.LIST_MAX
    assert "engine_speed_rpm" not in g["results"]["clamping"]      # an array
    assert all(not isinstance(v, list) or all(isinstance(x, dict) for x in v)
               for stage in g["results"].values() for v in stage.values())


def test_the_readme_describes_the_goldens_as_they_are():
    import re

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(r"its lists of at most (\d+) entries.*?at most (\d+) lines a spec", readme, re.S)
    assert m and (int(m[1]), int(m[2])) == (goldens.LIST_MAX, MAX_LINES)
    for cmd in ("python -m pytest tests/test_golden.py --update-goldens",
                "cvtsize check specs/cs-pto.yaml -f json | python tests/goldens.py > "
                "tests/golden/cs-pto.json"):
        assert cmd in readme
