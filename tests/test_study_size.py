"""`cvtsize size` (issue 21 item 3): the optimum of one variable and one binding check is
what bisection with `cvtsize check` finds (the CLI run in the test), it passes `cvtsize
check`, the sized spec keeps every byte of the base spec but the sized values; two
objectives give the Pareto set of a problem whose front is known."""
from __future__ import annotations

import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

from studyfiles import base_spec, study_file

from cvtsize.cli import app

LO, HI, TOL = 45.0, 75.0, 2e-3        # piston outer radius [mm]; relative tolerance


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    """`cvtsize size` of the smallest pistons on the static reference spec, -o sized.yaml."""
    from conftest import CliRunner

    folder = tmp_path_factory.mktemp("size")
    base = base_spec(folder, "\ncontrol:", "static.yaml")
    study = study_file(folder, f"""
        design:
          piston_radius:
            paths: [actuation.primary.piston_geometry.outer_radius,
                    actuation.secondary.piston_geometry.outer_radius]
            bounds: [{LO} mm, {HI} mm]
        minimize: clamping.piston_area_primary_cm2
        tolerance: {TOL}
        """, spec="static.yaml")
    out = folder / "sized.yaml"
    r = CliRunner().invoke(app, ["size", str(study), "-o", str(out), "-f", "json"])
    assert r.exit_code == 0, r.stderr
    return SimpleNamespace(folder=folder, base=base, out=out, doc=json.loads(r.stdout))


def _with_radius(base, folder, r_mm):
    f = folder / "probe.yaml"
    f.write_text(base.read_text().replace("outer_radius: 64.2 mm", f"outer_radius: {r_mm!r} mm"))
    return f


def test_the_optimum_equals_bisection_with_cvtsize_check(sized, runner):
    """Bisection on the radius with `cvtsize check` (exit 0 passes, 1 fails) over the same
    bounds to the same tolerance brackets the same boundary."""
    xtol = TOL * (HI - LO)

    def passes(r_mm):
        res = runner.invoke(app, ["check", str(_with_radius(sized.base, sized.folder, r_mm)),
                                  "-q"])
        assert res.exit_code in (0, 1), res.stderr
        return res.exit_code == 0

    assert passes(HI) and not passes(LO)
    good, bad = HI, LO
    while good - bad > xtol:
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if passes(mid) else (good, mid)
    opt = sized.doc["optimum"]
    r = opt["inputs"]["piston_radius"]
    assert sized.doc["tolerance"]["piston_radius"]["abs"] == pytest.approx(xtol)
    snap = 10 ** math.floor(math.log10(xtol))   # the optimum is written at this decimal step
    assert abs(r - good) <= xtol + snap + 1e-9, (r, good, bad)
    assert opt["binding"] == ["hydraulics.line_pressure"]
    assert 0 <= opt["margins"]["hydraulics.line_pressure"] < 0.01


def test_the_sized_spec_passes_check_and_changes_only_the_sized_values(sized, runner):
    r = runner.invoke(app, ["check", str(sized.out), "-q"])
    assert r.exit_code == 0, r.stdout + r.stderr
    old, new = sized.base.read_text().splitlines(), sized.out.read_text().splitlines()
    assert len(old) == len(new)
    changed = [(a, b) for a, b in zip(old, new) if a != b]
    radius = sized.doc["optimum"]["inputs"]["piston_radius"]
    assert len(changed) == 2
    for a, b in changed:
        assert a.strip() == "outer_radius: 64.2 mm"
        assert re.fullmatch(r"\s*outer_radius: ([\d.]+) mm", b)
        assert float(b.split(":")[1].split()[0]) == pytest.approx(radius, abs=1e-12)
    assert sized.doc["verified"]["passed"] is True and sized.doc["exit_code"] == 0
    # the optimum is minimal: two tolerance steps smaller fail a check
    step = TOL * (HI - LO)
    smaller = _with_radius(sized.base, sized.folder, round(radius - 2 * step, 6))
    assert runner.invoke(app, ["check", str(smaller), "-q"]).exit_code == 1


