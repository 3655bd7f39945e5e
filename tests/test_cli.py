"""The CLI through click's CliRunner (tests/conftest.py): exit codes, bad input, determinism, reports."""
import hashlib
import json

import pytest

from conftest import ERROR_LINE, REFERENCE, SPEC
from cvtsize.cli import app


def _errors(result):
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert lines, "no error printed"
    assert "Traceback" not in result.stderr + result.stdout
    for ln in lines:
        assert ERROR_LINE.match(ln), ln
    return [ERROR_LINE.match(ln).groupdict() for ln in lines]


def test_reference_spec_passes_and_the_summary_says_so(runner):
    """Summary first: the verdict and the counts of the JSON, every warning family at its
    spec line; -v adds every table of every stage (their titles from the results
    themselves) and every check."""
    r = runner.invoke(app, ["check", str(SPEC)])
    assert r.exit_code == 0, r.output
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    lines = r.stdout.splitlines()
    assert lines[0].startswith("PASSED")
    warns = [c for c in doc["checks"] if c["status"] == "warn"]
    counts = next(ln for ln in lines if " checks: " in ln)
    assert f"{len(doc['checks'])} checks: 0 failed, {len(warns)} warnings, 0 waived" in counts
    for c in warns:
        family = ".".join(c["id"].split(".")[:2])
        assert any(family in ln and ln.strip().startswith("!") for ln in lines), family
    assert len(lines) < 40
    from cvtsize.pipeline import run
    from cvtsize.report import presenters
    from cvtsize.spec import load_spec

    verbose = runner.invoke(app, ["check", str(SPEC), "-v"]).stdout
    words = " ".join(verbose.split())        # a title wraps at the width, between words
    for stage in run(load_spec(SPEC)).stages:
        for t in presenters.tables(stage.result):
            assert " ".join(t.title.split()) in words, t.title
    for c in doc["checks"]:
        assert c["id"] in verbose
    assert "[rpm]" in verbose and "[kN]" in verbose and "[bar]" in verbose


def test_json_carries_the_numbers(runner):
    r = runner.invoke(app, ["check", str(SPEC), "--format", "json"])
    assert r.exit_code == 0
    doc = json.loads(r.stdout)
    assert set(doc) >= {"spec", "passed", "checks", "results"} and doc["passed"] is True
    kin = doc["results"]["kinematics"]
    assert kin["initial_belt_ratio"] == 2.4 and kin["final_belt_ratio"] == 1.22
    idle = kin["bands"][0]
    assert idle["band"] == "idle" and idle["primary_speed_rpm"] == pytest.approx(1320)
    rated = doc["results"]["clamping"]["cases"][0]["arrangements"][0]
    assert "pressure_primary_bar" in rated and "force_primary_kn" in rated


def test_strict_fails_on_model_warnings(runner):
    r = runner.invoke(app, ["check", str(SPEC), "--strict", "--format", "json"])
    assert r.exit_code == 1
    assert json.loads(r.stdout)["passed"] is False


def test_failed_design_check_exits_1_and_names_it(runner, variant):
    spec = variant("max_pressure: 60 bar", "max_pressure: 30 bar")
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 1
    assert "FAILED" in r.stdout and "clamping.pressure.rated.up" in r.stdout


def test_coverage_shortfall_exits_1(runner, variant):
    spec = variant("radius_min: 27.7 mm", "radius_min: 32 mm", "ratio: auto ", "ratio: 2.4 ",
                   "ratio: auto ", "ratio: 1.22 ")
    r = runner.invoke(app, ["check", str(spec), "--format", "json"])
    assert r.exit_code == 1
    failed = {c["id"] for c in json.loads(r.stdout)["checks"] if not c["passed"]}
    assert "kinematics.ud_covers" in failed


