"""The coupled ratio map of the set over the intermediate sheaves' travel (section 4.2,
eq. 2.2 per variator), the application it serves, and the map's checks."""
from __future__ import annotations

import math

import numpy as np

from ...physics import geometry as geo
from ...physics import series as ser
from ...records import dataclass
from ...results import make_check
from ...units import fmt, num

NAME = "series"
GRID = 61


def variator(v):
    L = v.belt_length if v.belt_length is not None else float(
        geo.belt_length(v.centre_distance, v.radius_max, v.radius_min))
    return ser.Variator(v.centre_distance, L, v.half_sheave_angle, v.radius_min, v.radius_max)


@dataclass
class Application:
    """The SCVT's application, from ``driveline`` or from a constant-speed ``load``."""

    kind: str
    input_ratio: float
    max_power: float
    max_torque: float          # inf for a constant-speed load (power-limited)
    required_coverage: float
    coverage_path: str
    power_path: str


def application(spec) -> Application:
    dl = spec.driveline
    if dl is not None:
        return Application("driveline", dl.input_ratio, dl.max_power, dl.max_torque,
                            dl.required_coverage, "driveline.required_coverage",
                            "driveline.max_power")
    ld = spec.load   # as the CS-PTO: hold the load's speed over idle … over-speed (eq. 2.1)
    P = ld.power / (ld.efficiency if ld.power_basis == "electrical" else 1.0)
    sp = spec.engine.speeds
    return Application("constant-speed load", 1.0, P, math.inf, sp.overspeed / sp.idle,
                        "engine.speeds", "load.power")


@dataclass
class RatioMap:
    """The coupled ratio map over the travel (SI), its limits and coverages."""

    A: ser.Variator
    B: ser.Variator
    g: ser.SeriesGeometry
    x: np.ndarray
    at: dict
    which: str
    resA: float
    resB: float

    @property
    def r(self):
        return self.at["r"]

    @property
    def ud(self):
        return float(min(self.r[0], self.r[-1]))

    @property
    def od(self):
        return float(max(self.r[0], self.r[-1]))

    def coverage_of(self, key):
        v = self.at[key]
        return float(max(v[-1] / v[0], v[0] / v[-1]))


def coupled_map(spec) -> RatioMap:
    sv = spec.variators
    A, B = variator(sv.A), variator(sv.B)
    g = ser.SeriesGeometry(A, B, sv.coupling)
    _, x_max, which, _ = g.x_range()
    x = np.linspace(0.0, x_max, GRID)
    at = g.at(x)
    resA = float(np.max(ser.belt_residual(A.a, A.L, at["R_pA"], at["R_sA"])))
    resB = float(np.max(ser.belt_residual(B.a, B.L, at["R_pB"], at["R_sB"])))
    return RatioMap(A, B, g, x, at, which, resA, resB)


def map_checks(spec, m: RatioMap, dl) -> list:
    sv, at = spec.variators, m.at
    cov, covA, covB = m.od / m.ud, m.coverage_of("r_A"), m.coverage_of("r_B")
    req, margin = dl.required_coverage, spec.requirements.coverage_margin
    w_pA_max = spec.engine.speeds.overspeed * dl.input_ratio
    w_pB_max = float(w_pA_max * np.max(at["r_A"]))
    return [
        make_check("series.length_conserved", NAME, passed=max(m.resA, m.resB) <= 1e-9,
                   value=max(m.resA, m.resB), limit=1e-9, unit="mm", spec_path="variators",
                   message=f"both belt lengths conserved at all {GRID} solved positions "
                           f"(A {fmt(m.A.L, 'mm', '.1f')}, B {fmt(m.B.L, 'mm', '.1f')})",
                   fail=f"a belt length is not conserved: off by up to "
                        f"{max(m.resA, m.resB):.3g} mm; the radii cannot be trusted"),
        make_check("series.coverage", NAME, passed=cov >= req * (1 + margin),
                   value=cov, limit=req * (1 + margin), unit="-",
                   spec_path=dl.coverage_path,
                   message=f"set coverage {cov:.2f} = A {covA:.2f} × B {covB:.2f} over the coupled "
                           f"travel (travel ends with {m.which}); the {dl.kind} needs {req:.3g}"
                           + (f" + {margin * 100:g} %" if margin else ""),
                   fail=f"set coverage {cov:.2f} = A {covA:.2f} × B {covB:.2f} is short of the "
                        f"{req * (1 + margin):.3g} the {dl.kind} needs"),
        make_check(
            "series.input_speed", NAME, passed=w_pA_max <= sv.A.max_input_speed and
            w_pB_max <= sv.B.max_input_speed, value=max(w_pA_max / sv.A.max_input_speed,
                                                         w_pB_max / sv.B.max_input_speed),
            limit=1.0, unit="-", spec_path="engine.speeds.overspeed",
            message=f"at the engine's over-speed A's primary turns {fmt(w_pA_max, 'rpm', '.0f')} "
                    f"(limit {num(sv.A.max_input_speed, 'rpm', '.0f')}), B's primary up to "
                    f"{fmt(w_pB_max, 'rpm', '.0f')} (limit {num(sv.B.max_input_speed, 'rpm', '.0f')})",
            fail=f"a primary turns too fast at the engine's over-speed: A "
                 f"{fmt(w_pA_max, 'rpm', '.0f')} (limit {num(sv.A.max_input_speed, 'rpm', '.0f')}), "
                 f"B {fmt(w_pB_max, 'rpm', '.0f')} (limit {num(sv.B.max_input_speed, 'rpm', '.0f')})"),
        make_check(
            "series.rated_power", NAME,
            passed=dl.max_power <= min(sv.A.rated_power, sv.B.rated_power),
            value=dl.max_power, limit=min(sv.A.rated_power, sv.B.rated_power), unit="kW",
            spec_path=dl.power_path,
            message=f"{'engine' if dl.kind == 'driveline' else 'load'} power within both "
                    "variators' ratings",
            fail=f"the {'engine' if dl.kind == 'driveline' else 'load'} power "
                 f"{fmt(dl.max_power, 'kW', '.3g')} exceeds a variator's rating "
                 f"({fmt(min(sv.A.rated_power, sv.B.rated_power), 'kW', '.3g')})"),
    ]
