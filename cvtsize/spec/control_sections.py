"""The control section's plain parts (section 2.4): the operating grid, the valve G_h, the
bounds, margins, controller structure and as-built gains.  The section itself, with a part per
registered shift model, is built in spec/model.py."""
# no `from __future__ import annotations`: the sections read their annotations as objects

import math
from typing import Literal, Optional

from ..section import Field

from ..defaults import CONTROL_INTEGRAL_TIMES
from ..fields import DEG, RPM, Q, Section
from .sections import SLOW


class OperatingGrid(Section):
    """Points to linearize at (eq. 2.18): engine speed × engine acceleration."""

    engine_speed: list[Q("angular_speed", "Engine speeds ω_e", ge=1 * RPM, why=SLOW)] = Field(
        default=[550 * RPM, 900 * RPM, 1300 * RPM, 1700 * RPM, 2500 * RPM], min_length=1,
        max_length=50)
    engine_acceleration: list[Q("angular_acceleration", "Engine accelerations ω̇_e")] = Field(
        default=[-600 * RPM, -100 * RPM, -10 * RPM, 10 * RPM, 100 * RPM, 600 * RPM], min_length=1,
        max_length=50)
    load_speed: Optional[Q("angular_speed", "Generator speed ω_g (omit: load.speed)", ge=1 * RPM, why=SLOW)] = None
    load_case: Optional[str] = Field(
        None, description="Load case whose secondary torque τ_s is used (omit: the first "
        "continuous one)")


class Resonance(Section):
    frequency: Q("frequency", "Natural frequency ω_n", gt=0)
    damping: Q("dimensionless", "Damping ratio ζ", gt=0)


class ValveSpec(Section):
    """G_h: valve command u [-] → clamping force [N].  Parametric or measured FRF (fig. 2.14).

    Parametric: gain · Π(1 + s/z) / Π(1 + s/p) · Π ω_n²/(s² + 2ζω_n s + ω_n²) · e^{−sT},
    or with ``integrator_gain`` instead of ``gain`` an extra 1/s (a flow valve filling
    the piston).  FRF: a CSV file of frequency [Hz], magnitude, phase [deg].
    """

    name: str = Field(min_length=1)
    gain: Optional[Q("force", "Static gain: force per unit command", gt=0)] = None
    integrator_gain: Optional[Q("force_rate", "Gain of an integrating valve: force rate per "
                                              "unit command", gt=0)] = None
    zeros: list[Q("frequency", "Real zeros (left half plane)", gt=0)] = Field([], max_length=20)
    poles: list[Q("frequency", "Real poles (left half plane)", gt=0)] = Field([], max_length=20)
    resonances: list[Resonance] = Field([], max_length=20)
    delay: Q("time", "Pure time delay T (exact e^{−sT})", ge=0, le=10.0,
             usual=(0.0, 0.05), source="proportional valves: a few ms") = 0.0
    frf_file: Optional[str] = Field(None, description="CSV: frequency [Hz], magnitude, phase "
                                    "[deg]; path relative to the spec")
    frf_magnitude: Literal["dB", "abs"] = Field("dB", description="Magnitude column: dB or absolute [N]")


class Bound(Section):
    max: Q("level", "Largest allowed magnitude")
    below: Q("frequency", "The bound holds for all frequencies below this", gt=0,
             usual=(1e-3, 1e3), source="eq. 2.33/2.34: 0.1 … 10")


class Bounds(Section):
    """Design requirements (eq. 2.33/2.34; defaults: the thesis's numbers, read in Hz)."""

    # built through validation: bare numbers are in the fields' units (dB, Hz)
    inner_sensitivity: Bound = Bound(max=-30, below=10)
    speed_sensitivity: Bound = Bound(max=-26, below=0.1)
    disturbance_sensitivity: Bound = Bound(max=-16, below=0.1)


class Margins(Section):
    gain: Q("level", "Least gain margin (both ends of the stable gain range)", ge=0) = 6.0
    phase: Q("angle", "Least phase margin", ge=0, lt=math.pi) = 30 * DEG


_TI_N = "nine" if CONTROL_INTEGRAL_TIMES[2] == 9 else str(CONTROL_INTEGRAL_TIMES[2])
_TI_SPAN = (f"log-spaced {CONTROL_INTEGRAL_TIMES[0]:g}/ω_b … {CONTROL_INTEGRAL_TIMES[1]:g}/ω_b")


class ControllerSpec(Section):
    """Controller structure: P (default) or PI, C = K (1 + 1/(T_i s))."""

    structure: Literal["P", "PI"] = "P"
    integral_times: list[Q("time", "PI: integral times T_i to search", gt=0)] = Field(
        [], max_length=50, description="PI: the integral times T_i to search (empty: "
        f"{_TI_N}, {_TI_SPAN}, ω_b the band edge of the loop's sensitivity bound)",
        json_schema_extra={"x-default-text": f"{_TI_N} T_i, {_TI_SPAN} (ω_b: the loop's bound "
                                             "band edge)"})


class Gains(Section):
    """As-built gains to check instead of designing (e.g. eq. 2.38's, units stated)."""

    inner: Q("inner_gain", "C_h: valve command per N of force error", gt=0)
    outer: Q("speed_gain", "C_v: N of F_σ per rad/s of generator-speed error", gt=0)
    inner_integral_time: Optional[Q("time", "T_i of C_h (PI)", gt=0)] = None
    outer_integral_time: Optional[Q("time", "T_i of C_v (PI)", gt=0)] = None
