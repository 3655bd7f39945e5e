"""`cvtsize diff` (issue 24, item 10; issue 22, item 6): each finding read off the output.

* the text output opens with the one-line summary the markdown has;
* no row twice: an array's max is not listed beside its record's own ``<name>_max``;
* ``--compact`` ranks by the checked margin (how close a check is to flipping), read back
  from the printed value and limit;
* specs of different layouts: the diff says so and stays short;
* a saved JSON document as OLD (a golden, tests/test_golden.py): bad documents are exit 2.
"""
from __future__ import annotations

import json
import re

import pytest

from conftest import ROOT, SPEC, md_table
from cvtsize.cli import app

TRUCK = ROOT / "specs" / "scvt-truck.yaml"
GAINS = ROOT / "specs" / "cs-pto-thesis-gains.yaml"


@pytest.fixture(scope="module")
def idle(tmp_path_factory):
    """The reference spec with idle at 600 rpm: inputs, checks and results move, none flips."""
    p = tmp_path_factory.mktemp("diff") / "idle.yaml"
    text = SPEC.read_text()
    assert "    idle: 550 rpm" in text
    p.write_text(text.replace("    idle: 550 rpm", "    idle: 600 rpm", 1))
    return p


@pytest.fixture(scope="module")
def idle_markdown(idle):
    from conftest import CliRunner

    r = CliRunner().invoke(app, ["diff", str(SPEC), str(idle), "-f", "markdown"])
    assert r.exit_code == 0, r.output
    return r.stdout


def _sections(md: str) -> dict[str, str]:
    """{table title: its markdown} of a diff."""
    parts = re.split(r"^### ", md, flags=re.M)
    return {p.splitlines()[0]: "### " + p for p in parts[1:]}


def _count(title_prefix: str, md: str) -> int:
    for title in _sections(md):
        if title.startswith(title_prefix):
            return len(md_table(md, title))
    return 0


def test_the_text_output_has_the_markdowns_summary_line(runner, idle, idle_markdown):
    text = runner.invoke(app, ["diff", str(SPEC), str(idle)], env={"COLUMNS": "200"}).stdout
    lines = text.splitlines()
    summary = next(ln for ln in idle_markdown.splitlines() if "checks flipped" in ln)
    assert lines[1] == summary          # right under the title line, word for word
    flipped, new_fail, moved, inputs, results = map(int, re.findall(r"\d+", summary))
    assert (flipped, new_fail) == (0, 0)
    assert inputs == 1 == _count("Inputs changed", idle_markdown)
    assert results == _count("Results moved", idle_markdown) > 0
    assert moved == _count("Checks moved", idle_markdown) > 0


def test_no_result_is_listed_twice(idle_markdown):
    """`hydraulics.cases[rated].power (max)` was the same number as `…power_max`, one row each."""
    keys = [row["result"] for row in md_table(idle_markdown, "Results moved")]
    assert len(keys) == len(set(keys))
    assert "hydraulics.cases[rated].power_max" in keys
    for key in keys:
        m = re.fullmatch(r"(.+) \((min|max)\)", key)
        if m:
            assert f"{m[1]}_{m[2]}" not in keys, key


def _margin(value: str, limit: str) -> float:
    v, lim = float(value), float(limit)
    return abs(v - lim) / abs(lim)


def test_compact_ranks_by_the_checked_margin(runner, idle):
    """The checks that moved, closest to flipping first — each margin recomputed here from the
    value and limit the table prints — and each stage's results: a check's value first, in the
    order of that check's margin."""
    md = runner.invoke(app, ["diff", str(SPEC), str(idle), "-f", "markdown", "--compact"]).stdout
    title = next(t for t in _sections(md) if t.startswith("Checks moved"))
    rows = md_table(md, title)
    margins = [float(r["margin new"].rstrip(" %")) for r in rows]
    assert margins == sorted(margins, key=abs) and len(rows) >= 3
    for r in rows:
        assert float(r["margin new"].rstrip(" %")) == pytest.approx(
            100 * _margin(r["new value"], r["new limit"]), rel=2e-2)
    # hydraulics.axial_speed (13.6 %) is closer to flipping than the line pressure (30 %)
    ids = [r["check"] for r in rows]
    assert ids.index("hydraulics.axial_speed") < ids.index("hydraulics.line_pressure")
    stage = md_table(md, next(t for t in _sections(md) if t.startswith("hydraulics:")))
    shown = [r["check margin"] for r in stage]
    checked = [abs(float(m.rstrip(" %"))) for m in shown if m != "–"]
    assert checked and checked == sorted(checked)
    assert shown[:len(checked)] == [m for m in shown if m != "–"]   # checked ones first


