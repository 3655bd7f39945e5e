"""The simulation's defects of issue 20 item 4 and its hidden tolerance (issue 19 items 3 and
7), each a test that failed before them:

* a ramp from t = 0 with the feedforward off read s_f 0.244 at t = 0 (the arrangement of the
  start blended from one never computed): now the same as the ramp started at 1 s;
* the floored arrangements stepped the commands (F_p = eq_f + u took the clamped pulley
  below F_κ): the strategy's commands are continuous in the speed controller's u across
  the floor, and at every step of a run the clamped pulley is commanded ≥ F_κ and the other
  ≥ the floor — F_κ and F_min recomputed here from the series (eq. 2.5, 2.27);
* model_validity added overlapping times (199.6 % of the run): the union, counted here from
  the flags of every step;
* the cycle CSV reader refused breakpoints and 1/3 s steps rounded to 4 decimals, and after
  a rejected row cited steps that are not in the file;
* a step that does not divide the valve delay silently changed the delay;
* simulation.safety passed 1.1994 against 1.2 through a hidden 0.1 %; a floor is ≥;
* a saturation was a warning whatever it cost; it is now judged by what lifting it gives back.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ERROR_LINE, RPM, SPEC

pytest.importorskip("numba")

from cvtsize.cli import app  # noqa: E402

WHTC = "  cycle: whtc\n  whtc: {low_speed: 1000 rpm, preferred_speed: 1300 rpm, high_speed: 2200 rpm}\n"


def _spec(tmp_path, simulation: str, name="sim.yaml", replace=()):
    """The reference spec (stages as they are) with a simulation section of the test's own."""
    text = SPEC.read_text()
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path / name
    p.write_text(text + "\nsimulation:\n" + simulation)
    return p


def _csv(path, t, n_rpm):
    with open(path, "w") as f:
        f.write("time_s,engine_speed_rpm\n")
        for a, b in zip(t, n_rpm):
            f.write(f"{float(a)!r},{float(b)!r}\n")
    return path


def _check(doc, cid):
    return next(c for c in doc["checks"] if c["id"] == cid)


def _doc(runner, spec, command="check"):
    r = runner.invoke(app, [command, str(spec), "-f", "json"])
    assert r.exit_code in (0, 1), r.output
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def reference_doc(design):
    """The JSON document of `cvtsize check specs/cs-pto.yaml -f json`, from the module's run."""
    from cvtsize.report import jsonout

    return json.loads(jsonout.render(design[1]))


# --- the start of a run ------------------------------------------------------------------
def _sampled(t_break, n_break, dt=0.01):
    """Breakpoints sampled uniformly (a cycle any reader takes)."""
    t = np.round(np.arange(t_break[0], t_break[-1] + dt / 2, dt), 9)
    return t, np.interp(t, t_break, n_break)


def test_a_ramp_from_t0_without_feedforward_starts_as_one_started_later(tmp_path, runner):
    docs = []
    for k, t0 in enumerate((0.0, 1.0)):
        t, n = _sampled([0.0, t0 + 1e-9, t0 + 1.0, t0 + 3.0], [550.0, 550.0, 1050.0, 1050.0])
        _csv(tmp_path / f"r{k}.csv", t, n)
        docs.append(_doc(runner, _spec(tmp_path, f"  cycle: r{k}.csv\n  feedforward: false\n"
                                                 "  switch_blend: 0.5 s\n",
                                       name=f"s{k}.yaml"))["results"]["simulation"])
    at0, later = docs
    for side in ("primary", "secondary"):
        assert at0[f"safety_{side}_min"] > 1.0
        assert at0[f"safety_{side}_min"] == pytest.approx(later[f"safety_{side}_min"], rel=2e-2)


# --- the strategy's commands -----------------------------------------------------------
@pytest.fixture(scope="module")
def design(tmp_path_factory):
    """The reference design (its simulation section: the reference's) and its Setup."""
    from cvtsize.pipeline import needs_of, run
    from cvtsize.spec import load_spec
    from cvtsize.stages import simulation as stage

    from conftest import REFERENCE

    loaded = load_spec(REFERENCE)
    rr = run(loaded)
    return loaded, rr, stage.prepare(loaded.spec, needs_of(stage, [s.result for s in rr.stages]))


