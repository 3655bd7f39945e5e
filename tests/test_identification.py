"""Identification (issue 13) on data from known systems generated here, never by the tool:

* a linear plant (2nd order + a transport delay) with output noise, started away from its
  periodic steady state: the true FRF within 3 σ_total at ≥ 95 % of the lines, while the
  plain DFT ratio of the same data carries the leakage LPM removes;
* a Wiener plant (the same dynamics, then a cubic): σ_NL well above σ_noise and the odd
  detection lines above the noise floor; the linear plant: neither;
* 2 × 2 MIMO, orthogonal and single-experiment; several realizations; data without a
  description (lines found in the input);
* the Ide model (the control stage's speed loop) simulated here around a valid point with a
  small multisine on F_σ: its BLA against M4/(jω − M1) of the stage's linearization;
* the reference valve simulated, identified, written as an FRF file and designed on: the
  same feasible C_h interval as the parametric valve within 1 dB;
* eq. 3.32 on FRFs of known phase; the vectorized LPM against a line-by-line reference;
* every class of bad data or description: exit 2, file:line.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ERROR_LINE, RPM, SPEC, excite, write_data

from cvtsize.cli import app

FS = 1000.0


def _identify(runner, data, *args):
    r = runner.invoke(app, ["identify", str(data), "--format", "json", *args])
    assert r.exit_code in (0, 1), r.output
    return json.loads(r.stdout)["results"]["identification"], r.exit_code


def _G(pair):
    return (10 ** (np.array(pair["magnitude_db"]) / 20)
            * np.exp(1j * np.radians(pair["phase_deg"])))


def _sigma(pair, key="sigma_total_db"):
    return 10 ** (np.array(pair[key], dtype=float) / 20)


def _plant(delay=5):
    import scipy.signal as sg   # here: ~0.9 s of a worker's collection otherwise
    wn, z = 2 * np.pi * 30, 0.2
    b, a, _ = sg.cont2discrete(([wn ** 2], [1, 2 * z * wn, wn ** 2]), 1 / FS, "zoh")
    return b.ravel(), a, delay


def _respond(u, plant, zi=None):
    import scipy.signal as sg
    b, a, D = plant
    ud = np.concatenate([np.zeros(D), u])[:len(u)]
    if zi is None:
        return sg.lfilter(b, a, ud)
    return sg.lfilter(b, a, ud, zi=zi)[0]


def _true(plant, f_hz):
    import scipy.signal as sg
    b, a, D = plant
    w = 2 * np.pi * np.asarray(f_hz) / FS
    return sg.freqz(b, a, worN=w)[1] * np.exp(-1j * w * D)


@pytest.fixture
def siso(runner, tmp_path):
    csv, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "1", "--band",
                                      "1", "200", "--offset", "0", "--amplitude", "1",
                                      "--range", "-1", "1", "--seed", "3")
    return csv, desc_path, desc, d


def test_linear_plant_with_a_transient_is_covered_by_three_sigma(runner, tmp_path, siso):
    _, desc_path, desc, d = siso
    plant = _plant()
    rng = np.random.default_rng(1)
    y = _respond(d["u"], plant, zi=np.array([3.0, -2.0])) + 0.01 * rng.standard_normal(len(d["u"]))
    data = write_data(tmp_path / "data.csv", d["time_s"], {"u": d["u"], "y": y})
    res, code = _identify(runner, data, "--excitation", str(desc_path), "--input", "u",
                          "--output", "y")
    assert code == 0
    f = np.array(res["frequency_hz"])
    pair = res["pairs"][0]
    G, s = _G(pair), _sigma(pair, "sigma_noise_db")      # one realization: the noise's σ
    true = _true(plant, f)
    assert np.mean(np.abs(G - true) <= 3 * s) >= 0.95
    # the same data through a plain DFT ratio: the transient's leakage, far beyond σ
    N, k = desc["samples_per_period"], np.array(desc["lines"])
    U, Y = np.fft.rfft(d["u"][:2 * N]), np.fft.rfft(y[:2 * N])
    plain = Y[2 * k] / U[2 * k]
    assert np.median(np.abs(plain - true)) > 10 * np.median(np.abs(G - true))
    assert np.mean(np.abs(plain - true) <= 3 * s) < 0.5
    # one realization of a full multisine: σ_NL and σ_total cannot be separated (issue 19)
    assert pair["sigma_nl_db"] is None and pair["sigma_total_db"] is None
    assert res["nl_source"] is None and "cannot be told from the noise" in res["nl_note"]


def _wiener_run(runner, tmp_path, cubic):
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "1", "--band", "1",
                                    "200", "--kind", "odd-random", "--offset", "0", "--amplitude",
                                    "1", "--range", "-1", "1", "--seed", "5", name=f"w{cubic}")
    v = _respond(d["u"], _plant(0))
    y = v + cubic * v ** 3 + 0.01 * np.random.default_rng(2).standard_normal(len(v))
    data = write_data(tmp_path / f"w{cubic}.csv", d["time_s"], {"u": d["u"], "y": y})
    res, _ = _identify(runner, data, "--excitation", str(desc_path), "--input", "u", "--output", "y")
    return res


def test_a_cubic_nonlinearity_shows_in_sigma_nl_and_the_detection_lines(runner, tmp_path):
    lin, nl = _wiener_run(runner, tmp_path, 0.0), _wiener_run(runner, tmp_path, 2.0)
    det = lambda r, kind: next(x for x in r["detection"] if x["kind"] == kind)   # noqa: E731
    p_nl, p_lin = nl["pairs"][0], lin["pairs"][0]
    assert p_nl["median_nl_rel_db"] > p_nl["median_noise_rel_db"] + 15
    assert det(nl, "odd")["excess_db"] > 15          # odd distortions at the odd detection lines
    assert det(nl, "even")["excess_db"] < 3          # a cubic makes no even ones
    assert p_lin["median_nl_rel_db"] < p_lin["median_noise_rel_db"]
    assert abs(det(lin, "odd")["excess_db"]) < 3 and abs(det(lin, "even")["excess_db"]) < 3


def _mimo_systems():
    """Four first-order DT systems: G[o][i] = b/(1 − a z⁻¹) with distinct gains and poles."""
    gains = [[1.0, 0.5], [-0.3, 2.0]]
    poles = [[0.9, 0.7], [0.95, 0.8]]
    return gains, poles


def _mimo_data(u1, u2):
    import scipy.signal as sg
    gains, poles = _mimo_systems()
    y = []
    for o in range(2):
        y.append(sum(sg.lfilter([gains[o][i] * (1 - poles[o][i])], [1, -poles[o][i]], u)
                     for i, u in enumerate((u1, u2))))
    rng = np.random.default_rng(7)
    return [yy + 0.002 * rng.standard_normal(len(yy)) for yy in y]


@pytest.mark.parametrize("orthogonal, f0", [("--orthogonal", "2"), ("--no-orthogonal", "1")])
def test_two_by_two_mimo(runner, tmp_path, orthogonal, f0):
    """One experiment with independent phases: G_0 of the local polynomial, biased where G
    curves over its 2n + 1 lines (docs/identification.md: a finer f0), hence 1 Hz."""
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", f0, "--band", f0,
                                    "300", "--input", "a", "--input", "b", orthogonal,
                                    "--offset", "0", "--amplitude", "1", "--range", "-1", "1")
    assert desc["experiments"] == (2 if orthogonal == "--orthogonal" else 1)
    y1, y2 = _mimo_data(d["a"], d["b"])
    data = write_data(tmp_path / "m.csv", d["time_s"], {"a": d["a"], "b": d["b"], "y1": y1, "y2": y2})
    res, _ = _identify(runner, data, "--excitation", str(desc_path), "--input", "a", "--input",
                       "b", "--output", "y1", "--output", "y2")
    f = np.array(res["frequency_hz"])
    gains, poles = _mimo_systems()
    z = np.exp(-1j * 2 * np.pi * f / FS)
    for pair in res["pairs"]:
        o, i = int(pair["output"][1]) - 1, "ab".index(pair["input"])
        true = gains[o][i] * (1 - poles[o][i]) / (1 - poles[o][i] * z)
        s = _sigma(pair, "sigma_noise_db")               # one realization: the noise's σ
        assert np.mean(np.abs(_G(pair) - true) <= 3 * s) >= 0.95, pair["output"]


def test_realizations_and_periods_are_averaged(runner, tmp_path):
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "2", "--band", "2",
                                    "200", "--periods", "4", "--realizations", "4",
                                    "--offset", "0", "--amplitude", "1", "--range", "-1", "1")
    plant = _plant()
    y = _respond(d["u"], plant) + 0.01 * np.random.default_rng(3).standard_normal(len(d["u"]))
    data = write_data(tmp_path / "r.csv", d["time_s"], {"u": d["u"], "y": y})
    res, _ = _identify(runner, data, "--excitation", str(desc_path), "--input", "u",
                       "--output", "y", "--discard", "1")
    assert res["realizations"] == 4 and res["periods"] == 3
    assert res["discarded"]["periods_at_start"] == 1
    assert res["discarded"]["samples"] == 4 * desc["samples_per_period"]   # 1 of 4 periods × 4
    pair = res["pairs"][0]
    true = _true(plant, res["frequency_hz"])
    assert np.mean(np.abs(_G(pair) - true) <= 3 * _sigma(pair)) >= 0.95


def test_data_from_another_generator_without_a_description(runner, tmp_path, siso):
    _, desc_path, desc, d = siso
    plant = _plant()
    y = _respond(d["u"], plant) + 0.01 * np.random.default_rng(4).standard_normal(len(d["u"]))
    data = write_data(tmp_path / "o.csv", d["time_s"], {"u": d["u"], "y": y})
    a, _ = _identify(runner, data, "--excitation", str(desc_path), "--input", "u", "--output", "y")
    b, _ = _identify(runner, data, "--period", "1", "--input", "u", "--output", "y")
    assert b["frequency_hz"] == a["frequency_hz"]
    assert np.allclose(_G(b["pairs"][0]), _G(a["pairs"][0]), rtol=1e-9)


def test_the_ide_model_matches_the_control_stages_linearization(runner, tmp_path, reference_run):
    """Section 3.3.5's check: the Ide model (the control stage's speed loop) simulated here,
    RK4 at 100 Hz, around 1300 rpm / 3000 rpm / rated torque (up-shift arrangement), with a
    multisine of 0.5 % of F_σ on F_σ and a little output noise."""
    from cvtsize.spec import load_spec
    from cvtsize.stages.control import speed_loop

    spec = load_spec(SPEC).spec
    kin, geo = reference_run.stage("kinematics").result, reference_run.stage("geometry").result
    loop, _, _ = speed_loop(spec, kin, geo.solved)
    tau = reference_run.stage("control").result.torque_secondary
    w_e, w_g = 1300 * RPM, 3000 * RPM
    F0 = float(loop.steady_force(w_g, w_e, 0.0, tau, "up"))
    M1, M2, M3, M4, M5 = (float(m) for m in loop.jacobian(w_g, w_e, 0.0, F0, tau, "up"))
    amp = 0.005 * F0
    _, desc_path, desc, _ = excite(runner, tmp_path, "--fs", "100", "--f0", str(100 / 1024),
                                    "--band", "0.09", "3.2", "--offset", "0", "--amplitude",
                                    str(amp), "--range", str(-amp), str(amp), "--seed", "11")
    k, ph, c = np.array(desc["lines"]), np.array(desc["phases_rad"][0][0]), desc["inputs"][0]["scale"]
    w0 = 2 * np.pi * desc["f0_hz"]
    dF = lambda t: c * np.sum(np.sin(w0 * k * t + ph))                           # noqa: E731
    # Ide up-shifting is affine in F_σ (ṙ = ω_p σ (F_σ − κ F_κ), κ from the held side):
    # g(ω_g, F) = a(ω_g) + b(ω_g) F, tabulated from the model's own g on a fine ω_g grid
    from scipy.interpolate import CubicSpline

    wg = np.linspace(0.97 * w_g, 1.03 * w_g, 1201)
    a = loop.g(wg, w_e, 0.0, 0.0, tau, "up")
    b = loop.g(wg, w_e, 0.0, 1.0, tau, "up") - a
    rng = np.random.default_rng(0)
    probe_w, probe_F = wg[rng.integers(0, wg.size, 5)], F0 * (1 + 0.01 * rng.standard_normal(5))
    assert np.allclose(loop.g(probe_w, w_e, 0.0, probe_F, tau, "up"),
                       np.interp(probe_w, wg, a) + np.interp(probe_w, wg, b) * probe_F, rtol=1e-9)
    A, B = CubicSpline(wg, a), CubicSpline(wg, b)
    g = lambda t, x: float(A(x) + B(x) * (F0 + dF(t)))                          # noqa: E731
    h, n = 0.01, 2 * desc["samples_per_period"]
    x, ys = w_g, []
    for i in range(n):
        t = i * h
        ys.append(x)
        k1 = g(t, x)
        k2 = g(t + h / 2, x + h / 2 * k1)
        k3 = g(t + h / 2, x + h / 2 * k2)
        k4 = g(t + h, x + h * k3)
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    t = np.arange(n) * h
    u = np.array([dF(ti) for ti in t])
    y = np.array(ys) + 1e-3 * np.random.default_rng(5).standard_normal(n)
    data = write_data(tmp_path / "ide.csv", t, {"F_sigma": u, "w_g": y})
    res, _ = _identify(runner, data, "--excitation", str(desc_path), "--input", "F_sigma",
                       "--output", "w_g")
    s = 2j * np.pi * np.array(res["frequency_hz"])
    lin = M4 / (s - M1)
    pair = res["pairs"][0]
    assert len(lin) == 32
    assert np.mean(np.abs(_G(pair) - lin) <= 3 * _sigma(pair, "sigma_noise_db")) >= 0.95
    assert np.median(np.abs(_G(pair) / lin - 1)) < 0.02


def test_an_identified_valve_gives_the_parametric_valves_c_h_interval(runner, tmp_path,
                                                                      variant, reference_run):
    """The reference valve (1e5 N, a 5 Hz lag, 2 ms delay) simulated here in its periodic
    steady state plus noise, identified, written with -o and designed on."""
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "2000", "--f0", "0.5", "--band",
                                    "0.5", "400", "--offset", "0.5", "--amplitude", "0.3")
    N = desc["samples_per_period"]
    f = np.fft.rfftfreq(N, 1 / 2000)
    G = 1e5 / (1 + 1j * f / 5) * np.exp(-2j * np.pi * f * 2e-3)
    u = d["u"]
    one = np.fft.irfft(np.fft.rfft(u[:N]) * G, n=N)
    y = np.tile(one, len(u) // N) + 1.0 * np.random.default_rng(9).standard_normal(len(u))
    data = write_data(tmp_path / "valve-data.csv", d["time_s"], {"u": u, "force": y})
    frf = tmp_path / "valve.csv"
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input", "u",
                            "--output", "force", "-o", str(frf)])
    assert r.exit_code == 0, r.output
    spec = variant("""  valve:                       # G_h: valve command [-] → clamping force [N]
    - name: nominal            # ASSUMPTION: 100 dB static gain (fig. 2.14's low-frequency
                               # level), a 5 Hz lag and a 2 ms delay; the text copy gives no
                               # curve between (README "Control": fig. 2.14's −600° at
                               # 100 Hz, read as a 15 ms delay, leaves no gain feasible)
      gain: 1e5 N
      poles: [5 Hz]
      delay: 2 ms""",
                   f"""  valve:
    - name: measured
      frf_file: {frf}""")
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    measured = run(load_spec(spec)).stage("control").result.inner.intervals
    parametric = reference_run.stage("control").result.inner.intervals
    assert len(measured) == len(parametric) == 1
    for a, b in zip(measured[0], parametric[0]):
        assert abs(20 * math.log10(a / b)) < 1.0, (measured, parametric)


def test_the_slip_criterion_on_known_phases():
    from cvtsize.ident import slip

    f = np.arange(1, 33) * 0.1
    for delta, verdict in ((2.0, "micro-slip"), (-3.9, "micro-slip"), (4.5, "macro-slip")):
        G = np.exp(1j * np.radians(90 + delta)) * np.ones(32)
        v = slip.criterion(f, G)
        assert v.e_theta == pytest.approx(5 * abs(delta)) and v.verdict == verdict
    # a phase written −260° is 100°: 10° from θ_ref at each of the 5 lines
    G = np.exp(1j * np.radians(-260)) * np.ones(32)
    assert slip.criterion(f, G).e_theta == pytest.approx(50)
    assert slip.criterion(f, G, theta_ref=100).e_theta == pytest.approx(0, abs=1e-9)
    with pytest.raises(ValueError):
        slip.criterion(f[:30], G[:30])


def test_the_slip_verdict_through_the_cli(runner, tmp_path):
    _, desc_path, desc, d = excite(runner, tmp_path, "--fs", "100", "--f0", str(100 / 1024),
                                    "--band", "0.09", "3.2", "--offset", "0.5", "--amplitude",
                                    "0.2")
    N = desc["samples_per_period"]
    for delta, code in ((1.0, 0), (8.0, 1)):
        gain = 0.3 * np.exp(1j * np.radians(90 + delta))
        one = np.fft.irfft(np.fft.rfft(d["u"][:N] - 0.5) * gain, n=N)
        y = np.tile(one, 2)
        data = write_data(tmp_path / f"s{code}.csv", d["time_s"], {"u": d["u"], "r": y})
        res, ex = _identify(runner, data, "--excitation", str(desc_path), "--input", "u",
                            "--output", "r", "--slip")
        assert ex == code
        assert res["slip"]["e_theta_deg"] == pytest.approx(5 * delta, abs=0.05)
        assert res["slip"]["verdict"] == ("macro-slip" if code else "micro-slip")


@pytest.mark.parametrize("inputs, orthogonal, kind, realizations", [
    (("a",), True, "full", 1), (("a", "b"), True, "full", 1), (("a", "b"), False, "full", 1),
    (("a",), True, "odd-random", 1), (("a", "b"), True, "odd-random", 1),
    (("a", "b"), True, "full", 2), (("a", "b"), False, "odd", 2)])
def test_the_vectorized_lpm_equals_a_line_by_line_reference(inputs, orthogonal, kind,
                                                            realizations):
    import lpm_reference
    from cvtsize.ident import lpm, multisine as ms

    x = ms.design(ms.Design(1000, 2, (2, 300), kind=kind, inputs=inputs, orthogonal=orthogonal,
                            realizations=realizations, offset=0, amplitude=1, limits=(-1, 1),
                            seed=2))
    N, recs = x.design.samples_per_period, []
    for seg in x.segments:
        u = x.signals[seg["start_sample"]:seg["start_sample"] + 2 * N].T
        u2 = u if len(inputs) == 2 else np.vstack([u, np.zeros_like(u)])
        y = np.stack(_mimo_data(u2[0], u2[1])) + np.stack([np.sin(np.arange(2 * N) / 7)] * 2)
        y = y + 0.3 * y ** 3                       # distortions for the detection lines
        recs.append((seg["realization"], seg["experiment"], u, y, 2))
    mine = lpm.fast_lpm(recs, lpm.Lines(N, x.lines, x.detection, 2.0))
    G, vt, vn = lpm_reference.fast_lpm(recs, N, x.lines, x.detection)
    assert np.allclose(mine.G, G, rtol=1e-9, atol=1e-12)
    assert np.allclose(mine.var_noise, vn, rtol=1e-7, atol=1e-18)
    separable = realizations > 1 or kind == "odd-random"
    assert (vt is not None) == separable == (mine.var_total is not None)
    if separable:
        assert np.allclose(mine.var_total, vt, rtol=1e-7, atol=1e-18)


def test_the_excitation_is_what_it_says(runner, tmp_path):
    _, _, desc, d = excite(runner, tmp_path, "--fs", "1000", "--f0", "1", "--band", "3", "150",
                            "--kind", "odd-random", "--group", "4", "--input", "p", "--input", "s",
                            "--periods", "2", "--realizations", "2", "--offset", "0.4",
                            "--amplitude", "0.25", "--seed", "8")
    N, k = desc["samples_per_period"], np.array(desc["lines"])
    det = np.array(desc["detection_lines"])
    assert np.all(k % 2 == 1) and k.min() >= 3 and k.max() <= 150
    odd_det = det[det % 2 == 1]
    assert len(odd_det) == (len(k) + len(odd_det)) // 4     # one per full group of 4 odd lines
    for name in ("p", "s"):
        x = d[name]
        assert np.max(np.abs(x - 0.4)) == pytest.approx(0.25, rel=1e-9)
        assert 0.0 <= x.min() and x.max() <= 1.0
    spectra = {}
    for seg in desc["segments"]:
        a = seg["start_sample"]
        for name in ("p", "s"):
            one, two = d[name][a:a + N], d[name][a + N:a + 2 * N]
            assert np.allclose(one, two)                    # whole periods
            X = np.abs(np.fft.rfft(one - 0.4))
            assert np.all(X[k] > 1e-6 * X.max())
            rest = np.setdiff1d(np.arange(1, N // 2), k)
            assert np.max(X[rest]) < 1e-9 * X.max()
            spectra[(seg["realization"], seg["experiment"], name)] = np.fft.rfft(one - 0.4)[k]
    for i, name in enumerate(("p", "s")):     # the crest factor reported is the signal's
        x = d[name] - 0.4
        assert desc["inputs"][i]["crest_factor"] == pytest.approx(
            np.max(np.abs(x)) / np.sqrt(np.mean(x ** 2)), rel=1e-9)
    # orthogonal: per realization and line, the 2 × 2 input matrix over the experiments is
    # the DFT matrix times the lines' own amplitudes: well conditioned everywhere
    for m in (0, 1):
        Um = np.array([[spectra[(m, e, n)] for e in (0, 1)] for n in ("p", "s")])   # (2, 2, L)
        cond = np.linalg.cond(np.moveaxis(Um, 2, 0))
        assert np.max(cond) < 2
    same = runner.invoke(app, ["excite", "-o", str(tmp_path / "again.csv"), "--fs", "1000",
                               "--f0", "1", "--band", "3", "150", "--kind", "odd-random",
                               "--input", "p", "--input", "s", "--realizations", "2",
                               "--offset", "0.4", "--amplitude", "0.25", "--seed", "8"])
    assert same.exit_code == 0
    assert (tmp_path / "again.csv").read_bytes() == (tmp_path / "exc.csv").read_bytes()


@pytest.mark.parametrize("args, option", [
    (["--band", "1", "600"], "--band"),
    (["--f0", "0.3"], "--f0"),
    (["--offset", "0.9", "--amplitude", "0.2"], "--amplitude"),
    (["--kind", "even"], "--kind"),
])
def test_impossible_excitations_are_usage_errors(runner, tmp_path, args, option):
    r = runner.invoke(app, ["excite", "-o", str(tmp_path / "x.csv"), *args])
    assert r.exit_code == 2
    assert f"cvtsize excite: {option}:" in r.stderr and "Traceback" not in r.output
    assert not (tmp_path / "x.csv").exists()


BAD_DATA = {
    "missing_column": ("time_s,u\n" + "".join(f"{i / 1000},0\n" for i in range(8)), 1, "header"),
    "decreasing": ("time_s,u,y\n0,0,0\n0.001,0,0\n0.002,0,0\n0.0015,0,0\n0.004,0,0\n", 5, "time_s"),
    "non_uniform": ("time_s,u,y\n0,0,0\n0.001,0,0\n0.002,0,0\n0.0035,0,0\n0.004,0,0\n", 5, "time_s"),
    "nan": ("time_s,u,y\n0,0,0\n0.001,0,0\n0.002,nan,0\n0.003,0,0\n0.004,0,0\n", 4, "u"),
    "not_numbers": ("time_s,u,y\n# rig log\n0,0,0\n0.001,0,x\n0.002,0,0\n0.003,0,0\n", 4, "row"),
    "short_row": ("time_s,u,y\n0,0,0\n0.001,0\n0.002,0,0\n0.003,0,0\n0.004,0,0\n", 3, "row"),
}


@pytest.mark.parametrize("kind", sorted(BAD_DATA))
def test_bad_data_files_are_errors_at_file_and_line(runner, tmp_path, kind):
    text, line, path = BAD_DATA[kind]
    f = tmp_path / "bad.csv"
    f.write_text(text)
    r = runner.invoke(app, ["identify", str(f), "--input", "u", "--output", "y", "--period",
                            "0.002", "-o", str(tmp_path / "frf.csv")])
    assert r.exit_code == 2, r.output
    m = ERROR_LINE.match(r.stderr.strip().splitlines()[0])
    assert m and m["file"].endswith("bad.csv") and int(m["line"]) == line and m["path"] == path, \
        r.stderr
    assert not (tmp_path / "frf.csv").exists()


def test_data_shorter_than_its_description_promises(runner, tmp_path, siso):
    _, desc_path, desc, d = siso
    n = int(1.5 * desc["samples_per_period"])
    data = write_data(tmp_path / "short.csv", d["time_s"][:n], {"u": d["u"][:n], "y": d["u"][:n]})
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input", "u",
                            "--output", "y"])
    assert r.exit_code == 2
    m = ERROR_LINE.match(r.stderr.strip())
    assert m and m["file"].endswith("short.csv") and int(m["line"]) == n + 1
    assert "1.5 of the 2 periods" in m["msg"]


def test_a_rate_other_than_the_descriptions_and_a_broken_description(runner, tmp_path, siso):
    _, desc_path, desc, d = siso
    data = write_data(tmp_path / "slow.csv", d["time_s"] * 2, {"u": d["u"], "y": d["u"]})
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(desc_path), "--input", "u",
                            "--output", "y"])
    assert r.exit_code == 2 and "slow.csv:3: time_s:" in r.stderr and "1000 Hz" in r.stderr
    broken = tmp_path / "broken.json"
    broken.write_text('{\n  "format": "cvtsize-excitation",\n  "lines": [1, 2,\n}\n')
    r = runner.invoke(app, ["identify", str(data), "--excitation", str(broken), "--input", "u",
                            "--output", "y"])
    assert r.exit_code == 2 and r.stderr.startswith(f"{broken}:4: <document>: not JSON")


def test_an_frf_file_with_a_negative_sigma_is_a_spec_error(tmp_path):
    from cvtsize.spec import SpecErrors
    from cvtsize.spec.frf import read_frf

    f = tmp_path / "v.csv"
    f.write_text("frequency_hz,magnitude_db,phase_deg,sigma_noise,sigma_nl,sigma_total\n"
                 "1,100,-1,0.1,0,0.1\n2,100,-2,0.1,-0.5,0.1\n")
    with pytest.raises(SpecErrors) as e:
        read_frf(f)
    assert str(e.value.errors[0]).startswith(f"{f}:3: sigma:")
    f.write_text("frequency_hz,magnitude_db,phase_deg,sigma_noise,sigma_nl,sigma_total\n"
                 "1,100,-1,0.1,0,0.1\n2,100,-2,0.1,0.5,0.1\n")
    w, h = read_frf(f)
    assert np.allclose(w, 2 * np.pi * np.array([1, 2])) and np.allclose(np.abs(h), 1e5)
