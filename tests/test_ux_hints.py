"""What would pass (issue 24 item 7): the hint a failed check prints is applied to the spec and
the spec is run again — as written it passes, one printed step less it still fails.  The
numbers are read from the command line's output; the judge is the check itself, run on the
changed spec (an independent recomputation by the whole pipeline, not the hint's formula)."""
from __future__ import annotations

import json
import re

import pytest

from conftest import SPEC

from cvtsize.cli import app


def _status(runner, spec, cid):
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    return next(c for c in doc["checks"] if c["id"] == cid), doc


def _hint(runner, spec, cid) -> str:
    """The hint printed under ``cid`` in the terminal summary (one line, whitespace joined)."""
    out = runner.invoke(app, ["check", str(spec), "-q"], env={"COLUMNS": "200"}).stdout
    lines = out.splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.strip().startswith(f"✗ {cid} "))
    for j, ln in enumerate(lines[i + 1:], i + 1):
        if ln.strip().startswith("→ "):          # the hint and its wrapped lines (indented)
            more = []
            for nxt in lines[j + 1:]:
                if not nxt.startswith(" " * 8):
                    break
                more.append(nxt.strip())
            return " ".join([ln.strip()[2:]] + more)
        if ln.strip().startswith("✗ "):
            break
    raise AssertionError(f"no hint under {cid}: {out}")


def _number(text, pattern) -> str:
    m = re.search(pattern, text)
    assert m, (pattern, text)
    return m.group(1)


def _step(value: str) -> float:
    """One printed step of ``value`` ("34.5" → 0.1, "0.334" → 0.001, "6000" → 1)."""
    return 10.0 ** -len(value.split(".")[1]) if "." in value else 1.0


def _applied(variant, base, old, new, name):
    """The spec ``base`` with ``old`` replaced by ``new`` (a file next to it)."""
    text = base.read_text()
    assert old in text, old
    out = base.parent / name
    out.write_text(text.replace(old, new, 1))
    return out


def _both_ways(runner, variant, base, cid, old, fmt_new, value, fewer):
    """``fmt_new(value)`` passes ``cid``; one step short of it fails it (``fewer``: the hint is
    a least value, "≥ v", so v − step; else a most value, "≤ v", so v + step)."""
    step = _step(value)
    worse = float(value) - step if fewer else float(value) + step
    digits = len(value.split(".")[1]) if "." in value else 0
    good = _applied(variant, base, old, fmt_new(value), "hint.yaml")
    assert _status(runner, good, cid)[0]["passed"], (cid, fmt_new(value))
    bad = _applied(variant, base, old, fmt_new(f"{worse:.{digits}f}"), "less.yaml")
    assert not _status(runner, bad, cid)[0]["passed"], (cid, f"{worse:.{digits}f}")


# --- clamping.pressure: p = (F − c_f ω² − F_k)/A ------------------------------------------------
def test_7_pressure_hint_the_limit_and_the_piston_area(runner, variant):
    spec = variant("max_pressure: 60 bar ", "max_pressure: 30 bar ", name="p.yaml")
    cid = "clamping.pressure.rated.up"
    c, doc = _status(runner, spec, cid)
    assert not c["passed"]
    h = _hint(runner, spec, cid)
    assert h.startswith("needs ≤ 30.0 bar: raise `actuation.max_pressure` to ≥ ")
    p = _number(h, r"max_pressure` to ≥ ([\d.]+) bar")
    assert float(p) == pytest.approx(c["value"], abs=0.1) and float(p) >= c["value"]
    _both_ways(runner, variant, spec, cid, "max_pressure: 30 bar ",
               lambda v: f"max_pressure: {v} bar ", p, fewer=True)
    area = _number(h, r"primary piston area by ≥ [\d.]+ % \(to ≥ ([\d.]+) cm²")
    cf = doc["results"]["clamping"]["actuators"][0]["centrifugal_coefficient"]
    text = spec.read_text()
    start = text.index("  primary:\n    piston_geometry:")
    old = text[start:text.index("  secondary:", start)]          # the geometry block: the area
    _both_ways(runner, variant, spec, cid, old,                   # and c_f given instead
               lambda v: f"  primary:\n    piston_area: {v} cm^2\n    centrifugal_coefficient: "
                         f"{cf!r}\n", area, fewer=True)


