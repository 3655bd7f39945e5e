"""What `cvtsize identify` may claim (issue 19, items 9 and 10) and what it must refuse
(issue 24, item 3), on data generated here from known systems, never by the tool:

* the slip criterion (eq. 3.32) on a micro-slip response K/(s + a) of either sign, and on a
  macro-slip response whose phase has left ±90°: e_θ against the sum computed here from the
  true phase;
* σ_NL only where the data separate it: one realization of a linear lag with a delay makes
  no claim of distortions, and its σ follows the noise (against 2σ_v/(c √(N P)), the noise
  of the period-averaged DFT over the line's amplitude); two realizations or odd detection
  lines do separate it;
* a --period that does not fit the data is exit 2; what is discarded is always said;
* descriptions, column names and options that used to crash or pass: exit 2, file:line.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ERROR_LINE, excite, write_data

from cvtsize.cli import app


def _periodic(u, N, G_of_f, fs, offset=0.0):
    """The periodic steady-state response of G to u, period by period (N samples each: every
    segment of `excite`'s signal is whole periods of its own multisine)."""
    f = np.fft.rfftfreq(N, 1 / fs)
    blocks = (u[:len(u) // N * N] - offset).reshape(-1, N)
    return np.fft.irfft(np.fft.rfft(blocks, axis=1) * G_of_f(f), n=N, axis=1).ravel()


def _json(runner, *args, code=0):
    r = runner.invoke(app, ["identify", *args, "--format", "json"])
    assert r.exit_code == code, r.output
    return json.loads(r.stdout)["results"]["identification"]


def _first_error(r):
    m = ERROR_LINE.match(r.stderr.strip().splitlines()[0])
    assert m, r.stderr
    return m


# --- issue 19, item 9: the slip criterion's sign -------------------------------------------
IN_VEHICLE = ("--fs", "100", "--f0", str(100 / 1024), "--band", "0.09", "3.2", "--offset", "0.5",
              "--amplitude", "0.2")


@pytest.fixture
def vehicle(runner, tmp_path):
    """The thesis's in-vehicle experiment: 100 Hz, N = 1024, 32 lines up to 3.1 Hz."""
    return excite(runner, tmp_path, *IN_VEHICLE)[1:]


@pytest.mark.parametrize("K, extra_deg, verdict", [
    (2.0, 0.0, "micro-slip"), (-2.0, 0.0, "micro-slip"),     # K/(s + a): ∓90° at 3 Hz
    (2.0, -35.0, "macro-slip"), (-2.0, -35.0, "macro-slip"),   # the phase moved 35° away
    (2.0, 40.0, "macro-slip"), (-2.0, 40.0, "macro-slip")])
def test_the_slip_criterion_reads_either_sign_convention(runner, tmp_path, vehicle, K,
                                                         extra_deg, verdict):
    """Issue 19.9: a micro-slip F_p → r response K/(s + a) reads −90° (K > 0, eq. 2.14's sign
    with r = ω_s/ω_p) or +90° (K < 0); eq. 3.32 against +90° called the first macro-slip
    (e_θ ≈ 898°, exit 1). Expected e_θ: Σ over lines 28 … 32 of the true phase's distance
    from the nearer of ±90°, computed here."""
    desc_path, desc, d = vehicle
    N, fs, a = desc["samples_per_period"], desc["sampling_rate_hz"], 0.5
    G = lambda f: K / (2j * np.pi * f + a) * np.exp(1j * np.radians(extra_deg))   # noqa: E731
    y = _periodic(d["u"], N, G, fs, offset=0.5)
    data = write_data(tmp_path / "vehicle.csv", d["time_s"], {"u": d["u"], "r": y})
    res = _json(runner, str(data), "--excitation", str(desc_path), "--input", "u", "--output",
                "r", "--slip", code=0 if verdict == "micro-slip" else 1)
    f = np.array(desc["lines"][27:32]) * desc["f0_hz"]
    true = np.degrees(np.angle(G(f)))
    expected = min(np.sum(np.abs((true - ref + 180) % 360 - 180)) for ref in (90.0, -90.0))
    assert res["slip"]["verdict"] == verdict
    assert res["slip"]["e_theta_deg"] == pytest.approx(expected, abs=0.5)
    near = 90.0 if np.mean(true) > 0 else -90.0
    assert res["slip"]["theta_ref_deg"] == pytest.approx(near)
    assert "from the data" in res["slip"]["reference_sign"]


def test_a_fixed_sign_is_still_available(runner, tmp_path, vehicle):
    """--slip-sign positive is eq. 3.32 as printed: K/(s + a) with K > 0 is then macro-slip."""
    desc_path, desc, d = vehicle
    N, fs = desc["samples_per_period"], desc["sampling_rate_hz"]
    y = _periodic(d["u"], N, lambda f: 2.0 / (2j * np.pi * f + 0.5), fs, offset=0.5)
    data = write_data(tmp_path / "v.csv", d["time_s"], {"u": d["u"], "r": y})
    res = _json(runner, str(data), "--excitation", str(desc_path), "--input", "u", "--output",
                "r", "--slip", "--slip-sign", "positive", code=1)
    assert res["slip"]["e_theta_deg"] > 800
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input",
                            "u", "--output", "r", "--slip", "--slip-sign", "up"])
    assert r.exit_code == 2 and "cvtsize identify: --slip-sign:" in r.stderr


def test_the_criterion_function_is_sign_free():
    from cvtsize.ident import slip

    f = np.arange(1, 33) * 0.1
    for phase, e in ((-92.0, 10.0), (92.0, 10.0), (-130.0, 200.0), (50.0, 200.0)):
        v = slip.criterion(f, np.exp(1j * np.radians(phase)) * np.ones(32))
        assert v.e_theta == pytest.approx(e)
    # one sign for all five lines: a phase that jumps between conventions is not hidden
    ph = np.array([-90.0] * 27 + [90, -90, 90, -90, 90])
    assert slip.criterion(f, np.exp(1j * np.radians(ph))).e_theta == pytest.approx(2 * 180)


# --- issue 19, item 10 (a): σ_NL only where it can be separated -----------------------------
def _lag_delay(f):
    return 1 / (1 + 1j * f / 10.0) * np.exp(-2j * np.pi * f * 0.1)


def _lag_run(runner, tmp_path, noise, *extra, name="lag"):
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "1", "--band", "1",
                                 "200", "--offset", "0", "--amplitude", "1", "--range", "-1", "1",
                                 "--seed", "4", *extra, name=name)
    N = desc["samples_per_period"]
    y = _periodic(d["u"], N, _lag_delay, 1000.0)
    y = y + noise * np.random.default_rng(8).standard_normal(y.size)
    data = write_data(tmp_path / f"{name}.csv", d["time_s"], {"u": d["u"], "y": y})
    return data, desc_path, desc


