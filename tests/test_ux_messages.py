"""Messages and waivers (issue 24 items 6 and 11): what the command line prints for a mistake,
read from its output — one error per cause, the spec's own words, no cut advice, a reason
said once, no catch-all waiver, a broken spec as a JUnit <error>."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest

from conftest import ERROR_LINE, ROOT, SPEC

from cvtsize.cli import app

GAINS = ROOT / "specs" / "cs-pto-thesis-gains.yaml"
LIBRARY_WORDS = ("Input should", "Value error", "valid dictionary", "instance of",
                 "Assertion failed", "Field required", "Extra inputs")


# --- 6. one error per cause, the root cause itself ---------------------------------------
@pytest.mark.parametrize("old, new, typo, meant", [
    ("    idle: 550 rpm", "    idel: 550 rpm", "engine.speeds.idel", "idle"),
    ("  type: chain", "  typ: chain", "variator.typ", "type"),
])
def test_6_a_mistyped_key_is_one_error_at_the_typo(runner, variant, old, new, typo, meant):
    spec = variant(old, new)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, lines                         # not "required key is missing" too
    m = ERROR_LINE.match(lines[0])
    assert m["path"] == typo and f"did you mean '{meant}'" in m["msg"]
    assert int(m["line"]) == next(i for i, ln in enumerate(spec.read_text().splitlines(), 1)
                                  if ln == new)


@pytest.mark.parametrize("old, new", [
    ("layout: pto", "layout: ptoo"),
    ("  kind: generator", "  kind: 3"),
    ("    ratio: auto ", "    ratio: '' "),
    ("  type: chain", "  type: [chain]"),
    ("  speed_side_floor: true", "  speed_side_floor: sometimes"),
    ("  - name: rated\n    kind: continuous\n    power: rated", "  - 3"),
    ("  tolerance: 5 %", "  tolerance: {a: 1}"),
])
def test_6_errors_speak_the_specs_words_not_the_librarys(runner, variant, old, new):
    spec = variant(old, new)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2, r.output
    for ln in r.stderr.strip().splitlines():
        assert ERROR_LINE.match(ln), ln
        assert not any(w in ln for w in LIBRARY_WORDS), ln
        assert "must be" in ln or "expected" in ln or "unknown" in ln or "give" in ln, ln


@pytest.mark.parametrize("width", ["80", "200"])
def test_6_no_message_ends_in_an_ellipsis_at_any_width(runner, width):
    for spec in (SPEC, GAINS):
        out = runner.invoke(app, ["check", str(spec)], env={"COLUMNS": width}).stdout
        assert not [ln for ln in out.splitlines() if ln.rstrip().endswith("…")]


def test_6_a_waiver_s_reason_is_said_once(runner):
    r = runner.invoke(app, ["check", str(GAINS)], env={"COLUMNS": "100"})
    reason = "keeps the speed loop stable but misses"
    assert " ".join(r.stdout.split()).count(reason) == 1
    doc = json.loads(runner.invoke(app, ["check", str(GAINS), "-f", "json"]).stdout)
    waived = [c["id"] for c in doc["checks"] if c["status"] == "waived"]
    verbose = runner.invoke(app, ["check", str(GAINS), "-v"], env={"COLUMNS": "100"}).stdout
    summary = verbose[:verbose.index("Stages: ")]
    assert " ".join(summary.split()).count(reason) == 1      # -v: once too, in full
    flat = " ".join(summary.split())
    for cid in waived:            # -v names every waived check (by its family's list)
        fam, _, rest = cid.partition(".")[2].partition(".")
        assert cid in flat or rest in flat, cid


def test_6_the_starter_s_waivers_take_a_few_lines(runner, tmp_path):
    spec = tmp_path / "cvtsize.yaml"
    assert runner.invoke(app, ["init", str(spec)]).exit_code == 0
    out = runner.invoke(app, ["check", str(spec)], env={"COLUMNS": "100"}).stdout
    assert " ".join(out.split()).count("κ fit was measured at") == 1
    assert len(out.splitlines()) <= 14                     # 27 lines before, 20 of them reasons


def test_6_a_mistyped_ignore_says_what_was_meant_in_full(runner, variant):
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    r = runner.invoke(app, ["check", str(spec), "--ignore", "clamping.rated_powr"],
                      env={"COLUMNS": "80"})
    assert r.exit_code == 1
    flat = " ".join(r.stdout.split())
    assert "--ignore 'clamping.rated_powr' matches no check" in flat
    assert "did you mean 'clamping.rated_power'" in flat and "correct its pattern" in flat
    assert f"{spec}:1 " not in r.stdout and f"{spec}:1\n" not in r.stdout   # not "line 1"
    doc = json.loads(runner.invoke(app, ["check", str(spec), "--ignore", "clamping.rated_powr",
                                         "-f", "json"]).stdout)
    used = next(c for c in doc["checks"] if c["id"] == "waive.0.used")
    assert used["spec_line"] == 0


# --- 11. waivers name a check or a family; JUnit <error> --------------------------------------
@pytest.mark.parametrize("pattern", ["'*'", "'*.*'", "clamping.*", "'?lamping.rated_power'",
                                     "clamping", "'[cz]lamping.rated_power'"])
def test_11_a_catch_all_waiver_is_a_spec_error_at_its_line(runner, variant, pattern):
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="w.yaml")
    spec.write_text(spec.read_text() + f"\nwaive:\n  - check: {pattern}\n    reason: all\n")
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2, r.output
    m = ERROR_LINE.match(r.stderr.strip().splitlines()[0])
    assert m["path"] == "waive[0].check" and "names no check or family" in m["msg"]
    assert int(m["line"]) == len(spec.read_text().splitlines()) - 1
    r = runner.invoke(app, ["check", str(spec).replace("w.yaml", "w.yaml"), "--ignore",
                            pattern.strip("'")])
    assert r.exit_code == 2 and "--ignore" in r.stderr


def test_11_a_family_pattern_still_waives_its_family(runner, variant):
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="w.yaml")
    r = runner.invoke(app, ["check", str(spec), "--ignore", "clamping.rated_*", "-f", "json"])
    doc = json.loads(r.stdout)
    assert r.exit_code == 0 and any(c["status"] == "waived" for c in doc["checks"])


def test_11_a_broken_spec_is_a_junit_error(runner, variant):
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    root = ET.fromstring(runner.invoke(app, ["check", str(bad), str(SPEC), "-f", "junit"]).stdout)
    assert root.get("errors") == "1"
    suite = next(s for s in root.iter("testsuite") if s.get("name") == f"{bad}::spec")
    assert suite.get("errors") == "1" and suite.get("failures") == "0"
    assert suite.find("testcase/error") is not None and suite.find("testcase/failure") is None


def test_6_the_reference_spec_s_summary_is_one_screen(runner, monkeypatch):
    """README: 25 lines at 80 columns for the bundled reference spec (its 11 waived findings
    by 6 waivers, each reason once), run as the README runs it."""
    monkeypatch.chdir(ROOT)
    out = runner.invoke(app, ["check", "specs/cs-pto.yaml"], env={"COLUMNS": "80"}).stdout
    assert out.startswith("PASSED") and len(out.splitlines()) <= 25
