"""Issue 19, the static stages' verdict: what a PASS must mean for the clamping and hydraulic
design.  Each case is pinned against values recomputed here from the equations (eq. 2.2, 2.5,
2.8–2.10, 2.27, A.17, A.18, A.5/A.6 with eq. 2.14, section 2.3.2) and the spec's numbers —
never from the tool's own flags or intermediate arrays.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ERROR_LINE, ROOT, RPM, brentq
from cvtsize.cli import app

TRUCK = ROOT / "specs" / "scvt-truck.yaml"


def _json(runner, path, *args):
    r = runner.invoke(app, ["check", str(path), "-f", "json", *args])
    return r.exit_code, (json.loads(r.stdout) if r.stdout.strip() else None), r


def _checks(doc):
    return {c["id"]: c for c in doc["checks"]}


def _errors(r):
    return [ERROR_LINE.match(ln).groupdict() for ln in r.stderr.splitlines() if ERROR_LINE.match(ln)]


def _line_of(path, fragment):
    return next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if fragment in ln)


# --- item 5: κ-fit constants that make κ ≤ 0 on the variator's range ------------------------
def _a18(r, psi, c_k=0.45, c_i=1.0, c_l=0.38, c_j=0.73, c_h=1.2):
    x = (r - 1) / (r + 1)
    return c_k * np.sign(x) * np.abs(x) ** c_i + c_l * psi ** c_j + c_h


# the reference variator: a belt derived from both radius limits is symmetric (eq. 2.2), so
# UD = R_min/R_max and OD = R_max/R_min
UD, OD = 27.7 / 67.6, 67.6 / 27.7


def test_a_fit_with_negative_kappa_is_a_spec_error_at_its_line(runner, variant):
    spec = variant("  kappa_model: fit             # eq. A.18\n",
                   "  kappa_model: fit             # eq. A.18\n  kappa_fit:\n    c_h: -1\n")
    code, _, r = _json(runner, spec)
    assert code == 2
    (e,) = _errors(r)
    assert e["path"] == "clamping.kappa_fit.c_h" and int(e["line"]) == _line_of(spec, "c_h: -1")
    # κ ≤ 0 everywhere: at Ψ_s = 1 and r = OD, the largest κ is 0.45·(OD−1)/(OD+1) + 0.38 − 1 < 0
    assert _a18(OD, 1.0, c_h=-1) < 0
    assert f"over r {UD:.3g} … {OD:.3g}, Ψ_s 0 … 1" in e["msg"]
    least = _a18(UD, 0.0, c_h=-1)                    # the corner: r = UD, Ψ_s → 0
    assert f"least κ = {least:.3g} at r = {UD:.3g}, Ψ_s = 0" in e["msg"]
    # the F_p = −13.6 kN at 0 bar is this κ times a positive F_s: no clamping at all
    assert "must be > 0" in e["msg"]


@pytest.mark.parametrize("c_h, ok", [(0.19, True), (0.18, False)])
def test_the_kappa_floor_is_the_closed_form_corner(runner, variant, c_h, ok):
    """min κ over UD … OD × Ψ_s 0 … 1 is c_k (UD−1)/(UD+1) + c_h (c_l > 0): 0.19 gives +0.0016,
    0.18 gives −0.0084 — one is a (bad, but physical) design, the other a spec error."""
    corner = 0.45 * (UD - 1) / (UD + 1) + c_h
    assert (corner > 0) == ok
    code, _, r = _json(runner, variant("  kappa_model: fit             # eq. A.18\n",
                                       f"  kappa_model: fit             # eq. A.18\n"
                                       f"  kappa_fit: {{c_h: {c_h}}}\n"))
    if ok:
        assert code in (0, 1), r.stderr
    else:
        assert code == 2 and _errors(r)[0]["path"] == "clamping.kappa_fit.c_h"
        assert f"least κ = {corner:.3g}" in r.stderr


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(c_k=st.floats(-3, 3), c_i=st.floats(0.3, 3), c_l=st.floats(-3, 3), c_j=st.floats(0.3, 3),
       c_h=st.floats(-2, 3), lo=st.floats(0.3, 0.95), hi=st.floats(1.05, 3.5))
def test_the_kappa_rule_refuses_exactly_the_non_positive_fits(c_k, c_i, c_l, c_j, c_h, lo, hi):
    """Each term of A.18's form is monotone in its variable, so κ's least value over the
    rectangle is at one of its four corners (an independent closed form)."""
    from cvtsize.models.kappa.fit import FitKappa, KappaFit

    c = dict(c_k=c_k, c_i=c_i, c_l=c_l, c_j=c_j, c_h=c_h)
    corners = min(_a18(r, p, **c) for r in (lo, hi) for p in (0.0, 1.0))
    found = FitKappa.check_use(KappaFit(**c), (lo, hi), "the variator")
    assert bool(found) == (corners <= 0), (corners, found)


def test_a_table_with_a_non_positive_kappa_is_a_spec_error(runner, variant):
    spec = variant("  kappa_model: fit             # eq. A.18\n",
                   "  kappa_model: table\n  kappa_table:\n    ratio: [0.4, 2.5]\n"
                   "    psi: [0.1, 1]\n    kappa: [[1.0, 1.2],\n            [-0.5, 1.5]]\n")
    code, _, r = _json(runner, spec)
    (e,) = _errors(r)
    assert code == 2 and e["path"] == "clamping.kappa_table.kappa[1][0]"
    assert int(e["line"]) == _line_of(spec, "[-0.5, 1.5]") and "cannot clamp" in e["msg"]


def test_the_series_cvt_judges_the_fit_on_each_variator(runner, tmp_path):
    """A (40 … 79 mm: UD = 40/79) and B (52 … 91 mm: UD = 52/91), each belt symmetric: with
    c_h = 0.135 the least κ is −0.0125 on A's range and +0.0123 on B's."""
    ud_a, ud_b = 40 / 79, 52 / 91
    least_a, least_b = (0.45 * (u - 1) / (u + 1) + 0.135 for u in (ud_a, ud_b))
    assert least_a < 0 < least_b
    spec = tmp_path / "t.yaml"
    spec.write_text(TRUCK.read_text().replace("  kappa_model: cft ", "  kappa_model: fit\n"
                                              "  kappa_fit: {c_h: 0.135} #"))
    code, _, r = _json(runner, spec)
    (e,) = _errors(r)
    assert code == 2 and e["path"] == "clamping.kappa_fit.c_h"
    assert "variator A's ratio range" in e["msg"] and f"least κ = {least_a:.3g}" in e["msg"]


# --- item 6: provenance compares the variator the fit was identified on --------------------
def test_the_rhvf_fit_on_the_gci_chain_is_a_provenance_warning(runner, tmp_path):
    spec = tmp_path / "t.yaml"
    spec.write_text(TRUCK.read_text().replace("  kappa_model: cft ", "  kappa_model: fit "))
    code, doc, _ = _json(runner, spec)
    c = _checks(doc)
    for tag, (rmin, rmax, a) in ((".a", (40, 79, 170)), (".b", (52, 91, 220))):   # the spec's
        w = c[f"series.kappa_provenance{tag}"]
        assert not w["passed"] and w["severity"] == "warning"
        m = w["message"]
        assert "PIV RHVF 143" in m and "'GCI chain'" in m
        assert f"running radii {rmin} … {rmax} mm (fitted on 27.7 … 67.6 mm)" in m
        assert f"centre distance {a} mm (fitted on 120 … 160 mm)" in m
    assert _json(runner, spec, "--strict")[0] == 1
    # the bundled SCVT uses the CFT (no fitted variator): no finding
    c = _checks(_json(runner, TRUCK)[1])
    assert c["series.kappa_provenance.a"]["passed"] and c["series.kappa_provenance.b"]["passed"]


def test_constants_declared_as_fitted_on_this_variator_pass(runner, tmp_path):
    spec = tmp_path / "t.yaml"
    spec.write_text(TRUCK.read_text().replace(
        "  kappa_model: cft ",
        "  kappa_fit:\n    fitted_on:\n      source: a GCI chain rig (hypothetical)\n"
        "      variator: GCI chain\n      variator_type: chain\n      radius: [40 mm, 91 mm]\n"
        "      centre_distance: [170 mm, 220 mm]\n  kappa_model: fit "))
    c = _checks(_json(runner, spec)[1])
    assert c["series.kappa_provenance.a"]["passed"] and c["series.kappa_provenance.b"]["passed"]


def test_the_reference_fit_is_on_its_own_variator(runner, variant):
    from conftest import SPEC

    c = _checks(_json(runner, SPEC)[1])["clamping.kappa_provenance"]
    assert c["passed"] and "type, name, radii, centre distance compared" in c["message"]
    moved = _checks(_json(runner, variant("  centre_distance: 140 mm", "  centre_distance: 170 mm",
                                          "  radius_max: 67.6 mm", "  radius_max: 80 mm"))[1])
    m = moved["clamping.kappa_provenance"]["message"]
    assert not moved["clamping.kappa_provenance"]["passed"]
    assert "running radii 27.7 … 80 mm" in m and "centre distance 170 mm" in m
    renamed = _checks(_json(runner, variant("  name: PIV RHVF 143", "  name: my chain"))[1])
    assert "not on 'my chain'" in renamed["clamping.kappa_provenance"]["message"]


def test_every_bundled_kappa_model_declares_what_it_was_fitted_on():
    from cvtsize.models.kappa import REGISTRY
    from cvtsize.models.kappa.fit import A18, FitKappa

    assert FitKappa.fitted_on is A18
    assert A18.variator == "PIV RHVF 143" and A18.variator_type == "chain"
    assert A18.ratio == (0.5, 2.0) and A18.psi == (0.2, 0.5)       # fig. 2.11's range
    assert A18.radius == (0.0277, 0.0676) and A18.centre_distance == (0.12, 0.16)   # A.13
    for cls in REGISTRY:
        src = cls.__dict__.get("fitted_on")
        assert src is not None, cls.name        # declared next to the model, with a source
        if not isinstance(src, property):
            assert src.source, cls.name


# --- items 1 and 2: the line against every pressure the design commands ------------------
BETA, MU, RHO = math.radians(11), 0.09, 870.0
A_PISTON = math.pi * (0.0642 ** 2 - 0.020 ** 2)                              # 117 cm²
C_F = RHO * math.pi * ((0.0642 ** 4 - 0.020 ** 4) / 4 - 0.020 ** 2 * (0.0642 ** 2 - 0.020 ** 2) / 2)
W_G, R_BI, R_BF = 3000 * RPM, 2.4, 1.22                                # the thesis's belts


def _length(a, Rp, Rs):
    phi = math.asin((Rp - Rs) / a)
    return 2 * a * math.cos(phi) + (math.pi + 2 * phi) * Rp + (math.pi - 2 * phi) * Rs


def _point(rpm, tau_s):
    """Eq. 2.1, 2.2 (brentq), 2.5, 2.27, C.1 and the spring at one engine speed."""
    a, L = 0.14, _length(0.14, 0.0676, 0.0277)
    w_e = rpm * RPM
    r = W_G / (R_BI * R_BF * w_e)
    R_s = brentq(lambda R: _length(a, r * R, R) - L, 0.01, 0.1)
    w_p, w_s = R_BI * w_e, W_G / R_BF
    F_min = tau_s * math.cos(BETA) / (2 * MU * R_s)
    F_k = math.cos(BETA) * (tau_s + 0.3 * 120) / (2 * MU * R_s)
    spring = 2000 + 50e3 * 2 * math.tan(BETA) * (0.0676 - R_s)
    return dict(r=r, R_s=R_s, w_p=w_p, w_s=w_s, F_min=F_min, F_k=F_k, w_e=w_e,
                F0_p=C_F * w_p ** 2, F0_s=C_F * w_s ** 2 + spring)


def _hold_up(rpm, tau_s):
    """Up-shift / hold arrangement: the secondary at F_κ (above its zero-pressure force), the
    primary at κ F_s (eq. A.18 at Ψ_s = F_min/F_κ, A.17); its pressure by eq. 2.8 [bar]."""
    p = _point(rpm, tau_s)
    assert p["F_k"] > p["F0_s"]
    F_p = float(_a18(p["r"], p["F_min"] / p["F_k"])) * p["F_k"]
    assert F_p > 1.2 * p["F_min"] and F_p > p["F0_p"]        # no floor binds the primary
    return (F_p - C_F * p["w_p"] ** 2) / A_PISTON / 1e5


def _shift_up(rpm, decel_rpm_s, tau_s):
    """Up-shifting with a decelerating engine (A.5 with Ide, eq. 2.14, table 2.1):
    ṙ = r ω̇/ω_e, F_s = F_κ, F_p = κ F_κ + ṙ/(ω_p σ) [bar]."""
    p = _point(rpm, tau_s)
    r = p["r"]
    sigma = 19e-7 * r - 20e-7 if r > 1.39 else None            # table 2.1, 1.39 … OD
    r_dot = r * decel_rpm_s * RPM / p["w_e"]
    F_p = float(_a18(r, p["F_min"] / p["F_k"])) * p["F_k"] + r_dot / (p["w_p"] * sigma)
    return (F_p - C_F * p["w_p"] ** 2) / A_PISTON / 1e5


TAU_RATED = 30e3 / (W_G / R_BF)        # 30 kW at the generator shaft, lossless final belt
TAU_PEAK = 120.0


def _no_control(variant, *pairs):
    from conftest import SPEC

    text = SPEC.read_text()
    base = SPEC.parent / "no-control.yaml"
    base.write_text(text[:text.index("\ncontrol:")] + "\n")
    return variant(*pairs, base=base)


REGULATED = ("    strategy: regulated        # line-pressure valve holds the highest need (section "
             "2.3.2)\n    margin: 2 bar              # ASSUMPTION: regulation margin")


def test_a_fixed_line_below_holding_fails_and_names_each_point(runner, variant):
    """The issue's case: no control, a fixed 10 bar line — it exited 0 claiming a saving."""
    spec = _no_control(variant, REGULATED, "    strategy: fixed\n    value: 10 bar")
    code, doc, _ = _json(runner, spec)
    c = _checks(doc)
    assert code == 1
    for case, tau, stated in (("rated", TAU_RATED, 34.4), ("start_up_peak", TAU_PEAK, 35.3)):
        need = _hold_up(550, tau)
        assert need == pytest.approx(stated, abs=0.05)                   # the figures
        chk = c[f"hydraulics.hold_pressure.{case}"]
        assert not chk["passed"] and chk["severity"] == "error" and chk["limit"] == 10
        assert chk["value"] == pytest.approx(need, rel=1e-6)
        assert "up-shift / hold arrangement at 550 rpm" in chk["message"]
        assert f"the primary needs {need:.1f} bar" in chk["message"]
        assert f"to ≥ {need:.1f} bar" in chk["message"]                 # what would pass
        assert chk["spec_path"] == "hydraulics.line_pressure.value"
    clutch = c["hydraulics.clutch_pressure"]
    assert not clutch["passed"] and clutch["value"] == 15 and clutch["limit"] == 10
    # no saving is claimed for a line that cannot serve the design
    h = doc["results"]["hydraulics"]
    assert h["line_served"] is False
    assert all(s is None for case in h["cases"] for s in case["saving"])
    # without a control section there is no shift model: said, as a warning
    w = c["hydraulics.shift_pressure"]
    assert w["severity"] == "warning" and not w["passed"] and "not evaluated" in w["message"]


