"""Stage (layout scvt) — series CVT: coupled ratio map, four-pulley forces, servo pumps, shift models.

Thesis chapter 4 (section 4.2), docs/models.md §1, §5, §9; physics in physics/series.py.

Modules: ratio_map (1), forces (2), pumps (3), shift (4), result (the typed results).

1. Geometry: from the intermediate sheaves' travel x, both variators' radii (each belt
   length conserved, eq. 2.2), r_A, r_B, the overall r = r_A r_B, UD/OD and coverage of
   the set, the actuated sheaves' travel.  Check: coverage ≥ the driveline's need.
2. Forces per load case over the ratio range: the torque each variator carries, F_min per
   variator (eq. 2.5), the intermediate shaft's balance F_sA = F_pB, the thrust-ratio chain
   F_pA = κ_A κ_B F_sB, the safety factor of all four pulleys and the critical one, the
   actuated pressures (eq. 2.8–2.10).
3. Servo pumps (fig. 4.2): shift-pump flow A_pA ẋ_pA for the required shift rate, the
   pressure pump's leakage + the secondary chamber's volume change, each pump's Δp·Q/η,
   against a valve-based system at a fixed line pressure.
4. Shift models by name — Ide (eq. 2.14), Shafai (eq. 4.14), CMM (eq. 4.16/4.17), new
   (eq. 4.20) — the overall ṙ each predicts at the same forces and point, and their spread.

Checks: series.length_conserved, series.coverage, series.input_speed, series.rated_power,
series.safety.<case>, series.pressure.<case>, series.kappa_range.<case> (warning),
series.pump_pressure.
"""
from __future__ import annotations

import numpy as np

from ...models.kappa import make_model
from ...physics import geometry as geo
from ...results import StageOutput
from ..build import actuator, provenance_check
from .forces import Side, case_checks, case_forces, kappa_fn
from .pumps import servo_pumps
from .ratio_map import NAME, application, coupled_map, map_checks
from .result import SeriesCase, SeriesResult, ShiftModel
from .shift import shift_models

TITLE = "Series CVT: coupled ratio map, four-pulley forces, servo pumps, shift models (ch. 4)"

__all__ = ["NAME", "TITLE", "SeriesCase", "SeriesResult", "ShiftModel", "run"]


def run(loaded, needs=None) -> StageOutput:
    spec = loaded.spec
    sv, dl = spec.variators, application(spec)
    m = coupled_map(spec)
    at = m.at
    checks = map_checks(spec, m, dl)
    model = make_model(spec.clamping)
    kappas = (kappa_fn(model, Side(m.A.a, at["r_A"], at["R_pA"], at["R_sA"],
                                   sv.A.traction_coefficient, m.A.beta)),
              kappa_fn(model, Side(m.B.a, at["r_B"], at["R_pB"], at["R_sB"],
                                   sv.B.traction_coefficient, m.B.beta)))
    act = spec.actuation
    actA = actuator("primary", act.primary, act.oil_density, sv.A.radius_max, m.A.beta)
    actB = actuator("secondary", act.secondary, act.oil_density, sv.B.radius_max, m.B.beta)
    xsB = 2 * np.tan(m.B.beta) * (sv.B.radius_max - at["R_sB"])     # opening from closed
    cases = []
    for case in spec.load_cases:
        cases.append(case_forces(spec, m, case, dl, kappas, (actA, actB)))
        checks += case_checks(spec, cases[-1], m.r, model)
    checks += [provenance_check(NAME, model, sv.A, "clamping.kappa_model", ".a", "variator A"),
               provenance_check(NAME, model, sv.B, "clamping.kappa_model", ".b", "variator B")]
    pumps, pump_checks = servo_pumps(spec, m, cases, actA, actB)
    checks += pump_checks
    models, point, spread = shift_models(spec, m.g, model, at, cases,
                                          spec.clamping.required_safety_factor)
    udA, odA = geo.ratio_limits(m.A.a, m.A.L, m.A.R_min, m.A.R_max)
    udB, odB = geo.ratio_limits(m.B.a, m.B.L, m.B.R_min, m.B.R_max)
    res = SeriesResult(
        coupling=sv.coupling, travel_limit=m.which, kappa_model=f"{model.name}: {model.source}",
        cases=cases, shift_models=models, shift_point=point, travel=m.x, ratio_a=at["r_A"],
        ratio_b=at["r_B"], ratio=m.r, radius_primary_a=at["R_pA"], radius_secondary_a=at["R_sA"],
        radius_primary_b=at["R_pB"], radius_secondary_b=at["R_sB"],
        travel_primary_a=geo.axial_travel(at["R_pA"], float(at["R_pA"][0]), m.A.beta),
        travel_secondary_b=xsB, belt_length_a=m.A.L, belt_length_b=m.B.L, ud=m.ud, od=m.od,
        coverage=m.od / m.ud, coverage_a=m.coverage_of("r_A"), coverage_b=m.coverage_of("r_B"),
        coverage_a_full=odA / udA, coverage_b_full=odB / udB,
        coverage_required=dl.required_coverage, shift_model_spread=spread, residual_a=m.resA,
        residual_b=m.resB, required_safety_factor=spec.clamping.required_safety_factor, **pumps)
    return StageOutput(NAME, TITLE, res, checks)