def test_one_realization_of_a_linear_system_claims_no_distortion(runner, tmp_path):
    """Issue 19.10: one realization of a 10 Hz lag with a 0.1 s delay read "nonlinear
    distortions 33.9 dB above the noise" — the local polynomial's model error, the same at
    any noise level. Now: σ_NL and σ_total are null with the reason, the text says they
    cannot be separated, and σ_noise follows the noise: 2σ_v/(c √(N P)) at every line
    (c the line's amplitude, from the description's scale)."""
    levels = {}
    for noise in (1e-3, 1e-2):
        data, desc_path, desc = _lag_run(runner, tmp_path, noise, name=f"lag{noise:g}")
        res = _json(runner, str(data), "--excitation", str(desc_path), "--input", "u",
                    "--output", "y")
        pair = res["pairs"][0]
        assert pair["sigma_nl_db"] is None and pair["median_nl_rel_db"] is None
        assert pair["sigma_total_db"] is None and res["nl_source"] is None
        assert "cannot be told from the noise" in res["nl_note"]
        N, P, c = desc["samples_per_period"], desc["periods"], desc["inputs"][0]["scale"]
        expected = 20 * np.log10(2 * noise / (c * np.sqrt(N * P)))
        assert np.median(pair["sigma_noise_db"]) == pytest.approx(expected, abs=1.5)
        levels[noise] = np.median(pair["sigma_noise_db"])
        r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path),
                                "--input", "u", "--output", "y"])
        assert r.exit_code == 0
        assert "above the noise" not in r.stdout and "not separable" in r.stdout
    assert levels[1e-2] - levels[1e-3] == pytest.approx(20.0, abs=1.5)


