"""Every number the README states is asserted here, with a stated tolerance.

Each claim is a pattern that must occur in the README (its numbers captured) and the route
that computes those numbers now: a run of a bundled spec, a spec value, or a constant of the
code.  Change a result and the README claim fails; change the README and this fails.

Not claims: equation and figure numbers, the example error lines, goals ("goal ≤ 100 ms"),
and the Performance section's timings — those are the benchmark scripts' to measure
(tests/benchmarks/), never a timed test's.
"""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from conftest import ROOT, RPM, SPEC

README = (ROOT / "README.md").read_text()
TRUCK = ROOT / "specs" / "scvt-truck.yaml"
GAINS = ROOT / "specs" / "cs-pto-thesis-gains.yaml"


@pytest.fixture(scope="module")
def runs():
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    return {"pto": run(load_spec(SPEC)), "scvt": run(load_spec(TRUCK)),
            "gains": run(load_spec(GAINS))}


def _variant(tmp_path, path, old, new):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    text = path.read_text()
    assert old in text
    f = tmp_path / path.name
    f.write_text(text.replace(old, new, 1))
    return run(load_spec(f))


def _check(run, cid):
    return next(c for c in run.checks if c.id == cid)


def _claim(pattern):
    """The numbers the README states where ``pattern`` matches (its groups, as floats)."""
    m = re.search(pattern, README, flags=re.S)
    assert m, f"README no longer says: {pattern}"
    return [float(g.replace("−", "-").replace(" ", "")) for g in m.groups()]


def _agree(stated, now, rel=None, abs_=None):
    for s, v in zip(stated, now):
        assert s == pytest.approx(v, rel=rel, abs=abs_), (stated, now)


# --- kinematics, clamping ----------------------------------------------------------------
def test_belt_ratios(runs):
    k = runs["pto"].stage("kinematics").result
    _agree(_claim(r"`r_bi = ([\d.]+)` and `r_bf = ([\d.]+)`"),
           (k.initial_belt_ratio, k.final_belt_ratio), abs_=1e-9)


def test_the_thesis_strategy_slips(tmp_path):
    run = _variant(tmp_path, SPEC, "speed_side_floor: true", "speed_side_floor: false")
    cl = run.stage("clamping").result
    rated, peak = cl.cases[0].arrangements[1], cl.cases[2].arrangements[1]
    i_idle = cl.band_labels.index("idle")
    _agree(_claim(r"secondary at s_f = ([\d.]+) at idle \(([\d.]+) for the 120"),
           (rated.safety[i_idle], peak.safety_min), abs_=5e-4)
    assert not _check(run, "clamping.no_slip.rated.down").passed


def test_the_fit_is_used_outside_its_range(runs):
    cl = runs["pto"].stage("clamping").result
    psi, r = _claim(r"runs the fit at Ψ_s ≈ ([\d.]+) \(30 kW\) and down to r = ([\d.]+)")
    _agree([psi], [cl.cases[0].arrangements[0].psi_secondary[0]], abs_=0.005)
    _agree([r], [cl.ratio.min()], abs_=0.005)


# --- hydraulics --------------------------------------------------------------------------
def test_cruise_demand_and_baseline(runs):
    h = runs["pto"].stage("hydraulics").result
    i = h.band_labels.index("cruise")
    xdot = max(abs(h.axial_speed_primary_dec[i]), abs(h.axial_speed_secondary_acc[i]))
    _agree(_claim(r"1200 rpm/s at cruise gives ([\d.]+) mm/s and ([\d.]+) L/min"),
           (xdot * 1e3, h.shift_flow[i] * 6e4), abs_=0.05)
    _agree(_claim(r"10 L/min at 40 bar, η 0\.98 → (\d+) W"), [h.baseline_power], abs_=0.5)


