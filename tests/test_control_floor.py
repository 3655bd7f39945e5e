"""The control stage designs on the strategy the clamping stage sizes with (issue 19, item 4).

A chamber cannot go below p = 0: each pulley's least force is its zero-pressure floor
F_0 = c_f ω² + F_k(R) (eq. 2.8–2.10).  With a 30 kN secondary spring the secondary sits at
F_0 at every grid point: A.1's up-shift arrangement holds it there (p = 0, above F_κ) and
the down-shift is floored (the σ secondary held at F_0, the primary controlled).  Both are
then the same physical arrangement — secondary at F_0, primary controlled — so every point
is checked against one independent computation written here from the equations alone:
own belt-length root find (eq. 2.2, brentq), own c_f (appendix C.1), own spring (eq. 2.10),
own κ (A.18) and σ_Ide (table 2.1), the closed-form steady state of A.25 with the floor,
F_p = κ(r, F_min/F_0) F_0 + ṙ*/(ω_p σ), ṙ* = −r ω̇_e/ω_e, and M1 … M5 as central
differences of that g (eq. 2.17).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import RPM, brentq, partials

SPRING = "      preload: 30000 N"


@pytest.fixture(scope="module")
def spring_run(tmp_path_factory):
    from conftest import SPEC
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    text = SPEC.read_text()
    assert "      preload: 2000 N" in text
    f = tmp_path_factory.mktemp("floor") / "spring30.yaml"
    f.write_text(text.replace("      preload: 2000 N", SPRING, 1))
    loaded = load_spec(f)
    return loaded, run(loaded)


class Independent:
    """The CS-PTO speed loop with the secondary at its zero-pressure floor, from the spec's
    numbers and the equations only (no cvtsize physics)."""

    def __init__(self, spec, r_bi, r_bf):
        v, c, act = spec.variator, spec.clamping, spec.actuation
        self.a, self.beta, self.mu = v.centre_distance, v.half_sheave_angle, v.traction_coefficient
        self.R_max = v.radius_max
        self.L = self.length(v.radius_max, v.radius_min)          # the belt that reaches both
        g = act.secondary.piston_geometry                          # C.1, no compensation chamber
        self.c_f = act.oil_density * math.pi * ((g.outer_radius ** 4 - g.inner_radius ** 4) / 4
                                                - g.feed_radius ** 2 * (g.outer_radius ** 2
                                                                        - g.inner_radius ** 2) / 2)
        self.F_k0, self.k = act.secondary.spring.preload, act.secondary.spring.stiffness
        fit = c.kappa_fit
        self.kfit = (fit.c_k, fit.c_i, fit.c_l, fit.c_j, fit.c_h)
        s = spec.control.sigma_ide
        self.breaks, self.c_m, self.c_n = list(s.breaks), list(s.c_m), list(s.c_n)
        self.r_bi, self.r_bf = r_bi, r_bf

    def length(self, R_p, R_s):        # eq. 2.2
        phi = math.asin((R_p - R_s) / self.a)
        return 2 * self.a * math.cos(phi) + (math.pi + 2 * phi) * R_p + (math.pi - 2 * phi) * R_s

    def R_s(self, r):
        hi = min(self.L / (math.pi * (1 + r)), 0.999 * self.a / max(abs(r - 1), 1e-9))
        return brentq(lambda x: self.length(r * x, x) - self.L, 1e-4, hi, xtol=1e-15, rtol=1e-15)

    def kappa(self, r, psi):           # A.18
        c_k, c_i, c_l, c_j, c_h = self.kfit
        x = (r - 1) / (r + 1)
        return c_k * math.copysign(abs(x) ** c_i, x) + c_l * abs(psi) ** c_j + c_h

    def sigma(self, r):                # table 2.1
        k = sum(1 for b in self.breaks if r >= b)
        return self.c_m[k] * r + self.c_n[k]

    def floor_s(self, w_s, R_s):       # eq. 2.8–2.10 at p = 0; the spring closed at R_max
        x_open = 2 * math.tan(self.beta) * (self.R_max - R_s)
        return self.c_f * w_s ** 2 + self.F_k0 + self.k * x_open

    def forces(self, w_g, w_e, tau_s):
        r = w_g / (self.r_bi * self.r_bf * w_e)
        R_s = self.R_s(r)
        F_s = self.floor_s(w_g / self.r_bf, R_s)
        F_min = math.cos(self.beta) * tau_s / (2 * self.mu * R_s)
        return r, F_s, F_min, self.kappa(r, F_min / F_s)

    def g(self, w_g, w_e, dw_e, F_p, tau_s):      # eq. 2.17 with Ide's ṙ (eq. 2.14)
        r, F_s, _, kap = self.forces(w_g, w_e, tau_s)
        c = self.r_bi * self.r_bf * w_e
        return dw_e * w_g / w_e + c * (self.r_bi * w_e) * self.sigma(r) * (F_p - kap * F_s)

    def steady(self, w_g, w_e, dw_e, tau_s):       # A.25 with the floor: F_p, F_s
        r, F_s, _, kap = self.forces(w_g, w_e, tau_s)
        return kap * F_s + (-r * dw_e / w_e) / (self.r_bi * w_e * self.sigma(r)), F_s

    def jacobian(self, x0):
        """M1 … M5: Richardson-extrapolated central differences of g (conftest.partials)."""
        return partials(lambda x: self.g(*x), x0)


def _designed(res):
    return [p for p in res.points if p.valid]


def test_every_point_is_designed_on_the_floored_arrangement(spring_run):
    """A 30 kN spring: no point is left out for a negative chamber pressure; the up-shift
    points hold the secondary at p = 0 (A.1's arrangement, above F_κ), the down-shift points
    are floored at the secondary's zero-pressure force; and the outer loop is designed."""
    _, run = spring_run
    res = run.stage("control").result
    in_band = [p for p in res.points if p.sigma > 0]
    assert in_band and all(p.valid for p in in_band), [p.excluded for p in in_band if not p.valid]
    for p in in_band:
        if p.direction == "up":
            assert p.arrangement == "up"
            assert "held secondary at its zero-pressure force" in p.arrangement_reason
        else:
            assert p.arrangement == "down, floored"
            assert "secondary's zero-pressure force" in p.arrangement_reason
            assert "acts on the primary" in p.arrangement_reason
        assert p.pressure_secondary == pytest.approx(0.0, abs=1e-6)   # p = 0 [Pa]
    checks = {c.id: c for c in run.checks}
    assert checks["control.outer.design"].passed, checks["control.outer.design"].message
    assert "no usable gain" not in checks["control.outer.design"].message
    assert res.outer.feasible and np.isfinite(res.outer.gain)


def test_the_floored_steady_state_and_linearization_against_an_independent_route(spring_run):
    """Every designed point: F_s = the independent zero-pressure force, F_p = A.25 with it
    (rel 1e-9), M1 … M5 = central differences of the independent g (rel 1e-6)."""
    loaded, run = spring_run
    kin = run.stage("kinematics").result
    res = run.stage("control").result
    ind = Independent(loaded.spec, kin.initial_belt_ratio, kin.final_belt_ratio)
    w_g, tau = res.load_speed, res.torque_secondary
    pts = _designed(res)
    assert len(pts) == 48
    for p in pts:
        F_p, F_s = ind.steady(w_g, p.engine_speed, p.engine_acceleration, tau)
        assert p.force_secondary == pytest.approx(F_s, rel=1e-9)
        assert p.force_primary == pytest.approx(F_p, rel=1e-9)
        assert p.force_sigma == pytest.approx(F_p, rel=1e-9)
        M = ind.jacobian([w_g, p.engine_speed, p.engine_acceleration, F_p, tau])
        got = [p.m1, p.m2, p.m3, p.m4, p.m5]
        for k in range(5):
            assert got[k] == pytest.approx(M[k], rel=1e-6, abs=1e-12 * max(abs(M[k]), 1)), \
                (p.direction, round(p.engine_speed / RPM), k, got[k], M[k])


def test_a_point_nothing_can_design_on_says_so(runner, variant):
    """Every grid point left out (σ_Ide ≤ 0 at 2500 rpm only): the speed loop is not designed,
    and the check says that no point is left to design on, not that the inner loop failed."""
    import json

    from cvtsize.cli import app

    spec = variant("    engine_speed: [550 rpm, 900 rpm, 1300 rpm, 1700 rpm, 2500 rpm]",
                   "    engine_speed: [2500 rpm]")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    c = next(c for c in doc["checks"] if c["id"] == "control.outer.design")
    assert not c["passed"] and "no operating point to design on" in c["message"]
    assert "no usable gain" not in c["message"]
    inner = next(c for c in doc["checks"] if c["id"] == "control.inner.design")
    assert inner["passed"]
