"""One output layer for every command (issue 23, item 2): one registry of formats, one JSON
envelope.  The judges are the documents themselves and the process's own exit code, never
the renderer's code: every command's JSON carries the envelope's keys, its ``exit_code`` is
the exit code the command returned, its ``errors`` are the lines printed on stderr."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from conftest import ERROR_LINE, REFERENCE, ROOT, SPEC  # noqa: F401

from cvtsize import __version__
from cvtsize.cli import app

ENVELOPE = ("strict", "errors", "exit_code", "command", "version")


def _doc(r, command):
    """The JSON document of a CliRunner result, its envelope checked against the run."""
    doc = json.loads(r.stdout)
    assert set(ENVELOPE) <= set(doc) and tuple(doc)[-2:] == ("command", "version"), list(doc)
    assert doc["command"] == command and doc["version"] == __version__
    assert doc["exit_code"] == r.exit_code
    assert isinstance(doc["strict"], bool)
    stderr = [ln for ln in r.stderr.splitlines() if ERROR_LINE.match(ln)]
    assert len(doc["errors"]) == len(stderr)
    for e, line in zip(doc["errors"], stderr):       # the same errors as stderr's lines
        assert set(e) == {"file", "line", "path", "message"}
        m = ERROR_LINE.match(line)
        assert (e["file"], e["line"], e["path"], e["message"]) == \
            (m["file"], int(m["line"]), m["path"], m["msg"])
    return doc


# --- check ---------------------------------------------------------------------------------
def test_check_json_carries_the_envelope_and_the_exit_code(runner, variant):
    ok = _doc(runner.invoke(app, ["check", str(SPEC), "-f", "json"]), "check")
    assert ok["exit_code"] == 0 and ok["errors"] == [] and ok["passed"] is True
    strict = _doc(runner.invoke(app, ["check", str(SPEC), "-f", "json", "--strict"]), "check")
    assert strict["exit_code"] == 1 and strict["strict"] is True
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    doc = _doc(runner.invoke(app, ["check", str(bad), "-f", "json"]), "check")
    assert doc["exit_code"] == 2 and doc["errors"][0]["path"] == "clamping.c_s"


def test_several_specs_one_envelope_with_every_error(runner, variant):
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    fail = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    doc = _doc(runner.invoke(app, ["check", str(SPEC), str(bad), str(fail), "-f", "json"]),
               "check")
    assert doc["exit_code"] == 2 and [d["exit_code"] for d in doc["runs"]] == [0, 2, 1]
    assert doc["errors"] == doc["runs"][1]["errors"] != []


def test_exit_zero_the_envelope_says_what_the_process_returned(runner, variant):
    fail = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    for specs in ([fail], [SPEC, fail]):
        r = runner.invoke(app, ["check", *map(str, specs), "-f", "json", "--exit-zero"])
        doc = _doc(r, "check")
        assert r.exit_code == 0 == doc["exit_code"]
        runs = doc.get("runs", [doc])
        assert runs[-1]["passed"] is False                # the verdict stays in the run


# --- simulate ------------------------------------------------------------------------------
def _flat_cycle(path):
    t = np.arange(0.0, 5.0 + 1e-9, 0.1)
    path.write_text("time_s,engine_speed_rpm,load_power_kw\n"
                    + "".join(f"{x:.1f},1500,10\n" for x in t))
    return path


def test_simulate_json_carries_the_envelope(runner, tmp_path):
    r = runner.invoke(app, ["simulate", str(SPEC), "--cycle",
                            str(_flat_cycle(tmp_path / "flat.csv")), "-f", "json"])
    doc = _doc(r, "simulate")   # the default envelope runs too: its verdict may fail (exit 1)
    assert doc["exit_code"] in (0, 1) and doc["passed"] is (doc["exit_code"] == 0)
    assert doc["results"]["simulation"]["duration"] == pytest.approx(5.0, abs=0.01)
    assert {c["stage"] for c in doc["checks"]} == {"simulation"}


def test_simulate_a_spec_it_cannot_run_is_a_document_with_its_error(runner):
    r = runner.invoke(app, ["simulate", str(SPEC), "-f", "json"])   # no simulation section
    doc = _doc(r, "simulate")
    assert doc["exit_code"] == 2 and doc["errors"][0]["path"] == "simulation"
    for fmt in ("text", "markdown"):      # the error on stderr, nothing on stdout
        r = runner.invoke(app, ["simulate", str(SPEC), "-f", fmt])
        assert r.exit_code == 2 and r.stdout == "" and "simulation section" in r.stderr


# --- identify ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """An excitation and data from a known FIR system y = 0.5 u[n] + 0.3 u[n-1] (not the tool's)."""
    from conftest import CliRunner

    tmp = tmp_path_factory.mktemp("ident")
    exc = tmp / "exc.csv"
    r = CliRunner().invoke(app, ["excite", "-o", str(exc), "--band", "1", "50", "--periods", "2"])
    assert r.exit_code == 0, r.output
    d = np.genfromtxt(exc, delimiter=",", names=True)
    u = d["u"] - 0.5
    y = 0.5 * u + 0.3 * np.concatenate([[u[-1]], u[:-1]])   # periodic: the last sample wraps
    data = tmp / "data.csv"
    data.write_text("time_s,u,y\n" + "".join(f"{t:.9g},{a + 0.5:.12g},{b:.12g}\n"
                                              for t, a, b in zip(d["time_s"], u, y)))
    return data, tmp / "exc.json"


def test_identify_json_carries_the_envelope(runner, measured):
    data, desc = measured
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc), "--input", "u",
                            "--output", "y", "-f", "json"])
    doc = _doc(r, "identify")
    assert doc["exit_code"] == 0
    res = doc["results"]["identification"]
    pair, f = res["pairs"][0], np.array(res["frequency_hz"])
    h = 10 ** (np.array(pair["magnitude_db"]) / 20)
    true = np.abs(0.5 + 0.3 * np.exp(-2j * np.pi * f / 1000.0))   # the FIR at fs = 1 kHz
    assert np.allclose(h, true, rtol=1e-6)


