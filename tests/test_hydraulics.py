"""Hydraulic actuation (section 2.3.2; docs/models.md §6, §9): thesis numbers, invariants, CLI."""
import json

import numpy as np
import pytest

from conftest import ERROR_LINE, RPM, SPEC
from cvtsize.cli import app
from cvtsize.physics import geometry as geo
from cvtsize.physics import hydraulics as hy


def test_seven_litres_per_minute_at_ten_mm_per_s():
    """Section 2.3.2: ~7 L/min for 10 mm/s; docs/models.md §10: area ≈ 117 cm² (122 mm piston)."""
    area = np.pi * (0.0642**2 - 0.020**2)          # the reference spec's piston geometry
    assert area == pytest.approx(117e-4, rel=0.01)
    assert hy.piston_flow(area, 10e-3) * 6e4 == pytest.approx(7.0, rel=0.01)
    assert hy.piston_flow(area, 20e-3) == pytest.approx(2 * hy.piston_flow(area, 10e-3))  # linear


def test_baseline_power_close_to_700_W():
    """10 L/min at 40 bar with η 0.98 ≈ 680 W ("close to 700 W", section 2.3.2)."""
    assert hy.actuation_power(40e5, 10 / 6e4, 0.98) == pytest.approx(680.3, abs=0.1)


def test_thesis_design_point_1200_rpm_s_at_cruise(reference_run):
    """1200 rpm/s of engine acceleration → about 10 mm/s → about 7 L/min (section 2.3.1/2.3.2)."""
    h = reference_run.stage("hydraulics").result
    i = h.band_labels.index("cruise")
    assert h.acceleration[i] == pytest.approx(1200 * RPM)
    xdot = max(abs(h.axial_speed_primary_dec[i]), abs(h.axial_speed_secondary_acc[i]))
    assert xdot * 1e3 == pytest.approx(10.0, rel=0.05)
    assert h.shift_flow[i] * 6e4 == pytest.approx(7.0, rel=0.05)


def test_power_through_the_pump_shaft(reference_run):
    """Actuation power by another route: the pump's shaft torque τ = V_d Δp/(2π η_hm) at its
    shaft speed, η_hm = η_pump/η_vol (a fixed-displacement pump), against eq. 2.39's
    p Q/η; and the regulated line pressure covers every steady pulley pressure."""
    h = reference_run.stage("hydraulics").result
    clamp = reference_run.stage("clamping").result
    eta, eta_vol = 0.98, 0.9
    for c, cr in zip(h.cases, clamp.cases):
        torque = h.displacement * c.line_pressure / (2 * np.pi * (eta / eta_vol))
        assert np.allclose(c.power, torque * h.pump_speed, rtol=1e-12)
        need = np.maximum.reduce([np.maximum(a.pressure_primary, a.pressure_secondary)
                                  for a in cr.arrangements])
        assert np.all(c.line_pressure >= need + 2e5 * (1 - 1e-12))   # + the 2 bar margin


def test_shift_rate_holds_the_output_speed():
    """d/dt (r ω_e) = 0 with ṙ = −r ω̇_e/ω_e: finite difference of r(ω_e) along ω̇_e."""
    w, a, dt = 1000 * RPM, 900 * RPM, 1e-6
    r = lambda we: 3000 * RPM / (2.4 * 1.22 * we)   # noqa: E731
    assert hy.shift_rate(r(w), w, a) == pytest.approx((r(w + a * dt) - r(w - a * dt)) / (2 * dt), rel=1e-6)


def test_full_stroke_volumes_equal_for_equal_areas():
    """Integrating dR/dr over UD → OD: the primary gains what the secondary loses (equal strokes)
    — the volume entering one piston equals the one leaving the other.  Instantaneously the
    two differ by φ_s/φ_p (eq. 2.2 at constant length); they coincide at r = 1."""
    a, L = 0.14, float(geo.belt_length(0.14, 0.0676, 0.0277))
    ud, od = geo.ratio_limits(a, L, 0.0277, 0.0676)
    r = np.geomspace(ud, od, 20001)
    dp, ds = geo.radius_derivatives(a, *geo.radii_at_ratio(a, L, r))
    beta, area = np.radians(11), 117e-4
    v_in = area * np.trapezoid(hy.axial_speed(beta, dp, 1.0), r)
    v_out = -area * np.trapezoid(hy.axial_speed(beta, ds, 1.0), r)
    assert v_in == pytest.approx(v_out, rel=1e-6)
    assert v_in == pytest.approx(area * 2 * np.tan(beta) * (0.0676 - 0.0277), rel=1e-6)
    dp1, ds1 = geo.radius_derivatives(a, *geo.radii_at_ratio(a, L, 1.0))
    assert dp1 == pytest.approx(-ds1)


