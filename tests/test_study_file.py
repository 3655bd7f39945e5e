"""Bad study files (issue 21 item 6): `study.yaml:line: dotted.path: message`, exit 2, no
traceback, nothing written — each case at the line of the key that is wrong."""
from __future__ import annotations

import pytest

from conftest import ERROR_LINE
from studyfiles import base_spec, line_of, study_file

from cvtsize.cli import app


@pytest.fixture
def folder(tmp_path):
    base_spec(tmp_path)
    return tmp_path


def _errors(runner, study, command="sweep", *args):
    out = study.parent / "out.csv"
    r = runner.invoke(app, [command, str(study), "-o", str(out), *args] if command == "sweep"
                      else [command, str(study), *args])
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert "Traceback" not in r.stdout + r.stderr
    assert not out.exists()
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    found = [ERROR_LINE.match(ln) for ln in lines]
    assert all(found), lines
    return found


CASES = [
    # (vary or other body, the fragment on the line the error names, path, words of the message)
    ("vary:\n  variator.traction_coefficent: {values: [0.09]}\n", "traction_coefficent",
     "vary.variator.traction_coefficent", "did you mean 'variator.traction_coefficient'"),
    ("vary:\n  variator.type: {values: [1]}\n", "variator.type", "vary.variator.type",
     "not numeric"),
    ("vary:\n  load_cases[7].power: {values: [10 kW]}\n", "load_cases[7]",
     "vary.load_cases[7].power", "has 3 items"),
    ("vary:\n  variator.traction_coefficient: {range: [0.05, 1.2]}\n", "traction_coefficient",
     "vary.variator.traction_coefficient.range[1]", "must be below 1"),
    ("vary:\n  load.power: {values: [20 kW, 3 bar]}\n", "load.power", "vary.load.power.values[1]",
     "a power needs"),
    ("vary:\n  load.power: {uniform: [40 kW, 30 kW]}\n", "load.power", "vary.load.power.uniform",
     "lo must be below hi"),
    ("method: montecarlo\nsamples: 10\nvary:\n  clamping.c_s:\n    normal: {mean: 0.3, sd: 0}\n",
     "sd: 0", "vary.clamping.c_s.normal.sd", "must be positive"),
    ("method: montecarlo\nsamples: 10\nvary:\n  clamping.c_s:\n    normal: {mean: 0.3, sd: 0.1}\n",
     "normal:", "vary.clamping.c_s.normal", "mean − 5 sd reaches"),
    ("vary:\n  clamping.c_s:\n    triangular: {lo: 0.2, mode: 0.5, hi: 0.4}\n", "triangular",
     "vary.clamping.c_s.triangular", "lo ≤ mode ≤ hi"),
    ("method: lhs\nsamples: 2000000\nvary:\n  clamping.c_s: {uniform: [0.2, 0.4]}\n", "samples",
     "samples", "less than or equal to 1000000"),
    ("vary:\n  clamping.c_s: {range: [0.2, 0.4], n: 1000}\n  load.power: {range: [10, 30], n: "
     "1001}\n", "vary:", "vary", "more than a study may run (1000000)"),
    ("method: sobol\nsamples: 100\nvary:\n  clamping.c_s: {uniform: [0.2, 0.4]}\n", "samples",
     "samples", "power of two"),
    ("vary:\n  clamping.c_s: {normal: {mean: 0.3, sd: 0.01}}\n", "clamping.c_s",
     "vary.clamping.c_s.normal", "a grid takes values: or range:"),
    ("method: lhs\nvary:\n  clamping.c_s: {uniform: [0.2, 0.4]}\n", "method", "method",
     "needs samples"),
    ("vary:\n  r:\n    paths: [load.power, actuation.max_pressure]\n    values: [1]\n", "paths",
     "vary.r.paths", "of one kind"),
    ("vary:\n  load.power: {values: [20 kW], uniform: [1, 2]}\n", "load.power", "vary.load.power",
     "exactly one of"),
    ("vary:\n  load.power: {value: [20 kW]}\n", "value:", "vary.load.power.value", "unknown key"),
    ("design:\n  load.power: {}\nminimize: clamping.safety_min\n", "load.power",
     "design.load.power", "bounds: [lo, hi] or catalogue"),
    ("design:\n  load.power: {bounds: [20 kW, 30 kW]}\nminimize: clamping.safety_mni\n",
     "minimize", "minimize", "did you mean 'clamping.safety_min'"),
    ("design:\n  load.power: {bounds: [20 kW, 30 kW]}\nminimize: simulation.actuation_energy_kj\n",
     "minimize", "minimize", "needs stages: all"),
    ("vary:\n  load.power: {values: [20 kW]\n", "values", "<document>", "YAML"),
]