def test_the_floored_commands_are_continuous_in_the_speed_controllers_output(design):
    """steps._commands (compiled) on both arrangements, u swept across the value where the
    σ force meets the floor: no step, the shift force F_p − κ F_s linear in u throughout
    (the one the unfloored arrangement asks for), both pulleys at or above their bounds."""
    from cvtsize.sim import records, steps

    _, _, setup = design
    p = records.packed(setup.params)[0]
    F_min, F_k = 10e3, 14e3
    s_cmd = setup.params.clamping.s_cmd
    floor = s_cmd * F_min
    pt = steps.Point(200.0, 0.0, 314.0, 480.0, 480.0, 0.06, 0.05, 0.02, -0.02, 5.0, F_min,
                     F_k, 400.0, 30e3)
    for a, eq, k in ((0, 13e3, 1.3), (1, 13e3, 1.1)):
        eqs = np.zeros(4)
        eqs[2 * a], eqs[2 * a + 1] = eq, k
        boundary = floor - eq if a == 0 else eq - floor
        us = boundary + np.linspace(-2e3, 2e3, 4001)
        out = np.array([steps._commands(p, a, pt, u, eqs)[:2] for u in us])
        Fp, Fs = out[:, 0], out[:, 1]
        assert np.max(np.abs(np.diff(Fp))) < 5.0 and np.max(np.abs(np.diff(Fs))) < 5.0
        shift = Fp - k * Fs
        want = (eq + us - k * F_k) if a == 0 else (F_k - k * (eq - us))
        assert np.max(np.abs(shift - want)) < 1e-6 * F_k
        clamped, sigma = (Fs, Fp) if a == 0 else (Fp, Fs)
        assert clamped.min() >= F_k * (1 - 1e-12)
        assert sigma.min() >= floor * (1 - 1e-12)


def test_every_command_of_a_run_respects_both_bounds(design):
    """The envelope's band run at the rated case, every step: the clamped pulley (the
    secondary up-shifting, the primary down-shifting) commanded ≥ F_κ, the other ≥ s_cmd
    F_min — F_min = cos β τ_s/(2 μ R_s), F_κ = cos β (τ_s + c_s τ_max)/(2 μ R_s) from the
    series' ratio, engine speed and load power here."""
    from cvtsize.sim import run as sim_run
    from cvtsize.sim.records import CHANNELS
    from cvtsize.stages.simulation import envelope

    loaded, rr, setup = design
    spec = loaded.spec
    band = next(r for r in envelope.runs(spec, rr.stage("clamping").result, setup)
                if r.name == "band, rated")
    S = sim_run.run(setup, band.cycle, output_interval=setup.step).series
    col = {c: i for i, c in enumerate(CHANNELS)}
    kin = rr.stage("kinematics").result
    r = S[:, col["ratio"]]
    w_s = kin.initial_belt_ratio * S[:, col["engine_speed"]] * r
    tau = S[:, col["load_power"]] / (spec.drive.final_belt.efficiency * w_s)
    R_s = rr.stage("geometry").result.solved.at(r)["radius_secondary"]
    cb = math.cos(spec.variator.half_sheave_angle) / (2 * spec.variator.traction_coefficient)
    F_min, F_k = cb * tau / R_s, cb * (tau + spec.clamping.c_s * spec.clamping.tau_max) / R_s
    arr = S[:, col["arrangement"]].astype(int)
    down = arr % 2 == 1
    cp, cs = S[:, col["command_primary"]], S[:, col["command_secondary"]]
    floor = setup.params.clamping.s_cmd * F_min
    blend = np.zeros(len(arr), bool)   # a switch of arrangement blends two commands: skip it
    for i in np.nonzero(np.diff(arr % 2))[0]:
        blend[i:i + int(spec.simulation.switch_blend / setup.step) + 2] = True
    ok = ~blend
    assert ok.sum() > 0.5 * len(arr) and down[ok].any() and (~down[ok]).any()
    rel = 1e-4      # the kernel's radii from its 801-point table
    assert np.all(np.where(down, cp, cs)[ok] >= F_k[ok] * (1 - rel))
    assert np.all(np.where(down, cs, cp)[ok] >= floor[ok] * (1 - rel))


