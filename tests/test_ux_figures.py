"""Figures a reviewer reads in seconds (issue 24 item 13).  Each figure is drawn by its
presenter and read back from what matplotlib drew — lines, bands, markers, labels — against
the physics computed here from the spec's own numbers (eq. 2.1, eq. 2.8–2.10 and C.1), never
against the presenter's arithmetic."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import RPM, SPEC, drawn as _drawn


@pytest.fixture(scope="module")
def spec_values():
    import yaml

    return yaml.safe_load(SPEC.read_text())


def _q(text, unit_si):
    """'64.2 mm' → SI using the unit's factor."""
    from cvtsize.units import parse_quantity

    return parse_quantity(text, unit_si)


# --- speed map: the true 1/ω_e curve and the ±5 % band --------------------------------------
def test_13_the_ratio_needed_follows_1_over_engine_speed_densely(reference_run, spec_values):
    res = reference_run.stage("kinematics").result
    fig = _drawn(res, "kinematics-speed-map")
    ax = fig.axes[0]
    need = next(ln for ln in ax.get_lines() if ln.get_label().startswith("ratio needed"))
    x, y = (np.asarray(v, float) for v in need.get_data())
    assert len(x) >= 200                                  # not six points joined by straight lines
    # eq. 2.1: ω_g = ω_e r_bi r r_bf → r = ω_g/(r_bi r_bf ω_e), the same constant for every x
    k = to_rpm(spec_values["load"]["speed"]) / (res.initial_belt_ratio * res.final_belt_ratio)
    assert np.allclose(y * x, k, rtol=1e-9)
    idle, over = (to_rpm(spec_values["engine"]["speeds"][b]) for b in ("idle", "misuse"))
    assert x.min() == pytest.approx(idle) and x.max() == pytest.approx(over)
    tol = float(spec_values["load"]["tolerance"].split()[0]) / 100       # "5 %"
    band = next(c for c in ax.collections if "±5 %" in c.get_label())
    verts = band.get_paths()[0].vertices
    inside = verts[(verts[:, 0] > x.min()) & (verts[:, 0] < x.max())]
    ratio = inside[:, 1] * inside[:, 0] / k                # the band edges over the curve
    assert ratio.min() == pytest.approx(1 - tol, rel=1e-6) and ratio.max() == pytest.approx(
        1 + tol, rel=1e-6)


def to_rpm(text):
    return float(str(text).split()[0])


# --- clamping: the limit the check compares, its label clear of it --------------------------
def _c1(rho, r_o, r_i, r_f):
    """Appendix C.1 without a compensation chamber: c_f = ρπ[(R_o⁴ − R_i⁴)/4 − R_f²(R_o² − R_i²)/2]."""
    return rho * math.pi * ((r_o ** 4 - r_i ** 4) / 4 - r_f ** 2 * (r_o ** 2 - r_i ** 2) / 2)


def test_13_the_clamping_limit_is_a_p_max_plus_spring_and_centrifugal(reference_run, spec_values):
    res = reference_run.stage("clamping").result
    fig = _drawn(res, "clamping-forces")
    act = spec_values["actuation"]
    p_max = _q(act["max_pressure"], "pressure")
    rho = _q(act["oil_density"], "density")
    beta = _q(spec_values["variator"]["half_sheave_angle"], "angle")
    r_max = _q(spec_values["variator"]["radius_max"], "length")
    for ax, side in zip(fig.axes[:2], ("primary", "secondary")):
        g = {k: _q(v, "length") for k, v in act[side]["piston_geometry"].items()}
        area = math.pi * (g["outer_radius"] ** 2 - g["inner_radius"] ** 2)
        cf = _c1(rho, g["outer_radius"], g["inner_radius"], g["feed_radius"])
        w = res.primary_speed if side == "primary" else res.secondary_speed
        R = res.radius_primary if side == "primary" else res.radius_secondary
        spring = act[side].get("spring")
        f_k = 0.0 if spring is None else _q(spring["preload"], "force") + _q(
            spring["stiffness"], "stiffness") * 2 * math.tan(beta) * (r_max - R)   # eq. 2.10
        expected = (area * p_max + cf * w ** 2 + f_k) / 1e3                      # [kN]
        limit = next(ln for ln in ax.get_lines() if ln.get_color() == "r")
        assert np.allclose(limit.get_ydata(), expected, rtol=1e-9), side
        label = next(t for t in ax.texts if "pressure limit" in t.get_text())
        box = label.get_window_extent(fig.canvas.get_renderer())
        pts = ax.transData.transform(np.column_stack(limit.get_data()))
        assert not any(box.contains(px, py) for px, py in pts), side     # clear of its line
        assert box.y1 < min(pts[:, 1]) or box.y0 > max(pts[:, 1])