def test_a_flat_acceleration_needs_twice_the_flow_at_idle(tmp_path):
    run = _variant(tmp_path, SPEC, "acceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]",
                   "acceleration: [1200 rpm/s, 1200 rpm/s, 1200 rpm/s]")
    h = run.stage("hydraulics").result
    (stated,) = _claim(r"A flat\s+1200 rpm/s would need about (\d+) mm/s at idle")
    assert stated == pytest.approx(h.axial_speed_secondary_acc[0] * 1e3, abs=1.5)


# --- control -----------------------------------------------------------------------------
def test_sigma_sign_change():
    (r0,) = _claim(r"negative below r ≈ ([\d.]+)")
    assert r0 == pytest.approx(3.7 / 7.8, abs=5e-4)


def test_the_reference_control_design(runs):
    ctl = runs["pto"].stage("control").result
    n_valid, n_grid, n_bad, w_bad, n_floored = _claim(
        r"designed on (\d+) of its (\d+) linearizations \(30 grid points × up/down; the (\d+) at\s+"
        r"(\d+) rpm have σ_Ide ≤ 0; (\d+) down-shift points are floored")
    assert n_valid == sum(p.valid for p in ctl.points) and n_grid == len(ctl.points)
    assert n_bad == sum("σ_Ide" in p.excluded for p in ctl.points) and w_bad == 2500
    assert n_floored == sum(p.arrangement == "down, floored" for p in ctl.points)
    Kh, ti_h, lo_h, hi_h, db_h, Kv, ti_v, lo_v, hi_v, db_v, nf = _claim(
        r"C_h = ([\d.e-]+) 1/N,\s+T_i = ([\d.]+) s \(feasible ([\d.e-]+) … ([\d.e-]+) 1/N, ±([\d.]+) dB\) "
        r"and C_v = (\d+) N/\(rad/s\),\s+T_i = ([\d.]+) s \(feasible (\d+) … (\d+) N/\(rad/s\), "
        r"±([\d.]+) dB\), on (\d+) frequencies")
    (ilo, ihi), = ctl.inner.intervals
    (olo, ohi), = ctl.outer.intervals
    _agree((Kh, lo_h, hi_h), (ctl.inner.gain, ilo, ihi), rel=0.01)
    _agree((Kv, lo_v, hi_v), (ctl.outer.gain, olo, ohi), rel=0.005)
    _agree((ti_h, ti_v), (ctl.inner.integral_time, ctl.outer.integral_time), rel=0.02)
    _agree((db_h, db_v), (10 * math.log10(ihi / ilo), 10 * math.log10(ohi / olo)), abs_=0.05)
    assert nf == ctl.frequency_count


def test_the_thesis_gains(runs):
    run = runs["gains"]
    ctl = run.stage("control").result
    n, gm, sh = _claim(r"stable at all (\d+) design points but misses.*?its gain margin is ([\d.]+) dB "
                       r"at the two open-loop-unstable points.*?reaches only\s+(−[\d.]+) dB")
    design = [p for p in ctl.points if p.valid]
    assert n == len(design) and all(p.stable for p in design)
    assert all(p.speed_margin < 0 and p.disturbance_margin < 0 for p in design)
    unstable = [p for p in design if p.open_loop_unstable]
    assert len(unstable) == 2
    _agree([gm], [min(min(p.gain_margin_upper, p.gain_margin_lower) for p in unstable)], abs_=0.05)
    _agree([sh], [ctl.valves[0].sensitivity], abs_=0.05)
    _agree(_claim(r"C_h = ([\d.]+) read per bar\s+over the (\d+) cm² piston, C_v = (\d+) read"),
           (0.01, 117, 80), rel=0.01)


