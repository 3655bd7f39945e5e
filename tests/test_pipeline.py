"""The reference spec through the pipeline: invariants of the clamping stage."""
import numpy as np
import pytest

from cvtsize.physics import geometry as geo
from cvtsize.models.kappa import KappaInputs
from cvtsize.models.kappa.fit import FitKappa


def _case(run, name):
    return next(c for c in run.stage("clamping").result.cases if c.name == name)


def test_stages_are_ordered_and_each_has_checks(reference_run):
    assert [s.name for s in reference_run.stages] == ["plausibility", "kinematics", "geometry",
                                                      "clamping", "control", "hydraulics"]
    assert all(s.checks for s in reference_run.stages)
    for c in reference_run.checks:
        assert c.severity in ("error", "warning") and c.unit and c.message


def test_power_balance_and_secondary_torque_of_rated_load(reference_run):
    res = reference_run.stage("clamping").result
    rated = _case(reference_run, "rated")
    # 30 kW at the generator shaft, lossless final belt: τ_s ω_s = 30 kW
    assert np.allclose(rated.torque_secondary * res.secondary_speed, 30e3)
    assert np.allclose(rated.torque_primary * res.primary_speed,
                       rated.torque_secondary * res.secondary_speed)


def test_up_arrangement_follows_eq_2_27_and_the_kappa_map(reference_run):
    res = reference_run.stage("clamping").result
    peak = _case(reference_run, "start-up peak")
    up = peak.arrangements[0]
    assert up.name == "up"
    # secondary at F_κ,d: s_f,s = 1 + c_s τ_max / τ_s = 1 + 36/120 (eq. 2.27, A.17)
    assert np.allclose(up.safety_secondary, 1.3)
    assert np.allclose(up.psi_secondary * up.safety_secondary, 1.0)
    # primary at the equilibrium κ(r, Ψ_s) F_s (eq. 2.13, A.18), computed here independently
    k = FitKappa().kappa(KappaInputs(res.ratio, None, None, 0.09, np.radians(11)), 1 / 1.3)
    assert np.allclose(up.force_primary, k * up.force_secondary)


def test_thesis_strategy_leaves_the_down_shift_secondary_short(variant):
    """Without the speed-side floor the down-shift secondary gets F_κ/κ: s_f,s = s_κ/κ < 1.2."""
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    res = run(load_spec(variant("speed_side_floor: true", "speed_side_floor: false")))
    rated = _case(res, "rated")
    down = rated.arrangements[1]
    s_kappa = 1 + 0.3 * 120 / rated.torque_secondary
    assert np.allclose(down.safety_secondary * down.kappa, s_kappa)
    assert down.safety_min < 1.0
    failed = [c.id for c in res.failed()]
    assert "clamping.safety.rated.down" in failed


def test_geometry_grid_conserves_length(reference_run):
    g = reference_run.stage("geometry").result
    Lg = geo.belt_length(g.centre_distance, g.grid.radius_primary, g.grid.radius_secondary)
    assert np.max(np.abs(Lg - g.belt_length)) < 1e-12
    assert g.grid.ratio[0] == pytest.approx(g.ud) and g.grid.ratio[-1] == pytest.approx(g.od)


def test_kappa_range_warnings_name_the_points(reference_run):
    """The fit is used at Ψ_s ≈ 0.76 for 30 kW: outside 0.2 … 0.5 → a warning, not silence."""
    w = [c for c in reference_run.checks if c.id == "clamping.kappa_range.rated.up"][0]
    assert w.severity == "warning" and not w.passed
    assert "Ψ_s = 0.764" in w.message


def test_hydraulics_stage_runs_only_with_its_section(tmp_path):
    from conftest import SPEC
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    text = SPEC.read_text()
    p = tmp_path / "no-hydraulics.yaml"
    p.write_text(text[:text.index("\nhydraulics:")] + "\n")
    assert [s.name for s in run(load_spec(p)).stages] == ["plausibility", "kinematics", "geometry",
                                                          "clamping"]
