"""The series stage's typed results: per load case, per shift model, the whole set."""
from __future__ import annotations

from dataclasses import field

import numpy as np

from ...records import dataclass
from ...results import NOJSON, StageResult, quantity


@dataclass
class SeriesCase:
    name: str
    basis: str
    critical: list[str]                 # critical pulley at each grid point
    binding: list[str]                  # what sets the forces there: a safety factor, or an
                                        # actuated chamber at zero pressure (c_f ω² + spring)
    kappa_in_range: np.ndarray
    torque_primary_a: float = quantity("N*m")
    torque_intermediate: np.ndarray = quantity("N*m", "τ_sA = τ_pB")
    torque_secondary_b: np.ndarray = quantity("N*m")
    engine_speed: float = quantity("rpm", "speed the pressures are taken at")
    force_min_a: np.ndarray = quantity("kN")
    force_min_b: np.ndarray = quantity("kN")
    force_primary_a: np.ndarray = quantity("kN", "actuated")
    force_secondary_a: np.ndarray = quantity("kN", "= force_primary_b (intermediate shaft)")
    force_primary_b: np.ndarray = quantity("kN")
    force_secondary_b: np.ndarray = quantity("kN", "actuated")
    kappa_a: np.ndarray = quantity("-")
    kappa_b: np.ndarray = quantity("-")
    safety_primary_a: np.ndarray = quantity("-")
    safety_secondary_a: np.ndarray = quantity("-")
    safety_primary_b: np.ndarray = quantity("-")
    safety_secondary_b: np.ndarray = quantity("-")
    pressure_primary_a: np.ndarray = quantity("bar")
    pressure_secondary_b: np.ndarray = quantity("bar")
    safety_min: float = quantity("-")
    pressure_max: float = quantity("bar")


@dataclass
class ShiftModel:
    name: str
    equation: str
    basis: str
    validity: str
    engine_speed: float = quantity("rpm")
    ratio: float = quantity("-")
    ratio_rate: float = quantity("1/s", "overall ṙ of the set")
    intermediate_force: float = quantity("kN", "F_sA = F_pB during the shift")
    axial_speed: float = quantity("mm/s", "intermediate sheaves")


@dataclass
class SeriesResult(StageResult):
    coupling: str
    travel_limit: str                  # which radius ends the travel
    kappa_model: str
    cases: list[SeriesCase]
    shift_models: list[ShiftModel]
    shift_point: str
    pressure_pump_case: str            # the load case that sets the pressure pump's Δp
    shift_pump_case: str               # … and the shift pump's
    travel: np.ndarray = quantity("mm", "intermediate sheaves from the UD end")
    ratio_a: np.ndarray = quantity("-")
    ratio_b: np.ndarray = quantity("-")
    ratio: np.ndarray = quantity("-", "overall r = r_A r_B")
    radius_primary_a: np.ndarray = quantity("mm")
    radius_secondary_a: np.ndarray = quantity("mm")
    radius_primary_b: np.ndarray = quantity("mm")
    radius_secondary_b: np.ndarray = quantity("mm")
    travel_primary_a: np.ndarray = quantity("mm", "actuated sheave of A's primary")
    travel_secondary_b: np.ndarray = quantity("mm", "actuated sheave of B's secondary, opening "
                                                    "from closed (radius_max)")
    belt_length_a: float = quantity("mm")
    belt_length_b: float = quantity("mm")
    ud: float = quantity("-")
    od: float = quantity("-")
    coverage: float = quantity("-")
    coverage_a: float = quantity("-", "A over the coupled travel")
    coverage_b: float = quantity("-", "B over the coupled travel")
    coverage_a_full: float = quantity("-", "A's own OD/UD")
    coverage_b_full: float = quantity("-", "B's own OD/UD")
    coverage_required: float = quantity("-")
    max_shift_rate: float = quantity("1/s")
    axial_speed_primary_a: np.ndarray = quantity("mm/s", "at the max shift rate")
    axial_speed_secondary_b: np.ndarray = quantity("mm/s")
    shift_pump_flow: np.ndarray = quantity("L/min")
    pressure_pump_flow: np.ndarray = quantity("L/min")
    shift_pump_pressure: np.ndarray = quantity("bar", "|p_pA − p_sB|, the largest over the load "
                                                      "cases at each position")
    pressure_pump_pressure: np.ndarray = quantity("bar", "p_sB, the largest over the load cases")
    shift_pump_power: np.ndarray = quantity("W")
    pressure_pump_power: np.ndarray = quantity("W")
    servo_power_max: float = quantity("W", "both pumps, worst point, shifting at the max rate")
    servo_power_hold: float = quantity("W", "both pumps holding (leakage only), worst point")
    valve_line_pressure: float = quantity("bar")
    valve_flow: float = quantity("L/min", "sized for the peak shift + leakage flow")
    valve_power: float = quantity("W", "p_line Q / η, continuous")
    shift_model_spread: float = quantity("%", "largest (max − min)/|mean| of the models' ṙ "
                                              "over the evaluation points")
    residual_a: float = field(default=0.0, metadata=NOJSON)
    residual_b: float = field(default=0.0, metadata=NOJSON)
    required_safety_factor: float = quantity("-", "clamping.required_safety_factor", default=1.0)