def test_control_constants():
    from cvtsize.physics import control as ctl
    from cvtsize.units import to_unit

    assert _claim(r"1 N/\(rad/s\) = ([\d.]+) N/rpm")[0] == pytest.approx(to_unit(1.0, "N/rpm"), abs=5e-5)
    lo, stab, need = _claim(r"From 1/(\d+) of the lowest band.*?up to (\d+)× the gain.*?and (\d+)× "
                            r"the bound's need")
    assert (stab, need) == (ctl.STABILITY_HEADROOM, ctl.GAIN_HEADROOM) and lo == 1000
    (step,) = _claim(r"the delay turns < ([\d.]+) rad per step")
    assert step == 0.25
    g, pm = _claim(r"default (\d+) dB and (\d+)°\)")
    from cvtsize.spec.model import Margins
    assert (g, pm) == (Margins().gain, round(math.degrees(Margins().phase)))


def test_the_literal_valve_reading_is_a_15_ms_delay():
    """−600° at 100 Hz less the 5 Hz lag's phase there, as a pure delay."""
    (T,) = _claim(r"−600° at 100 Hz would mean a ~(\d+) ms delay")
    lag = math.degrees(math.atan(100 / 5))
    assert T == pytest.approx((600 - lag) / 360 / 100 * 1e3, abs=1.0)


# --- series CVT --------------------------------------------------------------------------
def test_the_series_cvt(runs):
    res = runs["scvt"].stage("series").result
    full, peak = res.cases
    cov, a, b = _claim(r"gives coverage ([\d.]+) = ([\d.]+) × ([\d.]+)")
    _agree((cov, a, b), (res.coverage, res.coverage_a, res.coverage_b), abs_=0.005)
    (sf,) = _claim(r"s_f ≥ ([\d.]+) on all four pulleys")
    assert min(c.safety_min for c in res.cases) >= sf * (1 - 1e-9)
    we, r0, p_od, F_sB, F_pA, p_max = _claim(
        r"At full load \((\d+) rpm\).*?from r = ([\d.]+) up its chamber is at\s+zero pressure.*?— "
        r"([\d.]+) bar at OD\s+\(F_sB ([\d.]+) kN, F_pA ([\d.]+) kN\)\. At most ([\d.]+) bar")
    zero = [i for i, bnd in enumerate(full.binding) if bnd != "safety factor"]
    _agree([we], [full.engine_speed / RPM], abs_=0.5)
    _agree([r0], [res.ratio[zero[0]]], abs_=0.005)
    _agree((p_od, F_sB, F_pA), (full.pressure_primary_a[-1] / 1e5, full.force_secondary_b[-1] / 1e3,
                                full.force_primary_a[-1] / 1e3), abs_=0.05)
    _agree([p_max], [max(c.pressure_max for c in res.cases) / 1e5], abs_=0.05)
    dp_s, dp_p, servo, hold, valve, spread = _claim(
        r"shift pump's\s+Δp reaches ([\d.]+) bar \(full load\), the pressure pump's ([\d.]+) bar "
        r"\(torque peak\); ~([\d.]+) kW.*?\((\d+) W\s+holding\) against ([\d.]+) kW for the valve\s+"
        r"system, and a shift-model spread of (\d+) %")
    assert (res.shift_pump_case, res.pressure_pump_case) == ("full load", "torque peak")
    _agree((dp_s, dp_p), (res.shift_pump_pressure.max() / 1e5, res.pressure_pump_pressure.max() / 1e5),
           abs_=0.05)
    _agree((servo, valve), (res.servo_power_max / 1e3, res.valve_power / 1e3), abs_=0.05)
    _agree([hold], [res.servo_power_hold], abs_=0.5)
    _agree([spread], [res.shift_model_spread * 100], abs_=0.5)


