"""The batch engine (cvtsize.study.batch) against the per-spec pipeline, design by design.

Each design of a batch is also written out as a user would edit the spec — its values in SI
units in the YAML — loaded with load_spec and run through pipeline.run: every check agrees
(passed exactly, value and limit to 1e-9 relative, beyond the 10 decimals make_check keeps),
every headline result agrees with the design's own JSON result, and a design the loader
refuses is refused by the batch with the loader's path and messages.
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT, SPEC

RPM = 2 * math.pi / 60
BASES = {"cs-pto": SPEC, "cs-pto-thesis-gains": ROOT / "specs" / "cs-pto-thesis-gains.yaml"}
#: CVTSIZE_BATCH_EXAMPLES=50 for a longer run (each design costs a whole pipeline.run, ~0.5 s)
PROFILE = settings(max_examples=int(os.environ.get("CVTSIZE_BATCH_EXAMPLES", "3")),
                   deadline=None, derandomize=True,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

#: path → (SI range drawn from, its SI unit as the user writes it); some draws break a rule
PATHS = {
    "load.power": ((5e3, 60e3), "W"),
    "load.speed": ((2500 * RPM, 3500 * RPM), "rad/s"),
    "load.tolerance": ((0.01, 0.08), ""),
    "load_cases[1].power": ((2e3, 40e3), "W"),
    "load_cases[2].torque": ((60.0, 180.0), "N*m"),
    "engine.speeds.idle": ((400 * RPM, 800 * RPM), "rad/s"),
    "engine.speeds.cruise": ((900 * RPM, 1500 * RPM), "rad/s"),
    "engine.speeds.overspeed": ((1800 * RPM, 2900 * RPM), "rad/s"),
    "variator.radius_min": ((0.022, 0.034), "m"),
    "variator.radius_max": ((0.058, 0.072), "m"),
    "variator.centre_distance": ((0.125, 0.16), "m"),
    "variator.half_sheave_angle": ((9 * math.pi / 180, 13 * math.pi / 180), "rad"),
    "variator.traction_coefficient": ((0.07, 0.11), ""),
    "variator.rated_power": ((25e3, 50e3), "W"),
    "variator.max_input_speed": ((5000 * RPM, 7000 * RPM), "rad/s"),
    "clamping.c_s": ((0.0, 0.5), ""),
    "clamping.tau_max": ((80.0, 160.0), "N*m"),
    "clamping.required_safety_factor": ((1.0, 1.5), ""),
    "clamping.kappa_fit.c_h": ((0.9, 1.5), ""),
    "clamping.kappa_fit.c_l": ((0.2, 0.5), ""),
    "actuation.max_pressure": ((40e5, 80e5), "Pa"),
    "actuation.primary.piston_geometry.outer_radius": ((0.05, 0.07), "m"),
    "actuation.secondary.spring.preload": ((0.0, 4000.0), "N"),
    "actuation.secondary.spring.stiffness": ((0.0, 1e5), "N/m"),
    "drive.ratio_step": ((0.005, 0.02), ""),
    "drive.final_belt.efficiency": ((0.9, 1.0), ""),
    "requirements.coverage_margin": ((0.0, 0.5), ""),
    "requirements.ratio_margin": ((0.0, 0.05), ""),
    "hydraulics.acceleration.acceleration[1]": ((600 * RPM, 1500 * RPM), "rad/s^2"),
    "hydraulics.acceleration.engine_speed[1]": ((700 * RPM, 2400 * RPM), "rad/s"),
    "hydraulics.max_axial_speed": ((8e-3, 16e-3), "m/s"),
    "hydraulics.clutch_pressure": ((0.0, 20e5), "Pa"),
    "hydraulics.component_max_pressure": ((40e5, 70e5), "Pa"),
    "hydraulics.flow_margin": ((0.0, 0.3), ""),
    "hydraulics.pump.volumetric_efficiency": ((0.8, 1.0), ""),
    "hydraulics.pump.max_pressure": ((50e5, 80e5), "Pa"),
    "hydraulics.line_pressure.margin": ((0.0, 5e5), "Pa"),
}


def _parse(path):
    out = []
    for part in path.replace("]", "").split("."):
        key, *idx = part.split("[")
        out += [key] + [int(i) for i in idx]
    return out


def _edited(base, values, tmp_path, name):
    """The base spec's YAML with ``values`` ({path: SI}) written in as a user would."""
    data = yaml.safe_load(base.read_text())
    for path, x in values.items():
        keys, node = _parse(path), data
        for key in keys[:-1]:
            if isinstance(node, dict) and key not in node:
                node[key] = {}
            node = node[key]
        unit = PATHS[path][1] if path in PATHS else ""
        node[keys[-1]] = f"{x!r} {unit}" if unit else float(x)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return p


