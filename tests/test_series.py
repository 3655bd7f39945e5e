"""Series CVT (issue 5): coupled geometry, four-pulley forces, servo pumps, shift models.

Invariants (belt lengths, the intermediate shaft's force balance, coverage = product),
the degenerate case (B locked at 1:1 → the single variator A), hand-computed shift-model
values (eq. 2.14, 4.14, 4.16/4.17, 4.20) and an independent derivative route.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import ROOT
from cvtsize.cli import app
from cvtsize.physics import geometry as geo
from cvtsize.physics import series as ser
from cvtsize.models.shift import cmm, ide, new, shafai
from cvtsize.models.kappa import KappaInputs
from cvtsize.models.kappa.fit import FitKappa

TRUCK = ROOT / "specs" / "scvt-truck.yaml"


@pytest.fixture(scope="module")
def truck_run():
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    return run(load_spec(TRUCK))


@pytest.fixture
def truck_variant(tmp_path):
    def make(*pairs, name="scvt.yaml"):
        text = TRUCK.read_text()
        for old, new in zip(pairs[::2], pairs[1::2]):
            assert old in text, old
            text = text.replace(old, new, 1)
        p = tmp_path / name
        p.write_text(text)
        return p
    return make


def _geometry():
    A = ser.Variator(0.17, float(geo.belt_length(0.17, 0.079, 0.040)), math.radians(11), 0.040, 0.079)
    B = ser.Variator(0.22, float(geo.belt_length(0.22, 0.091, 0.052)), math.radians(11), 0.052, 0.091)
    return A, B


def test_belt_lengths_conserved_and_coverage_is_the_product(truck_run):
    res = truck_run.stage("series").result
    A, B = _geometry()
    assert np.all(ser.belt_residual(A.a, A.L, res.radius_primary_a, res.radius_secondary_a) < 1e-9)
    assert np.all(ser.belt_residual(B.a, B.L, res.radius_primary_b, res.radius_secondary_b) < 1e-9)
    # coverage of the set = product of each variator's coverage at the coupled extremes
    cA = res.ratio_a[-1] / res.ratio_a[0]
    cB = res.ratio_b[-1] / res.ratio_b[0]
    assert res.coverage == pytest.approx(cA * cB, rel=1e-12)
    assert res.ratio == pytest.approx(res.ratio_a * res.ratio_b, rel=1e-12)
    # with matched sheave spans both variators reach their own full coverage
    assert res.coverage_a == pytest.approx(res.coverage_a_full, rel=1e-9)
    assert res.coverage_b == pytest.approx(res.coverage_b_full, rel=1e-9)
    # every radius stays inside its limits over the coupled travel
    for R, lo, hi in ((res.radius_primary_a, A.R_min, A.R_max), (res.radius_secondary_a, A.R_min, A.R_max),
                      (res.radius_primary_b, B.R_min, B.R_max), (res.radius_secondary_b, B.R_min, B.R_max)):
        assert np.all(R >= lo - 1e-12) and np.all(R <= hi + 1e-12)


def test_intermediate_shaft_force_balance_and_kappa_chain(truck_run):
    """F_sA = F_pB (not actuated), κ_A = F_pA/F_sA and κ_B = F_pB/F_sB at every point, κ from
    the CFT evaluated independently at each pulley pair's own Ψ_s; every s_f ≥ required."""
    from cvtsize.models.kappa.cft import CftKappa

    res = truck_run.stage("series").result
    A, B = _geometry()
    cft = CftKappa()
    for c in res.cases:
        assert np.array_equal(c.force_secondary_a, c.force_primary_b)
        assert c.force_primary_a == pytest.approx(c.kappa_a * c.kappa_b * c.force_secondary_b, rel=1e-12)
        for (a, R_p, R_s, r, F_p, F_s, F_min) in (
                (A.a, res.radius_primary_a, res.radius_secondary_a, res.ratio_a, c.force_primary_a,
                 c.force_secondary_a, c.force_min_a),
                (B.a, res.radius_primary_b, res.radius_secondary_b, res.ratio_b, c.force_primary_b,
                 c.force_secondary_b, c.force_min_b)):
            _, php, phs = geo.wrap_angles(a, R_p, R_s)
            k = cft.kappa(KappaInputs(r, php, phs, 0.09, math.radians(11)), F_min / F_s)
            assert F_p / F_s == pytest.approx(k, rel=1e-9)
        for s in (c.safety_primary_a, c.safety_secondary_a, c.safety_primary_b, c.safety_secondary_b):
            assert np.all(s >= 1.3 * (1 - 1e-9))
        # B carries more torque than A's input wherever A reduces speed (r_A < 1)
        lower = res.ratio_a < 1
        assert np.all(c.torque_intermediate[lower] > c.torque_primary_a)