# --- inputs the README quotes: they are the bundled specs' --------------------------------
def test_quoted_inputs_are_the_specs(runs):
    from cvtsize.spec import load_spec

    pto, truck = load_spec(SPEC).spec, load_spec(TRUCK).spec
    idle, over, g = _claim(r"Diesel engine \((\d+) … (\d+) rpm\) and a generator held at\s+(\d+) rpm")
    _agree((idle, over, g), (pto.engine.speeds.idle / RPM, pto.engine.speeds.overspeed / RPM,
                             pto.load.speed / RPM), abs_=1e-6)
    cs, P = _claim(r"with the thesis's c_s = ([\d.]+) at (\d+) kW")
    _agree((cs, P), (pto.clamping.c_s, pto.load.power / 1e3), abs_=1e-9)
    tq, pw, cov = _claim(r"DAF LF45: (\d+) N·m, (\d+) kW, coverage ([\d.]+)")
    _agree((tq, pw, cov), (truck.driveline.max_torque, truck.driveline.max_power / 1e3,
                           truck.driveline.required_coverage), abs_=1e-9)
    grid = pto.control.grid
    lo, hi, alo, ahi = _claim(r"ω_e ∈ \{(\d+) … (\d+)\} rpm × ω̇_e ∈ \{(−\d+) … (\d+)\} rpm/s")
    _agree((lo, hi, alo, ahi), (min(grid.engine_speed) / RPM, max(grid.engine_speed) / RPM,
                                min(grid.engine_acceleration) / RPM,
                                max(grid.engine_acceleration) / RPM), abs_=1e-6)
    assert np.isclose(_claim(r"limits\s+the loaded engine to (\d+) rpm/s at idle")[0],
                      pto.hydraulics.acceleration.acceleration[0] / RPM)


def test_output_conventions():
    from cvtsize import diff
    from cvtsize.report import jsonout

    rel, abs_ = _claim(r"by more than ([\d.e-]+) relative\s+and ([\d.e-]+) absolute")
    assert (rel, abs_) == (diff.REL_TOL, diff.ABS_TOL)
    rows, budget, limit = _claim(r"at most (\d+) rows each.*?under ([\d ]+) characters \(a GitHub "
                                 r"comment holds ([\d ]+)\)")
    assert (rows, budget) == (diff.ROWS_PER_STAGE, diff.BUDGET) and limit == 65536
    assert _claim(r"Numbers have (\d+)\s+significant digits")[0] == 10
    assert jsonout._num(1.23456789012345) == 1.234567890
    assert _claim(r"Numbers\s+carry (\d+) significant digits")[0] == 10
    assert "The document is indented by two spaces" in README
    text = jsonout.dumps({"a": {"b": [1.5, 2.5]}, "c": "x"})
    assert text.splitlines()[1:3] == ['  "a": {', '    "b": [1.5, 2.5]'], text


# --- the drive-cycle and envelope simulation -------------------------------------------
@pytest.fixture(scope="module")
def whtc():
    """The reference spec with its simulation section: the run, and variants of its
    simulation section through the stage on the same stage results (``which``: the runs)."""
    import dataclasses

    from cvtsize.pipeline import needs_of, run
    from cvtsize.spec import load_spec
    from cvtsize.stages import simulation as stage
    from cvtsize.stages.simulation import checks
    from conftest import REFERENCE

    loaded = load_spec(REFERENCE)
    ref = run(loaded)
    needs = needs_of(stage, [s.result for s in ref.stages])

    def variant(which=("cycle", "envelope"), envelope=None, uncertainty=None, **update):
        sim = loaded.spec.simulation
        if envelope:
            update["envelope"] = sim.envelope.model_copy(update=envelope)
        if uncertainty is False:     # the nominal plant only
            update["uncertainty"] = None
        elif uncertainty:
            update["uncertainty"] = sim.uncertainty.model_copy(update=uncertainty)
        spec = loaded.spec.model_copy(update={"simulation": sim.model_copy(update=update)})
        res, effects = stage.verdict(dataclasses.replace(loaded, spec=spec), needs, which)
        return res, {c.id: c for c in checks.checks(spec, res, effects)}

    return ref, variant