def _json_at(doc, name):
    node = doc
    for key in _parse(name):
        node = node[key]
    return node


def _close(a, b, what):
    if a is None or (isinstance(a, float) and math.isnan(a)):
        assert b is None or math.isnan(b), what
        return
    assert b is not None and not math.isnan(b), what
    assert b == pytest.approx(a, rel=1e-9, abs=2e-10), what


def _compare(res, i, run):
    from cvtsize.report.jsonout import document

    ids = set()
    for c in run.checks:
        if c.stage in ("numerics", "waivers", "control", "simulation"):
            continue
        ids.add(c.id)
        col = res.checks[c.id]
        assert col.present[i], c.id
        assert col.passed[i] == c.passed, (c.id, c.passed, c.message)
        assert (col.severity, col.unit) == (c.severity, c.unit), c.id
        _close(c.value, float(col.value[i]), (c.id, "value"))
        _close(c.limit, float(col.limit[i]), (c.id, "limit"))
    shown = {cid for cid, col in res.checks.items() if col.present[i]}
    assert shown == ids, shown ^ ids
    doc = document(run)["results"]
    for name, x in res.results.items():
        if name.split(".")[0] in ("clamping", "hydraulics") and name.count(".") == 1 and \
                name.split(".")[1] in ("safety_min", "pressure_max_bar", "power_max",
                                       "line_pressure_bar"):
            continue            # the aggregates: checked below from the JSON
        _close(_json_at(doc, name), float(x[i]), name)
    arrs = [a for c in doc["clamping"]["cases"] for a in c["arrangements"]]
    _close(min(a["safety_min"] for a in arrs), float(res.results["clamping.safety_min"][i]),
           "safety_min")
    _close(max(a["pressure_max_bar"] for a in arrs),
           float(res.results["clamping.pressure_max_bar"][i]), "pressure_max")
    line = next(c for c in run.checks if c.id == "hydraulics.line_pressure")
    _close(line.value, float(res.results["hydraulics.line_pressure_bar"][i]), "line")
    cont = [c["power_max"] for c in doc["hydraulics"]["cases"] if c["kind"] == "continuous"]
    _close(max(cont), float(res.results["hydraulics.power_max"][i]), "power_max")


@st.composite
def batches(draw):
    base = draw(st.sampled_from(sorted(BASES)))
    paths = draw(st.lists(st.sampled_from(sorted(PATHS)), min_size=2, max_size=6, unique=True))
    n = 3
    values = {p: [draw(st.floats(*PATHS[p][0])) for _ in range(n)] for p in paths}
    return base, values


