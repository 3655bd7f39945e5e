"""Control stage (issue 4): linearization, loop analysis with exact delays, gain sets.

Published values and independent routes: eq. 2.19's M1 … M5 against a numerical
derivative of the same nonlinear g (eq. 2.17); sensitivity and margins of a first-order
loop with delay against their closed forms; a first-order Padé approximation against
the exact delay; table 2.1's σ_Ide sign change (r ≈ 0.474).
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import RPM, SPEC, brentq, partials
from cvtsize.cli import app
from cvtsize.physics import control as ctl


@pytest.fixture(scope="module")
def loop_and_kin():
    from cvtsize.spec import load_spec
    from cvtsize.stages import control, kinematics

    loaded = load_spec(SPEC)
    kin = kinematics.run(loaded).result
    from cvtsize.stages import geometry
    geo_res = geometry.run(loaded, geometry.Needs(kin)).result
    loop, geo, model = control.speed_loop(loaded.spec, kin, geo_res.solved)
    return loop, kin, loaded


def _control(run):
    return run.stage("control").result


# --- linearization -----------------------------------------------------------------------
POINTS = [(900, 100, "up"), (1300, -600, "up"), (1700, 10, "up"), (550, 600, "down"),
          (1300, 600, "down"), (1700, -100, "down"),
          # the floored arrangements (the σ side held at s_f,req F_min, the other controlled)
          (550, 100, "down, floored"), (1300, -10, "down, floored"), (900, 600, "up, floored")]


@pytest.mark.parametrize("we_rpm,ae_rpm,arr", POINTS)
def test_linearization_equals_the_numerical_derivative(loop_and_kin, we_rpm, ae_rpm, arr):
    """M1 … M5 (eq. 2.19, closed form) vs central differences of g (eq. 2.17) with
    Richardson extrapolation: relative error ≤ 1e-6."""
    loop, kin, loaded = loop_and_kin
    w_g, tau = 3000 * RPM, 116.5
    x0 = [w_g, we_rpm * RPM, ae_rpm * RPM, None, tau]
    x0[3] = float(loop.steady_force(w_g, x0[1], x0[2], tau, arr))
    assert np.isfinite(x0[3])
    assert abs(float(loop.g(*x0, arr))) < 1e-9 * abs(x0[2] * w_g / x0[1])   # steady: ω̇_g = 0
    M = [float(m) for m in loop.jacobian(*x0, arr)]

    for k, num in enumerate(partials(lambda x: float(loop.g(*x, arr)), x0)):
        assert M[k] == pytest.approx(num, rel=1e-6, abs=1e-12 * max(abs(num), 1)), (k, M[k], num)


def test_m3_is_the_speed_ratio(loop_and_kin):
    """A.32: M3 = ω_g/ω_e (both arrangements)."""
    loop, *_ = loop_and_kin
    for arr in ("up", "down"):
        F = loop.steady_force(3000 * RPM, 1300 * RPM, 10 * RPM, 116.5, arr)
        M3 = loop.jacobian(3000 * RPM, 1300 * RPM, 10 * RPM, F, 116.5, arr)[2]
        assert float(M3) == pytest.approx(3000 / 1300)


def test_up_shift_steady_force_is_a25(loop_and_kin):
    """A.25 at ω̇_e = 0: F_σ = κ F_κ (no shift); the down-shift holds F_κ = κ F_σ."""
    loop, *_ = loop_and_kin
    args = (3000 * RPM, 1300 * RPM, 0.0, 116.5)
    F_up = float(loop.steady_force(*args, "up"))
    p = loop.state(3000 * RPM, 1300 * RPM, F_up, 116.5, "up")
    assert F_up == pytest.approx(float(p.kappa * p.F_held), rel=1e-12)
    F_dn = float(loop.steady_force(*args, "down"))
    q = loop.state(3000 * RPM, 1300 * RPM, F_dn, 116.5, "down")
    assert float(q.F_held) == pytest.approx(float(q.kappa) * F_dn, rel=1e-9)


# --- loop analysis against closed forms --------------------------------------------------
def _first_order(K, T, tau=1.0):
    w = ctl.frequency_grid(1e-3, 1e3, T)
    return w, (K * ctl.delay(w, T) / (1j * w * tau + 1))[None, :]


def test_sensitivity_and_margins_of_a_first_order_loop_with_delay():
    """L = K e^{−sT}/(τs + 1): |S| = 1/|1 + L|; ω_u T + atan(ω_u τ) = π gives the
    ultimate gain K_u = √(1 + (ω_u τ)²); crossover ω_c = √(K² − 1)/τ,
    PM = π − atan(ω_c τ) − ω_c T; GM = K_u/K."""
    K, T, tau = 3.0, 0.1, 1.0
    w, L = _first_order(K, T, tau)
    S = 1 / (1 + L[0])
    closed = 1 / np.abs(1 + K * np.exp(-1j * w * T) / (1 + 1j * w * tau))
    assert np.allclose(np.abs(S), closed, rtol=1e-12)
    wu = brentq(lambda x: x * T + math.atan(x * tau) - math.pi, 1e-3, 1e3)
    Ku = math.sqrt(1 + (wu * tau) ** 2)
    wc = math.sqrt(K ** 2 - 1) / tau
    pm = math.pi - math.atan(wc * tau) - wc * T
    gm, pm_num, wc_num = ctl.margins(L, w)
    assert gm[0] == pytest.approx(Ku / K, rel=1e-4)
    assert pm_num[0] == pytest.approx(pm, abs=2e-4)
    assert wc_num[0] == pytest.approx(wc, rel=1e-4)
    stable = ctl.stable_gain_set(L / K, w, 0)[0]
    assert stable.shape == (1, 2) and stable[0, 0] == 0
    assert stable[0, 1] == pytest.approx(Ku, rel=1e-4)
    assert ctl.unstable_poles(L, w, 0)[0] == 0
    assert ctl.unstable_poles(L * (Ku / K) * 1.01, w, 0)[0] == 2   # a complex pair crosses


def test_pade_trap_is_reported_unstable():
    """e^{−sT}/(s + 1) with T = 1 s: a first-order Padé (1 − sT/2)/(1 + sT/2) predicts
    stability up to K = 1 + 2/T = 3; the exact delay's limit is K_u ≈ 2.26.  At K = 2.6
    the Padé loop is stable and the real one is not — the tool must say unstable."""
    T, K = 1.0, 2.6
    pade_poly = np.polyadd(np.polymul([1, 1], [T / 2, 1]), K * np.array([-T / 2, 1]))
    assert np.all(np.roots(pade_poly).real < 0)                  # Padé: stable
    w, L = _first_order(K, T)
    assert ctl.unstable_poles(L, w, 0)[0] > 0                    # exact: unstable
    wu = brentq(lambda x: x * T + math.atan(x) - math.pi, 1e-3, 1e3)
    assert math.sqrt(1 + wu ** 2) < K < 1 + 2 / T


def test_unstable_open_loop_needs_enough_gain():
    """L = K e^{−sT}/(s − a), a > 0: P = 1; stable for a < K < K_u with
    ω_u T = atan(ω_u/a)... exactly: phase −ωT − (π − atan(ω/a)) = −π."""
    a, T = 1.0, 0.1
    w = ctl.frequency_grid(1e-3, 1e3, T)
    L0 = (ctl.delay(w, T) / (1j * w - a))[None, :]
    s = ctl.stable_gain_set(L0, w, 1)[0]
    wu = brentq(lambda x: x * T - math.atan(x / a), 1e-2, 1e3)
    Ku = math.sqrt(wu ** 2 + a ** 2)
    assert s.shape == (1, 2)
    assert s[0, 0] == pytest.approx(a, rel=1e-4) and s[0, 1] == pytest.approx(Ku, rel=1e-3)
    assert ctl.unstable_poles(0.5 * L0, w, 1)[0] == 1            # too little gain: the pole stays


def test_pi_controller_with_an_integrator_at_the_origin():
    """(1 + 1/s)/(s + 1) · K: stable for every K > 0 (no delay); with a delay the upper
    limit is where the phase reaches −180°."""
    w = ctl.frequency_grid(1e-4, 1e3, 0.1)
    L0 = ((1 + 1 / (1j * w)) / (1j * w + 1))[None, :]
    assert ctl.stable_gain_set(L0, w, 0, origin=[1])[0].tolist() == [[0.0, math.inf]]
    L1 = L0 * ctl.delay(w, 0.1)
    # (1 + 1/s)/(s + 1) = 1/s: the loop is K e^{−0.1 s}/s, stable for K < π/(2·0.1)
    assert ctl.stable_gain_set(L1, w, 0, origin=[1])[0][0, 1] == pytest.approx(math.pi / 0.2, rel=1e-3)


def test_bound_forbidden_set_matches_direct_evaluation():
    """|S| ≤ b as a gain set from the quadratic in K, checked against |1/(1 + K L0)|."""
    w, L = _first_order(1.0, 0.05)
    band = w <= 1.0
    ivs, _ = ctl.bound_forbidden(L[:, band], 1 / 10 ** (-20 / 20))
    forbidden = ctl.merge(ivs)
    assert forbidden.shape == (1, 2)
    k_min = forbidden[0, 1]
    for K, ok in ((k_min * 1.001, True), (k_min * 0.999, False)):
        worst = np.max(20 * np.log10(np.abs(1 / (1 + K * L[0, band]))))
        assert (worst <= -20) == ok


# --- the stage on the reference spec ----------------------------------------------------
def test_sigma_table_is_flagged(reference_run):
    """Table 2.1's first segment 7.8e-7 r − 3.7e-7 ≤ 0 below r = 3.7/7.8 = 0.474, inside
    0.41 … 1.86: a warning naming the range and the excluded points."""
    c = next(c for c in reference_run.checks if c.id == "control.sigma_valid")
    assert c.severity == "warning" and not c.passed
    res = _control(reference_run)
    assert res.sigma_zero_ratios and res.sigma_zero_ratios[0] == pytest.approx(3.7 / 7.8, abs=1e-3)
    excluded = [p for p in res.points if "σ_Ide" in p.excluded]
    assert excluded and all(p.ratio < 3.7 / 7.8 for p in excluded)
    assert {round(p.engine_speed / RPM) for p in excluded} == {2500}
    assert "2500 rpm" in c.message and "0.474" in c.message


def test_open_loop_instability_is_flagged_where_m1_is_positive(reference_run):
    res = _control(reference_run)
    for p in res.points:
        if p.valid:
            assert p.open_loop_unstable == (p.m1 > 0)
            if p.open_loop_unstable:
                assert p.stable is not None   # designed with the pole counted


def test_reference_design_meets_every_bound_with_units(runner):
    r = runner.invoke(app, ["check", str(SPEC), "-f", "json"])
    doc = json.loads(r.stdout)
    checks = {c["id"]: c for c in doc["checks"]}
    for cid in ("control.inner.design", "control.outer.design", "control.inner.stable",
                "control.outer.stable", "control.outer.speed_sensitivity",
                "control.outer.disturbance_sensitivity", "control.inner.sensitivity"):
        assert checks[cid]["passed"], checks[cid]
    ctl_res = doc["results"]["control"]
    assert ctl_res["inner"]["gain_unit"] == "1/N" and ctl_res["outer"]["gain_unit"] == "N/(rad/s)"
    assert ctl_res["frequency_count"] >= 1000
    text = runner.invoke(app, ["check", str(SPEC), "-v"]).stdout
    assert "N/(rad/s)" in text and "1/N" in text and "Speed loop per operating point" in text


def test_feasible_interval_endpoints_judged_independently(reference_run):
    """The design's interval ends, judged by an independent route (tests/independent.py:
    python-control, the exact delay on its own grid, a 12th-order Padé for the closed-loop
    poles): 1 % inside every requirement holds at every point, 1 % outside one fails."""
    import independent as ind

    res = _control(reference_run)
    inner, outer = res.inner, res.outer
    assert inner.feasible and outer.feasible
    (lo, hi), = [iv for iv in inner.intervals if iv[0] <= inner.gain <= iv[1]]
    (vlo, vhi), = [iv for iv in outer.intervals if iv[0] <= outer.gain <= iv[1]]
    Th, Tv = inner.integral_time, outer.integral_time
    for K, ok in ((lo * 1.01, True), (lo * 0.99, False), (hi * 0.99, True), (hi * 1.01, False)):
        assert ind.inner_verdict(K, Th) == ok, (K, lo, hi)
    plants = [(p.m1, p.m2, p.m3, p.m4) for p in res.points if p.valid]
    for K, ok in ((vlo * 1.01, True), (vlo * 0.99, False), (vhi * 0.99, True), (vhi * 1.01, False)):
        assert ind.outer_verdict(K, Tv, plants, inner.gain, Th) == ok, (K, vlo, vhi)


def test_down_shifting_meets_the_bounds_better_than_up_shifting(reference_run):
    """Section 2.4.3: down-shifting obeys the criteria better.  Here, at the same gains, the
    down-shift points' worst |S_v| lies below the up-shift points' on average.  (Many
    down-shift points are excluded: A.1's down-shift arrangement puts the secondary below
    F_min — the clamping stage's finding — and the tool does not design on slip.)"""
    res = _control(reference_run)
    up = [p.speed_sensitivity for p in res.points if p.valid and p.direction == "up"]
    down = [p.speed_sensitivity for p in res.points if p.valid and p.direction == "down"]
    assert up and down
    assert np.mean(down) < np.mean(up)


def test_hz_reading_of_the_inner_bound_is_infeasible_with_the_reason(runner, variant):
    """Read as 10 Hz (62.8 rad/s), |S_h| < −30 dB needs a loop gain the 2 ms delay cannot
    carry: no PI gain is feasible, and the check says by how many dB and where."""
    spec = variant("inner_sensitivity: {max: -30 dB, below: 10 rad/s}",
                   "inner_sensitivity: {max: -30 dB, below: 10 Hz}")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    c = next(c for c in doc["checks"] if c["id"] == "control.inner.design")
    assert not c["passed"] and "short by" in c["message"] and "Hz" in c["message"]
    assert c["value"] < 0   # the shortfall in dB


def test_proportional_control_is_infeasible_for_the_reference(runner, variant):
    """The reference spec uses PI because no proportional gain meets the bounds: P in the
    pressure loop, and (with the PI pressure loop) P in the speed loop, are infeasible."""
    for old, loop in (("    structure: PI              # no P gain", "inner"),
                      ("  outer:\n    structure: PI", "outer")):
        spec = variant(old, old.replace("PI", "P "), name=f"p-{loop}.yaml")
        doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
        c = next(c for c in doc["checks"] if c["id"] == f"control.{loop}.design")
        assert not c["passed"] and "no P gain is feasible" in c["message"], c
        assert "short by" in c["message"]


def test_thesis_gains_fall_short_and_say_where(runner):
    from conftest import ROOT

    spec = ROOT / "specs" / "cs-pto-thesis-gains.yaml"
    r = runner.invoke(app, ["check", str(spec), "-f", "json"])
    assert r.exit_code == 0          # its findings are waived, each with the reason
    doc = json.loads(r.stdout)
    failed = [c for c in doc["checks"] if not c["passed"] and c["severity"] == "error"]
    assert failed and all(c["id"].startswith("control.") and c["status"] == "waived"
                          for c in failed)
    bare = runner.invoke(app, ["check", str(spec), "-f", "json", "--ignore", "no.such_check"])
    assert bare.exit_code == 0
    assert all(c["waiver"]["reason"] for c in failed)
    assert any("rpm" in c["message"] for c in failed)   # names operating points
    res = doc["results"]["control"]
    assert res["inner"]["mode"] == "check" and res["outer"]["mode"] == "check"


def test_measured_frf_gives_the_same_design_as_its_model(runner, variant, tmp_path):
    """Independent route for G_h: the parametric valve's response written as FRF data
    (frequency, dB, degrees) must give the same feasible gains."""
    w = np.geomspace(2 * np.pi * 1e-6, 2 * np.pi * 2e4, 40000)
    h = ctl.rational(w, 1e5, (), (2 * np.pi * 5,)) * ctl.delay(w, 2e-3)
    csv = tmp_path / "valve.csv"
    rows = ["frequency_hz,magnitude_db,phase_deg"]
    rows += [f"{f:.12g},{m:.12g},{p:.12g}" for f, m, p in
             zip(w / (2 * np.pi), 20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h))))]
    csv.write_text("\n".join(rows) + "\n")
    spec = variant("      gain: 1e5 N\n", "      frf_file: valve.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles [5 Hz]\n",
                   "      delay: 2 ms\n", "      # delay 2 ms\n")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    ref = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    a, b = doc["results"]["control"]["inner"], ref["results"]["control"]["inner"]
    assert a["feasible"] and b["feasible"]
    assert a["intervals"][0][0] == pytest.approx(b["intervals"][0][0], rel=2e-3)
    assert a["intervals"][0][1] == pytest.approx(b["intervals"][0][1], rel=2e-3)
    csv.write_text("frequency_hz,magnitude_db,phase_deg\n1,100,0\n0.5,90,-10\n")
    bad = runner.invoke(app, ["check", str(spec)])
    assert bad.exit_code == 2 and f"{csv}:3: frequency: must be positive and increasing" in bad.stderr