def _worst(runs, nominal):
    """(largest deviation, its run; least s_f; least slip s_f; longest slip; longest outside)
    over the nominal plant's runs or every plant's."""
    rs = [r for r in runs if (r.corner == "nominal") == nominal or not nominal]
    dev = max(rs, key=lambda r: r.max_deviation)
    return (dev, min(r.safety_min for r in rs), min(r.slip_safety_min for r in rs),
            max(r.time_slipping for r in rs), max(r.time_outside for r in rs))


def test_the_simulation_step(whtc):
    ref, _ = whtc
    res = ref.stage("simulation").result
    step, ms, n = _claim(r"crossover period \(([\d.]+) ms, the (\d+) ms delay in (\d) steps")
    _agree([step, ms, n], [res.step * 1e3, 2.0, res.delay_steps], rel=1e-4)
    _agree(_claim(r"time series \(CSV, figure\) every `output_interval` \((\d+) ms\)"),
           [res.output_interval * 1e3], rel=1e-9)


def test_the_reference_over_the_whtc(whtc):
    ref, _ = whtc
    r = ref.stage("simulation").result
    (n_runs, T, n_corners, lo, hi, acc) = _claim(
        r"The verdict is (\d+) runs: the WHTC\s+\((\d+) s\) and the envelope set on the nominal "
        r"plant and on the (\d+) corners of its uncertainty\s+set, covering (\d+) … (\d+) rpm and "
        r"\|ω̇_e\| up to (\d+) rpm/s")
    assert n_runs == len(r.every_run) and n_corners == len(r.corners)
    _agree([T], [r.duration], abs_=1)
    _agree([lo, hi, acc], [r.covered_engine_speed[0] / RPM, r.covered_engine_speed[1] / RPM,
                           r.covered_engine_acceleration / RPM], rel=2e-3)
    (dev, when, rms, outside, sp, ss, cmd, pp, ps, pl, energy, mean, base, saving) = _claim(
        r"over the WHTC the generator speed stays within ([\d.]+) % of 3000 rpm \(at ([\d.]+) s; "
        r"RMS\s+([\d.]+) %\), (\d+) s outside ±5 %; least s_f ([\d.]+) on the primary and "
        r"([\d.]+) on the secondary \(the\s+floored σ side, commanded at ([\d.]+)\), no slip; "
        r"peak pressures ([\d.]+) bar primary, ([\d.]+) bar\s+secondary, ([\d.]+) bar line.*?"
        r"actuation takes (\d+) kJ, a mean of (\d+) W against the constant-flow\s+system's "
        r"(\d+) W: a saving of (\d+) W")
    _agree([dev, rms], [100 * r.max_deviation, 100 * r.rms_deviation], rel=0.03)
    _agree([when], [r.max_deviation_time], abs_=0.1)
    assert outside == r.time_outside == 0 and r.time_slipping == 0
    _agree([sp, ss, cmd], [r.safety_primary_min, r.safety_secondary_min, r.floor_command],
           abs_=5e-4)
    _agree([pp, ps, pl], [r.pressure_primary_max / 1e5, r.pressure_secondary_max / 1e5,
                          r.line_pressure_max / 1e5], abs_=0.05)
    _agree([energy, mean, base, saving], [r.actuation_energy / 1e3, r.actuation_power_mean,
                                          r.baseline_power, r.saving_mean], abs_=0.5)
    assert r.time_flow_limited == r.time_end_stop == r.time_pressure_line == 0
    assert r.time_pressure_zero == 0 and r.time_out_of_band == 0
    assert r.time_kappa_out == pytest.approx(r.duration)
    lo, hi = _claim(r"\(Ψ_s ≈ ([\d.]+) …\s+([\d.]+) against")
    sf_s = r.series[:, r.channels.index("safety_secondary")]
    _agree([lo, hi], [1 / sf_s.max(), 1 / sf_s.min()], abs_=0.005)