def test_b_locked_at_one_to_one_reduces_to_variator_a():
    """Degenerate SCVT: B locked at 1:1 (κ_B = 1, no slip on B) — the set's ratio map,
    coverage and forces are those of variator A alone."""
    A, _ = _geometry()
    g = ser.SeriesGeometry(A, None)
    _, x_max, _, _ = g.x_range()
    at = g.at(np.linspace(0, x_max, 41))
    assert at["r"] == pytest.approx(at["r_A"], rel=0)
    ud, od = geo.ratio_limits(A.a, A.L, A.R_min, A.R_max)
    assert at["r"][0] == pytest.approx(ud, rel=1e-9) and at["r"][-1] == pytest.approx(od, rel=1e-9)
    # single-variator route: radii from the ratio by the pto geometry, not from x
    R_p, R_s = geo.radii_at_ratio(A.a, A.L, at["r_A"])
    assert at["R_pA"] == pytest.approx(R_p, rel=1e-9) and at["R_sA"] == pytest.approx(R_s, rel=1e-9)
    fit = FitKappa()
    tau = 500.0
    F_min = tau * math.cos(A.beta) / (2 * 0.09 * at["R_pA"])
    inp = KappaInputs(at["r_A"], at["r_A"], at["r_A"], 0.09, A.beta)
    from cvtsize.models.strategy import HeldForces, hold_ratio

    def locked(lo_p, lo_s):   # B locked at 1:1: κ_B = 1, nothing to hold
        F = np.maximum(lo_p, lo_s)
        return HeldForces(F, F, np.ones_like(F), lo_p > lo_s)
    ch = ser.clamp_chain(F_min, np.zeros_like(F_min),
                         lambda lo_p, lo_s: hold_ratio(fit, inp, F_min, lo_p, lo_s), locked, 1.3)
    # a single variator with both pulleys at s_f ≥ 1.3: F_s = 1.3 F_min (κ > 1), F_p = κ F_s
    F_s = 1.3 * F_min
    assert np.all(fit.kappa(inp, F_min / F_s) > 1)
    assert ch["F_sA"] == pytest.approx(F_s, rel=1e-9)
    assert ch["F_pA"] == pytest.approx(fit.kappa(inp, F_min / F_s) * F_s, rel=1e-9)
    assert ch["F_sB"] == pytest.approx(ch["F_sA"], rel=1e-12)   # 1:1, κ_B = 1


def test_ratio_derivative_matches_finite_difference():
    A, B = _geometry()
    g = ser.SeriesGeometry(A, B)
    _, x_max, _, _ = g.x_range()
    x = np.linspace(0.05, 0.95, 7) * x_max
    h = 1e-7
    fd = (g.at(x + h)["r"] - g.at(x - h)["r"]) / (2 * h)
    assert g.at(x)["dr"] == pytest.approx(fd, rel=1e-6)


def _shift_state(r=1.0, w_p=100.0, w_s=100.0, F_p=20000.0, F_s=10000.0, kappa=1.5,
                 dr_dxp=5.0):
    from cvtsize.models.shift import ShiftState

    return ShiftState(r, w_p, w_s, F_p, F_s, kappa, dr_dxp)


def test_shift_models_at_hand_computed_points():
    # eq. 2.14: 100 · 2e-7 · (20000 − 1.5 · 10000) = 0.1
    assert ide.kernel((2e-7,), _shift_state()) == pytest.approx(0.1)
    # eq. 4.14: ẋ_p = 5000 N / 1e5 N·s/m = 0.05 m/s; ṙ = 5 /m · 0.05 = 0.25
    assert shafai.kernel((1e5,), _shift_state()) == pytest.approx(0.25)
    # eq. 4.16/4.17: Δ = (1 + 0.02 (10 − 20)) 1e-3 = 8e-4; 100 · 8e-4 · 0.5 · ln(4/3)
    assert cmm.kernel((0.5,), _shift_state()) == pytest.approx(100 * 8e-4 * 0.5 * math.log(4 / 3))
    # eq. 4.20: ω_min = 100 (the primary), F_def = F_p;
    # 2e-7 · 1.2 · (50 + 100 + 1e-4 · 20000) · 5000
    assert new.kernel((2e-7, 50.0, 1e-4), _shift_state(r=1.2, w_s=120.0)) == pytest.approx(
        2e-7 * 1.2 * 152 * 5000)
    # the slower side is the secondary when r < 1: ω_min = ω_s = 80, F_def = F_s
    assert new.kernel((2e-7, 0.0, 1e-4), _shift_state(r=0.8, w_s=80.0)) == pytest.approx(
        2e-7 * 0.8 * (80 + 1.0) * 5000)


