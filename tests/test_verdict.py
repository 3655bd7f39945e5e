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

from conftest import ERROR_LINE, ROOT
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