def test_the_reference_over_the_envelope_and_its_corners(whtc):
    ref, _ = whtc
    stage_out = ref.stage("simulation")
    r = stage_out.result
    dev, sf = _claim(r"over the envelope on the nominal plant the largest deviation is ([\d.]+) %"
                     r" \('band, start-up\s+peak'\) and the least s_f ([\d.]+)")
    d, least, _, _, _ = _worst(r.every_run, nominal=True)
    _agree([dev, sf], [100 * d.max_deviation, least], abs_=5e-4 * 10)
    assert d.name == "band, start-up peak"
    scale, worst, sf_req, slip, mu = _claim(
        r"decided by the slowest plant, plant_shift_scale = ([\d.]+):\s+([\d.]+) % at worst.*?"
        r"the least s_f against s_f,req is ([\d.]+);.*?the lowest μ decides: ([\d.]+) \(μ = "
        r"([\d.]+)\)")
    d, least, least_slip, _, _ = _worst(r.every_run, nominal=False)
    _agree([worst, sf_req, slip], [100 * d.max_deviation, least, least_slip], abs_=5e-3)
    assert f"plant_shift_scale = {scale:g}" in d.corner
    low_mu = min(r.every_run, key=lambda x: x.slip_safety_min)
    assert f"μ = {mu:g}" in low_mu.corner
    line, flow = _claim(r"lifting them gives back\s+([\d.]+) % and ([\d.e-]+) % of generator speed")
    for cid, stated in (("pressure_line", line), ("flow", flow)):
        c = next(x for x in stage_out.checks if x.id == f"simulation.saturation.{cid}")
        assert c.passed
        _agree([stated], [c.value / 100 * 5.0], rel=0.1)      # % of the ±5 % band → of speed


def test_what_would_change_the_verdict(whtc):
    _, variant = whtc
    env = ("envelope",)
    res, chk = variant(which=env, floor_margin=0.0)
    nom, corner = _claim(r"undershoot: least s_f ([\d.]+) on the nominal plant's envelope and "
                         r"([\d.]+) in the corners")
    _agree([nom, corner], [_worst(res.every_run, True)[1], _worst(res.every_run, False)[1]],
           abs_=5e-4)
    assert not chk["simulation.safety"].passed
    res, chk = variant(which=env, uncertainty=False, envelope=dict(load_step_time=0.0))
    sf, ms = _claim(r"the\s+secondary slips, s_f ([\d.]+) for (\d+) ms")
    _, least, _, slip, _ = _worst(res.every_run, True)
    _agree([sf, ms], [least, 1e3 * slip], abs_=5e-4 * 1e3)
    assert not chk["simulation.no_slip"].passed
    res, chk = variant(which=env, envelope=dict(corner_time=0.0))
    nom, corner, ms = _claim(r"\(`corner_time: 0`\): s_f ([\d.]+) on\s+the nominal plant, "
                             r"([\d.]+) in the corners \(a slip of (\d+) ms\)")
    _agree([nom, corner], [_worst(res.every_run, True)[1], _worst(res.every_run, False)[1]],
           abs_=5e-4)
    _agree([ms], [1e3 * _worst(res.every_run, False)[3]], abs_=1)
    for lo, hi, dev_pat in ((0.6, 1.4, r"plant_shift_scale 0.6 … 1.4 leaves the generator ([\d.]+) %"
                                       r"\s+slow in 'band, start-up peak' \(([\d.]+) s outside"),
                            (0.5, 2.0, r"0.5 … 2, (\d+) % \(([\d.]+) s\)")):
        res, chk = variant(which=env, uncertainty=dict(plant_shift_scale=[lo, hi]))
        dev, out = _claim(dev_pat)
        d, _, _, _, longest = _worst(res.every_run, False)
        _agree([dev, out], [100 * d.max_deviation, longest], rel=0.05)
        assert not chk["simulation.tolerance"].passed
    res, chk = variant(which=env, feedforward=False, uncertainty=False)
    dev, out = _claim(r"the tolerance on the nominal plant, ([\d.]+) % at worst \(([\d.]+) s outside\)")
    d, _, _, _, longest = _worst(res.every_run, True)
    _agree([dev, out], [100 * d.max_deviation, longest], rel=0.05)
    res, chk = variant(which=env, switch_blend=0.0)
    (sf,) = _claim(r"\(`switch_blend: 0`\): least s_f ([\d.]+) on the nominal")
    _agree([sf], [_worst(res.every_run, True)[1]], abs_=5e-4)
    assert _worst(res.every_run, False)[3] > 0 and not chk["simulation.no_slip"].passed