def test_ide_and_new_model_coincide_where_the_terms_reduce():
    """Eq. 4.20 with c_ω = c_p = 0 and r ≥ 1 (ω_min = ω_p) and σ_n = σ_Ide / r is eq. 2.14."""
    for r in (1.0, 1.4, 2.2):
        w_p = 150.0
        s = _shift_state(r=r, w_p=w_p, w_s=r * w_p, F_p=25000.0, F_s=12000.0, kappa=1.3)
        a = ide.kernel((3e-7,), s)
        b = new.kernel((3e-7 / r, 0.0, 0.0), s)
        assert b == pytest.approx(a, rel=1e-12)


def _thesis_rates(st, consts):
    """ṙ of A and B for each model at intermediate force F, from the thesis's formulas
    (eq. 2.14, 4.14, 4.16/4.17, 4.20), written out here: (rate_A(F), rate_B(F)) per model."""
    (sA, bA, cA, nA), (sB, bB, cB, nB) = consts
    d = lambda F_s: (1 + 0.02 * (F_s / 1e3 - 20)) * 1e-3   # noqa: E731  eq. 4.17 (F_s in kN)

    def new(r, w_p, w_s, sig, F_p, F_s, k):   # ω_min and F_def of the slower pulley, c_ω = 50
        slow_p = w_p <= w_s
        return sig * r * (50 + (w_p if slow_p else w_s)) * (F_p - k * F_s)
    A = dict(ide=lambda F: st["w_pA"] * sA * (st["F_pA"] - st["kA"] * F),
             shafai=lambda F: st["dxpA"] * (st["F_pA"] - st["kA"] * F) / bA,
             cmm=lambda F: st["w_pA"] * d(F) * cA * math.log(st["F_pA"] / (st["kA"] * F)),
             new=lambda F: new(st["rA"], st["w_pA"], st["w_sA"], nA, st["F_pA"], F, st["kA"]))
    B = dict(ide=lambda F: st["w_sA"] * sB * (F - st["kB"] * st["F_sB"]),
             shafai=lambda F: st["dxpB"] * (F - st["kB"] * st["F_sB"]) / bB,
             cmm=lambda F: st["w_sA"] * d(st["F_sB"]) * cB * math.log(F / (st["kB"] * st["F_sB"])),
             new=lambda F: new(st["rB"], st["w_sA"], st["w_sB"], nB, F, st["F_sB"], st["kB"]))
    return {m: (A[m], B[m]) for m in A}


def _state(res, case, g, w_e_rpm, ratio, offset):
    """One evaluation point from the stage's own arrays (forces interpolated along the travel)."""
    x_mm, r = np.array(res["travel_mm"]), np.array(res["ratio"])
    x0 = float(np.interp(ratio, r, x_mm)) * 1e-3
    p = g.at(np.array([x0]))
    f = {k: float(np.interp(x0 * 1e3, x_mm, np.array(case[k]))) for k in
         ("force_primary_a_kn", "force_secondary_a_kn", "force_secondary_b_kn", "kappa_a", "kappa_b")}
    rA, rB = float(p["r_A"][0]), float(p["r_B"][0])
    w_pA = w_e_rpm * math.pi / 30
    t = 2 * math.tan(math.radians(11))
    return dict(F_pA=f["force_primary_a_kn"] * 1e3 + offset, F_sA=f["force_secondary_a_kn"] * 1e3,
                F_sB=f["force_secondary_b_kn"] * 1e3, kA=f["kappa_a"], kB=f["kappa_b"], rA=rA,
                rB=rB, w_pA=w_pA, w_sA=w_pA * rA, w_sB=w_pA * rA * rB, drA=float(p["dr_A"][0]),
                drB=float(p["dr_B"][0]), dr=float(p["dr"][0]),
                dxpA=float(p["dr_A"][0]) / (t * float(p["dR_pA"][0])),
                dxpB=float(p["dr_B"][0]) / (t * float(p["dR_pB"][0])))


