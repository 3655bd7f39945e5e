"""The drive-cycle simulation (issue 12) against independent routes, never against itself:

* small signal: a sinusoidal engine-speed disturbance through the nonlinear time-stepping
  loop against the frequency response the control stage's own linearization (M1 … M5 of
  eq. 2.19, its gains) gives, the response evaluated here with the exact delay;
* constant engine speed: the loop settles and its pulley forces are the clamping stage's;
* a ramp faster than the pump can follow: flow saturation, and the CLI gate fails (exit 1);
* the actuation energy against ∫ p_line Q_pump / η dt from the time series, Q from the pump's
  own data (displacement × speed × η_vol), not from the kernel;
* halving the step moves the largest deviation by < 1 % (relative);
* every class of bad cycle file: exit 2 with file:line, nothing written.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ERROR_LINE, REFERENCE, RPM, SPEC

pytest.importorskip("numba")

from cvtsize.cli import app  # noqa: E402

GRID = ("engine_acceleration: [-600 rpm/s, -100 rpm/s, -10 rpm/s, 10 rpm/s, 100 rpm/s, 600 rpm/s]")
GRID_0 = ("engine_acceleration: [-600 rpm/s, -100 rpm/s, -10 rpm/s, 0 rpm/s, 10 rpm/s, "
          "100 rpm/s, 600 rpm/s]")


def _spec(tmp_path, simulation: str, grid=GRID, name="sim.yaml"):
    """The reference spec (stages as they are) with a simulation section of the test's own."""
    text = SPEC.read_text().replace(GRID, grid)
    p = tmp_path / name
    p.write_text(text + "\nsimulation:\n" + simulation)
    return p


def _csv(path, t, n_rpm, power_kw=None):
    with open(path, "w") as f:
        f.write("time_s,engine_speed_rpm" + (",load_power_kw" if power_kw is not None else "") + "\n")
        for i, (a, b) in enumerate(zip(t, n_rpm)):
            f.write(f"{a:.6f},{b:.9f}" + (f",{power_kw[i]:.6f}" if power_kw is not None else "") + "\n")
    return path


