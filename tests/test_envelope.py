"""The time-domain verdict over the envelope and under model error (issue 20; issue 19 items 3
and 7, the simulation's part), against independent expectations:

* what the verdict covered is the spec's own band and acceleration envelope (idle, over-speed,
  the hydraulics table's largest rate);
* an envelope ramp takes the time ∫ dω/ω̇(ω) integrated here from the spec's table;
* a ramp faster than the pump: where the run is flow-limited, ṙ is the pump's net flow over
  the filling piston's A · 2 tan β · |dR/dr| — computed here from the pump's data and the
  geometry stage's radii, not from the kernel;
* the controller's sensor: after a step of ω̇_e its reading is the closed form
  a (1 − exp(−(t − t_0 − D)/τ)) of a first-order filter behind a delay D;
* a slow ramp (100 rpm/s) across the band holds the tolerance and reaches the closed-form
  ratio ω_g/(r_bi r_bf ω_e) at both ends (no frozen ratio where σ ≤ 0);
* the corner that must decide does: the slowest plant the tolerance, the lowest μ the slip
  margin (s_f with the plant's μ recomputed here from the series: F/(cos β τ_s/(2 μ R_s)));
* each defect found (issue 20 item 4) and the simulation's hidden tolerance (issue 19.7).

The reference spec runs once for the module (its WHTC, envelope and 32 corners); the other
tests run short cycles through one Setup.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ERROR_LINE, REFERENCE, RPM, SPEC

pytest.importorskip("numba")

from cvtsize.cli import app  # noqa: E402


@pytest.fixture(scope="module")
def reference():
    """The reference spec through the pipeline: (loaded, RunResult, the simulation's Needs)."""
    from cvtsize.pipeline import needs_of, run
    from cvtsize.spec import load_spec
    from cvtsize.stages import simulation as stage

    loaded = load_spec(REFERENCE)
    rr = run(loaded)
    return loaded, rr, needs_of(stage, [s.result for s in rr.stages])


@pytest.fixture(scope="module")
def setup(reference):
    """The reference design's Setup, for the tests' own cycles."""
    from cvtsize.stages import simulation as stage

    loaded, _, needs = reference
    return stage.prepare(loaded.spec, needs)


def _col(name):
    from cvtsize.sim.records import CHANNELS

    return CHANNELS.index(name)


def _ramp(w0, w1, rate, hold=0.5, start=0.0):
    """A cycle: held, a ramp at ``rate`` [rpm/s], held; ``start`` [s] before it."""
    from cvtsize.spec.cycle import Cycle

    T = abs(w1 - w0) / rate
    t = np.array([0.0, start + hold, start + hold + T, start + 2 * hold + T])
    return Cycle("ramp", t, np.array([w0, w0, w1, w1]) * RPM)


def _check(stage_out, cid):
    return next(c for c in stage_out.checks if c.id == cid)


# --- what the verdict covered ------------------------------------------------------------
def test_the_verdict_covers_the_served_band_at_the_envelopes_rates(reference, runner):
    loaded, rr, _ = reference
    res = rr.stage("simulation").result
    spec = loaded.spec
    lo, hi = res.covered_engine_speed
    assert lo == pytest.approx(spec.engine.speeds.idle, rel=1e-12)
    assert hi == pytest.approx(spec.engine.speeds.overspeed, rel=1e-12)
    table = spec.hydraulics.acceleration
    top = max(max(table.acceleration), max(table.deceleration))
    assert res.covered_engine_acceleration == pytest.approx(top, rel=2e-3)
    assert res.covered_engine_acceleration <= spec.engine.max_acceleration * (1 + 1e-9)
    from cvtsize.report import jsonout

    sim = json.loads(json.dumps(jsonout.serialize(res)))      # as the JSON writes it
    assert sim["covered_engine_speed_rpm"] == pytest.approx([550.0, 2500.0])
    assert sim["covered_engine_acceleration_rpm_s"] == pytest.approx(1200.0, rel=2e-3)
    text = runner.invoke(app, ["simulate", str(REFERENCE)], env={"COLUMNS": "200"}).stdout
    assert "covered engine speed" in text and "550 … 2500" in text
    assert "covered engine acceleration" in text and "1200" in text


def test_an_envelope_ramp_takes_the_time_the_acceleration_table_gives(reference, setup):
    """idle → over-speed at ω̇ = a(ω) takes ∫ dω / a(ω): quadrature here of the spec's table
    (scipy), against the run's breakpoints."""
    from scipy.integrate import quad

    from cvtsize.stages.simulation import envelope

    loaded, _, needs = reference
    spec = loaded.spec
    t = spec.hydraulics.acceleration
    a = lambda w: min(np.interp(w, t.engine_speed, t.acceleration),   # noqa: E731
                      spec.engine.max_acceleration)
    s = spec.engine.speeds
    want, _ = quad(lambda w: 1.0 / a(w), s.idle, s.overspeed, points=list(t.engine_speed))
    times, w = envelope.ramp(s.idle, s.overspeed, lambda x: envelope.rates(spec, x)[0])
    assert times[-1] == pytest.approx(want, rel=1e-6)
    assert w[0] == s.idle and w[-1] == s.overspeed
    band = next(r for r in envelope.runs(spec, needs.clamping, setup) if r.kind == "band")
    slope = np.diff(band.cycle.engine_speed) / np.diff(band.cycle.time)
    assert np.max(np.abs(slope)) <= spec.engine.max_acceleration * (1 + 1e-9)


def test_the_envelope_set_has_every_load_case_and_every_load_step(reference, setup):
    from cvtsize.stages.simulation import envelope

    loaded, _, needs = reference
    runs = envelope.runs(loaded.spec, needs.clamping, setup)
    cases = [c.name for c in loaded.spec.load_cases]
    assert [r.name for r in runs if r.kind == "band"] == [f"band, {c}" for c in cases]
    assert [r.kind for r in runs].count("slow") == 1
    steps = [r for r in runs if r.kind == "steps"]
    assert len(steps) == 2
    order = steps[0].cycle.source.split(": ", 1)[1].split(" → ")
    pairs = set(zip(order[:-1], order[1:]))
    assert pairs == {(a, b) for a in cases for b in cases if a != b}   # each step once
    assert len(order) - 1 == len(pairs)


# --- the pump's limit, the sensor's closed form -----------------------------------------
def test_a_ramp_faster_than_the_pump_shifts_at_the_pumps_flow(reference, setup):
    """A 1500 rpm/s ramp from idle down-shifts: the secondary fills.  Where the run is
    flow-limited its ṙ is q_net / (A_s · 2 tan β · |dR_s/dr|), with q_net = V_d n η_vol −
    clutch − lubrication − leakage (the pump on the generator shaft: n its speed in the
    series) and A_s = π (r_o² − r_i²), all from the spec and the geometry stage here."""
    from cvtsize.sim import run as sim_run
    from cvtsize.sim.records import F_FLOW

    loaded, rr, _ = reference
    spec = loaded.spec
    o = sim_run.run(setup, _ramp(550, 900, 1500), output_interval=setup.step)
    S = o.series
    flow = (S[:, _col("flags")].astype(int) & F_FLOW) > 0
    assert flow.sum() > 20
    h, hyd = spec.hydraulics, rr.stage("hydraulics").result
    n_pump = S[:, _col("generator_speed")] / (2 * math.pi) * h.pump.speed_ratio
    q_net = (hyd.displacement * n_pump * h.pump.volumetric_efficiency
             - h.clutch_flow - h.lubrication_flow - h.leakage_flow)
    g = spec.actuation.secondary.piston_geometry
    A_s = math.pi * (g.outer_radius ** 2 - g.inner_radius ** 2)
    geo = rr.stage("geometry").result.solved
    r = S[:, _col("ratio")]
    dRs = geo.at(r)["dradius_secondary_dratio"]
    limit = -q_net / (A_s * 2 * math.tan(spec.variator.half_sheave_angle) * np.abs(dRs))
    rdot = np.gradient(r, S[:, 0])
    inner = flow & np.roll(flow, 1) & np.roll(flow, -1)
    assert np.median(np.abs(rdot[inner] / limit[inner] - 1)) < 2e-3
    assert np.all(rdot[~flow] >= limit[~flow] * (1 + 1e-2))   # never faster than the pump


def test_the_controllers_acceleration_is_a_filtered_delayed_derivative(reference, setup):
    """A step of ω̇_e from 0 to a at t_0: the sensed value is a (1 − exp(−(t − t_0 − D)/τ))
    from t_0 + D on (the filter's discrete form is exact at the steps), 0 before."""
    from cvtsize.sim import run as sim_run

    sensor = reference[0].spec.simulation.acceleration_sensor
    D, tau = sensor.delay, sensor.time_constant
    a = 300 * RPM
    o = sim_run.run(setup, _ramp(800, 900, 300, hold=0.5), output_interval=setup.step)
    S = o.series
    t, sensed = S[:, 0], S[:, _col("acceleration_sensed")]
    t0 = 0.5
    after = (t > t0 + D + 2 * setup.step) & (t < t0 + 0.3)
    want = a * (1 - np.exp(-(t[after] - t0 - D) / tau))
    assert np.max(np.abs(sensed[after] - want)) < 2e-3 * a
    assert np.all(np.abs(sensed[t < t0 + D - setup.step]) < 1e-9 * a)


# --- no frozen ratio --------------------------------------------------------------------
def test_a_slow_ramp_across_the_band_holds_the_tolerance_and_reaches_both_ends(reference):
    """The slow ramp (≤ 100 rpm/s) of the reference's envelope set: within the tolerance, and
    the ratio at each end is the closed form ω_g,ref/(r_bi r_bf ω_e) — the run does not hold
    the ratio where σ_Ide ≤ 0 (below r ≈ 0.474) but runs the fallback, and says so."""
    loaded, rr, _ = reference
    res = rr.stage("simulation").result
    slow = next(r for r in res.runs if r.kind == "slow")
    assert slow.engine_acceleration_max <= 100 * RPM * (1 + 1e-6)
    assert slow.time_outside == 0 and slow.max_deviation < 0.01
    assert slow.time_shift_model_out > 1.0
    S = res.envelope_series[slow.name]
    kin = rr.stage("kinematics").result
    c = kin.initial_belt_ratio * kin.final_belt_ratio
    w = S[:, _col("engine_speed")]
    r = S[:, _col("ratio")]
    top = np.argmax(w)
    assert r[top] == pytest.approx(loaded.spec.load.speed / (c * w[top]), rel=2e-3)
    assert r[-1] == pytest.approx(loaded.spec.load.speed / (c * w[-1]), rel=2e-3)
    check = _check(rr.stage("simulation"), "simulation.model_validity")
    assert check.severity == "warning" and not check.passed
    assert "held at their last valid value" in check.message


def test_the_hold_fallback_holds_the_constants_of_the_nearest_valid_ratio(reference):
    """models/shift/validity.py on the reference's σ_Ide: valid on fitted_on.ratio ∩ σ > 0;
    outside it σ of the nearest valid ratio (table 2.1's first segment at r = 0.5: 2e-8)."""
    from cvtsize.models.shift import validity
    from cvtsize.models.shift.ide import Ide

    loaded = reference[0]
    model = Ide.from_control(loaded.spec.control.sigma_ide)
    r = np.array([0.41, 0.45, 0.474, 0.5, 1.0, 2.0, 2.2])
    assert validity.valid(model, r).tolist() == [False, False, False, True, True, True, False]
    (sigma,) = validity.constants(model, r, "hold")
    assert sigma[:3] == pytest.approx([7.8e-7 * 0.5 - 3.7e-7] * 3, rel=1e-12)
    assert sigma[-1] == pytest.approx(19e-7 * 2.0 - 20e-7, rel=1e-12)
    (raw,) = validity.constants(model, r, None)
    assert np.isnan(raw[[0, 1, 2, 6]]).all() and raw[3] == pytest.approx(2e-8)


# --- the corners that decide -------------------------------------------------------------
def test_the_slowest_plant_decides_the_tolerance_and_the_lowest_mu_the_slip(reference):
    loaded, rr, _ = reference
    res = rr.stage("simulation").result
    u = loaded.spec.simulation.uncertainty
    assert len(res.corners) == 2 ** 5
    worst = max(res.corners, key=lambda c: c.max_deviation)
    assert f"plant_shift_scale = {u.plant_shift_scale[0]:.3g}" in worst.corner
    slip = min(res.corners, key=lambda c: c.slip_safety_min)
    assert f"μ = {u.traction_coefficient[0]:.3g}" in slip.corner
    tol = _check(rr.stage("simulation"), "simulation.tolerance")
    assert f"plant_shift_scale = {u.plant_shift_scale[0]:.3g}" in tol.message
    slipping = _check(rr.stage("simulation"), "simulation.no_slip")
    assert f"μ = {u.traction_coefficient[0]:.3g}" in slipping.message


def test_the_plants_mu_sets_its_slip_margin(reference, setup):
    """A plant of μ = 0.08 under a controller clamping for 0.09: its s_f against slip, from
    the series here — F / (cos β τ_s / (2 μ R_s)), τ_s = P/(η_bf ω_s) — is the reported one."""
    from dataclasses import replace

    from cvtsize.sim import run as sim_run
    from cvtsize.stages.simulation import corners
    from cvtsize.stages.simulation.result import summary

    loaded, rr, _ = reference
    spec = loaded.spec
    plant = corners.corners(spec.model_copy(update={"simulation": spec.simulation.model_copy(
        update={"uncertainty": spec.simulation.uncertainty.model_copy(update={
            "plant_shift_scale": None, "kappa_error": None, "valve_gain": None,
            "valve_delay": None})})}), setup)[1]
    assert plant.label == "μ = 0.08"
    o = sim_run.run(plant.setup, _ramp(1400, 1000, 400), output_interval=setup.step)
    s = summary("r", "band", plant.label, o, plant.setup.params.variator.slip_scale)
    S = o.series
    kin = rr.stage("kinematics").result
    w_s = kin.initial_belt_ratio * S[:, _col("engine_speed")] * S[:, _col("ratio")]
    tau = S[:, _col("load_power")] / (spec.drive.final_belt.efficiency * w_s)
    R_s = rr.stage("geometry").result.solved.at(S[:, _col("ratio")])["radius_secondary"]
    F_min = math.cos(spec.variator.half_sheave_angle) * tau / (2 * 0.08 * R_s)
    sf = np.minimum(S[:, _col("force_primary")], S[:, _col("force_secondary")]) / F_min
    assert s.slip_safety_min == pytest.approx(sf.min(), rel=1e-5)   # R_s: the kernel's table
    assert s.slip_safety_min == pytest.approx(s.safety_min * 0.08 / 0.09, rel=1e-12)
    _ = replace   # (the corner is the Setup with another record: nothing else changed)


def test_a_valve_delay_corner_runs_whole_steps_rounded_outward(reference, setup):
    from cvtsize.stages.simulation import corners

    spec = reference[0].spec
    u = spec.simulation.uncertainty.model_copy(update={
        "plant_shift_scale": None, "kappa_error": None, "valve_gain": None,
        "traction_coefficient": None})
    spec = spec.model_copy(update={"simulation": spec.simulation.model_copy(
        update={"uncertainty": u})})
    lo, hi = corners.corners(spec, setup)[1:]
    h = setup.step
    assert lo.setup.params.loops.delay_n == math.floor(u.valve_delay[0] / h + 1e-9)
    assert hi.setup.params.loops.delay_n == math.ceil(u.valve_delay[1] / h - 1e-9)
    assert lo.setup.params.loops.delay_n * h <= u.valve_delay[0]
    assert hi.setup.params.loops.delay_n * h >= u.valve_delay[1]
    assert "run as 2 steps" in lo.label and "run as 5 steps" in hi.label


def test_runs_on_threads_give_the_serial_results(setup):
    from cvtsize.sim import run as sim_run

    jobs = [sim_run.Job(setup, _ramp(550 + 100 * k, 1500, 300 + 50 * k), output_interval=0.01)
            for k in range(4)]
    serial = sim_run.batch(jobs, threads=1)
    threaded = sim_run.batch(jobs, threads=2)
    for a, b in zip(serial, threaded):
        assert a.metrics == b.metrics
        assert np.array_equal(a.series, b.series)