# --- model validity: the union of the times --------------------------------------------
def test_model_validity_counts_each_step_once(design):
    from cvtsize.sim import run as sim_run
    from cvtsize.sim.records import CHANNELS, F_INVALID, F_KAPPA
    from cvtsize.spec.cycle import Cycle

    _, _, setup = design
    cyc = Cycle("ramp", np.array([0.0, 1.0, 20.0, 21.0]), np.array([1500, 1500, 2500, 2500]) * RPM)
    o = sim_run.run(setup, cyc, output_interval=setup.step)
    m = o.metrics
    flags = o.series[:, CHANNELS.index("flags")].astype(int)
    assert m["t_invalid"] > 1.0 and m["t_kappa_out"] > 1.0
    assert m["t_invalid"] + m["t_kappa_out"] > o.duration          # they overlap …
    union = np.count_nonzero(flags & (F_INVALID | F_KAPPA)) * setup.step
    assert m["t_models_out"] == pytest.approx(union, rel=1e-9)     # … counted once
    assert m["t_models_out"] <= o.duration * (1 + 1e-12)


def test_the_model_validity_warning_is_at_most_the_time_run(reference_doc):
    doc = reference_doc
    c, sim = _check(doc, "simulation.model_validity"), doc["results"]["simulation"]
    total = sum(r["duration"] for r in sim.get("runs", ())) or sim["duration"]
    assert 0 < c["value"] <= total * (1 + 1e-9)
    assert "%" in c["message"] and float(c["message"].split("(")[1].split(" %")[0]) <= 100


# --- the cycle CSV -------------------------------------------------------------------------
def test_breakpoints_are_read_exactly_and_fed_without_overshoot(tmp_path):
    from cvtsize.sim.build import cycle_inputs
    from cvtsize.spec.cycle import read_cycle

    f = _csv(tmp_path / "c.csv", [0.0, 5.0, 5.1, 15.0], [1000.0, 1000.0, 1050.0, 1050.0])
    c = read_cycle(f)
    assert c.time.tolist() == [0.0, 5.0, 5.1, 15.0]
    assert c.engine_speed.tolist() == [x * RPM for x in (1000.0, 1000.0, 1050.0, 1050.0)]
    _, w, dw, _ = cycle_inputs(c, 1e-3, 0.0, None, 0.0)
    assert np.max(dw) == pytest.approx(500 * RPM, rel=1e-9)      # 50 rpm in 0.1 s, no more
    assert set(np.round(dw / RPM, 6)) == {0.0, 500.0}
    assert w.min() == pytest.approx(1000 * RPM) and w.max() == pytest.approx(1050 * RPM)


def test_third_second_steps_rounded_to_four_decimals_are_a_cycle(tmp_path):
    from cvtsize.spec.cycle import read_cycle

    t = [round(k / 3, 4) for k in range(31)]
    c = read_cycle(_csv(tmp_path / "c.csv", t, [1000.0 + 10 * k for k in range(31)]))
    assert c.time.tolist() == t


def test_a_bad_row_is_reported_at_its_own_line_and_later_rows_at_theirs(tmp_path):
    from cvtsize.spec import SpecErrors
    from cvtsize.spec.cycle import read_cycle

    text = ("time_s,engine_speed_rpm\n0,1000\n1,1000\n2,1000\n3,-5\n4,1000\n3.5,1000\n"
            "5,1000\n")
    (tmp_path / "c.csv").write_text(text)
    with pytest.raises(SpecErrors) as e:
        read_cycle(tmp_path / "c.csv")
    errs = [(x.line, x.path) for x in e.value.errors]
    assert errs == [(5, "engine_speed_rpm"), (7, "time_s")]
    assert "3.5 s here, 4 s at line 6" in e.value.errors[1].message


@pytest.mark.parametrize("command", ["check", "simulate"])
def test_a_time_out_of_order_is_an_error_at_its_line(tmp_path, runner, command):
    (tmp_path / "c.csv").write_text("time_s,engine_speed_rpm\n0,1000\n1,1000\n0.5,1000\n")
    res = runner.invoke(app, [command, str(_spec(tmp_path, "  cycle: c.csv\n"))])
    assert res.exit_code == 2, res.output
    m = ERROR_LINE.match(res.stderr.strip().splitlines()[0])
    assert m and m["file"].endswith("c.csv") and int(m["line"]) == 4 and m["path"] == "time_s"