def test_halving_the_step(whtc):
    _, variant = whtc
    one, _ = variant(which=("cycle",), start=100.0, duration=60.0)
    half, _ = variant(which=("cycle",), start=100.0, duration=60.0, step=one.step / 2)
    _agree(_claim(r"halving the step\s+moves the largest deviation by ([\d.]+) %"),
           [100 * abs(half.max_deviation / one.max_deviation - 1)], abs_=0.05)


# --- identification ------------------------------------------------------------------------
def test_the_slip_criterions_constants():
    from cvtsize.ident import slip

    first, last, ref, measured, thr = _claim(
        r"e_θ = Σ_\{i=(\d+)…(\d+)\} \|θ_ref − ∠G_BLA,i\(1,1\)\| \(eq\. 3\.32\) with θ_ref = (\d+)° "
        r"\(eq\. 3\.32;\s+fig\. 3\.15 measured ~(\d+)°: `--slip-reference`\) and macro-slip above "
        r"(\d+)°")
    assert (first, last, ref, thr) == (*slip.BINS, slip.THETA_REF, slip.THRESHOLD)
    assert measured == 100


def test_the_readme_excite_line_runs(tmp_path, runner, monkeypatch):
    """The identification example's `cvtsize excite …` line, as written."""
    import shlex

    from cvtsize.cli import app

    line = next(ln for ln in README.splitlines() if ln.startswith("cvtsize excite -o exc.csv"))
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, shlex.split(line)[1:])
    assert r.exit_code == 0, r.output
    import json

    desc = json.loads((tmp_path / "exc.json").read_text())
    assert desc["f0_hz"] == 0.5 and desc["band_hz"] == [0.5, 400] and len(desc["lines"]) == 800


# --- hostile input -----------------------------------------------------------------------
def _schema_of(model, name):
    """A field's JSON schema (the numeric branch, display units) and its usual range."""
    prop = model.model_json_schema()["properties"][name]
    prop = prop.get("allOf", [prop])[0] if "anyOf" not in prop else prop
    num = next(b for b in prop["anyOf"] if b.get("type") == "number")
    return num, prop.get("x-usual")


def test_the_loader_and_size_limits():
    from cvtsize.spec import consistency, frf, loader

    (size,) = _claim(r"A spec is at most ([\d ]+) bytes, one YAML document")
    (depth,) = _claim(r"nested at most\s+(\d+) levels")
    (nodes,) = _claim(r"and at most ([\d ]+) values once its aliases are expanded")
    assert (size, depth, nodes) == (loader.MAX_BYTES, loader.MAX_DEPTH, loader.MAX_NODES)
    (freqs,) = _claim(r"frequency grid is at most ([\d ]+)\s+frequencies")
    (steps,) = _claim(r"a simulation at most ([\de]+) fixed steps")
    assert (freqs, steps) == (consistency.MAX_FREQUENCIES, consistency.MAX_SIM_STEPS)
    db, hz = _claim(r"FRF magnitudes beyond (\d+) dB, frequencies beyond ([\de]+) Hz")
    assert (db, hz) == (frf.MAX_DB, frf.MAX_FREQUENCY_HZ)


