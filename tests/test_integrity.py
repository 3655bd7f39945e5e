"""Issue 10's findings, one regression test each, and a hand-calculated series-CVT point.

The hand calculation re-derives one position of the SCVT from the spec's numbers with its
own root finds (scipy's brentq on eq. 2.2 and on eq. 4.12/4.13), its own fixed point and
eq. 2.8–2.10 / C.1 — not from the tool's intermediate arrays.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ERROR_LINE, ROOT, RPM, SPEC, brentq
from cvtsize.cli import app

TRUCK = ROOT / "specs" / "scvt-truck.yaml"


def _json(runner, path, *args):
    r = runner.invoke(app, ["check", str(path), "-f", "json", *args])
    return r.exit_code, json.loads(r.stdout) if r.stdout.strip() else None


def _checks(doc):
    return {c["id"]: c for c in doc["checks"]}


# --- 1. the required factor is a margin on top of physics; physics that slips fails -------
def test_a_safety_factor_below_one_is_a_spec_error(runner, tmp_path):
    spec = tmp_path / "starter.yaml"
    assert runner.invoke(app, ["init", str(spec)]).exit_code == 0
    text = spec.read_text().replace("required_safety_factor: 1.2", "required_safety_factor: 0.5")
    spec.write_text(text)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2
    hit = [ERROR_LINE.match(ln).groupdict() for ln in r.stderr.splitlines() if ERROR_LINE.match(ln)]
    assert hit and hit[0]["path"] == "clamping.required_safety_factor"
    assert "at least 1" in hit[0]["msg"] and "slips" in hit[0]["msg"]
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "required_safety_factor" in ln)
    assert int(hit[0]["line"]) == line


def test_a_strategy_that_slips_is_a_failed_check(runner, variant):
    """A.1's down-shift arrangement without the floor: the secondary gets F_κ/κ, s_f < 1."""
    code, doc = _json(runner, variant("speed_side_floor: true", "speed_side_floor: false"))
    assert code == 1
    c = _checks(doc)["clamping.no_slip.rated.down"]
    assert not c["passed"] and c["value"] < 1 and c["limit"] == 1
    assert "slips" in c["message"]
    rated = doc["results"]["clamping"]["cases"][0]["arrangements"][1]
    # s_f,s = (1 + c_s τ_max/τ_s)/κ at every point (eq. 2.27 over the equilibrium, A.17)
    tau = doc["results"]["clamping"]["cases"][0]["torque_secondary"]
    expected = (1 + 0.3 * 120 / np.array(tau)) / np.array(rated["kappa"])
    assert np.allclose(rated["safety_secondary"], expected, rtol=1e-9)


# --- 2, 3. SCVT: no negative pressure, the forces follow; the spring from closed --------
def _cft_kappa(r_phi_p, phi_s, mu, beta, psi_s):
    """κ of eq. 4.12/4.13 at the secondary's Ψ, α by brentq (own route)."""
    c = math.cos(beta) / (2 * mu)

    def forces(alpha):
        q = math.exp(mu * alpha / math.sin(beta))
        fp = c + q / (q - 1) * (r_phi_p - alpha) / (2 * math.tan(beta))
        fs = c + 1 / (q - 1) * (phi_s - alpha) / (2 * math.tan(beta))
        return fp, fs
    alpha = brentq(lambda a: c / forces(a)[1] - psi_s, 1e-9, min(r_phi_p, phi_s))
    fp, fs = forces(alpha)
    return fp / fs


def _length(a, Rp, Rs):
    phi = math.asin((Rp - Rs) / a)
    return 2 * a * math.cos(phi) + (math.pi + 2 * phi) * Rp + (math.pi - 2 * phi) * Rs


def _partner(a, L, R):
    return brentq(lambda x: _length(a, R, x) - L, 1e-6, R + a * 0.999)


def _wraps(a, Rp, Rs):
    phi = math.asin((Rp - Rs) / a)
    return math.pi + 2 * phi, math.pi - 2 * phi