# --- the step and the valve delay ----------------------------------------------------------
def test_a_step_that_does_not_divide_the_delay_is_rounded_and_said(tmp_path, runner):
    sim = _doc(runner, _spec(tmp_path, WHTC + "  duration: 2 s\n  step: 0.7 ms\n"),
               "simulate")["results"]["simulation"]
    assert sim["delay_steps"] == 3
    assert sim["step_ms"] * sim["delay_steps"] == pytest.approx(2.0, rel=1e-9)   # the 2 ms
    assert any("0.7 ms asked for is rounded to 0.6667 ms" in a for a in sim["assumptions"])
    assert any("exactly 3 steps of 0.6667 ms" in a for a in sim["assumptions"])


# --- a floor is ≥; a saturation by its effect ----------------------------------------------
def test_a_least_safety_factor_just_below_the_required_fails(tmp_path, runner):
    """A slow ramp (100 rpm/s) with the speed-side floor commanded at exactly s_f,req: its
    pressure loop follows the moving floor a little below it — by less than the 0.1 % that
    used to pass; that is a failure now, against the printed limit s_f,req itself."""
    _csv(tmp_path / "c.csv", *_sampled([0.0, 1.0, 10.5, 12.0], [550.0, 550.0, 1500.0, 1500.0]))
    doc = _doc(runner, _spec(tmp_path, "  cycle: c.csv\n  switch_blend: 0.5 s\n"))
    c, sim = _check(doc, "simulation.safety"), doc["results"]["simulation"]
    least = min(sim["safety_primary_min"], sim["safety_secondary_min"])
    assert 1.2 * (1 - 1e-3) < least < 1.2                 # inside the old hidden tolerance
    assert not c["passed"] and c["limit"] == 1.2 and c["value"] < 1.2
    assert "0.1 %" not in c["message"]


def test_the_reference_commands_its_floor_above_the_requirement_and_says_so(reference_doc):
    c = _check(reference_doc, "simulation.safety")
    assert c["passed"] and c["limit"] == 1.2 and c["value"] >= 1.2
    assert "the floor is commanded at s_f 1.284" in c["message"]


def test_no_shift_margin_and_no_safety_margin_slip_in_the_time_domain(tmp_path, runner):
    spec = _spec(tmp_path, WHTC + "  start: 100 s\n  duration: 60 s\n",
                 replace=[("c_s: 0.3 ", "c_s: 0 "),
                          ("required_safety_factor: 1.2 ", "required_safety_factor: 1.0 ")])
    c = _check(_doc(runner, spec), "simulation.no_slip")
    assert not c["passed"] and c["value"] > 0 and c["severity"] == "error"


def test_a_line_too_low_for_the_envelope_costs_tolerance_and_is_an_error(tmp_path, runner):
    """A fixed 36 bar line: the band runs ask for more while shifting (42.6 bar at 550 rpm,
    −600 rpm/s); lifting the limit gives back more than a tenth of the tolerance band."""
    spec = _spec(tmp_path, WHTC + "  duration: 2 s\n",
                 replace=[("strategy: regulated", "strategy: fixed\n    value: 36 bar")])
    c = _check(_doc(runner, spec), "simulation.saturation.pressure_line")
    assert c["severity"] == "error" and not c["passed"]
    assert c["value"] >= c["limit"] == 10.0
    assert "band" in c["message"] and "gives back" in c["message"]


def test_a_saturation_that_costs_nothing_stays_information(reference_doc):
    """The reference's corners touch the pump's flow limit for a few ms: lifting it gives
    back next to nothing, and the check passes, saying what it measured."""
    c = _check(reference_doc, "simulation.saturation.flow")
    assert c["passed"] and 0 < c["value"] < 1.0 and "costs little" in c["message"]


def test_an_uncertainty_range_upside_down_is_a_spec_error(tmp_path, runner):
    spec = _spec(tmp_path, WHTC + "  uncertainty:\n    valve_gain: [3 dB, -3 dB]\n")
    res = runner.invoke(app, ["check", str(spec)])
    assert res.exit_code == 2, res.output
    m = ERROR_LINE.match(res.stderr.strip().splitlines()[0])
    assert m and m["path"] == "simulation.uncertainty.valve_gain"
    assert "[3 dB, -3 dB]" in m["msg"]