# --- safety: up and down apart, failures highlighted, the required line behind --------------
def test_13_safety_up_and_down_apart_and_the_required_line_behind(reference_run):
    res = reference_run.stage("clamping").result
    fig = _drawn(res, "clamping-safety")
    panels = [ax for ax in fig.axes if ax.get_lines()]
    assert len(panels) == 2
    assert panels[0].get_title().startswith("up-shift") and panels[1].get_title().startswith(
        "down-shift")
    for ax in panels:
        req = next(ln for ln in ax.get_lines() if ln.get_label().startswith("required"))
        curves = [ln for ln in ax.get_lines() if ln.get_label() in {c.name for c in res.cases}]
        assert len(curves) == len(res.cases)
        assert all(c.get_zorder() > req.get_zorder() for c in curves)
        assert all(c.get_marker() not in (None, "", "None") for c in curves)   # coinciding
        assert len({c.get_color() for c in curves}) == len(curves)              # curves stay seen


def test_13_a_failing_safety_curve_is_highlighted_at_its_worst_point(variant):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    spec = variant("    torque: 120 N*m ", "    torque: 200 N*m ", name="t.yaml")
    res = run(load_spec(spec)).stage("clamping").result
    fig = _drawn(res, "clamping-safety")
    up = fig.axes[0]
    failing = [ln for ln in up.get_lines() if "FAILS" in ln.get_label()]
    others = [ln for ln in up.get_lines() if ln.get_label() in {c.name for c in res.cases}]
    assert len(failing) == 1 and failing[0].get_label().startswith("start-up peak")
    assert failing[0].get_linewidth() > max(o.get_linewidth() for o in others)
    worst = min(next(a for a in c.arrangements if a.name == "up").safety.min() for c in res.cases)
    ring = [ln for ln in up.get_lines() if ln.get_markeredgecolor() == "r"]
    assert ring and ring[0].get_ydata()[0] == pytest.approx(worst)
    assert any("1.180 < 1.2" in t.get_text() for t in up.texts)


# --- |S_v|, |S_d|: grouped by speed, discrete colours, the worst point, the unit -------------------
@pytest.mark.parametrize("stem, which, name", [("control-sv", "s_v", "|S_v|"),
                                               ("control-sd", "s_d", "|S_d|")])
def test_13_sensitivities_grouped_by_speed_with_the_worst_point(reference_run, stem, which, name):
    res = reference_run.stage("control").result
    fig = _drawn(res, stem)
    assert not any(ax.get_label() == "<colorbar>" for ax in fig.axes)   # 4 speeds: discrete
    panels = [ax for ax in fig.axes if ax.get_title().endswith("-shifting")]
    assert [ax.get_title() for ax in panels] == ["up-shifting", "down-shifting"]
    speeds = sorted({round(p.engine_speed / RPM) for p in res.points if p.valid})
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert len(labels) == len(set(labels)) <= 8                          # no repeated styles
    assert all(any(lab.startswith(f"{w} rpm") for lab in labels) for w in speeds)
    bound = next(b for b in res.bounds if b["name"] == name)
    f = res.freq / (2 * math.pi)
    band = f <= bound["below_hz"]
    for ax, d in zip(panels, ("up", "down")):
        curves = [ln for ln in ax.get_lines() if ln.get_label().endswith("accelerations)")]
        assert len({ln.get_color() for ln in curves}) == len(curves) == len(speeds)
        rows = [20 * np.log10(row) for p, row in zip(res.points, getattr(res, which))
                if p.valid and p.direction == d and np.all(np.isfinite(row))]
        worst = max(float(np.max(r[band])) for r in rows)                 # from the data
        ring = next(ln for ln in ax.get_lines() if ln.get_label().startswith("worst"))
        assert ring.get_ydata()[0] == pytest.approx(worst)
        assert any(f"worst {worst:.1f} dB" in t.get_text() for t in ax.texts)
    if name == "|S_d|":
        assert "(rad/s)/(rad/s)" in panels[0].get_ylabel()                # S_d has its unit


# --- pump flow: the margin line and the peak ------------------------------------------------------
def test_13_pump_flow_with_its_margin_line_and_its_peak(reference_run, spec_values):
    res = reference_run.stage("hydraulics").result
    fig = _drawn(res, "hydraulics-flow")
    ax = fig.axes[0]
    margin = float(spec_values["hydraulics"]["flow_margin"])
    demand = res.demand_flow * 60e3                                         # m³/s → L/min
    line = next(ln for ln in ax.get_lines() if "flow margin" in ln.get_label())
    assert np.allclose(line.get_ydata(), demand * (1 + margin), rtol=1e-9)
    peak = next(ln for ln in ax.get_lines() if ln.get_label().startswith("peak demand"))
    assert peak.get_ydata()[0] == pytest.approx(demand.max())
    assert f"{demand.max():.2f} L/min" in peak.get_label()