# --- clamping.safety: s_f = 1 + c_s τ_max / τ_s on the clamped pulley ------------------------------
@pytest.fixture
def raised_torque(variant):
    return variant("    torque: 120 N*m ", "    torque: 200 N*m ", name="t.yaml")


def test_7_a_raised_load_case_torque_is_blamed_on_its_line_not_on_c_s(runner, raised_torque):
    c, _ = _status(runner, raised_torque, "clamping.safety.start_up_peak.up")
    assert not c["passed"]
    line = next(i for i, ln in enumerate(raised_torque.read_text().splitlines(), 1)
                if "torque: 200 N*m" in ln)
    assert c["spec_path"] == "load_cases[2].torque" and c["spec_line"] == line
    text = runner.invoke(app, ["check", str(raised_torque), "-q"]).stdout
    assert f"{raised_torque}:{line}" in text
    ok, _ = _status(runner, SPEC, "clamping.safety.rated.up")          # a passing one: c_s, as
    assert ok["spec_path"] == "clamping.c_s"                            # before


@pytest.mark.parametrize("what, pattern, old, new, fewer", [
    ("c_s", r"`clamping.c_s` to ≥ ([\d.]+)", "c_s: 0.3 ", "c_s: {} ", True),
    ("tau_max", r"`clamping.tau_max` to ≥ ([\d.]+) N·m", "tau_max: 120 N*m ", "tau_max: {} N*m ",
     True),
    ("torque", r"to ≤ ([\d.]+) N·m \(now", "    torque: 200 N*m ", "    torque: {} N*m ", False),
])
def test_7_safety_hint_each_input_that_moves_it(runner, variant, raised_torque, what, pattern, old,
                                                new, fewer):
    cid = "clamping.safety.start_up_peak.up"
    h = _hint(runner, raised_torque, cid)
    assert h.startswith("needs s_f ≥ 1.2 on the secondary pulley")
    v = _number(h, pattern)
    _both_ways(runner, variant, raised_torque, cid, old, lambda x: new.format(x), v, fewer)


def test_7_the_down_shift_floor_hint(runner, variant):
    spec = variant("speed_side_floor: true", "speed_side_floor: false", name="f.yaml")
    cid = "clamping.safety.rated.down"
    assert not _status(runner, spec, cid)[0]["passed"]
    h = _hint(runner, spec, cid)
    assert "set `clamping.speed_side_floor: true`" in h
    fixed = _applied(None, spec, "speed_side_floor: false", "speed_side_floor: true", "on.yaml")
    assert _status(runner, fixed, cid)[0]["passed"]


# --- clamping.rated_power: P = τ_s ω_s ------------------------------------------------------------
def test_7_rated_power_hint_the_rating_and_the_load(runner, variant):
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="r.yaml")
    cid = "clamping.rated_power"
    h = _hint(runner, spec, cid)
    rating = _number(h, r"`variator.rated_power` to ≥ ([\d.]+) kW")
    _both_ways(runner, variant, spec, cid, "rated_power: 25 kW", lambda v: f"rated_power: {v} kW",
               rating, fewer=True)
    cut = _number(h, r"load case 'rated' by ≥ ([\d.]+) %")
    old = "  power: 30 kW "
    _both_ways(runner, variant, spec, cid, old,
               lambda v: f"  power: {30 * (1 - float(v) / 100):.6f} kW ", cut, fewer=True)


# --- kinematics.coverage: OD/UD = (R_max/R_min)² ------------------------------------------------------
def test_7_coverage_hint_the_margin_and_the_radius_range(runner, variant):
    spec = variant("coverage_margin: 0.2", "coverage_margin: 0.5", name="c.yaml")
    cid = "kinematics.coverage"
    h = _hint(runner, spec, cid)
    margin = _number(h, r"coverage_margin` to ≤ ([\d.]+)")
    _both_ways(runner, variant, spec, cid, "coverage_margin: 0.5",
               lambda v: f"coverage_margin: {v}", margin, fewer=False)
    factor = _number(h, r"R_max/R_min by a factor ≥ ([\d.]+)")
    _both_ways(runner, variant, spec, cid, "radius_min: 27.7 mm",
               lambda v: f"radius_min: {27.7 / float(v):.6f} mm", factor, fewer=True)