def _coupled(st, ra, rb):
    """The intermediate force where both variators move the shared sheaves equally (brentq)."""
    from scipy.optimize import brentq

    hi = 10 * max(st["F_pA"], st["F_sB"], st["F_sA"])
    F = brentq(lambda F: ra(F) / st["drA"] - rb(F) / st["drB"], 1e-6 * hi, hi, xtol=1e-12, rtol=1e-14)
    return st["dr"] * ra(F) / st["drA"]


def test_shift_models_recomputed_from_the_thesis_formulas(runner):
    """The series stage's four predictions at every evaluation point, recomputed independently:
    the thesis's rate formulas written out here, each omitted constant identified from Ide at
    calibrate_at (the model's rate = Ide's at Ide's intermediate force), the coupled rate by
    brentq; and the reported spread from those numbers."""
    doc = json.loads(runner.invoke(app, ["check", str(TRUCK), "-f", "json"]).stdout)
    res = doc["results"]["series"]
    case = res["cases"][0]                          # shift_models.load_case: full load
    A, B = _geometry()
    g = ser.SeriesGeometry(A, B)
    ones = ((3e-7, 1.0, 1.0, 1.0), (3e-7, 1.0, 1.0, 1.0))
    cal = _state(res, case, g, 1500, 1.0, 2000.0)
    rates = _thesis_rates(cal, ones)
    F_cal = None
    from scipy.optimize import brentq

    hi = 10 * max(cal["F_pA"], cal["F_sB"], cal["F_sA"])
    F_cal = brentq(lambda F: rates["ide"][0](F) / cal["drA"] - rates["ide"][1](F) / cal["drB"],
                   1e-6 * hi, hi, xtol=1e-12, rtol=1e-14)
    consts = []
    for side in (0, 1):
        ide = rates["ide"][side](F_cal)
        consts.append((3e-7, rates["shafai"][side](F_cal) / ide, ide / rates["cmm"][side](F_cal),
                       ide / rates["new"][side](F_cal)))
    got = {(m["name"], m["engine_speed_rpm"], m["ratio"]): m["ratio_rate"] for m in res["shift_models"]}
    spreads = []
    for w_rpm, ratio in ((800, 0.35), (1500, 1.0), (2200, 2.5)):
        st = _state(res, case, g, w_rpm, ratio, 2000.0)
        vals = []
        for name, (ra, rb) in _thesis_rates(st, consts).items():
            label = {"ide": "Ide", "shafai": "Shafai", "cmm": "CMM", "new": "new"}[name]
            v = _coupled(st, ra, rb)
            assert got[(label, w_rpm, ratio)] == pytest.approx(v, rel=1e-6), (name, w_rpm, ratio)
            vals.append(v)
        spreads.append((max(vals) - min(vals)) / abs(np.mean(vals)))
    assert res["shift_model_spread_pct"] == pytest.approx(100 * max(spreads), rel=1e-6)


def test_coupled_rate_moves_both_variators_at_the_same_axial_speed():
    dr_A, dr_B, dr = 4.0, 3.0, 2.5   # multiply coupling: both ratios rise with x
    ra = lambda F: 0.3 - 1e-5 * F     # noqa: E731  A's secondary force slows A
    rb = lambda F: -0.2 + 2e-5 * F    # noqa: E731
    rdot, F, xdot = ser.coupled_rate(ra, rb, (dr_A, dr_B, dr), (1.0, 1e5))
    assert ra(F) / dr_A == pytest.approx(rb(F) / dr_B, rel=1e-9)
    assert rdot == pytest.approx(dr * xdot)


def test_truck_check_passes_and_prints_the_layout(runner):
    r = runner.invoke(app, ["check", str(TRUCK), "-v"])
    assert r.exit_code == 0, r.output
    for s in ("Coupled ratio map", "Coverage of the set", "forces on all four pulleys", "critical",
              "Servo-pump actuation", "Shift models", "[kN]", "[bar]", "[1/s]"):
        assert s in r.stdout, s
    doc = json.loads(runner.invoke(app, ["check", str(TRUCK), "-f", "json"]).stdout)
    assert [k for k in doc["results"]] == ["plausibility", "series"]
    s = doc["results"]["series"]
    assert s["coverage"] >= 11.6 and len(s["shift_models"]) == 12
    from conftest import md_table

    md = runner.invoke(app, ["check", str(TRUCK), "-f", "markdown"]).stdout
    rows = md_table(md, "Shift models")
    assert len(rows) == len(s["shift_models"])
    for row, m in zip(rows, s["shift_models"]):
        assert row["model"] == m["name"] and float(row["ṙ [1/s]"]) == pytest.approx(m["ratio_rate"], rel=1e-3)
    pumps = {row["quantity"]: row["value"] for row in md_table(md, "Servo-pump actuation")}
    assert float(pumps["servo power while shifting (worst point)"]) == pytest.approx(s["servo_power_max"], abs=0.5)