BAD = [
    # (description, replacements, expected dotted path, message fragment, expected line)
    ("unknown key", ("    idle: 550 rpm", "    idle: 550 rpm\n    idel: 560 rpm"),
     "engine.speeds.idel", "unknown key 'idel' (did you mean 'idle'?)", 15),
    ("wrong type", ("traction_coefficient: 0.09", "traction_coefficient: [0.09]"),
     "variator.traction_coefficient", "expected a number", None),
    ("wrong dimension", ("max_pressure: 60 bar", "max_pressure: 60 rpm"),
     "actuation.max_pressure", "needs [length]^-1", None),
    ("NaN", ("c_s: 0.3 ", "c_s: .nan "), "clamping.c_s", "finite", None),
    ("infinity", ("tau_max: 120 N*m", "tau_max: .inf"), "clamping.tau_max", "finite", None),
    ("non-positive", ("traction_coefficient: 0.09", "traction_coefficient: 0"),
     "variator.traction_coefficient", "must be greater than 0", None),
    ("idle above over-speed", ("idle: 550 rpm", "idle: 2600 rpm"),
     "engine.speeds.idle", "must be below", 14),
    ("UD above OD", ("radius_min: 27.7 mm", "radius_min: 70 mm"),
     "variator.radius_min", "must be below radius_max", None),
    ("radii no belt allows", ("radius_max: 67.6 mm", "radius_max: 67.6 mm\n  belt_length: 900 mm"),
     "variator.belt_length", "no running radii", None),
    ("belt cannot wrap", ("centre_distance: 140 mm", "centre_distance: 35 mm"),
     "variator.centre_distance", "cannot wrap", None),
    ("missing key", ("  c_s: 0.3 ", "  # c_s removed "), "clamping.c_s", "required key is missing", None),
    ("bad literal", ("kappa_model: fit", "kappa_model: magic"), "clamping.kappa_model",
     "'fit', 'cft' or 'table'", None),
    ("python tag", ("name: CS-PTO (thesis ch. 2)", "name: !!python/object/apply:os.system ['true']"),
     "name", "tag not allowed", 8),
    ("duplicate key", ("  c_s: 0.3 ", "  c_s: 0.3\n  c_s: 0.4 "), "clamping.c_s", "duplicate key", None),
    ("load case without shaft", ("    shaft: secondary", "    # shaft removed"),
     "load_cases[2].torque", "needs 'shaft'", None),
]


@pytest.mark.parametrize("desc,pairs,path,fragment,line", BAD, ids=[b[0] for b in BAD])
def test_bad_input_exits_2_with_file_line_path(runner, variant, desc, pairs, path, fragment, line):
    spec = variant(*pairs)
    before = hashlib.sha256(spec.read_bytes()).hexdigest()
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2, (desc, r.output)
    errs = _errors(r)
    hit = [e for e in errs if e["path"] == path]
    assert hit, (desc, errs)
    assert fragment in hit[0]["msg"], (desc, hit[0])
    assert hit[0]["file"] == str(spec)
    if line is not None:
        assert int(hit[0]["line"]) == line
    lines = spec.read_text().splitlines()
    assert 1 <= int(hit[0]["line"]) <= len(lines)
    assert hashlib.sha256(spec.read_bytes()).hexdigest() == before   # never written


@pytest.mark.parametrize("text,fragment", [
    ("engine: [\n", "YAML"), ("", "empty"), ("# just a comment\n", "empty"),
    ("- a\n- b\n", "must be a mapping"),
])
def test_broken_documents_exit_2(runner, tmp_path, text, fragment):
    p = tmp_path / "broken.yaml"
    p.write_text(text)
    r = runner.invoke(app, ["check", str(p)])
    assert r.exit_code == 2
    assert fragment in _errors(r)[0]["msg"]


def test_missing_file_and_usage_errors_exit_2(runner, tmp_path):
    r = runner.invoke(app, ["check", str(tmp_path / "nope.yaml")])
    assert r.exit_code == 2 and "file not found" in r.stderr
    assert runner.invoke(app, ["check", str(SPEC), "--format", "xml"]).exit_code == 2
    assert runner.invoke(app, ["frobnicate"]).exit_code == 2


def test_hz_is_read_as_revolutions(runner, variant):
    """load.speed '50 Hz' is 3000 rpm: the design is the reference design."""
    r = runner.invoke(app, ["check", str(variant("speed: 3000 rpm", "speed: 50 Hz")),
                            "--format", "json"])
    assert r.exit_code == 0
    assert json.loads(r.stdout)["results"]["kinematics"]["load_speed_rpm"] == pytest.approx(3000)


def test_internal_error_exits_3(runner, monkeypatch):
    import cvtsize.pipeline as pl

    def boom(loaded):
        raise RuntimeError("kaput")

    monkeypatch.setattr(pl, "run", boom)
    r = runner.invoke(app, ["check", str(SPEC)])
    assert r.exit_code == 3 and "internal error" in r.stderr and "Traceback" not in r.stderr