def test_flow_scales_linearly_with_acceleration(variant):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    base = run(load_spec(SPEC)).stage("hydraulics").result
    double = run(load_spec(variant(
        "acceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]", "acceleration: [1200 rpm/s, 2400 rpm/s, 2400 rpm/s]",
        "deceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]", "deceleration: [1200 rpm/s, 2400 rpm/s, 2400 rpm/s]",
    ))).stage("hydraulics").result
    assert np.allclose(double.shift_flow, 2 * base.shift_flow)
    assert np.allclose(double.axial_speed_secondary_acc, 2 * base.axial_speed_secondary_acc)


def test_engine_pump_sized_at_cruise_fails_at_idle(runner, variant):
    """An engine-driven pump that just covers the cruise demand is short at idle: exit 1."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    h = run(load_spec(SPEC)).stage("hydraulics").result
    i = h.band_labels.index("cruise")
    v_d = h.demand_flow[i] / (1200 / 60 * 0.9)       # m³/rev at 1200 rpm, η_vol 0.9
    spec = variant("drive: generator ", "drive: engine ", "displacement: auto",
                   f"displacement: {v_d * 1e6:.4f} cm^3")
    r = runner.invoke(app, ["check", str(spec), "--format", "json"])
    assert r.exit_code == 1
    chk = {c["id"]: c for c in json.loads(r.stdout)["checks"]}["hydraulics.pump_flow"]
    assert not chk["passed"] and "550 rpm" in chk["message"]


@pytest.mark.parametrize("old,new,path,fragment", [
    ("volumetric_efficiency: 0.9", "volumetric_efficiency: 1.2", "hydraulics.pump.volumetric_efficiency",
     "at most 1"),
    ("leakage_flow: 0.5 L/min", "leakage_flow: -0.5 L/min", "hydraulics.leakage_flow", "at least 0"),
    ("drive: generator ", "drive: intermediate ", "hydraulics.pump.drive", "has no shaft 'intermediate'"),
    ("strategy: regulated", "strategy: fixed", "hydraulics.line_pressure.value", "needs 'value'"),
    ("deceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]", "deceleration: [600 rpm/s, 1200 rpm/s]",
     "hydraulics.acceleration.deceleration", "needs 3 values"),
])
def test_bad_hydraulics_input_exits_2(runner, variant, old, new, path, fragment):
    r = runner.invoke(app, ["check", str(variant(old, new))])
    assert r.exit_code == 2, r.output
    errs = [ERROR_LINE.match(ln).groupdict() for ln in r.stderr.splitlines() if ln.strip()]
    hit = [e for e in errs if e["path"] == path]
    assert hit and fragment in hit[0]["msg"], errs


def test_hydraulics_in_json_and_markdown(reference_document, reference_report):
    """The reference spec's JSON and its report (the session's), table cells against the JSON."""
    h = reference_document["results"]["hydraulics"]
    assert h["baseline_power"] == pytest.approx(680.27, abs=0.01)
    assert "shift_flow_l_min" in h and "displacement_cm3" in h and "axial_speed_peak_mm_s" in h
    out = reference_report
    from conftest import md_table

    md = out.read_text()
    rows = md_table(out.read_text(), "Line pressure, actuation power and saving")
    idle = next(r for r in rows if r["load case"] == "rated" and r["point"] == "idle")
    i = h["band_labels"].index("idle")
    assert float(idle["saving [W]"]) == pytest.approx(h["cases"][0]["saving"][i], abs=0.5)
    assert float(idle["p line [bar]"]) == pytest.approx(h["cases"][0]["line_pressure_bar"][i], abs=0.05)
    assert "## Hydraulic actuation" in md


def test_actuation_power_limit_fails_when_exceeded(runner, variant):
    spec = variant("    efficiency: 0.98\n", "    efficiency: 0.98\n  max_actuation_power: 0.5 kW\n")
    r = runner.invoke(app, ["check", str(spec), "--format", "json"])
    assert r.exit_code == 1
    chk = {c["id"]: c for c in json.loads(r.stdout)["checks"]}["hydraulics.power"]
    assert not chk["passed"] and chk["unit"] == "W" and chk["limit"] == pytest.approx(500)