@PROFILE
@given(batches())
def test_every_design_of_a_batch_is_the_pipeline_s_design(tmp_path_factory, case):
    from cvtsize.pipeline import run
    from cvtsize.spec import SpecErrors, load_spec
    from cvtsize.study.batch import evaluate

    base_name, values = case
    base = BASES[base_name]
    tmp = tmp_path_factory.mktemp("batch")
    res = evaluate(load_spec(base), {p: np.array(v) for p, v in values.items()})
    for i in range(res.n):
        design = {p: v[i] for p, v in values.items()}
        try:
            loaded = load_spec(_edited(base, design, tmp, f"d{i}"))
        except SpecErrors as exc:
            assert not res.valid[i], design
            said = [(e.path, e.message) for e in exc.errors]
            assert res.invalid_path[i] == said[0][0]
            assert res.errors(i) == said
            continue
        assert res.valid[i], (design, res.errors(i))
        try:
            r = run(loaded)
        except SpecErrors:
            continue            # the control stage (not static) refuses this design
        _compare(res, i, r)


@pytest.mark.parametrize("values, path, fragment", [
    ({"variator.radius_min": 0.07}, "variator.radius_min", "must be below radius_max"),
    ({"engine.speeds.idle": 2600 * RPM}, "engine.speeds.idle", "must be below cruise"),
    ({"variator.traction_coefficient": 1.2}, "variator.traction_coefficient", "must be below 1"),
    ({"load_cases[1].power": -5.0}, "load_cases[1].power", "greater than 0"),
    ({"variator.centre_distance": 0.12}, "variator.centre_distance", "collide"),
    ({"hydraulics.acceleration.engine_speed[1]": 2600 * RPM},
     "hydraulics.acceleration.engine_speed", "strictly increasing"),
])
def test_an_invalid_design_is_refused_as_the_loader_refuses_it(tmp_path, values, path, fragment):
    """A design breaking a field's range or a cross-field rule, among valid ones: the batch
    marks it alone, with the loader's path and message (which say what is wrong)."""
    from cvtsize.spec import SpecErrors, load_spec
    from cvtsize.study.batch import evaluate

    (p, bad), = values.items()
    good = float(np.mean(PATHS[p][0]))
    res = evaluate(load_spec(SPEC), {p: np.array([good, bad, good])})
    assert list(res.valid) == [True, False, True]
    with pytest.raises(SpecErrors) as exc:
        load_spec(_edited(SPEC, {p: bad}, tmp_path, "bad"))
    said = [(e.path, e.message) for e in exc.value.errors]
    assert said[0][0] == path and any(fragment in m for _, m in said), said
    assert res.invalid_path[1] == path and res.errors(1) == said
    assert np.isnan(res.checks["clamping.safety.rated.up"].value[1])
    assert not res.passed[1] and not res.checks["clamping.safety.rated.up"].present[1]


def test_a_batch_costs_the_same_python_calls_whatever_its_size(monkeypatch):
    """No loop over designs: the κ equilibria (models.strategy.hold_ratio) and the stages'
    solves are called as often for 400 designs as for 2 (one chunk each)."""
    from cvtsize.models import strategy
    from cvtsize.spec import load_spec
    from cvtsize.stages import clamping, pressure_needs
    from cvtsize.study.batch import evaluate

    calls = []

    def counted(*a, **k):
        calls.append(1)
        return strategy.hold_ratio(*a, **k)

    monkeypatch.setattr(clamping, "hold_ratio", counted)
    monkeypatch.setattr(pressure_needs, "hold_ratio", counted)
    loaded = load_spec(SPEC)
    counts = []
    for n in (2, 400):
        calls.clear()
        rng = np.random.default_rng(n)
        res = evaluate(loaded, {"load.power": rng.uniform(10e3, 50e3, n),
                                "variator.radius_min": rng.uniform(0.026, 0.03, n)}, chunk=4000)
        counts.append(len(calls))
        assert res.n == n and res.valid.all()
    assert counts[0] == counts[1] == 12          # 3 load cases × (2 arrangements + 2 shifts)