# --- hydraulics: ẋ ∝ ω̇_e, the pump's displacement, the line's ratings ---------------------------------
def test_7_axial_speed_hint_the_limit_and_the_acceleration_envelope(runner, variant):
    spec = variant("max_axial_speed: 12 mm/s", "max_axial_speed: 8 mm/s", name="a.yaml")
    cid = "hydraulics.axial_speed"
    assert not _status(runner, spec, cid)[0]["passed"]
    h = _hint(runner, spec, cid)
    v = _number(h, r"max_axial_speed` to ≥ ([\d.]+) mm/s")
    _both_ways(runner, variant, spec, cid, "max_axial_speed: 8 mm/s",
               lambda x: f"max_axial_speed: {x} mm/s", v, fewer=True)
    cut = _number(h, r"by ≥ ([\d.]+) % \(ẋ")
    old = ("    acceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]\n"
           "    deceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]")

    def scaled(x):
        f = 1 - float(x) / 100
        row = f"[{600 * f:.6f} rpm/s, {1200 * f:.6f} rpm/s, {1200 * f:.6f} rpm/s]"
        return f"    acceleration: {row}\n    deceleration: {row}"

    _both_ways(runner, variant, spec, cid, old, scaled, cut, fewer=True)


def test_7_pump_hint_the_displacement(runner, variant):
    spec = variant("displacement: auto", "displacement: 1 cm^3", name="d.yaml")
    cid = "hydraulics.pump_flow"
    h = _hint(runner, spec, cid)
    v = _number(h, r"displacement ≥ ([\d.]+) cm³/rev to cover the demand")
    _both_ways(runner, variant, spec, cid, "displacement: 1 cm^3",
               lambda x: f"displacement: {x} cm^3", v, fewer=True)


def test_7_line_pressure_hint_the_ratings(runner, raised_torque):
    cid = "hydraulics.line_pressure"
    h = _hint(runner, raised_torque, cid)
    p = _number(h, r"to ≥ ([\d.]+) bar \(both\)")
    old = ("component_max_pressure: 50 bar", "    max_pressure: 60 bar       # ASSUMPTION\n")

    def ratings(x):
        text = raised_torque.read_text().replace(old[0], f"component_max_pressure: {x} bar", 1)
        return text.replace(old[1], f"    max_pressure: {x} bar\n", 1)

    good = raised_torque.parent / "good.yaml"
    good.write_text(ratings(p))
    assert _status(runner, good, cid)[0]["passed"]
    bad = raised_torque.parent / "bad.yaml"
    bad.write_text(ratings(f"{float(p) - 0.1:.1f}"))
    assert not _status(runner, bad, cid)[0]["passed"]


def test_7_every_failure_of_these_variants_has_a_hint(runner, variant, raised_torque):
    """No failed check is left without what would pass (a family without its own physics
    still names the limit and the input it depends on most)."""
    spec = variant("max_pressure: 60 bar ", "max_pressure: 20 bar ", "rated_power: 40 kW",
                   "rated_power: 25 kW", name="all.yaml")
    for s in (spec, raised_torque):
        doc = json.loads(runner.invoke(app, ["check", str(s), "-f", "json"]).stdout)
        for c in doc["checks"]:
            if c["status"] == "FAIL" and c["value"] is not None and c["limit"] is not None:
                assert _hint(runner, s, c["id"]).startswith("needs "), c["id"]


def test_7_the_hint_is_in_every_format_that_shows_a_failure(runner, variant):
    import xml.etree.ElementTree as ET

    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="r.yaml")
    h = _hint(runner, spec, "clamping.rated_power")
    for fmt in ("markdown", "github", "junit"):
        out = runner.invoke(app, ["check", str(spec), "-f", fmt]).stdout
        if fmt == "junit":
            out = ET.fromstring(out).find(".//failure").get("message")
        assert " ".join(h.split()).replace("%", "%25" if fmt == "github" else "%") in \
            " ".join(out.split()), fmt
    summary = runner.invoke(app, ["check", str(spec), "-f", "markdown", "--summary"]).stdout
    assert f"**what would pass:** {h}" in summary
    report = runner.invoke(app, ["report", str(spec)]).stdout
    assert f"**what would pass:** {h}" in report