def test_identify_data_it_cannot_read_is_a_document_with_its_error(runner, measured, tmp_path):
    _, desc = measured
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,u,y\n0,0.5,0\n0.001,oops,0\n")
    r = runner.invoke(app, ["identify", str(bad), "--excitation", str(desc), "--input", "u",
                            "--output", "y", "-f", "json"])
    doc = _doc(r, "identify")
    assert doc["exit_code"] == 2 and doc["errors"] and doc["errors"][0]["file"] == str(bad)


# --- diff ----------------------------------------------------------------------------------
def test_diff_json_carries_the_envelope_and_the_moves(runner, variant):
    new = variant("idle: 550 rpm", "idle: 600 rpm")
    r = runner.invoke(app, ["diff", str(SPEC), str(new), "-f", "json", "--fail-on",
                            "any-change"])
    doc = _doc(r, "diff")
    assert doc["exit_code"] == 1 and (doc["old"], doc["new"]) == (str(SPEC), str(new))
    assert doc["inputs"] == [{"path": "engine.speeds.idle", "old": "550 rpm", "new": "600 rpm"}]
    row = next(m for m in doc["results"] if m["key"] == "kinematics.bands[idle].primary_speed")
    # eq. 2.1 through the belt ratio 2.4: 550 → 1320 rpm, 600 → 1440 rpm
    assert (row["old"], row["new"], row["change"], row["unit"]) == \
        (pytest.approx(1320), pytest.approx(1440), pytest.approx(120), "rpm")
    assert row["change_pct"] == pytest.approx(100 * 120 / 1320)
    assert doc["summary"].startswith(f"{len(doc['checks'])} checks flipped")
    assert f"{len(doc['results'])} results moved" in doc["summary"]


def test_diff_json_of_identical_specs_is_an_empty_document(runner):
    doc = _doc(runner.invoke(app, ["diff", str(SPEC), str(SPEC), "-f", "json"]), "diff")
    assert doc["exit_code"] == 0 and doc["checks"] == doc["inputs"] == doc["results"] == []


