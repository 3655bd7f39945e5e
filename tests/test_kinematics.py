"""Kinematics against the thesis's published numbers (eq. 2.1, fig. 2.8, section 2.3)."""
import pytest

from conftest import RPM
from cvtsize.physics import kinematics as kin


def _band(run, name):
    return next(b for b in run.stage("kinematics").result.bands if b.band == name)


def test_auto_rule_gives_the_thesis_belt_ratios(reference_run):
    """r_bi = 2.4 and r_bf = 1.22 (section 2.3.2) under the stated 'auto' rule."""
    k = reference_run.stage("kinematics").result
    assert (k.initial_belt_source, k.final_belt_source) == ("auto", "auto")
    assert k.initial_belt_ratio == pytest.approx(2.4, abs=1e-12)
    assert k.final_belt_ratio == pytest.approx(1.22, abs=1e-12)


@pytest.mark.parametrize("band,primary_rpm,ratio", [
    ("idle", 1320, 1.86), ("cruise", 2880, 0.85), ("nominal", 4560, None), ("overspeed", 6000, 0.41),
])
def test_speed_map_of_fig_2_8(reference_run, band, primary_rpm, ratio):
    b = _band(reference_run, band)
    assert b.primary_speed / RPM == pytest.approx(primary_rpm, abs=0.5)
    if ratio is not None:  # the figure prints two decimals
        assert b.ratio_needed == pytest.approx(ratio, abs=0.005)
    assert b.load_speed / RPM == pytest.approx(3000, rel=1e-9)


def test_required_coverage_is_4_5(reference_run):
    k = reference_run.stage("kinematics").result
    assert k.coverage_required == pytest.approx(2500 / 550)
    assert round(k.coverage_required, 1) == 4.5          # section 2.3.1
    assert k.ratio_max_needed / k.ratio_min_needed == pytest.approx(k.coverage_required)


def test_unserved_peak_leaves_tolerance(reference_run):
    """At the 3000 rpm short-term peak the variator sits at UD: generator ≈ 3600 rpm."""
    b = _band(reference_run, "peak")
    k = reference_run.stage("kinematics").result
    assert not b.served
    assert b.ratio == pytest.approx(k.ud)
    assert b.load_speed == pytest.approx(k.ud * 2.4 * 1.22 * 3000 * RPM)


def test_rule_functions_round_down_and_respect_limits():
    r_bi = kin.auto_initial_ratio(6000 * RPM, 2500 * RPM, 0.01)
    assert r_bi == 2.4 and r_bi * 2500 <= 6000
    assert kin.auto_initial_ratio(6000 * RPM, 2510 * RPM, 0.01) == pytest.approx(2.39)
    r_bf = kin.auto_final_ratio(3000 * RPM, 2500 * RPM, 2.4, 0.40976, 0.0, 0.01)
    assert r_bf == pytest.approx(1.22)
    assert 3000 / (2.4 * r_bf * 2500) >= 0.40976          # over-speed needs ≥ UD
    assert kin.auto_final_ratio(3000 * RPM, 2500 * RPM, 2.4, 0.40976, 0.05, 0.01) == pytest.approx(1.16)