def test_two_realizations_or_odd_detection_lines_separate_it(runner, tmp_path):
    """The same linear system with two realizations: σ_NL from their spread, which for a
    linear system is the noise (the mean σ_total² over the lines within 1 dB of the mean
    σ_noise²: a spread of two has one degree of freedom per line, its median lies 1.6 dB below
    its mean); with an odd-random multisine, one realization: σ_NL from the odd detection
    lines."""
    data, desc_path, _ = _lag_run(runner, tmp_path, 1e-2, "--realizations", "2", name="m2")
    res = _json(runner, str(data), "--excitation", str(desc_path), "--input", "u", "--output", "y")
    pair = res["pairs"][0]
    assert res["nl_source"] == "the spread over 2 realizations" and res["nl_note"] is None
    power = lambda key: np.mean(10 ** (np.array(pair[key], float) / 10))   # noqa: E731
    assert 10 * np.log10(power("sigma_total_db") / power("sigma_noise_db")) == pytest.approx(
        0.0, abs=1.0)
    data, desc_path, desc = _lag_run(runner, tmp_path, 1e-2, "--kind", "odd-random", name="or")
    res = _json(runner, str(data), "--excitation", str(desc_path), "--input", "u", "--output", "y")
    odd_det = [k for k in desc["detection_lines"] if k % 2 == 1]
    assert res["nl_source"] == f"the {len(odd_det)} odd detection lines"
    assert res["pairs"][0]["sigma_total_db"] is not None


def test_an_frf_file_without_separable_distortions_carries_sigma_noise_only(runner, tmp_path):
    data, desc_path, _ = _lag_run(runner, tmp_path, 1e-2)
    frf = tmp_path / "frf.csv"
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input", "u",
                            "--output", "y", "-o", str(frf)])
    assert r.exit_code == 0, r.output
    text = frf.read_text()
    assert "frequency_hz,magnitude_db,phase_deg,sigma_noise\n" in text and "sigma_nl" not in text
    from cvtsize.spec.frf import read_frf

    w, h = read_frf(frf)
    assert np.allclose(h, _lag_delay(w / (2 * np.pi)), atol=0.05)


# --- issue 19, item 10 (b), (c): the period, and what is discarded --------------------------
@pytest.fixture
def two_second(runner, tmp_path):
    """A 2 s period (100 Hz, N = 200), three periods, through a 3 Hz lag."""
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "100", "--f0", "0.5", "--band", "0.5",
                                 "20", "--periods", "3", "--offset", "0", "--amplitude", "1",
                                 "--range", "-1", "1", name="two")
    y = _periodic(d["u"], desc["samples_per_period"], lambda f: 1 / (1 + 1j * f / 3), 100.0)
    return desc_path, desc, d, y


def test_a_period_that_does_not_fit_the_data_is_exit_2(runner, tmp_path, two_second):
    """Issue 19.10: data with a 2 s period run with --period 1.3 exited 0 with 30 "excited
    lines". The input's energy between the harmonics of 1.3 s is most of it."""
    _, _, d, y = two_second
    data = write_data(tmp_path / "two.csv", d["time_s"], {"u": d["u"], "y": y})
    for wrong in ("1.3", "1", "0.7"):
        r = runner.invoke(app, ["identify", str(data), "--period", wrong, "--input", "u",
                                "--output", "y", "-o", str(tmp_path / "frf.csv")])
        assert r.exit_code == 2, (wrong, r.output)
        assert r.stderr.startswith("cvtsize identify: --period: ") and "does not repeat" in r.stderr
        assert "Traceback" not in r.output and not (tmp_path / "frf.csv").exists()
    res = _json(runner, str(data), "--period", "2", "--input", "u", "--output", "y")
    assert res["lines"] == 40
    # a measured input with a little noise (30 dB below it) still fits its period
    noisy = d["u"] + 0.03 * np.std(d["u"]) * np.random.default_rng(1).standard_normal(d["u"].size)
    data = write_data(tmp_path / "noisy.csv", d["time_s"], {"u": noisy, "y": y})
    _json(runner, str(data), "--period", "2", "--input", "u", "--output", "y")