@pytest.mark.parametrize("which", ["hold", "shift"])
def test_the_line_floor_is_strict_at_the_independent_need(runner, variant, which):
    """A fixed line just below / at the highest need (the start-up peak at 550 rpm: holding
    35.27 bar; up-shifting at −600 rpm/s, 43.44 bar) fails / passes — no tolerance."""
    need = _hold_up(550, TAU_PEAK) if which == "hold" else _shift_up(550, 600, TAU_PEAK)
    cid = f"hydraulics.{which}_pressure.start_up_peak"
    for value, ok in ((need - 0.005, False), (need + 0.005, True)):
        spec = variant(REGULATED, f"    strategy: fixed\n    value: {value:.3f} bar")
        c = _checks(_json(runner, spec)[1])[cid]
        assert c["passed"] == ok, (value, c["message"])
        assert c["value"] == pytest.approx(need, rel=1e-6)


@pytest.mark.parametrize("grid_change", [
    ("    engine_speed: [550 rpm, 900 rpm,", "    load_case: part load\n    engine_speed: [550 rpm, 900 rpm,"),
    ("    engine_speed: [550 rpm, 900 rpm,", "    engine_speed: [900 rpm,"),
])
def test_the_shift_envelope_does_not_follow_the_control_grid(runner, variant, grid_change):
    """Issue 19 item 2: a fixed 40 bar line; shifting at rated load at 550 rpm and −600 rpm/s
    needs 42.6 bar — found whatever the control grid's load case or speeds."""
    need = _shift_up(550, 600, TAU_RATED)
    assert need == pytest.approx(42.6, abs=0.05)
    spec = variant(REGULATED, "    strategy: fixed\n    value: 40 bar", *grid_change)
    code, doc, _ = _json(runner, spec)
    c = _checks(doc)["hydraulics.shift_pressure.rated"]
    assert code == 1 and not c["passed"] and c["limit"] == 40
    assert c["value"] == pytest.approx(need, rel=1e-6)
    assert "up-shifting at 550 rpm -600 rpm/s" in c["message"] and f"{need:.1f} bar" in c["message"]


