"""Curated expectations (issue 22, item 6): the thesis's published numbers — and the README
statements built on them — each with its tolerance and its source.

Most are pinned by the tests of their discipline, next to the physics they check; ``PINNED``
says where, and ``test_every_published_number_is_pinned_where_this_says`` keeps each of those
references true (the named test exists and states the number, so deleting or editing it
fails here). The ones no other test pins are asserted below. The goldens (tests/
test_golden.py) are no substitute: they say that nothing moved, these say that it is right.
"""
from __future__ import annotations

import ast
import math

import pytest

from conftest import REFERENCE, ROOT, RPM

GAINS = ROOT / "specs" / "cs-pto-thesis-gains.yaml"

#: (quantity, published value and tolerance, source, test file::test that pins it, a token of
#: the published number that test's source states)
PINNED = [
    ("belt ratios r_bi, r_bf (the 'auto' rule)", "2.4 and 1.22, ±1e-12",
     "section 2.3.2; README 'Kinematics'", "test_kinematics.py::test_auto_rule_gives_the_thesis_belt_ratios", "1.22"),
    ("primary speed at idle, cruise, nominal, over-speed", "1320, 2880, 4560, 6000 rpm, ±0.5 rpm",
     "fig. 2.8", "test_kinematics.py::test_speed_map_of_fig_2_8", "4560"),
    ("ratio needed, idle … over-speed", "1.86 … 0.41, ±0.005 (two printed decimals)",
     "fig. 2.8", "test_kinematics.py::test_speed_map_of_fig_2_8", "0.41"),
    ("required coverage", "4.5 (to the printed decimal)", "section 2.3.1",
     "test_kinematics.py::test_required_coverage_is_4_5", "4.5"),
    ("axial sheave speed at 1200 rpm/s, cruise", "about 10 mm/s, ±5 %", "section 2.3.1, A.1",
     "test_hydraulics.py::test_thesis_design_point_1200_rpm_s_at_cruise", "10.0"),
    ("shift flow at that speed", "about 7 L/min, ±5 %", "section 2.3.2",
     "test_hydraulics.py::test_thesis_design_point_1200_rpm_s_at_cruise", "7.0"),
    ("the same, as the README states it", "9.9 mm/s and 6.9 L/min, ±0.05",
     "README 'Hydraulic actuation'", "test_readme.py::test_cruise_demand_and_baseline", "1200 rpm/s"),
    ("piston area that 7 L/min at 10 mm/s implies", "117 cm², ±1 %",
     "section 2.3.2; docs/models.md §10", "test_hydraulics.py::test_seven_litres_per_minute_at_ten_mm_per_s",
     "117e-4"),
    ("the constant-flow system it replaces", "10 L/min at 40 bar, η 0.98: 680 W ('close to 700 W'), ±0.1 W",
     "section 2.3.2", "test_hydraulics.py::test_baseline_power_close_to_700_W", "680.3"),
    ("κ of the fit over r_ω 0.5 … 2, Ψ_s 0.2 … 0.5", "1.17 … 1.58, ±0.01", "fig. 2.11, eq. A.18",
     "test_kappa_clamping.py::test_fit_range_matches_fig_2_11", "1.58"),
    ("σ_Ide ≤ 0 below", "r = 3.7/7.8 ≈ 0.474, ±1e-3", "table 2.1",
     "test_control.py::test_sigma_table_is_flagged", "0.474"),
    ("secondary radius map R_s(ω_g/ω_e)", "the A.13 cubic, ±1 %", "eq. A.13",
     "test_geometry.py::test_radii_close_to_the_thesis_secondary_map_A13", "8480.1e-5"),
    ("down-shifting meets the bounds better than up-shifting", "mean worst |S_v| lower",
     "section 2.4.3", "test_control.py::test_down_shifting_meets_the_bounds_better_than_up_shifting",
     "np.mean(down) < np.mean(up)"),
    ("generator speed held within ±5 % over a drive cycle", "0 s outside over the WHTC",
     "sections 2.1, 2.5.1; README 'Drive-cycle simulation'", "test_readme.py::test_the_reference_over_the_whtc",
     "time_outside == 0"),
    ("eq. 2.38's gains: stable, but |S_v|, |S_d| missed at every design point", "48 points, ±0.05 dB",
     "eq. 2.38; README 'Control'", "test_readme.py::test_the_thesis_gains", "(0.01, 117, 80)"),
    ("SCVT coverage for the 700 N·m, 136 kW truck", "≥ 11.6", "section 4.1",
     "test_series.py::test_truck_check_passes_and_prints_the_layout", "11.6"),
]