def test_data_not_periodic_with_its_description_is_a_data_error(runner, tmp_path, two_second):
    desc_path, _, d, y = two_second
    other = np.random.default_rng(3).standard_normal(d["u"].size)    # another signal
    data = write_data(tmp_path / "other.csv", d["time_s"], {"u": other, "y": y})
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input", "u",
                            "--output", "y"])
    assert r.exit_code == 2
    m = _first_error(r)
    assert m["file"].endswith("other.csv") and m["path"] == "u" and int(m["line"]) == 2


def test_what_is_discarded_is_always_said(runner, tmp_path, two_second):
    """Issue 19.10: a record of 2.5 periods run with --period 2 silently dropped the half."""
    _, desc, d, y = two_second
    N = desc["samples_per_period"]
    n = int(2.5 * N)
    data = write_data(tmp_path / "half.csv", d["time_s"][:n], {"u": d["u"][:n], "y": y[:n]})
    res = _json(runner, str(data), "--period", "2", "--input", "u", "--output", "y")
    dis = res["discarded"]
    assert dis["samples"] == n - 2 * N and dis["time"] == pytest.approx((n - 2 * N) / 100)
    assert any("0.5 of a period" in t for t in dis["notes"])
    r = runner.invoke(app, ["identify", str(data), "--period", "2", "--input", "u", "--output",
                            "y"], env={"COLUMNS": "200"})
    assert r.exit_code == 0
    assert f"{n - 2 * N} samples" in r.stdout and "0.5 of a period" in r.stdout
    # nothing discarded says so; --discard and --periods are counted
    full = write_data(tmp_path / "full.csv", d["time_s"], {"u": d["u"], "y": y})
    assert _json(runner, str(full), "--period", "2", "--input", "u", "--output",
                 "y")["discarded"]["samples"] == 0
    res = _json(runner, str(full), "--period", "2", "--input", "u", "--output", "y",
                "--discard", "1")
    assert res["discarded"]["samples"] == N and res["discarded"]["periods_at_start"] == 1


# --- issue 24, item 3: exit 3 and accepted-although-wrong ----------------------------------
def _broken(tmp_path, desc, change):
    """The description with ``change`` applied, written as `excite` writes it (indent=1)."""
    d = json.loads(json.dumps(desc))
    change(d)
    p = tmp_path / "broken.json"
    p.write_text(json.dumps(d, indent=1) + "\n")
    return p


def _line_of(text, needle, start=0):
    lines = text.splitlines()
    return next(i for i, ln in enumerate(lines, 1) if i > start and needle in ln)


@pytest.fixture
def small(runner, tmp_path):
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "10", "--band", "10",
                                 "200", "--offset", "0", "--amplitude", "1", "--range", "-1", "1",
                                 "--realizations", "2", name="small")
    y = _periodic(d["u"], desc["samples_per_period"], lambda f: 1 / (1 + 1j * f / 30), 1000.0)
    data = write_data(tmp_path / "small.csv", d["time_s"], {"u": d["u"], "y": y})
    return data, desc_path, desc


def _run(runner, data, desc_file):
    return runner.invoke(app, ["identify", str(data), "--excitation", str(desc_file), "--input",
                               "u", "--output", "y"])