def test_the_regulated_reference_line_covers_the_envelope(runner):
    from conftest import SPEC

    code, doc, _ = _json(runner, SPEC)
    c = _checks(doc)
    peak = _shift_up(550, 600, TAU_PEAK)
    assert c["hydraulics.shift_pressure.start_up_peak"]["value"] == pytest.approx(peak, rel=1e-6)
    assert c["hydraulics.shift_pressure.rated"]["value"] == pytest.approx(
        _shift_up(550, 600, TAU_RATED), rel=1e-6)
    line = c["hydraulics.line_pressure"]
    assert line["passed"] and line["value"] == pytest.approx(peak + 2, rel=1e-6) and line["limit"] == 50
    # the shift model's gain vanishes at r = 3.7/7.8 (table 2.1): not judged there, said so
    m = c["hydraulics.shift_model"]
    assert m["severity"] == "warning" and "0.5 … 2" in m["message"]
    r0 = 3.7 / 7.8
    assert f"≤ 0 at r = 0.41 … {0.464:.3g}" in m["message"] and 0.464 < r0 < 0.475


# --- the README's numbers for these checks -------------------------------------------------
def _claim(pattern):
    import re

    m = re.search(pattern, (ROOT / "README.md").read_text(), flags=re.S)
    assert m, f"README no longer says: {pattern}"
    return [float(g.replace("−", "-")) for g in m.groups()]