# --- the registry --------------------------------------------------------------------------
def test_every_format_declares_what_it_renders():
    from cvtsize.report import formats

    mods = formats.formats()
    assert list(mods) == ["text", "json", "markdown", "junit", "github"]
    for name, mod in mods.items():
        assert mod.NAME == name and isinstance(mod.HELP, str) and mod.HELP
        assert isinstance(mod.SPEC_ERRORS_ON_STDERR, bool)
        assert mod.RENDERS and set(mod.RENDERS) <= {"outcomes", "tables"}
    assert formats.names("tables") == ("text", "json", "markdown")


@pytest.mark.parametrize("args", [["check", str(SPEC)], ["simulate", str(REFERENCE)],
                                  ["diff", str(SPEC), str(SPEC)]])
def test_a_format_a_command_cannot_render_is_a_usage_error(runner, args):
    """check offers every format; simulate and diff the three that draw tables."""
    r = runner.invoke(app, args + ["-f", "xml"])
    assert r.exit_code == 2 and "'xml' is not one of" in r.output
    if args[0] != "check":
        r = runner.invoke(app, args + ["-f", "junit"])
        assert r.exit_code == 2 and "'text', 'json', 'markdown'" in r.output


def test_the_readme_states_the_envelope():
    text = (ROOT / "README.md").read_text()
    block = text[text.index("## JSON output"):]
    keys = re.findall(r'"(\w+)":', block[:block.index("```", block.index("```json") + 7)])
    assert tuple(k for k in keys if k in ENVELOPE) == ENVELOPE


def test_the_json_writes_each_array_of_numbers_on_one_line_and_holds_the_same_document(runner):
    """`check -f json`: every array of numbers is one line (``[a, b, …]``, the lines that
    open an array hold no number alone), and the document is the standard library's own
    reading of the same results: ``json.dumps(document(run), indent=2)`` parsed gives the
    same values (the run's numbers at 10 significant digits, undefined ones null)."""
    from cvtsize.pipeline import run
    from cvtsize.report.jsonout import document
    from cvtsize.spec import load_spec

    r = runner.invoke(app, ["check", str(SPEC), "-f", "json"])
    text = r.stdout
    doc = json.loads(text)
    alone = [ln for ln in text.splitlines() if re.fullmatch(r"\s*(-?[\d.eE+-]+|null),?", ln)]
    assert not alone, alone[:5]             # no number on a line of its own
    ratio = doc["results"]["clamping"]["ratio"]
    assert len(ratio) > 10 and f'"ratio": {json.dumps(ratio)}' in text
    result = run(load_spec(SPEC))
    plain = json.loads(json.dumps(document(result), indent=2))
    for key in ("passed", "checks", "results"):
        assert doc[key] == plain[key], key
    # the numbers themselves, from the run's SI arrays: 10 significant digits in their unit
    clamping = next(s.result for s in result.stages if s.name == "clamping")
    assert ratio == [float("%.10g" % x) for x in clamping.ratio]
    assert doc["results"]["clamping"]["dradius_primary_dratio_mm"] == \
        [float("%.10g" % (x / 1e-3)) for x in clamping.dradius_primary_dratio]


@pytest.mark.parametrize("spec", ["cs-pto-thesis-gains", "scvt-truck", "reference"])
def test_every_table_row_has_one_cell_per_header(reference_run, spec):
    """Every table the presenters build for a run has exactly one cell per header in every
    row (a short row shifts its cells under the wrong headers: an excluded operating point's
    reason used to land under "stable"), and one highlight flag per row where it has any.
    The reference spec (without its drive cycle) has excluded down-shift points."""
    from cvtsize.pipeline import run
    from cvtsize.report import presenters
    from cvtsize.spec import load_spec

    result = (reference_run if spec == "reference"      # the others simulate nothing
              else run(load_spec(ROOT / "specs" / f"{spec}.yaml")))
    checked = 0
    for stage in result.stages:
        for t in presenters.tables(stage.result):
            bad = [r for r in t.rows if len(r) != len(t.headers)]
            assert not bad, f"{t.title}: {len(t.headers)} headers, rows of {len(bad[0])} cells"
            assert not t.highlight or len(t.highlight) == len(t.rows), t.title
            checked += 1
    assert checked >= 5
    if spec == "reference":
        ctl = next(s.result for s in result.stages if s.name == "control")
        assert any(not p.valid for p in ctl.points), "no excluded point left to show"