@pytest.mark.parametrize("body, fragment, path, words", CASES,
                         ids=[c[2] + ":" + c[3][:20] for c in CASES])
def test_a_bad_study_file_names_the_line_and_path(runner, folder, body, fragment, path, words):
    study = study_file(folder, body)
    command = "size" if body.startswith("design") else "sweep"
    found = _errors(runner, study, command)
    e = found[0]
    assert e["file"] == str(study)
    assert words in e["msg"], e["msg"]
    if path == "<document>":   # YAML's own error: where its parser saw the problem
        assert int(e["line"]) >= line_of(study, fragment)
        return
    assert e["path"] == path, e.group(0)
    assert int(e["line"]) == line_of(study, fragment), (e.group(0), fragment)


def test_the_base_spec_errors_are_its_own_lines(runner, folder):
    bad = folder / "bad.yaml"
    bad.write_text((folder / "base.yaml").read_text().replace("power: 30 kW", "power: -3 kW"))
    study = study_file(folder, "vary:\n  clamping.c_s: {values: [0.3]}\n", spec="bad.yaml")
    e = _errors(runner, study)[0]
    assert e["file"].endswith("bad.yaml") and e["path"] == "load.power"
    assert int(e["line"]) == line_of(bad, "power: -3 kW")


def test_a_missing_base_spec(runner, folder):
    study = study_file(folder, "vary:\n  clamping.c_s: {values: [0.3]}\n", spec="nope.yaml")
    e = _errors(runner, study)[0]
    assert e["path"] == "spec" and "file not found" in e["msg"] and int(e["line"]) == 1


def test_bad_options_are_usage_errors(runner, folder):
    study = study_file(folder, "vary:\n  clamping.c_s: {values: [0.3]}\n")
    for args, words in ((["-o", str(folder / "x.txt")], ".csv or .parquet"),
                        (["--resume"], "needs -o")):
        r = runner.invoke(app, ["sweep", str(study), *args])
        assert r.exit_code == 2 and words in r.stderr, r.stderr
    r = runner.invoke(app, ["size", str(study)])
    assert r.exit_code == 2 and "needs a design: section" in r.stderr
    r = runner.invoke(app, ["sweep", str(study_file(folder, "seed: 1\n", name="novary.yaml"))])
    assert r.exit_code == 2 and "needs a vary: section" in r.stderr


def test_the_study_schema_is_current_and_the_reference_studies_name_it(runner):
    import json

    from conftest import ROOT

    r = runner.invoke(app, ["schema", "--study"])
    assert r.exit_code == 0
    schema = json.loads(r.stdout)
    committed = json.loads((ROOT / "studies" / "study.schema.json").read_text())
    assert committed == schema, "studies/study.schema.json is stale: cvtsize schema --study -o it"
    assert set(schema["properties"]) >= {"spec", "method", "samples", "seed", "stages", "vary",
                                         "design", "minimize", "margin", "tolerance"}
    for f in sorted((ROOT / "studies").glob("*.yaml")):
        assert f.read_text().startswith("# yaml-language-server: $schema=study.schema.json"), f