def test_readme_line_pressure_numbers():
    rated, peak, line, rating, hold_r, hold_p, clutch = _claim(
        r"worst is up-shifting at 550 rpm −600 rpm/s: ([\d.]+) bar on the primary at rated load\s+"
        r"\(([\d.]+) bar for the start-up peak\), a ([\d.]+) bar line within the (\d+) bar ratings; "
        r"a fixed\s+10 bar line fails holding at rated load \(([\d.]+) bar\), the start-up peak "
        r"\(([\d.]+) bar\) and the\s+clutch \((\d+) bar\)")
    assert rated == pytest.approx(_shift_up(550, 600, TAU_RATED), abs=0.05)
    assert peak == pytest.approx(_shift_up(550, 600, TAU_PEAK), abs=0.05)
    assert line == pytest.approx(_shift_up(550, 600, TAU_PEAK) + 2, abs=0.05) and rating == 50
    assert hold_r == pytest.approx(_hold_up(550, TAU_RATED), abs=0.05)
    assert hold_p == pytest.approx(_hold_up(550, TAU_PEAK), abs=0.05) and clutch == 15
    r0, rpm0, lo, hi = _claim(r"σ_Ide falls to zero at r = ([\d.]+), (\d+) rpm,.*?fig\. 2\.12's r "
                              r"([\d.]+) … ([\d.]+)")
    assert r0 == pytest.approx(3.7 / 7.8, abs=5e-4)
    assert rpm0 == pytest.approx(W_G / (R_BI * R_BF * r0) / RPM, abs=5)
    assert (lo, hi) == (0.5, 2.0)