@pytest.mark.parametrize("path, values, said", [
    ("variator.radius", [0.03], "no key 'radius'"),
    ("load_cases[0].power", [1e4], "'rated', not a quantity"),
    ("hydraulics.max_actuation_power", [1e3], "gives no value here"),
    ("control.gains.inner", [1e-5], "no 'control.gains' section"),
    ("control.frequency_points", [50.0], "100, not a quantity"),
    ("variator", [1.0], "a section"),
    ("load_cases[7].power", [1.0], "no item [7]"),
    ("load..power", [1.0], "not a dotted path"),
])
def test_a_path_that_names_no_numeric_value_is_refused_with_why(path, values, said):
    from cvtsize.spec import load_spec
    from cvtsize.study.batch import evaluate
    from cvtsize.study.batch_paths import PathError

    with pytest.raises(PathError) as exc:
        evaluate(load_spec(SPEC), {path: np.array(values)})
    assert exc.value.path == path and said in exc.value.message


def test_what_the_batch_cannot_vectorize_is_an_error_that_says_so():
    from cvtsize.spec import load_spec
    from cvtsize.study.batch import BatchError, evaluate

    loaded = load_spec(SPEC)
    for path, values in (("control.valve[0].delay", [1e-3, 2e-3]),       # a control rule
                         ("control.sigma_ide.c_m[0]", [7e-7, 8e-7])):    # the shift model
        with pytest.raises(BatchError, match="one design at a time"):
            evaluate(loaded, {path: np.array(values)})
    with pytest.raises(BatchError, match="same number of values"):
        evaluate(loaded, {"load.power": np.ones(3) * 3e4, "load.speed": np.ones(2) * 300.0})
    with pytest.raises(BatchError, match="static"):
        evaluate(loaded, {"load.power": np.ones(3) * 3e4}, stages="all")


def test_the_readme_s_batch_claims():
    """README, "Many designs at once": the chunk size and the four aggregates it names; its
    Performance section: the κ equilibria per design and the grid they are solved on."""
    import re

    from cvtsize.spec import load_spec
    from cvtsize.study import batch

    text = (ROOT / "README.md").read_text()
    section = text[text.index("### Many designs at once"):text.index("### Kinematics and")]
    chunk = int(re.search(r"in chunks of (\d+) designs", section).group(1))
    assert chunk == batch.CHUNK
    named = re.search(r"four aggregates \(([^)]*)\)", section.replace("\n", " ")).group(1)
    names = re.findall(r"`([^`]+)`", named)
    perf = text[text.index("## Performance"):text.index("## Development")].replace("\n", " ")
    held = int(re.search(r"every design holds (\d+) κ equilibria", perf).group(1))
    points = int(re.search(r"on the (\d+)-point band grid", perf).group(1))
    run = __import__("cvtsize.pipeline", fromlist=["run"]).run(load_spec(SPEC))
    clamp = run.stage("clamping").result
    assert points == clamp.ratio.size
    assert held == len(clamp.cases) * 2 * 2 == 12      # the count test_a_batch_costs… holds
    res = batch.evaluate(load_spec(SPEC), {"load.power": np.array([2e4, 3e4])})
    aggregates = [k for k in res.results if k.count(".") == 1 and "[" not in k and k.split(".")[1]
                  in ("safety_min", "pressure_max_bar", "power_max", "line_pressure_bar")]
    assert len(names) == 4 and set(names) == set(aggregates)


def test_only_the_results_asked_for_are_kept():
    from cvtsize.spec import load_spec
    from cvtsize.study.batch import BatchError, evaluate

    loaded = load_spec(SPEC)
    p = np.array([2e4, 3e4, 4e4])
    full = evaluate(loaded, {"load.power": p})
    some = evaluate(loaded, {"load.power": p},
                    results=["clamping.safety_min", "hydraulics.displacement_cm3"])
    assert set(some.results) == {"clamping.safety_min", "hydraulics.displacement_cm3"}
    assert np.array_equal(some.results["clamping.safety_min"], full.results["clamping.safety_min"])
    assert set(some.checks) == set(full.checks)
    with pytest.raises(BatchError, match="no headline result named 'nope'"):
        evaluate(loaded, {"load.power": p}, results=["nope"])