@pytest.fixture(scope="module")
def ss_design(tmp_path_factory):
    """The reference design with a linearization at ω̇_e = 0 in its grid (the gains are designed
    over it too); the pipeline results, for Setups of the test's own cycles."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    d = tmp_path_factory.mktemp("ss")
    _csv(d / "flat.csv", [0.0, 1.0], [1300.0, 1300.0])
    spec = _spec(d, "  cycle: flat.csv\n  feedforward: false\n", grid=GRID_0)
    loaded = load_spec(spec)
    return loaded, run(loaded)


def _setup(loaded, rr):
    from cvtsize.pipeline import needs_of
    from cvtsize.stages import simulation as stage

    return stage.prepare(loaded.spec, needs_of(stage, [s.result for s in rr.stages]))


def _linear_sd(ctl, point, w, tau_s, w_g, valve):
    """|δω_g/δω_e|(jw) of the linear loop: G_d S_v (eq. 2.20–2.22, 2.36) from the control
    stage's M1 … M5 and gains, with this test's own valve response and exact delay.  The
    load is constant power, so τ_s = P/(η ω_s) moves with ω_g: δτ_s = −τ_s δω_g/ω_g, which
    eq. 2.19 carries through M5 — M1 becomes M1 − M5 τ_s/ω_g."""
    s = 1j * w
    Gh = valve["gain"] / (1 + s / (2 * math.pi * valve["pole_hz"])) * np.exp(-s * valve["delay"])
    Kh, Th = ctl.inner.gain, ctl.inner.integral_time
    Kv, Tv = ctl.outer.gain, ctl.outer.integral_time
    Lh = Gh * Kh * (1 + 1 / (Th * s))
    Th_ = Lh / (1 + Lh)
    M1 = point.m1 - point.m5 * tau_s / w_g
    L = point.m4 / (s - M1) * Kv * (1 + 1 / (Tv * s)) * Th_
    return abs((point.m3 * s + point.m2) / (s - M1) / (1 + L))


def _amplitude(t, y, w):
    X = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(X, y, rcond=None)
    return math.hypot(c[0], c[1])


@pytest.mark.parametrize("w, amp_rpm", [(0.5, 12.0), (2.0, 3.0), (8.0, 0.9)])
def test_small_signal_matches_the_linearization(ss_design, w, amp_rpm):
    from cvtsize.sim import run as sim_run
    from cvtsize.spec.cycle import Cycle

    loaded, rr = ss_design
    ctl = rr.stage("control").result
    point = next(p for p in ctl.points if p.direction == "up" and p.engine_acceleration == 0
                 and abs(p.engine_speed - 1300 * RPM) < 1e-9)
    assert point.arrangement == "up" and point.valid
    # the disturbance stays inside the ±10 rpm/s deadband: one arrangement, no switching
    assert amp_rpm * w < 10.0
    setup = _setup(loaded, rr)
    periods = 2 * math.pi / w
    T = 20.0 + 6 * periods
    t = np.arange(0.0, T + 1e-9, 0.005)
    cyc = Cycle("sine", t, (1300.0 + amp_rpm * np.sin(w * t)) * RPM)
    o = sim_run.run(setup, cyc, output_interval=setup.step)
    col = {c: i for i, c in enumerate(__import__("cvtsize.sim.records", fromlist=["x"]).CHANNELS)}
    S = o.series
    keep = S[:, col["time_s"]] >= T - 5 * periods     # whole periods after the transient
    ts = S[keep, col["time_s"]]
    ratio = (_amplitude(ts, S[keep, col["generator_speed"]], w)
             / _amplitude(ts, S[keep, col["engine_speed"]], w))
    v = loaded.spec.control.valve[0]
    lin = _linear_sd(ctl, point, w, ctl.torque_secondary, loaded.spec.load.speed,
                     dict(gain=v.gain, pole_hz=v.poles[0] / (2 * math.pi), delay=v.delay))
    assert ratio == pytest.approx(lin, rel=0.02), (ratio, lin)


def test_constant_engine_speed_settles_to_the_clamping_forces(ss_design):
    """After a 1300 → 1250 rpm step-like ramp (0.5 s) the engine holds 1250 rpm: the deviation
    decays to nothing and F_p, F_s are the clamping stage's up-shift/hold forces there."""
    from cvtsize.sim import records
    from cvtsize.sim import run as sim_run
    from cvtsize.spec.cycle import Cycle

    loaded, rr = ss_design
    setup = _setup(loaded, rr)
    t = np.arange(0.0, 30.0 + 1e-9, 0.05)
    n = np.where(t < 1.0, 1300.0, np.where(t < 1.5, 1300.0 - 100.0 * (t - 1.0), 1250.0))
    o = sim_run.run(setup, Cycle("step", t, n * RPM), output_interval=0.05)
    col = {c: i for i, c in enumerate(records.CHANNELS)}
    S = o.series
    assert np.max(np.abs(S[:, col["deviation"]])) > 1e-4          # the ramp did disturb it
    assert abs(S[-1, col["deviation"]]) < 1e-7                      # … and it settled to 0
    clamp = rr.stage("clamping").result
    # the clamping stage's strategy at 1250 rpm (its grid is in engine speed): interpolate
    # its up/hold forces, rated case, to the sim's engine speed
    case = next(c for c in clamp.cases if c.name == "rated")
    up = next(a for a in case.arrangements if a.name == "up")
    ws = np.asarray(clamp.engine_speed)
    Fp = np.interp(1250 * RPM, ws, up.force_primary)
    Fs = np.interp(1250 * RPM, ws, up.force_secondary)
    assert S[-1, col["force_secondary"]] == pytest.approx(Fs, rel=2e-3)
    assert S[-1, col["force_primary"]] == pytest.approx(Fp, rel=2e-3)