def test_readme_kappa_numbers():
    least, r = _claim(r"`c_h: -1` gives κ = (−[\d.]+) at r = ([\d.]+), Ψ_s → 0")
    assert least == pytest.approx(float(_a18(UD, 0.0, c_h=-1)), abs=0.005)
    assert r == pytest.approx(UD, abs=0.005)
    r_a, R_a, a_a, lo, hi, a_lo, a_hi = _claim(
        r"GCI\s+chains \(radii (\d+) … (\d+) mm at (\d+) mm against the RHVF 143's ([\d.]+) … "
        r"([\d.]+) mm at (\d+) … (\d+) mm\)")
    assert (r_a, R_a, a_a) == (40, 79, 170)                          # specs/scvt-truck.yaml, A
    assert (lo, hi, a_lo, a_hi) == (27.7, 67.6, 120, 160)            # A.13, docs/models.md §10


# --- item 7, static part: floors are plain ≥ comparisons --------------------------------------
CS0 = ("  c_s: 0.3                     # eq. 2.27", "  c_s: 0",
       "  required_safety_factor: 1.2  # ASSUMPTION: not stated in the thesis",
       "  required_safety_factor: 1.0")


def test_zero_reserve_sits_at_the_slip_limit_and_says_so(runner, variant):
    """c_s = 0 makes F_κ (eq. 2.27) equal F_min (eq. 2.5): the clamped secondary sits at
    s_f = 1, Ψ = 1 — statics holds at the limit (Coulomb: Ψ ≤ 1), so the gate passes, and says
    it is the slip limit itself; a required factor of 1.0 is no margin: a plausibility
    warning (strict fails)."""
    p = _point(550, TAU_RATED)
    F_k0 = math.cos(BETA) * (TAU_RATED + 0 * 120) / (2 * MU * p["R_s"])
    assert F_k0 == pytest.approx(p["F_min"], rel=1e-15) and F_k0 > p["F0_s"]
    spec = variant(*CS0)
    code, doc, _ = _json(runner, spec)
    c = _checks(doc)
    assert code == 0
    chk = c["clamping.no_slip.rated.up"]
    assert chk["passed"] and chk["value"] == 1.0 and "at the slip limit itself" in chk["message"]
    sf = doc["results"]["clamping"]["cases"][0]["arrangements"][0]["safety_secondary"]
    assert f"at {sum(1 for x in sf if x == 1.0)} of {len(sf)} points" in chk["message"]
    w = c["plausibility.clamping.required_safety_factor"]
    assert w["severity"] == "warning" and "slip limit itself" in w["message"]
    assert _json(runner, spec, "--strict")[0] == 1