def test_a_value_in_a_flow_list_and_a_comment_keep_their_place(tmp_path):
    from cvtsize.study import sized as sized_spec
    from cvtsize.study.load import load_study

    base_spec(tmp_path, "\ncontrol:", "static.yaml")
    study = load_study(study_file(tmp_path, """
        design:
          hydraulics.acceleration.acceleration[1]: {bounds: [600 rpm/s, 3000 rpm/s]}
          load.power: {catalogue: [20 kW, 30 kW]}
        maximize: hydraulics.axial_speed_peak_mm_s
        """, spec="static.yaml"))
    text = sized_spec.sized_text(study, np.array([1500.5 * 2 * np.pi / 60, 25e3]))
    old = (tmp_path / "static.yaml").read_text().splitlines()
    diff = [(a, b) for a, b in zip(old, text.splitlines()) if a != b]
    assert diff == [
        ("  power: 30 kW                 # section 2.3.1: up to 30 kW continuous",
         "  power: 25 kW                 # section 2.3.1: up to 30 kW continuous"),
        ("    acceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]",
         "    acceleration: [600 rpm/s, 1500.5 rpm/s, 1200 rpm/s]")]


def test_two_objectives_give_the_known_pareto_front():
    """A toy problem with a known front: minimize f1 = x, f2 = 1 − x over x ∈ [0, 1] with the
    check x ≥ 0.3 and a catalogue y ∈ {0, 1} that only worsens f2 (f2 + y): the front is
    y = 0, x ∈ [0.3, 1], on the line f1 + f2 = 1."""
    from cvtsize.study.evaluate import CheckArrays, Evaluation
    from cvtsize.study.size import size

    def evaluator(X):
        n = len(X)
        x, y = X[:, 0], X[:, 1]
        check = CheckArrays("toy.x_min", "toy", "error", "-", "x", x.copy(), np.full(n, 0.3),
                            x >= 0.3, np.zeros(n, bool), np.ones(n, bool))
        return Evaluation(n, {"toy.x_min": check}, {"f2": 1 - x + y}, {"f2": "-"},
                          np.ones(n, bool), [None] * n, [None] * n)

    var = lambda name, how, params: SimpleNamespace(  # noqa: E731
        name=name, how=how, params=params, unit="-", fields=(SimpleNamespace(path=name),))
    study = SimpleNamespace(
        design=(var("x", "bounds", (0.0, 1.0)), var("y", "catalogue", (0.0, 1.0))),
        objectives=(("x", 1), ("f2", 1)), margin={}, tolerance=1e-3, seed=3, stages="static",
        path="toy", base=SimpleNamespace(path="toy"),
        optimizer=SimpleNamespace(population=24, generations=30))
    res = size(study, evaluator)
    front = res.summary["pareto_set"]
    assert len(front) >= 5 and res.summary["optimum"] is None
    for p in front:
        x, y = p["inputs"]["x"], p["inputs"]["y"]
        assert y == 0 and x >= 0.3
        assert p["results"]["f2"] == pytest.approx(1 - x, abs=1e-12)
    xs = sorted(p["inputs"]["x"] for p in front)
    assert xs[0] == pytest.approx(0.3, abs=0.05) and xs[-1] > 0.6


def test_no_passing_design_is_exit_1_and_no_sized_spec(runner, tmp_path):
    base_spec(tmp_path, "\ncontrol:", "static.yaml")
    study = study_file(tmp_path, """
        design:
          actuation.primary.piston_geometry.outer_radius: {catalogue: [25 mm, 30 mm]}
        minimize: clamping.piston_area_primary_cm2
        """, spec="static.yaml")
    out = tmp_path / "sized.yaml"
    r = runner.invoke(app, ["size", str(study), "-o", str(out), "-f", "json"])
    assert r.exit_code == 1, r.stderr
    doc = json.loads(r.stdout)
    assert doc["optimum"] is None and doc["exit_code"] == 1 and not out.exists()
    assert doc["evaluations"] == 2 and doc["method"] == "enumeration"