def test_a_diff_across_layouts_says_so_and_stays_short(runner):
    r = runner.invoke(app, ["diff", str(SPEC), str(TRUCK), "-f", "markdown"])
    md = r.stdout
    assert r.exit_code == 0
    assert "The layouts differ (pto → scvt)" in md.splitlines()[2]
    assert len(md.splitlines()) < 60, len(md.splitlines())
    assert "### Inputs changed" not in md
    one_side = {row["stage"]: (int(row["old"]), int(row["new"]))
                for row in md_table(md, "Checks on one side only (another layout)")}
    docs = [json.loads(runner.invoke(app, ["check", str(p), "-f", "json"]).stdout)
            for p in (SPEC, TRUCK)]
    ids = [{c["id"]: c["stage"] for c in d["checks"]} for d in docs]
    for stage, (n_old, n_new) in one_side.items():
        assert n_old == sum(s == stage and i not in ids[1] for i, s in ids[0].items())
        assert n_new == sum(s == stage and i not in ids[0] for i, s in ids[1].items())
    text = runner.invoke(app, ["diff", str(SPEC), str(TRUCK)], env={"COLUMNS": "100"}).stdout
    assert "The layouts differ" in text and len(text.splitlines()) < 60


def test_a_saved_document_is_compared_on_what_it_holds(runner, tmp_path):
    """OLD as `check -f json` output: the same spec is no change; a document without the
    clamping stage still compares every other result and every check; a result it holds that
    the run lacks is a change."""
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    full = tmp_path / "full.json"
    full.write_text(json.dumps(doc))
    r = runner.invoke(app, ["diff", str(full), str(SPEC), "--fail-on", "any-change"])
    assert r.exit_code == 0 and r.stdout == "" and "no changes" in r.stderr
    del doc["results"]["clamping"]
    doc["results"]["kinematics"]["no_such_result"] = 1.0
    doc["checks"][1]["value"] *= 1.01
    part = tmp_path / "part.json"
    part.write_text(json.dumps(doc))
    r = runner.invoke(app, ["diff", str(part), str(SPEC), "-f", "markdown", "--fail-on",
                            "any-change"])
    assert r.exit_code == 1
    rows = md_table(r.stdout, "Results moved (1)")
    assert rows[0]["result"] == "kinematics.no_such_result" and rows[0]["new"] == "–"
    moved = md_table(r.stdout, "Checks moved (1), the closest to flipping first")
    assert moved[0]["check"] == doc["checks"][1]["id"]


@pytest.mark.parametrize("content, message", [
    ("{not json", ":1: <document>: not JSON"),
    ('{"runs": [{"checks": []}, {"checks": []}]}', "holds 2 runs"),
    ('[1, 2]', "not a cvtsize document"),
    ('{"checks": [{"status": "pass"}]}', "not a cvtsize document"),
])
def test_a_bad_document_is_exit_2_with_where(runner, tmp_path, content, message):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    r = runner.invoke(app, ["diff", str(bad), str(SPEC)])
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.output
    assert r.stderr.startswith(str(bad))
    r = runner.invoke(app, ["diff", str(tmp_path / "missing.json"), str(SPEC)])
    assert r.exit_code == 2 and "file not found" in r.stderr


def test_every_moved_result_has_its_unit_against_a_saved_document(runner, tmp_path):
    """A saved document's keys name a unit by their suffix only when it is not plain SI
    (``_rpm``, ``_bar``, …): against a spec, the unit column carries what the spec's result
    fields declare — a time in s, a controller gain in the unit its loop names (the inner
    loop's valve command per newton of clamping force, the outer loop's newton per rad/s of
    speed error), a ratio as dimensionless — the same for spec against spec."""
    saved = tmp_path / "old.json"
    saved.write_text(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    moved = {}
    for old in (saved, SPEC):
        r = runner.invoke(app, ["diff", str(old), str(GAINS), "-f", "markdown"])
        assert r.exit_code == 0, r.output
        rows = moved[old] = {row["result"]: row for row in md_table(r.stdout, "Results moved")}
        assert rows and all(row["unit"] for row in rows.values()), \
            [k for k, row in rows.items() if not row["unit"]]
        assert rows["control.inner.gain"]["unit"] == "1/N"
        assert rows["control.outer.gain"]["unit"] == "N/(rad/s)"
        assert rows["plausibility.compared"]["unit"] == "-"
    doc = moved[saved]                       # keyed as in the JSON: plain SI has no suffix
    assert doc["control.inner.integral_time"]["unit"] == "s"
    assert doc["control.outer.intervals (max)"]["unit"] == "N/(rad/s)"   # absent in NEW