def test_no_hidden_slack_on_the_safety_floor(runner, variant):
    """One part in 10¹³ above the s_f = 1 the design reaches fails: the old (1 − 1e-12) slack
    passed it."""
    spec = variant(*CS0[:2], CS0[2], "  required_safety_factor: 1.0000000000001")
    code, doc, _ = _json(runner, spec)
    c = _checks(doc)["clamping.safety.rated.up"]
    assert code == 1 and not c["passed"] and c["value"] == 1.0


def test_the_pump_floor_is_exact_for_an_auto_pump_without_margin(runner, variant):
    """'auto' is the largest displacement the points need (section 2.3.2: Q = V_d n η_vol);
    with flow_margin 0 the weakest point gets exactly its flow — a pass without slack."""
    code, doc, _ = _json(runner, variant("  flow_margin: 0.1", "  flow_margin: 0"))
    c = _checks(doc)["hydraulics.pump_flow"]
    assert c["passed"] and c["value"] == pytest.approx(1.0, rel=1e-12)


def test_the_series_floor_states_its_rounding(runner):
    """The SCVT's four-pulley κ chain reaches s_f,req only to float rounding: the tolerance
    is in the message, not hidden."""
    c = _checks(_json(runner, TRUCK)[1])["series.safety.full_load"]
    assert c["passed"] and "to 1e-09 relative" in c["message"]