def test_a_ramp_faster_than_the_pump_saturates_and_fails_the_gate(tmp_path, runner):
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    n = np.clip(550.0 + (2500.0 - 550.0) * (t - 1.0) / 0.1, 550.0, 2500.0)
    _csv(tmp_path / "ramp.csv", t, n)
    spec = _spec(tmp_path, "  cycle: ramp.csv\n")
    res = runner.invoke(app, ["check", str(spec), "--format", "json"])
    assert res.exit_code == 1, res.output
    checks = {c["id"]: c for c in json.loads(res.stdout)["checks"]}
    assert not checks["simulation.tolerance"]["passed"]
    assert checks["simulation.saturation.flow"]["value"] > 0
    assert not checks["simulation.saturation.flow"]["passed"]


def test_actuation_energy_is_the_integral_of_line_pressure_times_pump_flow(tmp_path):
    """The time series as the CSV writes it (every step), against the pump's own data."""
    import io

    from cvtsize.pipeline import run
    from cvtsize.report.presenters.simulation import csv_text
    from cvtsize.spec import load_spec

    spec = _spec(tmp_path, "  cycle: whtc\n  whtc: {low_speed: 1000 rpm, preferred_speed: 1300 rpm,"
                           " high_speed: 2200 rpm}\n  start: 120 s\n  duration: 20 s\n"
                           "  output_interval: 0.0001 s\n")
    rr = run(load_spec(spec))
    sim, hyd = rr.stage("simulation").result, rr.stage("hydraulics").result
    data = np.genfromtxt(io.StringIO(csv_text(sim)), delimiter=",", names=True)
    assert sim.output_interval == pytest.approx(sim.step)      # every step written
    # Q from the pump's own data: V_d · n_pump · η_vol, the pump on the generator shaft
    # (speed ratio 1 in the spec); p the line pressure written; η_pump 0.98 of the spec
    q = hyd.displacement * data["generator_speed_rpm"] / 60 * 0.9
    p = data["line_pressure_bar"] * 1e5
    energy = np.sum(p * q / 0.98) * sim.step
    assert energy == pytest.approx(sim.actuation_energy, rel=1e-6)
    assert sim.actuation_power_mean == pytest.approx(energy / sim.duration, rel=1e-6)


