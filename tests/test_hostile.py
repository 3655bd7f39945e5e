"""Hostile and absurd input (issue 15): a regression test for every finding, numbered as in
the issue. Each asserts the contract — exit 2 with file:line and a clear message, or a
warning/failed check — and that nothing crashes (exit 3), hangs or leaks to stderr.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ERROR_LINE, ROOT, SPEC

from cvtsize.cli import app

TRUCK = ROOT / "specs" / "scvt-truck.yaml"


def _check(runner, path, *args):
    """`cvtsize check PATH ARGS` in process.  "Not a hang" is what these tests say by ending:
    each guard refuses by counting (the YAML's nodes, the frequency grid's points:
    physics.control.grid_size, tested against the grid it counts) before the work it
    bounds, and no default test times anything (README "Development")."""
    return runner.invoke(app, ["check", str(path), *args])


def _first_error(r):
    line = r.stderr.strip().splitlines()[0]
    m = ERROR_LINE.match(line)
    assert m, line
    return m


# --- 1. unbounded YAML --------------------------------------------------------------------
def _bomb(levels, width):
    out = "a0: &a0 [" + ", ".join(["x"] * width) + "]\n"
    for i in range(1, levels):
        out += f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]\n"
    return out


@pytest.mark.parametrize("text, fragment", [
    (_bomb(9, 9), "expands to more than"),
    (_bomb(7, 8), "expands to more than"),
    ("a: &r [*r]\n", "recursive alias"),
    ("a: " + "[" * 990 + "]" * 990 + "\n", "nested more than"),
    ("name: x\n---\nname: y\n", "single document"),
])
def test_1_yaml_that_cannot_be_a_spec_is_refused(runner, tmp_path, text, fragment):
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC.read_text() + "\n" + text)
    r = _check(runner, spec)
    assert r.exit_code == 2, r.exit_code
    assert fragment in r.stderr, r.stderr


def test_1_a_file_too_large_for_a_spec(runner, tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC.read_text() + "\n# " + "x" * 1_100_000 + "\n")
    r = _check(runner, spec)
    assert r.exit_code == 2 and r.stderr.startswith(f"{spec}: <document>: ")
    assert "limit 1000000" in r.stderr


# --- 2. one value may not hang the control stage ------------------------------------------
@pytest.mark.parametrize("below", ["1e9 Hz", "2e5 Hz"])
def test_2_a_bound_far_above_any_loop_is_an_error_not_a_hang(runner, variant, below):
    spec = variant("speed_sensitivity: {max: -26 dB, below: 0.1 rad/s}",
                   f"speed_sensitivity: {{max: -26 dB, below: {below}}}")
    r = _check(runner, spec)
    assert r.exit_code == 2
    assert _first_error(r)["path"] == "control.bounds.speed_sensitivity.below"


def test_2_a_valve_that_never_rolls_off_is_an_error_not_a_hang(runner, variant):
    spec = variant("      poles: [5 Hz]\n", "      poles: []\n")
    r = _check(runner, spec)
    assert r.exit_code == 2
    m = _first_error(r)
    assert m["path"] == "control.valve" and "limit 20000" in m["msg"]



@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(lo=st.floats(-6, 2), decades=st.floats(0.1, 8), delay=st.sampled_from([0.0, 1e-4, 2e-3, 0.015]),
       per_decade=st.integers(10, 400))
def test_2_the_grid_guard_counts_the_grid_it_guards(lo, decades, delay, per_decade):
    """The guard's count without building the grid (physics.control.grid_size) against the
    length of the grid built (frequency_grid): the limit is about the grid a run would use."""
    from cvtsize.physics import control as ctl

    w_lo, w_hi = 10 ** lo, 10 ** (lo + decades)
    assert ctl.grid_size(w_lo, w_hi, delay, per_decade) == \
        len(ctl.frequency_grid(w_lo, w_hi, delay, per_decade))

def test_2_a_shift_model_far_faster_than_a_variator_is_an_error_at_its_section(runner, variant):
    """Found by the fuzz suite: c_n = 0.083 1/(rad·N) (table 2.1's is −8.3e-8) keeps the speed
    loop's gain to ~1 MHz; the grid it would need is an error at control.sigma_ide, fast."""
    spec = variant("c_n: [-3.7e-7, -0.83e-7,", "c_n: [-3.7e-7, 0.083,")
    r = _check(runner, spec)
    assert r.exit_code == 2, r.exit_code
    m = _first_error(r)
    assert m["path"] == "control.sigma_ide" and "limit 20000" in m["msg"]
    mild = variant("c_n: [-3.7e-7, -0.83e-7,", "c_n: [-3.7e-7, -2e-4,")
    doc = json.loads(runner.invoke(app, ["check", str(mild), "-f", "json"]).stdout)
    warned = [c for c in doc["checks"] if c["id"] == "plausibility.control.sigma_ide.c_n"]
    assert warned and "table 2.1" in warned[0]["message"]

# --- 3. the unit parser takes its grammar only ----------------------------------------------
@pytest.mark.parametrize("value, fragment", [
    ("550 rpm)", "unbalanced parentheses"), ("220 (", "ends where a unit name"),
    ("550 rpm[", "cannot read"), ("1e5 m/0", "a number inside the unit"),
    ("550 rpm dB", "two units side by side"), ("550 rpm rpm", "two units side by side"),
])
def test_3_a_malformed_unit_is_a_message(runner, variant, value, fragment):
    spec = variant("    idle: 550 rpm", f"    idle: {value}")
    r = _check(runner, spec)
    assert r.exit_code == 2
    m = _first_error(r)
    assert m["path"] == "engine.speeds.idle" and fragment in m["msg"]


def test_3_no_double_units():
    from cvtsize.units import UnitError, parse_quantity

    for v, kind in (("0.3 % %", "dimensionless"), ("50 N/mm deg", "stiffness")):
        with pytest.raises(UnitError, match="side by side"):
            parse_quantity(v, kind)
    assert parse_quantity("0.3 %", "dimensionless") == pytest.approx(0.003)


# --- 4. values that pass validation must not crash a stage ---------------------------------
@pytest.mark.parametrize("old, new", [
    ("  initial_belt:", "  ratio_step: 100\n  initial_belt:"),
    ("  speed: 3000 rpm", "  speed: 1e-12 rpm"),
    ("  speed: 3000 rpm", "  speed: 2 rpm"),
    ("      delay: 2 ms\n", "      delay: 1e308 s\n"),
    ("speed_sensitivity: {max: -26 dB, below: 0.1 rad/s}",
     "speed_sensitivity: {max: -26 dB, below: 1e308 rad/s}"),
    ("  ratio_margin: 0 ", "  ratio_margin: 1" + "0" * 400 + " "),
])
def test_4_absurd_values_are_errors_or_checks_never_a_crash(runner, variant, old, new):
    text = SPEC.read_text()
    if "ratio_step" in new:   # the reference has no ratio_step: add it under drive
        spec = variant("drive:", "drive:\n  ratio_step: 100")
    else:
        assert old in text
        spec = variant(old, new)
    r = _check(runner, spec)
    assert r.exit_code in (1, 2), r.output
    assert "internal error" not in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("old, new", [
    ("      outer_radius: 110 mm", "      outer_radius: 1e308 mm"),
    ("required_safety_factor: 1.3", "required_safety_factor: 1e-6"),
])
def test_4_the_series_cvt_too(runner, tmp_path, old, new):
    text = TRUCK.read_text()
    assert old in text
    spec = tmp_path / "t.yaml"
    spec.write_text(text.replace(old, new, 1))
    r = _check(runner, spec)
    assert r.exit_code == 2 and "internal error" not in r.output


# --- 5. NaN and infinity ---------------------------------------------------------------------
@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_5_non_finite_numbers_stop_at_the_loader_in_every_format(runner, variant, value):
    spec = variant("  kappa_model: fit", f"  kappa_model: fit\n  kappa_fit: {{c_k: {value}}}")
    codes = {f: runner.invoke(app, ["check", str(spec), "-f", f]).exit_code
             for f in ("text", "json", "markdown", "junit", "github")}
    assert set(codes.values()) == {2}, codes
    r = runner.invoke(app, ["report", str(spec)])
    assert r.exit_code == 2


def test_5_an_frf_file_with_absurd_numbers(runner, variant, tmp_path):
    csv = tmp_path / "valve.csv"
    csv.write_text("frequency_hz,magnitude_db,phase_deg\n1,100,0\n2,1e300,-1\n3,100,-2\n")
    spec = variant("      gain: 1e5 N\n", "      frf_file: valve.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles\n", "      delay: 2 ms\n", "      # d\n")
    (spec.parent / "valve.csv").write_text(csv.read_text())
    r = _check(runner, spec)
    assert r.exit_code == 2
    m = _first_error(r)
    assert m["file"].endswith("valve.csv") and int(m["line"]) == 3



def _with_cycle(tmp_path, csv_text, extra=""):
    """The reference spec driven by a cycle CSV of its own (and `extra` simulation keys)."""
    ref = (ROOT / "specs" / "cs-pto.yaml").read_text()
    spec = tmp_path / "cycle-spec.yaml"
    spec.write_text(ref[:ref.index("\nsimulation:")] + "\nsimulation:\n  cycle: cycle.csv\n"
                    + extra)
    (tmp_path / "cycle.csv").write_text(csv_text)
    return spec


@pytest.mark.parametrize("csv_text, extra, where, fragment", [
    ("time_s,engine_speed_rpm\n0,800\n1,900\n2,1e300\n", "", ("cycle.csv", 4),
     "beyond what a cycle can hold"),
    ("time_s,engine_speed_rpm\n0,800\n1,900\n2,nan\n", "", ("cycle.csv", 4), "finite"),
    ("time_s,engine_speed_rpm\n0,800\n5000000,900\n", "", ("cycle-spec.yaml", None),
     "limit 5e+07"),
    ("time_s,engine_speed_rpm\n0,800\n1,900\n2,1000\n", "  start: 5000 s\n",
     ("cycle-spec.yaml", None), "nothing left to simulate"),
])
def test_5_a_cycle_file_that_no_run_can_take(runner, tmp_path, csv_text, extra, where,
                                             fragment):
    """Data files too: absurd or non-finite samples at their line; a cycle too long for the
    step bound, or a start past its end, at the spec's simulation keys."""
    spec = _with_cycle(tmp_path, csv_text, extra)
    r = _check(runner, spec)
    assert r.exit_code == 2, (r.exit_code, r.stderr)
    m = _first_error(r)
    assert m["file"].endswith(where[0]) and fragment in m["msg"], r.stderr
    if where[1] is not None:
        assert int(m["line"]) == where[1]
    else:
        assert m["path"].startswith("simulation")


def _rig(tmp_path, output):
    """A measured record of a multisine through y = output(u) (`cvtsize excite`'s signal)."""
    import numpy as np

    t = np.arange(2000) / 1000.0
    u = 0.5 + 0.3 * np.sin(2 * np.pi * 3 * t) * np.cos(2 * np.pi * 7 * t)
    y = output(u)
    p = tmp_path / "rig.csv"
    p.write_text("time_s,u,force\n" + "".join(f"{a:.17g},{b:.17g},{c:.17g}\n"
                                              for a, b, c in zip(t, u, y)))
    return p


@pytest.mark.parametrize("output, column, fragment", [
    (lambda u: u * 1e300, "force", "outside what a measurement holds"),
    (lambda u: u * 1e-300, "force", "outside what a measurement holds"),
    (lambda u: u * 0, "force", "did not respond"),
])
def test_5_measured_data_that_cannot_identify_anything(runner, tmp_path, output, column,
                                                       fragment):
    """Measured data: samples whose spectra would overflow or vanish, or an output that never
    moved, are data errors at the file (exit 2), not an FRF file full of inf."""
    data = _rig(tmp_path, output)
    out = tmp_path / "valve.csv"
    r = runner.invoke(app, ["identify", str(data), "--input", "u", "--output", "force",
                            "--period", "1", "-o", str(out)])
    assert r.exit_code == 2, (r.exit_code, r.stderr)
    m = _first_error(r)
    assert m["file"].endswith("rig.csv") and m["path"] == column and fragment in m["msg"]
    assert not out.exists()

# --- 6. physically absurd designs do not pass silently -------------------------------------
@pytest.mark.parametrize("old, new, outcome", [
    ("  half_sheave_angle: 11 deg", "  half_sheave_angle: 0.001 deg", "warn"),
    ("  oil_density: 870 kg/m^3", "  oil_density: 1e9 kg/m^3", "error"),
    ("  oil_density: 870 kg/m^3", "  oil_density: 50 kg/m^3", "error"),
    ("  centre_distance: 140 mm", "  centre_distance: 1 km", "error"),
    ("  max_pressure: 60 bar", "  max_pressure: 1e6 bar", "error"),
    ("  traction_coefficient: 0.09", "  traction_coefficient: 0.999", "warn"),
    ("    efficiency: 0.98 ", "    efficiency: 1e-9 ", "warn"),
    ("  flow_margin: 0.1", "  flow_margin: 1e6", "error"),
    ("  flow_margin: 0.1", "  flow_margin: 5", "warn"),
])
def test_6_absurd_designs_are_errors_or_warnings(runner, variant, old, new, outcome):
    spec = variant(old, new)
    path = None
    if outcome == "error":
        r = _check(runner, spec)
        assert r.exit_code == 2 and "physically possible" in r.stderr or "must be" in r.stderr
        return
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    warns = [c for c in doc["checks"] if c["id"].startswith("plausibility.")]
    assert warns, [c["id"] for c in doc["checks"] if c["status"] != "pass"]
    path = new.split(":")[0].strip()
    assert any(c["spec_path"].endswith(path) and "usual range" in c["message"] for c in warns)
    assert all(c["severity"] == "warning" for c in warns)


# --- 7. stderr hygiene ------------------------------------------------------------------------
def test_7_numeric_warnings_become_a_check_not_stderr(variant):
    spec = variant("  speed: 3000 rpm", "  speed: 2 rpm")
    r = subprocess.run([sys.executable, "-W", "default", "-m", "cvtsize", "check", str(spec),
                        "-f", "json"], capture_output=True, text=True)
    assert r.returncode == 1
    assert "Warning" not in r.stderr and ".py:" not in r.stderr, r.stderr
    doc = json.loads(r.stdout)
    nums = [c for c in doc["checks"] if c["id"] == "numerics.runtime"]
    assert all(c["severity"] == "warning" and ".py:" not in c["message"] for c in nums)


def test_7_exit_codes_do_not_depend_on_the_format(runner, variant):
    spec = variant("  speed: 3000 rpm", "  speed: 2 rpm")
    codes = {f: runner.invoke(app, ["check", str(spec), "-f", f]).exit_code
             for f in ("text", "json", "markdown", "junit", "github")}
    assert len(set(codes.values())) == 1, codes


# --- 8. error locations -------------------------------------------------------------------------
def test_8_a_file_level_error_names_the_file_without_a_line(runner, tmp_path):
    bad = tmp_path / "latin.yaml"
    bad.write_bytes(SPEC.read_bytes() + b"# caf\xe9\n")
    r = _check(runner, bad)
    assert r.exit_code == 2 and r.stderr.startswith(f"{bad}: <document>: not UTF-8")
    r = _check(runner, tmp_path / "missing.yaml")
    assert r.exit_code == 2 and ":0:" not in r.stderr


@pytest.mark.parametrize("text, fragment", [
    ("? [a, b]\n: 1\n", "a key must be a plain name"),
    ("2001-12-14: 1\n", "key '2001-12-14' is read by YAML as a timestamp"),
    ("3: 1\n", "key '3' is read by YAML as a int"),
])
def test_8_keys_are_shown_as_written(runner, tmp_path, text, fragment):
    spec = tmp_path / "k.yaml"
    spec.write_text(SPEC.read_text() + "\n" + text)
    r = _check(runner, spec)
    assert r.exit_code == 2 and fragment in r.stderr, r.stderr
    assert "None" not in r.stderr and "datetime" not in r.stderr


def test_8_a_path_that_is_not_a_regular_file(runner, tmp_path):
    r = runner.invoke(app, ["check", f"{SPEC}/"])
    assert r.exit_code == 2 and "is a file, not a folder" in r.stderr
    r = runner.invoke(app, ["simulate", str(tmp_path)])
    assert r.exit_code == 2 and "not a regular file" in r.stderr
    if os.path.exists("/dev/null"):
        r = runner.invoke(app, ["check", "/dev/null"])
        assert r.exit_code == 2


# --- issue 24 item 3: exit 3 and absurd values, each decided from the physics ----------------
def _first_error_of(runner, path):
    r = _check(runner, path)
    assert r.exit_code == 2 and "internal error" not in r.output, r.output
    return _first_error(r)


def test_24_a_vanishing_valve_delay_is_an_error_not_a_zero_division(runner, tmp_path):
    """1e-308 ms: the simulation's step is a whole fraction of the delay (ZeroDivisionError,
    exit 3). A delay is 0 or ≥ 1 µs (a pressure wave in oil needs ~1 µs per 1.4 mm)."""
    text = (ROOT / "specs" / "cs-pto.yaml").read_text()     # with its simulation
    spec = tmp_path / "d.yaml"
    spec.write_text(text.replace("      delay: 2 ms", "      delay: 1e-308 ms", 1))
    m = _first_error_of(runner, spec)
    assert m["path"] == "control.valve[0].delay" and "at least 1 µs" in m["msg"]
    assert int(m["line"]) == next(i for i, ln in enumerate(spec.read_text().splitlines(), 1)
                                  if "1e-308 ms" in ln)
    spec.write_text(text.replace("      delay: 2 ms", "      delay: 0 ms", 1))   # none: allowed
    r = _check(runner, spec)
    assert "delay" not in r.stderr and "internal error" not in r.output


def test_24_an_engine_power_no_engine_of_its_torque_has_is_an_error(runner, tmp_path):
    """1e-9 kW at 700 N·m: the maximum torque is reached at a running speed (≥ idle), so
    P_max ≥ T_max ω_idle = 700 N·m × 600 rpm = 44.0 kW, and ≤ T_max ω_overspeed = 183.3 kW."""
    spec = tmp_path / "t.yaml"
    for value in ("1e-9 kW", "40 kW", "200 kW"):
        spec.write_text(TRUCK.read_text().replace("  max_power: 136 kW", f"  max_power: {value}"))
        m = _first_error_of(runner, spec)
        assert m["path"] == "driveline.max_power"
        assert f"{700 * 600 * 2 * 3.141592653589793 / 60 / 1e3:.4g} kW" in m["msg"]
        assert f"{700 * 2500 * 2 * 3.141592653589793 / 60 / 1e3:.4g} kW" in m["msg"]


@pytest.mark.parametrize("old, new, path, fragment", [
    ("  kappa_model: fit", "  kappa_model: fit\n  kappa_fit: {c_k: 1e308}", "clamping.kappa_fit.c_k",
     "not a number a spec can mean"),
    ("  kappa_model: fit", "  kappa_model: fit\n  kappa_fit: {c_k: 1e7}", "clamping.kappa_fit.c_k",
     "at most 1e+06"),
    ("  kappa_model: fit", "  kappa_model: fit\n  kappa_fit: {c_k: 1e3}", "clamping.kappa_fit.c_k",
     "must be > 0"),
    ("  kappa_model: fit", "  kappa_model: fit\n  kappa_fit: {c_i: 0}", "clamping.kappa_fit.c_i",
     "greater than 0"),
])
def test_24_kappa_constants_no_variator_has_are_errors(runner, variant, old, new, path, fragment):
    m = _first_error_of(runner, variant(old, new))
    assert m["path"] == path and fragment in m["msg"], m


@pytest.mark.parametrize("old, new, path, source", [
    ("  half_sheave_angle: 11 deg", "  half_sheave_angle: 0.001 deg", "variator.half_sheave_angle",
     "1/tan β"),
    ("  efficiency: 0.87 ", "  efficiency: 1e-9 ", "load.efficiency", "0.85 … 0.97"),
])
def test_24_possible_but_absurd_values_are_plausibility_warnings(runner, variant, old, new, path,
                                                                 source):
    """A β of 0.001° or a generator efficiency of 1e-9 breaks no law — the warning names the
    usual range and why (strict fails on it)."""
    spec = variant(old, new)
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    w = [c for c in doc["checks"] if c["id"] == f"plausibility.{path}"]
    assert w and w[0]["severity"] == "warning" and "usual range" in w[0]["message"]
    assert source in w[0]["message"]
    assert runner.invoke(app, ["check", str(spec), "--strict"]).exit_code == 1