def test_integrating_valve_with_pi_is_refused(runner, variant):
    spec = variant("      gain: 1e5 N\n", "      integrator_gain: 6e5 N/s\n")
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2 and "control.inner.structure" in r.stderr and "double pole" in r.stderr


@pytest.mark.parametrize("old,new,path,fragment", [
    ("    c_n: [-3.7e-7, -0.83e-7, -14e-7, -0.76e-7, -20e-7]",
     "    c_n: [-3.7e-7, -0.83e-7, -14e-7, -0.76e-7]", "control.sigma_ide.c_m", "5 c_m and 5 c_n"),
    ("    breaks: [0.67, 0.88, 1.02, 1.39]", "    breaks: [0.67, 1.02, 0.88, 1.39]",
     "control.sigma_ide.breaks", "strictly increasing"),
    ("      gain: 1e5 N\n", "      gain: 1e5 N\n      integrator_gain: 6e5 N/s\n",
     "control.valve[0]", "give exactly one of"),
    ("      delay: 2 ms\n", "      delay: 2 rpm\n", "control.valve[0].delay", "needs [time]"),
    ("max: -30 dB, below: 10 rad/s", "max: -30 %, below: 10 rad/s",
     "control.bounds.inner_sensitivity.max", "in dB"),
])
def test_bad_control_input_exits_2_with_file_line_path(runner, variant, old, new, path, fragment):
    from conftest import ERROR_LINE

    spec = variant(old, new)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2, r.output
    hits = [m.groupdict() for m in map(ERROR_LINE.match, r.stderr.splitlines()) if m]
    hit = [h for h in hits if h["path"] == path]
    assert hit and fragment in hit[0]["msg"], hits
    text = spec.read_text().splitlines()
    line = next(i for i, ln in enumerate(text, 1) if new.split("\n")[0].strip() in ln)
    item = max(i for i, ln in enumerate(text[:line], 1) if ln.lstrip().startswith("- "))
    # at the changed line, or (an error about a whole list entry) at that entry's first line
    assert abs(int(hit[0]["line"]) - line) <= 1 or int(hit[0]["line"]) == item


def test_missing_frf_file_is_a_spec_error(runner, variant):
    spec = variant("      gain: 1e5 N\n", "      frf_file: missing.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles [5 Hz]\n", "      delay: 2 ms\n",
                   "      # delay\n")
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2 and "control.valve[0].frf_file: file not found" in r.stderr