def test_coverage_requirement_above_the_set_exits_1(runner, truck_variant):
    spec = truck_variant("  required_coverage: 11.6", "  required_coverage: 14")
    r = runner.invoke(app, ["check", str(spec), "-f", "json"])
    assert r.exit_code == 1
    failed = [c["id"] for c in json.loads(r.stdout)["checks"] if not c["passed"]]
    assert failed == ["series.coverage"]


@pytest.mark.parametrize("old,new,path,fragment", [
    ("layout: scvt", "layout: pto", "variators", "is not used by layout 'pto'"),
    ("layout: scvt", "layout: pto", "load", "layout 'pto' needs a 'load' section"),
    ("    shaft: engine", "    shaft: secondary", "load_cases[1].shaft", "acts on the 'engine'"),
    ("  coupling: multiply", "  coupling: sideways", "variators.coupling", "'multiply' or 'divide'"),
])
def test_bad_scvt_input_exits_2(runner, truck_variant, old, new, path, fragment):
    spec = truck_variant(old, new)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2
    assert any(f": {path}: " in ln and fragment in ln for ln in r.stderr.splitlines()), r.stderr


def test_a_pto_spec_read_as_scvt_names_the_layout(runner, tmp_path):
    """The layout's own name in its messages (scvt's layout key has no default to show)."""
    from conftest import REFERENCE

    spec = tmp_path / "as-scvt.yaml"
    spec.write_text(REFERENCE.read_text().replace("layout: pto", "layout: scvt", 1))
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2
    lines = r.stderr.splitlines()
    assert any(": variators: layout 'scvt' needs a 'variators' section" in ln for ln in lines)
    assert any(": hydraulics: 'hydraulics' is not used by layout 'scvt'" in ln for ln in lines)


def test_pto_spec_is_unchanged_by_the_layout(reference_run):
    """specs/cs-pto.yaml still runs the pto stages only, with its design results."""
    assert [s.name for s in reference_run.stages] == ["plausibility", "kinematics", "geometry",
                                                      "clamping", "control", "hydraulics"]
    kin = reference_run.stage("kinematics").result
    assert kin.initial_belt_ratio == 2.4 and kin.final_belt_ratio == 1.22


def test_constant_speed_load_variant(runner, truck_variant):
    """The SCVT serving a constant-speed load (as the CS-PTO): the coverage it needs is the
    engine band over-speed/idle (eq. 2.1), the rated torque is the load power at idle."""
    old = TRUCK.read_text()
    start, end = old.index("driveline:"), old.index("load_cases:")
    spec = truck_variant(old[start:end], "load:\n  kind: generator\n  speed: 3000 rpm\n"
                                         "  tolerance: 5 %\n  power: 60 kW\n\n")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    cov = next(c for c in doc["checks"] if c["id"] == "series.coverage")
    assert cov["limit"] == pytest.approx(2500 / 600) and cov["passed"]
    case = doc["results"]["series"]["cases"][0]
    assert case["torque_primary_a"] == pytest.approx(60e3 / (600 * 2 * math.pi / 60))
    both = truck_variant("  required_coverage: 11.6\n",
                         "  required_coverage: 11.6\nload: {speed: 3000 rpm, tolerance: 5 %, power: 60 kW}\n",
                         name="both.yaml")
    r = runner.invoke(app, ["check", str(both)])
    assert r.exit_code == 2 and "exactly one application" in r.stderr


def test_truck_json_is_byte_identical(runner):
    from shared_runs import fresh

    with fresh():     # two runs, not a run and its copy
        a = runner.invoke(app, ["check", str(TRUCK), "-f", "json"]).stdout
        b = runner.invoke(app, ["check", str(TRUCK), "-f", "json"]).stdout
    assert a == b and a
