"""The series CVT's sections (layout scvt, chapter 4): the two variators, the driveline,
the servo pumps, the shift-model points."""
# no `from __future__ import annotations`: the sections read their annotations as objects

from typing import Literal, Optional

from ..section import Field

from ..fields import RPM, Q, Section
from .sections import SLOW, VariatorSpec


class SeriesVariators(Section):
    """The two variators of a series CVT (chapter 4): A's secondary and B's primary share the
    intermediate shaft, their movable sheaves fixed to each other axially."""

    A: VariatorSpec
    B: VariatorSpec
    coupling: Literal["multiply", "divide"] = Field(
        "multiply", description="'multiply': moving the intermediate sheaves shifts A and B the "
        "same way (coverage = product); 'divide': opposite ways")


class DrivelineSpec(Section):
    """The SCVT's application: a truck driveline (section 4.2)."""

    max_torque: Q("torque", "Engine maximum torque", gt=0)
    max_power: Q("power", "Engine maximum power (between T_max ω_idle and T_max ω_overspeed)",
                 gt=0, usual=(10e3, 1e6), source="road-vehicle engines: 50 … 600 kW")
    input_ratio: Q("dimensionless", "Speed ratio engine → A's primary", gt=0) = 1.0
    required_coverage: Q("dimensionless", "Ratio coverage the driveline needs", gt=1)


class ServoPump(Section):
    efficiency: Q("dimensionless", "Pump and servo-motor efficiency", gt=0, le=1) = 0.85
    max_pressure: Optional[Q("pressure", "Pump pressure rating", gt=0)] = None


class ServoPumps(Section):
    """Servo-hydraulic actuation (section 4.2, fig. 4.2): the pressure pump holds the secondary
    (B) pressure from the sump; the shift pump moves oil between it and the primary (A)."""

    max_shift_rate: Q("rate", "Largest overall ratio rate |ṙ| to size for", gt=0)
    leakage_flow: Q("flow", "Leakage the pressure pump makes up", ge=0) = 0.0
    pressure_pump: ServoPump = ServoPump()
    shift_pump: ServoPump = ServoPump()
    valve_line_pressure: Optional[Q("pressure", "Fixed line pressure of the valve-based system "
                                                "compared against (omit: the highest need)", gt=0)] = None
    valve_pump_efficiency: Q("dimensionless", "Pump efficiency of that system", gt=0, le=1) = 0.9


class ShiftPoint(Section):
    engine_speed: Q("angular_speed", "Engine speed", ge=1 * RPM, why=SLOW)
    ratio: Q("dimensionless", "Overall ratio r = r_A r_B", gt=0)