def _function_source(path, name):
    """The source of test ``name`` in ``path``, with its decorators (its parameters)."""
    text = path.read_text(encoding="utf-8")
    fn = next((n for n in ast.parse(text).body
               if isinstance(n, ast.FunctionDef) and n.name == name), None)
    if fn is None:
        return None
    start = min([d.lineno for d in fn.decorator_list] + [fn.lineno])
    return "\n".join(text.splitlines()[start - 1:fn.end_lineno])


@pytest.mark.parametrize("quantity, value, source, where, token", PINNED,
                         ids=[p[0] for p in PINNED])
def test_every_published_number_is_pinned_where_this_says(quantity, value, source, where, token):
    file, name = where.split("::")
    code = _function_source(ROOT / "tests" / file, name)
    assert code is not None, f"{quantity} ({source}): {where} no longer exists"
    assert token in code, f"{quantity} ({source}): {where} no longer states {token!r}"


# --- pinned nowhere else --------------------------------------------------------------------
@pytest.fixture(scope="module")
def reference():
    from cvtsize.spec import load_spec

    return load_spec(REFERENCE).spec


def test_the_reference_spec_takes_eq_2_27_and_table_2_1_as_published(reference):
    """Eq. 2.27: μ = 0.09, c_s = 0.3, τ_max = 120 N·m; table 2.1's five σ_Ide segments;
    eq. A.18's κ constants (fig. 2.11) — the inputs the README's results rest on."""
    from cvtsize.models.kappa.fit import FitKappa

    assert reference.variator.traction_coefficient == pytest.approx(0.09, abs=1e-12)
    assert (reference.clamping.c_s, reference.clamping.tau_max) == pytest.approx((0.3, 120.0))
    s = reference.control.sigma_ide
    assert s.breaks == pytest.approx([0.67, 0.88, 1.02, 1.39])
    assert s.c_m == pytest.approx([7.8e-7, 3.5e-7, 19e-7, 5.5e-7, 19e-7], rel=1e-9)
    assert s.c_n == pytest.approx([-3.7e-7, -0.83e-7, -14e-7, -0.76e-7, -20e-7], rel=1e-9)
    k = FitKappa()
    assert (k.c_k, k.c_i, k.c_l, k.c_j, k.c_h) == pytest.approx((0.45, 1.0, 0.38, 0.73, 1.2))


def test_the_reference_spec_takes_eq_2_18_and_2_33_to_2_34_as_published(reference):
    """The analysis grid of eq. 2.18 (ω_e ∈ {550, 900, 1300, 1700, 2500} rpm at ω_g = 3000 rpm)
    and the bounds' levels of eq. 2.33/2.34: −30, −26 and −16 dB (their frequencies are read
    in rad/s, an ASSUMPTION of the spec, README 'Control')."""
    ctl = reference.control
    assert [round(w / RPM) for w in ctl.grid.engine_speed] == [550, 900, 1300, 1700, 2500]
    assert reference.load.speed / RPM == pytest.approx(3000)
    b = ctl.bounds
    assert (b.inner_sensitivity.max, b.speed_sensitivity.max, b.disturbance_sensitivity.max) == \
        (-30.0, -26.0, -16.0)


def test_with_the_thesis_gains_the_loop_is_most_sensitive_near_1700_rpm():
    """Section 2.4.3 (figs. 2.19–2.20, eq. 2.38's gains): 'the system is most sensitive to
    disturbances at around an engine speed of 1700 rpm'. The worst |S_v| of the thesis-gains
    spec's design points, per grid speed, is at 1700 rpm, by more than 10 dB."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    pts = [p for p in run(load_spec(GAINS)).stage("control").result.points if p.valid]
    worst: dict = {}
    for p in pts:
        w = round(p.engine_speed / RPM)
        worst[w] = max(worst.get(w, -math.inf), p.speed_sensitivity)
    first, second = sorted(worst.items(), key=lambda kv: -kv[1])[:2]
    assert first[0] == 1700, worst
    assert first[1] - second[1] > 10, worst