def test_json_and_markdown_are_byte_identical(runner, tmp_path, reference_report):
    """The reference spec (with its drive cycle): the report, its figures and its data files
    twice; the JSON of the spec without the cycle twice (tests/test_golden.py runs every
    bundled spec's JSON and markdown twice).  Each a run of its own (shared_runs.fresh)."""
    from shared_runs import fresh

    with fresh():
        outs = [runner.invoke(app, ["check", str(SPEC), "--format", "json"]).stdout
                for _ in range(2)]
        a, b = reference_report, tmp_path / "b" / "report.md"
        assert runner.invoke(app, ["report", str(REFERENCE), "-o", str(b)]).exit_code == 0
    assert outs[0] == outs[1]
    assert a.read_bytes() == b.read_bytes()
    images = sorted(p.name for p in (a.parent / "report_files").iterdir())
    assert images and images == sorted(p.name for p in (b.parent / "report_files").iterdir())
    for name in images:   # the figures are byte-stable too (no timestamp in the PNG)
        assert (a.parent / "report_files" / name).read_bytes() == \
            (b.parent / "report_files" / name).read_bytes()


def test_report_has_every_stage(runner, tmp_path):
    """Every stage's tables are in the report and carry the run's numbers (checked against the
    JSON of the same spec, cell by cell)."""
    from conftest import md_table

    out = tmp_path / "report.md"
    r = runner.invoke(app, ["report", str(SPEC), "-o", str(out), "--no-plots"])
    assert r.exit_code == 0
    md = out.read_text()
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    kin, clamp = doc["results"]["kinematics"], doc["results"]["clamping"]
    speed = {row["band"]: row for row in md_table(md, "Speed map")}
    for band in kin["bands"]:
        assert speed[band["band"]]["primary speed [rpm]"] == f"{band['primary_speed_rpm']:.0f}"
        assert speed[band["band"]]["ratio needed [-]"] == f"{band['ratio_needed']:.3f}"
    up = clamp["cases"][0]["arrangements"][0]
    table = md_table(md, "rated — up-shift")
    least = next(row for row in table if row["point"] == "least s_f")
    assert min(float(least["s_f,p [-]"]), float(least["s_f,s [-]"])) == pytest.approx(up["safety_min"], abs=0.005)
    hyd = md_table(md, "Shift-speed demand")
    cruise = next(row for row in hyd if row["point"] == "cruise")
    i = doc["results"]["hydraulics"]["band_labels"].index("cruise")
    assert float(cruise["Q shift [L/min]"]) == pytest.approx(doc["results"]["hydraulics"]["shift_flow_l_min"][i], abs=0.005)
    for title in ("Variator geometry", "Control design summary", "Speed loop per operating point",
                  "Line pressure needs"):
        assert md_table(md, title), title
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_bad_spec_leaves_no_report(runner, variant, tmp_path):
    out = tmp_path / "report.md"
    r = runner.invoke(app, ["report", str(variant("c_s: 0.3 ", "c_s: oops ")), "-o", str(out)])
    assert r.exit_code == 2 and not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["variant.yaml"]


def test_user_template_is_sandboxed(runner, tmp_path):
    good = tmp_path / "mine.j2"
    good.write_text("{{ run.spec_name }}: {{ summary.n_checks }} checks\n")
    r = runner.invoke(app, ["report", str(SPEC), "--template", str(good)])
    assert r.exit_code == 0 and r.stdout.startswith("CS-PTO (thesis ch. 2): ")
    evil = tmp_path / "evil.j2"
    evil.write_text("{{ run.__class__.__init__.__globals__ }}\n")
    out = tmp_path / "evil.md"
    r = runner.invoke(app, ["report", str(SPEC), "--template", str(evil), "-o", str(out)])
    assert r.exit_code == 2 and "template" in r.stderr and not out.exists()


def test_cft_model_runs_and_reports_missing_equilibria(runner, variant):
    """CFT by name: with the floor it sizes; without it the down-shift secondary has no κ
    equilibrium near OD (it would slip first) and the check says where; JSON stays valid."""
    ok = runner.invoke(app, ["check", str(variant("kappa_model: fit ", "kappa_model: cft ")),
                             "--format", "json"])
    assert ok.exit_code == 0, ok.output
    assert json.loads(ok.stdout)["results"]["clamping"]["kappa_model"] == "cft"
    bad = runner.invoke(app, ["check", str(variant("kappa_model: fit ", "kappa_model: cft ",
                                                   "speed_side_floor: true", "speed_side_floor: false")),
                              "--format", "json"])
    assert bad.exit_code == 1
    failed = {c["id"]: c for c in json.loads(bad.stdout)["checks"] if not c["passed"]}
    assert "clamping.kappa_solved.rated.down" in failed
    assert "no equilibrium" in failed["clamping.kappa_solved.rated.down"]["message"]
    assert "clamping.safety.rated.down" in failed
