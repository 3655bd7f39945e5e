"""The reference studies (studies/) run as CI runs them — each once — and the study
commands' output through the one output layer: the JSON envelope, --max-rows, markdown with
the figures it drew, the rows' columns."""
from __future__ import annotations

import json

import pytest

from conftest import ROOT

from cvtsize.cli import app

STUDIES = ROOT / "studies"


def _json(runner, *args):
    r = runner.invoke(app, [*map(str, args), "-f", "json"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["command"] == args[0] and doc["errors"] == [] and doc["exit_code"] == 0
    return doc


def _all_ran(doc):
    c = doc["counts"]
    assert c["designs"] == c["ran"] == c["passed"] + c["failed"] and c["errors"] == 0


def test_every_reference_study_is_tested_here():
    names = {p.stem for p in STUDIES.glob("*.yaml")}
    assert names == {"load-power", "pressure-map", "tolerances", "size-pistons"}


def test_load_power_holds_the_exact_probability_in_its_interval(runner):
    """studies/load-power.yaml: Monte Carlo on U(25, 45) kW against the rated 40 kW: p = 0.25;
    --max-rows cuts the designs listed, never the summary."""
    doc = _json(runner, "sweep", STUDIES / "load-power.yaml", "--max-rows", "3")
    _all_ran(doc)
    rec = doc["failure_probability"]["by_check"]["clamping.rated_power"]
    assert rec["ci95"][0] <= 0.25 <= rec["ci95"][1] and rec["n"] == 16
    assert len(doc["designs"]) == 3 and doc["counts"]["shown"] == 3
    assert doc["counts"]["designs"] == 16
    for d in doc["designs"]:
        assert set(d) >= {"design", "inputs", "passed", "failed_checks"}


def test_tolerances_rank_the_inputs_of_every_failing_check(runner):
    doc = _json(runner, "sweep", STUDIES / "tolerances.yaml")
    _all_ran(doc)
    sens = doc["sensitivity"]
    assert sens["method"] == "spearman"
    failing = [k for k, v in doc["failure_probability"]["by_check"].items()
               if v["failed"] and v["severity"] == "error"]
    assert failing
    for k in failing:
        rhos = [abs(r["rho"]) for r in sens["by_check"][k]]
        assert rhos == sorted(rhos, reverse=True)


def test_the_pressure_map_draws_its_figures_and_writes_its_rows(runner, tmp_path):
    figs, out = tmp_path / "figs", tmp_path / "rows.csv"
    r = runner.invoke(app, ["sweep", str(STUDIES / "pressure-map.yaml"), "-f", "markdown",
                            "--figures", str(figs), "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    for stem in ("study_map", "study_probability", "study_tornado", "study_pareto"):
        assert (figs / f"{stem}.png").is_file()
        assert f"]({figs / stem}.png)" in r.stdout
    assert "### Failure probability" in r.stdout
    assert "### Pareto front of the passing designs" in r.stdout
    head = out.read_text().splitlines()[0].split(",")
    assert head[:7] == ["design", "study", "status", "passed", "failed_checks", "path", "message"]
    assert "input.load.power [kW]" in head and "input.piston_radius [mm]" in head
    assert "check.clamping.rated_power.value [kW]" in head
    assert len(out.read_text().splitlines()) == 1 + 16


def test_size_pistons_finds_a_bound_optimum_that_passes(runner, tmp_path):
    """Judged on its static stages, as the study says; the sized spec is written."""
    doc = _json(runner, "size", STUDIES / "size-pistons.yaml", "-o", tmp_path / "sized.yaml")
    assert doc["optimum"]["binding"] and doc["verified"]["passed"]
    assert 45 < doc["optimum"]["inputs"]["piston_radius"] < 64.2
    assert (tmp_path / "sized.yaml").is_file()


def test_the_readme_states_the_study_limits_the_code_has():
    """README "Design studies": the numbers it states are the code's."""
    import re

    from cvtsize.study import load, model, size

    readme = (ROOT / "README.md").read_text()
    sec = readme[readme.index("## Design studies"):readme.index("## The spec\n")]

    def claim(pattern):
        m = re.search(pattern, sec, flags=re.S)
        assert m, pattern
        return [float(g) for g in m.groups()]

    assert claim(r"more than (\d+)\s+designs") == [model.MAX_DESIGNS]
    assert claim(r"mean ± (\d+) sd") == [load.SIGMAS_INSIDE]
    assert claim(r"`n` points, default (\d+)") == [model.GRID_POINTS]
    assert claim(r"(\d+) points over its bounds") == [size.SCAN_POINTS]
    a, b, rated, p = claim(r"uniformly on\s+(\d+) … (\d+) kW against the variator's rated (\d+) "
                           r"kW.*?= ([\d.]+)")
    assert p == (b - rated) / (b - a)
    study = (STUDIES / "load-power.yaml").read_text()
    assert f"uniform: [{a:g} kW, {b:g} kW]" in study
    assert "rated_power: 40 kW" in (ROOT / "specs" / "cs-pto.yaml").read_text()
    assert (ROOT / "docs" / "figures" / "study_map.png").is_file()
    assert "](docs/figures/study_map.png)" in sec