def test_halving_the_step_moves_the_largest_deviation_by_less_than_one_percent(tmp_path):
    """On the part of the WHTC with its largest deviation (the design's own default step and
    half of it; the valve delay stays a whole number of steps)."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    base = "  cycle: whtc\n  whtc: {low_speed: 1000 rpm, preferred_speed: 1300 rpm, " \
           "high_speed: 2200 rpm}\n  switch_blend: 0.5 s\n  start: 100 s\n  duration: 60 s\n"
    one = run(load_spec(_spec(tmp_path, base, name="a.yaml"))).stage("simulation").result
    half = run(load_spec(_spec(tmp_path, base + f"  step: {one.step / 2 * 1e3!r} ms\n",
                               name="b.yaml"))).stage("simulation").result
    assert half.delay_steps == 2 * one.delay_steps
    assert one.max_deviation > 1e-4
    assert half.max_deviation == pytest.approx(one.max_deviation, rel=0.01)


BAD = {
    "missing_column": ("time_s,speed\n0,1000\n1,1000\n", 1, "header"),
    "decreasing": ("time_s,engine_speed_rpm\n0,1000\n1,1000\n0.5,1000\n", 4, "time_s"),
    "out_of_order": ("time_s,engine_speed_rpm\n0,1000\n1,1000\n2,1000\n2,1000\n", 5, "time_s"),
    "nan": ("time_s,engine_speed_rpm\n0,1000\n1,nan\n", 3, "engine_speed_rpm"),
    "negative": ("time_s,engine_speed_rpm\n# a comment\n0,1000\n1,-5\n", 4, "engine_speed_rpm"),
    "not_a_number": ("time_s,engine_speed_rpm\n0,1000\n1,fast\n", 3, "row"),
    "negative_power": ("time_s,engine_speed_rpm,load_power_kw\n0,1000,10\n1,1000,-1\n", 3,
                       "load_power_kw"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
@pytest.mark.parametrize("command", ["check", "simulate", "report"])
def test_bad_cycle_files_are_spec_errors_at_file_and_line(tmp_path, runner, kind, command):
    text, line, path = BAD[kind]
    (tmp_path / "cycle.csv").write_text(text)
    spec = _spec(tmp_path, "  cycle: cycle.csv\n")
    out = tmp_path / "out"
    args = [command, str(spec)] + (["-o", str(out)] if command != "check" else [])
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    m = ERROR_LINE.match(res.stderr.strip().splitlines()[0])
    assert m, res.stderr
    assert m["file"].endswith("cycle.csv") and int(m["line"]) == line and m["path"] == path
    assert not out.exists() or not any(out.iterdir())


def test_simulate_with_a_cycle_option_overrides_the_spec(tmp_path, runner):
    t = np.arange(0.0, 5.0 + 1e-9, 0.1)
    _csv(tmp_path / "flat.csv", t, np.full_like(t, 1500.0), np.full_like(t, 10.0))
    res = runner.invoke(app, ["simulate", str(REFERENCE), "--cycle", str(tmp_path / "flat.csv"),
                              "--format", "json"])
    assert res.exit_code == 0, res.output
    sim = json.loads(res.stdout)["results"]["simulation"]
    assert sim["cycle"].startswith("flat.csv")
    assert sim["duration"] == pytest.approx(5.0, abs=0.01)
    assert sim["load_power_kw"] is None           # the cycle's own power column was used
    assert sim["max_deviation_pct"] < 1e-3


def test_the_same_inputs_give_byte_identical_output(tmp_path, runner):
    """Two processes' worth of the same spec: the JSON byte for byte, and the time series CSV
    of two runs (in-process: the CSV the report writes, without drawing the figures); each a
    run of its own (shared_runs.fresh)."""
    from shared_runs import fresh

    from cvtsize.pipeline import run
    from cvtsize.report.presenters.simulation import csv_text
    from cvtsize.spec import load_spec

    t = np.arange(0.0, 10.0 + 1e-9, 0.1)
    _csv(tmp_path / "c.csv", t, 1000 + 300 * np.sin(t))
    spec = _spec(tmp_path, "  cycle: c.csv\n")
    with fresh():
        outs = [runner.invoke(app, ["simulate", str(spec), "--format", "json"]) for _ in range(2)]
        a, b = (csv_text(run(load_spec(spec)).stage("simulation").result) for _ in range(2))
    assert outs[0].stdout == outs[1].stdout
    assert a == b


def test_the_report_of_the_reference_spec_carries_the_time_domain_verdict(reference_report,
                                                                          reference_document):
    """`cvtsize report specs/cs-pto.yaml` (the session's): the simulation's tables (cell by cell
    against the JSON of the same spec), its checks, its figure and its time series next to the
    report."""
    from conftest import md_table

    out = reference_report
    md = out.read_text()
    doc = reference_document
    sim = doc["results"]["simulation"]
    rows = {row["quantity"]: row for row in md_table(md, "Drive-cycle simulation: results")}
    dev = rows["largest generator-speed deviation"]
    assert float(dev["value"]) == pytest.approx(sim["max_deviation_pct"], rel=1e-2)
    assert f"{sim['max_deviation_time']:.1f} s" in dev["unit"]
    least = rows["least s_f, secondary"]["value"]
    assert float(least.split()[0]) == pytest.approx(sim["safety_secondary_min"], abs=5e-4)
    saving = rows["mean actuation power / baseline / saving"]["value"].split(" / ")
    assert [float(x) for x in saving] == pytest.approx(
        [sim["actuation_power_mean"], sim["baseline_power"], sim["saving_mean"]], abs=0.5)
    ids = {c["id"] for c in doc["checks"] if c["stage"] == "simulation"}
    assert {"simulation.tolerance", "simulation.safety", "simulation.no_slip"} <= ids
    for cid in ids:
        assert cid in md
    files = out.parent / "report_files"
    assert "report_files/simulation-cycle.png" in md and "(report_files/simulation.csv)" in md
    assert (files / "simulation-cycle.png").stat().st_size > 10_000
    head = (files / "simulation.csv").read_text().splitlines()[0].split(",")
    assert head[:2] == ["time_s", "engine_speed_rpm"] and "flags" in head


def test_one_process_compiles_and_says_so_on_one_stderr_line(tmp_path):
    """Two processes on a cold numba cache, released into kernel.run at once while the
    compile lock (sim/kernel.py ``_compiling``) is held here: one of them compiles and says
    "compiling … once" on stderr, once although it runs the kernel twice, never on stdout; the
    other waited, loaded the kernel from the cache and says nothing; both compute."""
    import os
    import subprocess
    import sys
    import time

    from conftest import ROOT

    (tmp_path / "toy.py").write_text("import numba\n\n\n@numba.njit(cache=True)\n"
                                     "def f(x):\n    return 2.0 * x\n")
    code = (f"import sys\nsys.path[:0] = [{str(tmp_path)!r}, {str(ROOT)!r}]\nimport toy\n"
            "from cvtsize.sim import kernel\nprint('up', flush=True)\nsys.stdin.readline()\n"
            "kernel.run(toy.f, 'toy', (1.0,))\nkernel.run(toy.f, 'toy', (2.0,))\n"
            "print(toy.f(3.0))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    sys.path[:0] = [str(tmp_path)]
    try:
        import toy

        from cvtsize.sim import kernel
        with kernel._compiling(toy.f, "toy"):
            procs = [subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      text=True, env=env) for _ in range(2)]
            for p in procs:     # both past their imports ...
                assert p.stdout.readline() == "up\n"
            for p in procs:     # ... and then both at once into kernel.run
                p.stdin.write("go\n")
                p.stdin.flush()
            time.sleep(0.5)
        outs = [p.communicate() for p in procs]
    finally:
        sys.path.remove(str(tmp_path))
        sys.modules.pop("toy", None)
    assert [o for o, _ in outs] == ["6.0\n", "6.0\n"], outs
    cold, warm = sorted((e for _, e in outs), key=len, reverse=True)
    note = cold.strip().splitlines()
    assert len(note) == 1 and note[0].startswith(
        "cvtsize: compiling the simulation kernel for shift model 'toy' once (~"), outs
    assert note[0].endswith("later runs load it from the cache")
    assert warm == "", outs


def test_every_time_domain_form_compiles_to_its_numpy_values():
    """The function the control stage runs on arrays and the one numba compiles into the
    kernel give the same ṙ (and G) at random states, for every registered model with a form."""
    import numba

    from cvtsize.models.shift import REGISTRY, ShiftState
    from cvtsize.sim.records import State

    rng = np.random.default_rng(7)
    n = 50
    s = ShiftState(rng.uniform(0.5, 2.2, n), rng.uniform(50, 300, n), rng.uniform(50, 300, n),
                   rng.uniform(1e4, 4e4, n), rng.uniform(1e4, 4e4, n), rng.uniform(1.0, 1.6, n),
                   rng.uniform(2.0, 8.0, n))
    c = np.array([2e-7, 50.0, 1e-4])
    forms = {cls.name: cls.time_domain for cls in REGISTRY if cls.time_domain is not None}
    assert {"ide", "shafai", "cmm", "new"} <= set(forms)
    for name, form in forms.items():
        for fn in filter(None, (form.rate, form.gain)):
            compiled = numba.njit(fn)
            want = fn(tuple(c), s)
            got = [compiled(c, State(s.r[i], s.w_p[i], s.w_s[i], s.F_p[i], s.F_s[i], s.kappa[i],
                                     s.dr_dxp[i], np.nan)) for i in range(n)]
            np.testing.assert_allclose(got, np.broadcast_to(want, (n,)), rtol=1e-14,
                                       err_msg=f"{name}.{fn.__name__}")


def test_one_compiled_kernel_serves_every_design_of_a_model(ss_design, tmp_path):
    """Designs that differ in the valve's order, the delay, the feedforward and the pump run
    through one compiled specialization of the model's kernel (the records keep their types)."""
    from cvtsize.pipeline import run
    from cvtsize.sim import kernel
    from cvtsize.sim import run as sim_run
    from cvtsize.spec import load_spec
    from cvtsize.spec.cycle import Cycle

    cyc = Cycle("flat", np.array([0.0, 0.5]), np.array([1300.0, 1300.0]) * RPM)
    loaded, rr = ss_design
    first = _setup(loaded, rr)
    spec = _spec(tmp_path, "  cycle: whtc\n  whtc: {low_speed: 1000 rpm, preferred_speed: 1300 "
                           "rpm, high_speed: 2200 rpm}\n  duration: 1 s\n")
    text = spec.read_text().replace(
        "      poles: [5 Hz]\n      delay: 2 ms", "      poles: [5 Hz]\n      zeros: [40 Hz]\n"
        "      resonances: [{frequency: 60 Hz, damping: 0.5}]\n      delay: 3 ms")
    spec.write_text(text.replace("strategy: regulated", "strategy: fixed\n    value: 45 bar"))
    other_loaded = load_spec(spec)
    second = _setup(other_loaded, run(other_loaded))
    assert second.plant.valve.Ad.shape == (3, 3) and first.plant.valve.Ad.shape == (1, 1)
    assert second.params.pump.line_fixed and not first.params.strategy.feedforward
    for s in (first, second):
        sim_run.run(s, cyc)
    assert first.form is second.form
    assert len(kernel.compiled(first.form).signatures) == 1


def test_the_plant_shift_scale_is_the_models_constants_scaled(tmp_path):
    """plant_shift_scale multiplies the plant's ṙ in the kernel; before, each model scaled its
    constants (Ide's σ × scale).  For a rate linear in its constant the two are the same
    plant up to rounding: a Plant whose σ table is scaled, run at scale 1, against the
    scale itself — the metrics agree to float noise, the time series too."""
    from dataclasses import replace

    from cvtsize.pipeline import run
    from cvtsize.sim import run as sim_run
    from cvtsize.spec import load_spec
    from cvtsize.stages import simulation as stage

    spec = _spec(tmp_path, "  cycle: whtc\n  whtc: {low_speed: 1000 rpm, preferred_speed: 1300 "
                           "rpm, high_speed: 2200 rpm}\n  plant_shift_scale: 0.2\n"
                           "  start: 100 s\n  duration: 60 s\n")
    loaded = load_spec(spec)
    scaled = _setup(loaded, run(loaded))
    sim = loaded.spec.simulation
    assert scaled.params.run.plant_scale == 0.2
    by_constants = replace(
        scaled, plant=scaled.plant._replace(coeff=np.ascontiguousarray(0.2 * scaled.plant.coeff)),
        params=scaled.params._replace(run=scaled.params.run._replace(plant_scale=1.0)))
    cyc = stage.load_cycle(sim, loaded.spec.engine, tmp_path)
    a, b = (sim_run.run(s, cyc, sim.start, sim.duration) for s in (scaled, by_constants))
    assert a.metrics["max_dev"] > 1e-3                    # the slow plant is felt
    for k in ("max_dev", "sum_dev2", "sf_p_min", "sf_s_min", "energy", "p_p_max"):
        assert a.metrics[k] == pytest.approx(b.metrics[k], rel=1e-9), k
    assert np.allclose(a.series, b.series, rtol=1e-9, atol=1e-9 * np.abs(a.series).max(axis=0))