def test_a_description_line_beyond_nyquist_is_exit_2_at_its_line(runner, tmp_path, small):
    data, _, desc = small
    N = desc["samples_per_period"]
    bad = _broken(tmp_path, desc, lambda d: d["lines"].__setitem__(-1, N // 2 + 7))
    r = _run(runner, data, bad)
    assert r.exit_code == 2, r.output                     # IndexError, exit 3 before
    m = _first_error(r)
    text = bad.read_text()
    start = _line_of(text, '"lines"')
    assert int(m["line"]) == _line_of(text, f" {N // 2 + 7}", start)
    assert m["path"] == f"lines[{len(desc['lines']) - 1}]" and "Nyquist" in m["msg"]


def test_a_segment_without_periods_is_exit_2_at_its_line(runner, tmp_path, small):
    data, _, desc = small
    bad = _broken(tmp_path, desc, lambda d: d["segments"][1].pop("periods"))
    r = _run(runner, data, bad)
    assert r.exit_code == 2, r.output                     # KeyError, exit 3 before
    m = _first_error(r)
    text = bad.read_text()
    segs = _line_of(text, '"segments"')
    second = [i for i, ln in enumerate(text.splitlines(), 1) if i > segs and ln.strip() == "{"][1]
    assert int(m["line"]) == second and m["path"] == "segments[1]" and "periods" in m["msg"]


@pytest.mark.parametrize("change, path, fragment", [
    (lambda d: d["lines"].__setitem__(3, d["lines"][2]), "lines[3]", "must increase"),
    (lambda d: d["lines"].__setitem__(0, 0), "lines[0]", "≥ 1"),
    (lambda d: d["lines"].__setitem__(1, 2.5), "lines[1]", "whole number"),
    (lambda d: d["lines"].__setitem__(0, 10 ** 30), "lines[0]", "Nyquist"),   # OverflowError
    (lambda d: d.__setitem__("samples_per_period", 10 ** 30), "samples_per_period", "1e+09"),
    (lambda d: d.__setitem__("samples_per_period", "100"), "samples_per_period", "whole number"),
    (lambda d: d.__setitem__("sampling_rate_hz", -1), "sampling_rate_hz", "> 0"),
    (lambda d: d["segments"][1].__setitem__("start_sample", 10), "segments[1].start_sample",
     "overlaps"),
    (lambda d: d["segments"][1].__setitem__("realization", 0), "segments[1]", "again"),
    (lambda d: d["segments"][0].__setitem__("periods", 0), "segments[0].periods", "≥ 1"),
    (lambda d: d.__setitem__("segments", []), "segments", "one or more"),
    (lambda d: d["inputs"][0].pop("name"), "inputs[0]", "name"),
    (lambda d: d.__setitem__("detection_lines", [d["lines"][0]]), "detection_lines",
     "both excited and a detection line"),
])
def test_every_broken_description_is_exit_2(runner, tmp_path, small, change, path, fragment):
    data, _, desc = small
    r = _run(runner, data, _broken(tmp_path, desc, change))
    assert r.exit_code == 2, r.output
    m = _first_error(r)
    assert m["file"].endswith("broken.json") and m["path"] == path and fragment in m["msg"], m[0]


def test_an_input_is_not_its_own_output(runner, tmp_path, small):
    data, desc_path, _ = small
    for args, option in ((["--input", "u", "--output", "u"], "--output"),
                         (["--input", "u", "--input", "u", "--output", "y"], "--input"),
                         (["--input", "u", "--output", "y", "--output", "y"], "--output")):
        r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), *args])
        assert r.exit_code == 2, (args, r.output)        # exit 0 with G = 1 before
        assert r.stderr.startswith(f"cvtsize identify: {option}: ")


@pytest.mark.parametrize("header, col", [("time_s,u,y,u", "'u' appears twice (columns 2 and 4)"),
                                         ("time_s,u,,y", "column 3 has no name")])
def test_a_csv_header_names_each_column_once(runner, tmp_path, small, header, col):
    data, desc_path, _ = small
    rows = data.read_text().splitlines()[1:]
    extra = [r + "," + r.split(",")[1] for r in rows]     # a fourth column
    bad = tmp_path / "dup.csv"
    bad.write_text("# rig log\n" + header + "\n" + "\n".join(extra) + "\n")
    r = runner.invoke(app, ["identify", str(bad), "--excitation", str(desc_path), "--input", "u",
                            "--output", "y"])
    assert r.exit_code == 2, r.output                     # the first `u` read silently before
    m = _first_error(r)
    assert int(m["line"]) == 2 and m["path"] == "header" and col in m["msg"]
