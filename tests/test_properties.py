"""Property-based tests (hypothesis) over randomly generated valid specs of both layouts.

Whatever the design, a run never passes with a pulley below s_f = 1 (Ψ > 1), a negative
chamber pressure, or a NaN where a value is defined; and on every result the belt length is
conserved, Ψ · s_f = 1 and the power balance holds.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT

PROFILE = settings(max_examples=25, deadline=None, derandomize=True,
                   suppress_health_check=[HealthCheck.too_slow])


def _run(tmp_path, data):
    from cvtsize.pipeline import run
    from cvtsize.spec import SpecErrors, load_spec

    p = tmp_path / "spec.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    try:
        return run(load_spec(p))
    except SpecErrors:
        assume(False)   # hypothesis drew an inconsistent combination: not a valid spec


def _starter(layout):
    text = (ROOT / "cvtsize" / "starters" / f"{layout}.yaml").read_text()
    return yaml.safe_load(text.replace("{schema}", "x").replace("{name}", "x"))


@st.composite
def pto_specs(draw):
    d = _starter("pto")
    idle = draw(st.floats(450, 900))
    d["engine"]["speeds"] = {"idle": f"{idle} rpm",
                             "overspeed": f"{idle * draw(st.floats(2.0, 4.5))} rpm"}
    d["load"]["speed"] = f"{draw(st.floats(1500, 3600))} rpm"
    d["load"]["power"] = f"{draw(st.floats(2, 40))} kW"
    d["load_cases"][1]["torque"] = f"{draw(st.floats(20, 150))} N*m"
    rmin = draw(st.floats(20, 35))
    rmax = rmin * draw(st.floats(1.6, 2.8))
    v = d["variator"]
    v.update(half_sheave_angle=f"{draw(st.floats(7, 14))} deg",
             traction_coefficient=draw(st.floats(0.05, 0.12)),
             centre_distance=f"{2 * rmax * draw(st.floats(1.03, 1.5))} mm",
             radius_min=f"{rmin} mm", radius_max=f"{rmax} mm", rated_power="80 kW",
             max_input_speed="9000 rpm")
    c = d["clamping"]
    c.update(c_s=draw(st.floats(0.0, 0.6)), tau_max=f"{draw(st.floats(50, 200))} N*m",
             required_safety_factor=draw(st.floats(1.0, 1.6)),
             kappa_model=draw(st.sampled_from(["fit", "cft"])),
             speed_side_floor=draw(st.booleans()))
    d["actuation"]["max_pressure"] = f"{draw(st.floats(20, 120))} bar"
    sp = d["actuation"]["secondary"]["spring"]
    sp.update(preload=f"{draw(st.floats(0, 6000))} N", stiffness=f"{draw(st.floats(0, 200))} N/mm")
    d["requirements"]["coverage_margin"] = 0.0
    return d


@st.composite
def scvt_specs(draw):
    d = _starter("scvt")
    d["driveline"]["max_torque"] = f"{draw(st.floats(300, 900))} N*m"
    d["driveline"]["max_power"] = f"{draw(st.floats(60, 140))} kW"
    d["driveline"]["required_coverage"] = 2.0
    for key, (lo, hi) in (("A", (35, 50)), ("B", (45, 60))):
        rmin = draw(st.floats(lo, hi))
        rmax = rmin * draw(st.floats(1.6, 2.2))
        d["variators"][key].update(radius_min=f"{rmin} mm", radius_max=f"{rmax} mm",
                                   centre_distance=f"{2 * rmax * draw(st.floats(1.05, 1.4))} mm",
                                   rated_power="300 kW", max_input_speed="20000 rpm")
    d["clamping"]["required_safety_factor"] = draw(st.floats(1.0, 1.6))
    d["actuation"]["max_pressure"] = "500 bar"
    d["actuation"]["secondary"]["spring"].update(preload=f"{draw(st.floats(0, 8000))} N",
                                                 stiffness=f"{draw(st.floats(0, 150))} N/mm")
    d.pop("shift_models", None)
    d["servo_pumps"]["pressure_pump"]["max_pressure"] = "500 bar"
    d["servo_pumps"]["shift_pump"]["max_pressure"] = "500 bar"
    return d


def _never_passes_unphysical(run, safeties, pressures):
    if run.passed():
        for s in safeties:
            assert np.all(np.isfinite(s)) and np.all(s >= 1 - 1e-9)
    for p in pressures:   # whether or not the run passes: a chamber cannot pull
        finite = p[np.isfinite(p)]
        assert np.all(finite >= 0)


@PROFILE
@given(spec=pto_specs())
def test_pto_physics_holds_on_every_random_design(tmp_path_factory, spec):
    from cvtsize.physics import geometry as geo

    run = _run(tmp_path_factory.mktemp("pto"), spec)
    g = run.stage("geometry").result
    L = geo.belt_length(g.centre_distance, g.grid.radius_primary, g.grid.radius_secondary)
    assert np.max(np.abs(L - g.belt_length)) < 1e-9
    clamp = run.stage("clamping").result
    safeties, pressures = [], []
    for case in clamp.cases:
        # power balance through a lossless variator: τ_p ω_p = τ_s ω_s
        assert np.allclose(case.torque_primary * clamp.primary_speed,
                           case.torque_secondary * clamp.secondary_speed, rtol=1e-12)
        for arr in case.arrangements:
            ok = np.isfinite(arr.kappa)
            assert np.allclose((arr.psi_secondary * arr.safety_secondary)[ok], 1.0, rtol=1e-9)
            assert np.allclose((arr.psi_primary * arr.safety_primary)[ok], 1.0, rtol=1e-9)
            if not np.all(ok):   # no equilibrium somewhere: the run says so and fails
                assert not run.passed()
            safeties += [arr.safety_primary, arr.safety_secondary]
            pressures += [arr.pressure_primary, arr.pressure_secondary]
    _never_passes_unphysical(run, safeties, pressures)
    if any(np.any(s < 1 - 1e-9) for s in safeties):
        assert any(c.id.startswith("clamping.no_slip") and not c.passed for c in run.checks)


@PROFILE
@given(spec=scvt_specs())
def test_scvt_physics_holds_on_every_random_design(tmp_path_factory, spec):
    from cvtsize.physics import series as ser

    run = _run(tmp_path_factory.mktemp("scvt"), spec)
    res = run.stage("series").result
    assert max(res.residual_a, res.residual_b) < 1e-9
    safeties, pressures = [], []
    s_req = spec["clamping"]["required_safety_factor"]
    for c in res.cases:
        assert np.array_equal(c.force_secondary_a, c.force_primary_b)   # intermediate shaft
        ok = np.isfinite(c.kappa_a) & np.isfinite(c.kappa_b)
        assert np.allclose((c.force_primary_a / (c.kappa_a * c.kappa_b * c.force_secondary_b))[ok],
                           1.0, rtol=1e-9)
        tpA, tI, tsB = ser.torques(c.torque_primary_a, res.ratio_a, res.ratio_b)
        # power through the set: τ_pA ω_pA = τ_sB ω_sB, ω_sB = r ω_pA
        assert np.allclose(tsB * res.ratio, c.torque_primary_a, rtol=1e-12)
        sf = [c.safety_primary_a, c.safety_secondary_a, c.safety_primary_b, c.safety_secondary_b]
        for s in sf:
            assert np.all(s[ok] >= s_req * (1 - 1e-9))
        safeties += sf
        pressures += [c.pressure_primary_a, c.pressure_secondary_b]
    _never_passes_unphysical(run, safeties, pressures)
    assert math.isfinite(res.servo_power_max)