def test_scvt_point_by_hand(runner):
    """Full load at the OD end (x = x_max): radii, torques, F_min, the κ chain with B's
    secondary at zero pressure, F_pA = κ_A κ_B F_sB, both pressures, all four s_f."""
    code, doc = _json(runner, TRUCK)
    res, case = doc["results"]["series"], doc["results"]["series"]["cases"][0]
    beta, mu, s_req = math.radians(11), 0.09, 1.3
    t2 = 2 * math.tan(beta)
    # geometry: both belts from their radius limits; at x_max A's primary reaches radius_max
    LA, LB = _length(0.17, 0.079, 0.040), _length(0.22, 0.091, 0.052)
    R_pA = 0.079
    R_sA = _partner(0.17, LA, R_pA)
    x = (0.079 - R_sA) * t2
    R_pB = 0.052 + x / t2
    R_sB = _partner(0.22, LB, R_pB)
    rA, rB = R_pA / R_sA, R_pB / R_sB
    assert res["ratio"][-1] == pytest.approx(rA * rB, rel=1e-9)
    assert res["radius_secondary_b_mm"][-1] == pytest.approx(R_sB * 1e3, rel=1e-9)
    # the full-load corner: 700 N·m at 136 kW / 700 N·m = 194.3 rad/s (1855 rpm)
    w_e = 136e3 / 700
    tau_pA, tau_I = 700.0, 700.0 / rA
    Fmin_A = tau_pA * math.cos(beta) / (2 * mu * R_pA)
    Fmin_B = tau_I * math.cos(beta) / (2 * mu * R_pB)
    # B's secondary piston (C.1, no compensation) and its spring, measured from closed (91 mm)
    rho = 870.0
    cf_B = rho * math.pi * ((0.130 ** 4 - 0.035 ** 4) / 4 - 0.035 ** 2 * (0.130 ** 2 - 0.035 ** 2) / 2)
    cf_A = rho * math.pi * ((0.110 ** 4 - 0.030 ** 4) / 4 - 0.030 ** 2 * (0.110 ** 2 - 0.030 ** 2) / 2)
    w_pA, w_sB = w_e, w_e * rA * rB
    spring = 3000 + 60e3 * t2 * (0.091 - R_sB)
    F0_sB, F0_pA = cf_B * w_sB ** 2 + spring, cf_A * w_pA ** 2
    phA, psA = _wraps(0.17, R_pA, R_sA)
    phB, psB = _wraps(0.22, R_pB, R_sB)
    F_sB = s_req * max(Fmin_A, Fmin_B)
    for _ in range(200):   # own fixed point (the four pulleys and both zero-pressure floors)
        kB = _cft_kappa(phB, psB, mu, beta, Fmin_B / F_sB)
        kA = _cft_kappa(phA, psA, mu, beta, Fmin_A / (kB * F_sB))
        F_sB = max(s_req * Fmin_B, s_req * Fmin_B / kB, s_req * Fmin_A / kB,
                   s_req * Fmin_A / (kA * kB), F0_sB, F0_pA / (kA * kB))
    F_pA = kA * kB * F_sB
    assert F_sB == pytest.approx(F0_sB, rel=1e-9)      # B's secondary at zero pressure here
    assert case["binding"][-1] == "B secondary at zero pressure"
    assert case["force_secondary_b_kn"][-1] == pytest.approx(F_sB / 1e3, rel=1e-6)
    assert case["force_primary_a_kn"][-1] == pytest.approx(F_pA / 1e3, rel=1e-6)
    assert case["kappa_a"][-1] == pytest.approx(kA, rel=1e-6)
    assert case["kappa_b"][-1] == pytest.approx(kB, rel=1e-6)
    A_A, A_B = math.pi * (0.110 ** 2 - 0.030 ** 2), math.pi * (0.130 ** 2 - 0.035 ** 2)
    assert case["pressure_primary_a_bar"][-1] == pytest.approx((F_pA - F0_pA) / A_A / 1e5, rel=1e-6)
    assert case["pressure_secondary_b_bar"][-1] == pytest.approx(0.0, abs=1e-9)
    for key, F, Fmin in (("safety_primary_a", F_pA, Fmin_A), ("safety_secondary_a", kB * F_sB, Fmin_A),
                         ("safety_primary_b", kB * F_sB, Fmin_B), ("safety_secondary_b", F_sB, Fmin_B)):
        assert case[key][-1] == pytest.approx(F / Fmin, rel=1e-6), key
    # the issue's own figures: F_sB ≈ 79.6 kN, F_pA ≈ 230.6 kN ≈ 64.6 bar
    assert F_sB / 1e3 == pytest.approx(79.6, abs=0.05) and F_pA / 1e3 == pytest.approx(230.6, abs=0.1)


def test_scvt_pressures_are_never_negative_and_the_spring_starts_at_its_preload(runner):
    code, doc = _json(runner, TRUCK)
    res = doc["results"]["series"]
    for case in res["cases"]:
        assert min(case["pressure_secondary_b_bar"]) >= 0 and min(case["pressure_primary_a_bar"]) >= 0
    # B's secondary is closed (at radius_max) at the UD end: the spring holds its preload there
    assert res["radius_secondary_b_mm"][0] == pytest.approx(91.0, abs=1e-6)
    assert res["travel_secondary_b_mm"][0] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(res["travel_secondary_b_mm"]) > 0)   # opening towards OD