def test_the_physical_and_usual_ranges():
    from cvtsize.spec.model import ActuationSpec, VariatorSpec
    from cvtsize.units import PHYSICAL, to_unit

    beta, usual = _schema_of(VariatorSpec, "half_sheave_angle")
    lo, hi = _claim(r"β in \((\d+)°, (\d+)°\)")
    assert (lo, hi) == (beta["exclusiveMinimum"], beta["exclusiveMaximum"])
    assert _claim(r"\(β (\d+)–(\d+)°") == usual
    mu, usual = _schema_of(VariatorSpec, "traction_coefficient")
    assert (mu["exclusiveMinimum"], mu["exclusiveMaximum"]) == (0, 1)
    assert _claim(r"μ ([\d.]+)–([\d.]+), oil") == usual
    rho, usual = _schema_of(ActuationSpec, "oil_density")
    assert _claim(r"of real oils \((\d+) … ([\d ]+) kg/m³\)") == [rho["minimum"], rho["maximum"]]
    assert _claim(r"oil (\d+)–([\d ]+) kg/m³") == usual
    a, usual = _schema_of(VariatorSpec, "centre_distance")
    assert _claim(r"a centre distance of\s+(\d+)–(\d+) mm") == usual
    rpm, m, bar, mw = _claim(r"\(([\d ]+) rpm, (\d+) m, ([\d ]+) bar, (\d+) MW, …: `units\.PHYSICAL`\)")
    assert rpm == pytest.approx(to_unit(PHYSICAL["angular_speed"], "rpm"))
    assert (m, bar, mw) == (PHYSICAL["length"], to_unit(PHYSICAL["pressure"], "bar"),
                            to_unit(PHYSICAL["power"], "MW"))


def test_the_fuzz_suite_as_described():
    import fuzz
    import test_fuzz

    bases, classes = _claim(r"the bundled specs \((\d+) bases:.*?across (\d+) mutation classes")
    assert (bases, classes) == (len(fuzz.BASES), len(fuzz.CLASSES))
    limit, with_cycle = _claim(r"at most (\d+) s per case, (\d+) s with the drive cycle,")
    assert (limit, with_cycle) == (fuzz.LIMIT, fuzz.limit_of("cs-pto-sim"))
    (cases,) = _claim(r"\(`tests/test_fuzz\.py`: (\d+)\s+hypothesis cases")
    assert cases == test_fuzz.CASES
    (long_cases,) = _claim(r"python tests/fuzz_long\.py --cases (\d+) --jobs 2")
    (marked,) = _claim(r"CVTSIZE_FUZZ_LONG_CASES=(\d+) by default")
    assert long_cases == marked == test_fuzz.LONG_CASES >= 5000


def test_every_speed_and_efficiency_in_the_schema_keeps_its_physical_range():
    """"efficiencies in (0, 1]" and "no shaft speed below 1 rpm", over every field of the schema."""
    import json

    (rpm,) = _claim(r"no shaft speed below (\d+) rpm")
    schema = json.loads((ROOT / "specs" / "cvtsize.schema.json").read_text())
    seen = {"speed": 0, "efficiency": 0}

    def walk(node, name=""):
        if isinstance(node, dict):
            num = next((b for b in node.get("anyOf", []) if b.get("type") == "number"), None)
            if num is not None and node.get("x-kind") == "angular_speed" and name != "c_omega":
                # (c_ω of eq. 4.20 is a shift-model constant, not a shaft speed: ≥ 0)
                seen["speed"] += 1
                assert num.get("minimum", num.get("exclusiveMinimum", -1)) >= rpm, name
            if num is not None and name.endswith("efficiency"):
                seen["efficiency"] += 1
                assert (num.get("exclusiveMinimum"), num.get("maximum")) == (0, 1), name
            for k, v in node.items():
                walk(v, k if k not in ("properties", "anyOf", "items", "$defs") else name)
        elif isinstance(node, list):
            for v in node:
                walk(v, name)

    walk(schema)
    assert seen["speed"] >= 10 and seen["efficiency"] >= 5, seen