# --- 4. servo pumps over every case and position ---------------------------------------
def test_servo_pumps_are_sized_over_every_case_and_position(runner):
    code, doc = _json(runner, TRUCK)
    res = doc["results"]["series"]
    dp = np.array([np.abs(np.array(c["pressure_primary_a_bar"]) - c["pressure_secondary_b_bar"])
                   for c in res["cases"]])
    pb = np.array([c["pressure_secondary_b_bar"] for c in res["cases"]])
    assert res["shift_pump_pressure_bar"] == pytest.approx(list(dp.max(axis=0)), rel=1e-9)
    assert res["pressure_pump_pressure_bar"] == pytest.approx(list(pb.max(axis=0)), rel=1e-9)
    names = [c["name"] for c in res["cases"]]
    assert res["shift_pump_case"] == names[int(np.unravel_index(dp.argmax(), dp.shape)[0])]
    chk = _checks(doc)["series.pump_pressure.shift"]
    assert chk["value"] == pytest.approx(dp.max(), rel=1e-9) and res["shift_pump_case"] in chk["message"]


# --- 5, 6. the control strategy is the clamping stage's; the line pressure covers it -----
def test_a_fixed_line_pressure_below_a_commanded_shift_pressure_fails(runner, variant):
    code, doc = _json(runner, SPEC)
    pts = [p for p in doc["results"]["control"]["points"] if p["valid"]]
    worst = max(pts, key=lambda p: max(p["pressure_primary_bar"], p["pressure_secondary_bar"]))
    assert (worst["direction"], worst["engine_speed_rpm"], worst["engine_acceleration_rpm_s"]) == ("up", 550, -600)
    assert worst["pressure_primary_bar"] == pytest.approx(42.6, abs=0.05)       # F_σ ≈ 50 kN
    assert worst["force_primary_kn"] == pytest.approx(50.0, abs=0.05)
    assert _checks(doc)["hydraulics.shift_pressure.rated"]["passed"]       # regulated: ≤ 50 bar
    fixed = variant("    strategy: regulated        # line-pressure valve holds the highest need (section 2.3.2)\n    margin: 2 bar              # ASSUMPTION: regulation margin",
                    "    strategy: fixed\n    value: 40 bar")
    code, doc = _json(runner, fixed)
    c = _checks(doc)["hydraulics.shift_pressure.rated"]
    assert code == 1 and not c["passed"] and "550 rpm -600 rpm/s" in c["message"]
    assert c["value"] == pytest.approx(42.6, abs=0.05) and c["limit"] == pytest.approx(40)


def test_the_control_stage_designs_on_the_floored_strategy(runner, reference_run):
    """With the speed-side floor, A.1's down-shift points that would slip are designed on the
    floored arrangement: the secondary at s_f,req F_min, the primary speed-controlled."""
    ctl = reference_run.stage("control").result
    floored = [p for p in ctl.points if p.arrangement == "down, floored"]
    assert floored and all(p.valid for p in floored)
    for p in floored:
        assert p.safety_secondary == pytest.approx(1.2, rel=1e-9)     # held at the floor
        assert p.safety_primary > 1 and "speed_side_floor" in p.arrangement_reason
    off = runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout   # the same spec, JSON
    assert json.loads(off)["results"]["control"]["strategy"].endswith("the clamping stage sizes")


# --- 7, 9. undefined is null; margins both ways -----------------------------------------
def test_excluded_points_carry_no_placeholder_numbers(runner):
    code, doc = _json(runner, SPEC)
    pts = doc["results"]["control"]["points"]
    excluded = [p for p in pts if not p["valid"]]
    assert excluded
    for p in excluded:
        assert p["m1"] is None and p["m4"] is None
        if p["force_sigma_kn"] is None:
            assert p["kappa"] is None and p["psi_secondary"] is None, p
    kappas = [p["kappa"] for p in pts if p["kappa"] is not None]
    assert max(kappas) < 2.5     # no κ = 303 from a 1 N placeholder force


def test_gain_margins_up_and_down_are_separate(reference_run):
    ctl = reference_run.stage("control").result
    for p in (q for q in ctl.points if q.valid):
        assert p.gain_margin_upper > 0
        if p.open_loop_unstable:      # an unstable plant needs a least gain: a finite lower margin
            assert np.isfinite(p.gain_margin_lower) and p.gain_margin_lower > 0
    assert any(p.open_loop_unstable for p in ctl.points if p.valid)


# --- 8. a model used outside what it was fitted on --------------------------------------
def test_a_pushbelt_with_the_chain_fit_warns(runner, variant):
    code, doc = _json(runner, variant("  type: chain", "  type: pushbelt"))
    assert code == 0      # a model-validity finding, not a design failure
    c = _checks(doc)
    assert not c["clamping.kappa_provenance"]["passed"] and c["clamping.kappa_provenance"]["severity"] == "warning"
    assert "chain" in c["clamping.kappa_provenance"]["message"]
    assert "pushbelt" in c["control.model_provenance"]["message"]
    assert _json(runner, variant("  type: chain", "  type: pushbelt"), "--strict")[0] == 1
