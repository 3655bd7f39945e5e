"""The spec: pydantic v2 models of a cvtsize YAML file.

Every numeric field is a *quantity*: a bare number is read in the unit named in
the field's description; a string with a unit ("3000 rpm", "40 bar",
"120 N*m", "11 deg") is converted with pint (see cvtsize.units) and refused
when its dimension is wrong.  After loading, every value is SI.

Unknown keys are errors (``extra="forbid"``): a typo is never ignored.
Cross-field consistency (band order, geometry that a belt can wrap, …) is
checked in cvtsize.spec.consistency, which knows the dotted path of each value.

Models
------
Spec            the whole file: a union on ``layout`` of PtoSpec (engine → belt → variator →
                belt → generator) and ScvtSpec (series CVT); each layout class declares its
                sections, the shafts a pump may be driven by, and nothing of the other's
EngineSpec      speed bands (fig. 2.8) and maximum acceleration
LoadSpec        generator target speed, tolerance, power, efficiency
LoadCase        a torque or power to size the variator for
DriveSpec       initial / final belt drives (eq. 2.1), ratio or "auto"
VariatorSpec    chain/pushbelt, β, μ, centre distance, belt length, radii
ClampingSpec    absolute safety strategy (eq. 2.27) and κ model by name, with a section per
                κ model that has parameters (from the κ-model registry)
ActuationSpec   pistons, springs, centrifugal terms (eq. 2.8–2.10, C.1)
RequirementsSpec margins on the ratio range
HydraulicsSpec  shift-speed demand, flows, pump, line pressure, power (section 2.3.2)
ControlSpec     σ_Ide, operating grid, valve G_h, bounds, margins, controllers, gains
ShiftModelsSpec series CVT: every registered shift model's constants per variator

The sections that depend on the model registries (ClampingSpec, ShiftModelParams,
ShiftModelsSpec, ControlSpec, PtoSpec, ScvtSpec, Spec) are built by ``current()``, again
whenever a model is registered; ``from cvtsize.spec.model import Spec`` gives the current.
"""
# no `from __future__ import annotations`: pydantic would re-evaluate every Q(...) string

import datetime
import math
from types import SimpleNamespace
from typing import Annotated, ClassVar, Literal, Optional, Union

from pydantic import Field, create_model

from ..models.kappa import REGISTRY as KAPPA_MODELS
from ..models.shift import REGISTRY as SHIFT_MODELS
from ..defaults import (SIM_ENVELOPE_HOLD, SIM_ENVELOPE_SLOW, SIM_SENSOR_DELAY,
                        SIM_SENSOR_FILTER)
from ..fields import DEG, RPM, Q, Section


SLOW = "a shaft turning slower than 1 rpm carries no power a CVT could size for"


class EngineSpeeds(Section):
    """Engine speed bands of fig. 2.8 (the band idle … overspeed is served)."""

    idle: Q("angular_speed", "Idle: lower end of the served band", ge=1 * RPM, why=SLOW,
            usual=(300 * RPM, 1500 * RPM), source="idle speeds of road-vehicle engines")
    cruise: Optional[Q("angular_speed", "Cruising speed", ge=1 * RPM, why=SLOW)] = None
    nominal: Optional[Q("angular_speed", "Nominal engine speed", ge=1 * RPM, why=SLOW)] = None
    overspeed: Q("angular_speed", "Long-term over-speed: upper end of the served band", ge=1 * RPM, why=SLOW,
                 usual=(1000 * RPM, 10000 * RPM), source="road-vehicle engines")
    peak: Optional[Q("angular_speed", "Short-term peak speed", ge=1 * RPM, why=SLOW)] = None
    misuse: Optional[Q("angular_speed", "Misuse: speeds above this damage the vehicle", ge=1 * RPM, why=SLOW)] = None


class EngineSpec(Section):
    name: str = "engine"
    speeds: EngineSpeeds
    max_acceleration: Q("angular_acceleration", "Largest engine acceleration magnitude", gt=0,
                        usual=(50 * RPM, 5000 * RPM), source="road-vehicle engines "
                        "(section 2.3.1: ~1200 rpm/s for the truck Diesel)")


class LoadSpec(Section):
    kind: Literal["generator"] = "generator"
    speed: Q("angular_speed", "Target load (generator) speed", ge=1 * RPM, why=SLOW,
             usual=(300 * RPM, 20000 * RPM), source="generators and pumps on a power take-off")
    tolerance: Q("dimensionless", "Allowed relative deviation of the load speed (0.05 or '5 %')",
                 gt=0, lt=1)
    power: Q("power", "Continuous power", gt=0)
    power_basis: Literal["shaft", "electrical"] = Field(
        "shaft", description="'shaft': power is the mechanical input of the generator; "
        "'electrical': its output, divided by efficiency for the shaft")
    efficiency: Q("dimensionless", "Generator efficiency (electrical / shaft power)", gt=0, le=1,
                  usual=(0.5, 1.0), source="electric machines: 0.85 … 0.97 at rated load (the "
                  "thesis's generator 0.87, section 2.5)") = 1.0


Shaft = Literal["engine", "primary", "secondary", "generator"]


class LoadCase(Section):
    """A load to size for: the continuous power (power: rated) or a torque on a shaft."""

    name: str = Field(min_length=1)
    kind: Literal["continuous", "peak"] = "continuous"
    power: Optional[Union[Literal["rated"], Q("power", "Power at the generator shaft", gt=0)]] = None
    torque: Optional[Q("torque", "Torque on the named shaft", gt=0)] = None
    shaft: Optional[Shaft] = Field(None, description="Shaft the torque acts on")


class BeltDrive(Section):
    ratio: Union[Literal["auto"], Q("dimensionless", "Speed ratio output/input", gt=0)] = "auto"
    efficiency: Q("dimensionless", "Belt-drive efficiency", gt=0, le=1,
                  usual=(0.8, 1.0), source="belt drives: 0.9 … 0.98") = 1.0


class DriveSpec(Section):
    """Belt drives around the variator (eq. 2.1): ω_p = r_bi ω_e, ω_g = r_bf ω_s."""

    initial_belt: BeltDrive = BeltDrive()
    final_belt: BeltDrive = BeltDrive()
    ratio_step: Q("dimensionless", "Rounding step of 'auto' belt ratios", gt=0, le=1,
                  usual=(1e-4, 0.1), source="a rounding step well below the ratios") = 0.01


class VariatorSpec(Section):
    type: Literal["chain", "pushbelt"]
    name: str = ""
    half_sheave_angle: Q("angle", "Half sheave angle β", gt=0, lt=45 * DEG,
                         usual=(7 * DEG, 15 * DEG), source="chain and pushbelt variators: "
                         "about 11°; a flatter sheave needs clamping growing as 1/tan β to hold "
                         "the belt against its tension (eq. 4.12/4.13), which a κ fit measured "
                         "at 11° does not know")
    traction_coefficient: Q("dimensionless", "Traction coefficient μ", gt=0, lt=1,
                            usual=(0.04, 0.15), source="lubricated steel on steel in chain and "
                            "pushbelt variators: about 0.09")
    centre_distance: Q("length", "Pulley centre distance a", gt=0,
                       usual=(0.05, 0.5), source="automotive and truck variators")
    belt_length: Optional[Q("length", "Belt/chain pitch length L (omit: the belt that "
                              "reaches radius_max against radius_min)", gt=0)] = None
    radius_min: Q("length", "Smallest running radius", gt=0,
                  usual=(0.01, 0.2), source="automotive and truck variators")
    radius_max: Q("length", "Largest running radius", gt=0,
                  usual=(0.02, 0.3), source="automotive and truck variators")
    rated_power: Q("power", "Rated power", gt=0)
    max_input_speed: Q("angular_speed", "Largest continuous primary speed", ge=1 * RPM, why=SLOW)


class PistonGeometry(Section):
    """Piston radii for the centrifugal coefficient of appendix C.1."""

    outer_radius: Q("length", "Piston outer radius R_po", gt=0)
    inner_radius: Q("length", "Piston inner radius R_pi", ge=0)
    feed_radius: Q("length", "Oil feed radius R_f", ge=0)
    compensation_radius: Optional[Q("length", "Radius R_c of a compensation chamber open to "
                                              "atmosphere (omit: none)", ge=0)] = None


class Spring(Section):
    preload: Q("force", "Spring force F_k,0 with the sheaves closed (UD)", ge=0)
    stiffness: Q("stiffness", "Spring stiffness k", ge=0)


class PulleyActuation(Section):
    piston_area: Optional[Q("area", "Piston area A (omit: from piston_geometry)", gt=0)] = None
    centrifugal_coefficient: Optional[Q("centrifugal_coefficient",
                                        "c_f of F = A p + c_f ω² (omit: from piston_geometry)",
                                        ge=0)] = None
    piston_geometry: Optional[PistonGeometry] = None
    spring: Optional[Spring] = None


class ActuationSpec(Section):
    max_pressure: Q("pressure", "Largest pulley pressure", gt=0,
                    usual=(5e5, 150e5), source="CVT hydraulics: 50 … 80 bar typical")
    oil_density: Q("density", "Oil density ρ", ge=87.0, le=8700.0,
                   why="real oils are within a factor of ten of 870 kg/m^3",
                   usual=(750.0, 1000.0), source="mineral and synthetic ATF") = 870.0
    primary: PulleyActuation
    secondary: PulleyActuation


class RequirementsSpec(Section):
    ratio_margin: Q("dimensionless", "Relative margin kept at both ends of the variator's "
                                     "ratio range", ge=0, lt=1,
                    usual=(0.0, 0.2), source="a margin of a few %") = 0.0
    coverage_margin: Q("dimensionless", "Relative margin of available over required coverage",
                       ge=0, le=10, usual=(0.0, 1.0), source="a margin, not a multiple") = 0.0


class AccelerationTable(Section):
    """Envelope of engine acceleration and deceleration magnitudes against engine speed."""

    engine_speed: list[Q("angular_speed", "Engine speeds of the table (increasing)", ge=1 * RPM, why=SLOW)] = \
        Field(min_length=2, max_length=1000)
    acceleration: list[Q("angular_acceleration", "Largest acceleration at each speed", ge=0)] = \
        Field(min_length=2, max_length=1000)
    deceleration: list[Q("angular_acceleration", "Largest deceleration magnitude at each speed",
                         ge=0)] = Field(min_length=2, max_length=1000)


class PumpSpec(Section):
    """Fixed-displacement pump (section 2.3.2)."""

    drive: str = Field("generator", description="Shaft that drives the pump: engine, primary, "
                       "secondary, generator (the CS-PTO's constant-speed CVT output) or electric")
    speed_ratio: Q("dimensionless", "Pump speed / driving-shaft speed", gt=0) = 1.0
    speed: Optional[Q("angular_speed", "Motor speed of an electric drive", ge=1 * RPM, why=SLOW)] = None
    displacement: Union[Literal["auto"], Q("volume", "Displacement per revolution", gt=0)] = "auto"
    volumetric_efficiency: Q("dimensionless", "Volumetric efficiency η_vol", gt=0, le=1,
                             usual=(0.5, 1.0), source="gear and vane pumps: 0.85 … 0.97")
    efficiency: Q("dimensionless", "Overall pump efficiency η_pump in P = p Q / η", gt=0, le=1,
                  usual=(0.3, 1.0), source="hydraulic pumps: 0.6 … 0.98")
    max_pressure: Q("pressure", "Pump pressure rating", gt=0)


class LinePressure(Section):
    strategy: Literal["regulated", "fixed"] = "regulated"
    margin: Q("pressure", "Regulation margin above the highest need ('regulated')", ge=0) = 0.0
    value: Optional[Q("pressure", "The constant line pressure ('fixed')", gt=0)] = None


class Baseline(Section):
    """The actuation system compared against (default: the RHVF 143's own, section 2.3.2)."""

    name: str = "constant-flow servo-hydraulic system of the RHVF 143"
    flow: Q("flow", "Constant flow", gt=0) = 10 / 60e3
    pressure: Q("pressure", "Constant pressure", gt=0) = 40e5
    efficiency: Q("dimensionless", "Pump efficiency", gt=0, le=1) = 0.98


class HydraulicsSpec(Section):
    """Hydraulic actuation sizing (section 2.3.2, docs/models.md §6 and §9)."""

    acceleration: Optional[AccelerationTable] = Field(
        None, description="Engine acceleration envelope (omit: engine.max_acceleration everywhere)")
    max_axial_speed: Q("velocity", "Largest axial sheave speed the actuation allows", gt=0)
    clutch_flow: Q("flow", "Clutch flow", ge=0) = 0.0
    lubrication_flow: Q("flow", "Lubrication flow", ge=0) = 0.0
    leakage_flow: Q("flow", "Leakage flow", ge=0) = 0.0
    clutch_pressure: Q("pressure", "Pressure the clutch needs", ge=0) = 0.0
    component_max_pressure: Q("pressure", "Pressure rating of valves and lines", gt=0)
    flow_margin: Q("dimensionless", "Margin of pump flow over the peak demand", ge=0, le=10,
                   usual=(0.0, 1.0), source="a margin, not a multiple") = 0.0
    pump: PumpSpec
    line_pressure: LinePressure = LinePressure()
    baseline: Baseline = Baseline()
    max_actuation_power: Optional[Q("power", "Limit on the actuation power", gt=0)] = None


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


class ControllerSpec(Section):
    """Controller structure: P (default) or PI, C = K (1 + 1/(T_i s))."""

    structure: Literal["P", "PI"] = "P"
    integral_times: list[Q("time", "PI: integral times T_i to search", gt=0)] = Field(
        [], max_length=50, description="PI: the integral times T_i to search (empty: nine, log-spaced "
        "0.001/ω_b … 10/ω_b, ω_b the band edge of the loop's sensitivity bound)",
        json_schema_extra={"x-default-text": "nine T_i, log-spaced 0.001/ω_b … 10/ω_b "
                                             "(ω_b: the loop's bound band edge)"})


class Gains(Section):
    """As-built gains to check instead of designing (e.g. eq. 2.38's, units stated)."""

    inner: Q("inner_gain", "C_h: valve command per N of force error", gt=0)
    outer: Q("speed_gain", "C_v: N of F_σ per rad/s of generator-speed error", gt=0)
    inner_integral_time: Optional[Q("time", "T_i of C_h (PI)", gt=0)] = None
    outer_integral_time: Optional[Q("time", "T_i of C_v (PI)", gt=0)] = None


class WhtcSpeeds(Section):
    """The engine speeds of the WHTC's denormalization (UN GTR No. 4; the idle speed is
    engine.speeds.idle): n = n_norm/100 (0.45 n_lo + 0.45 n_pref + 0.1 n_hi − n_idle) 2.0327
    + n_idle."""

    low_speed: Q("angular_speed", "n_lo: the lowest speed with 55 % of the maximum power", ge=1 * RPM, why=SLOW)
    preferred_speed: Q("angular_speed", "n_pref: the engine's preferred speed", ge=1 * RPM, why=SLOW)
    high_speed: Q("angular_speed", "n_hi: the highest speed with 70 % of the maximum power", ge=1 * RPM, why=SLOW)


class AccelerationSensor(Section):
    """How the controller sees the engine acceleration — the ω̇_e of the feedforward's shift
    rate ṙ_d = −r ω̇_e/ω_e and of the arrangement switch (docs/models.md §11.3).  ``filtered``:
    the engine speed sampled every step, ``delay`` late, differenced and passed through a
    first-order low-pass of ``time_constant``; ``ideal``: the cycle's exact derivative."""

    kind: Literal["filtered", "ideal"] = "filtered"
    time_constant: Q("time", "Time constant of the derivative's first-order filter (0: none)",
                     ge=0, usual=(0.0, 0.2), source="speed-derivative filters of engine and "
                     "transmission controllers: 5 … 50 ms") = SIM_SENSOR_FILTER
    delay: Q("time", "Delay of the speed signal (sensor, sampling, bus), in whole steps",
             ge=0, usual=(0.0, 0.05), source="crank-speed sensing and a CAN frame: 1 … 20 "
             "ms") = SIM_SENSOR_DELAY


def _range(kind, what, **bounds):
    return Optional[list[Q(kind, what, **bounds)]]


class UncertaintySpec(Section):
    """The plant's deviations from the controller's model (docs/models.md §11.5): each a range
    [lo, hi]; the verdict is the worst over the nominal plant and every corner of the box
    (2^k plants for the k ranges given), each run through the envelope set."""

    plant_shift_scale: _range("dimensionless", "The plant's shift rate / the model's", gt=0) = \
        Field(None, min_length=2, max_length=2)
    kappa_error: _range("dimensionless", "The plant's κ relative to the κ model's (-5 %: 5 % "
                        "lower)", gt=-0.5, lt=0.5) = Field(None, min_length=2, max_length=2)
    valve_gain: _range("level", "The valves' static gain relative to the model's G_h",
                       gt=-40, lt=40) = Field(None, min_length=2, max_length=2)
    valve_delay: _range("time", "The valves' delay (rounded outward to whole steps)", ge=0,
                        le=1.0) = Field(None, min_length=2, max_length=2)
    traction_coefficient: _range("dimensionless", "The plant's μ (the controller clamps for "
                                 "variator.traction_coefficient)", gt=0, lt=1) = \
        Field(None, min_length=2, max_length=2)


class EnvelopeSpec(Section):
    """The envelope runs (docs/models.md §11.4): per load case idle → over-speed → idle at the
    hydraulics acceleration table's rates (engine.max_acceleration without one, and at most
    it), a slow ramp both ways at the rated case, and load steps between every two load cases
    at idle and at over-speed."""

    hold: Q("time", "Time held at each end of a ramp and at each load", gt=0, le=60) = \
        SIM_ENVELOPE_HOLD
    slow_rate: Q("angular_acceleration", "Rate of the slow ramp across the band", gt=0,
                 le=100 * RPM) = SIM_ENVELOPE_SLOW
    load_step_time: Q("time", "Time a load step takes, linearly (0: a step)", ge=0, le=60) = 0.0
    corner_time: Q("time", "Time over which the engine's acceleration changes at a ramp's "
                   "start and end, linearly (0: a step of ω̇_e)", ge=0, le=5) = 0.0


class SimulationSpec(Section):
    """Closed-loop drive-cycle simulation of the CS-PTO (the control stage's design in time)."""

    cycle: str = Field("whtc", min_length=1, description="'whtc' (bundled, UN GTR No. 4) or a "
                       "CSV file with time_s, engine_speed_rpm and optionally load_power_kw, "
                       "relative to the spec")
    whtc: Optional[WhtcSpeeds] = None
    start: Q("time", "Start of the cycle segment run", ge=0) = 0.0
    duration: Optional[Q("time", "Length of the segment run (omit: to the cycle's end)",
                         gt=0)] = None
    step: Optional[Q("time", "Fixed integration step (omit: from the valve delay and the "
                             "inner loop's crossover)", gt=0)] = None
    output_interval: Q("time", "Spacing of the time series written and drawn; the metrics use "
                               "every step", gt=0) = 0.05
    valve: Optional[str] = Field(None, description="The control.valve point simulated (omit: "
                                 "the first; it must be parametric)")
    feedforward: bool = Field(True, description="Appendix A.1's shift-force feedforward from "
                              "the engine acceleration (false: the steady F_σ of the start)")
    shift_deadband: Q("angular_acceleration", "Engine acceleration beyond which the strategy "
                      "changes arrangement: down-shift above it, up-shift / hold below its "
                      "negative", ge=0) = 10 * RPM
    allowed_time_outside: Q("time", "Time the generator speed may spend outside "
                            "load.tolerance", ge=0) = 0.0
    switch_blend: Q("time", "Time over which the commanded forces move from one arrangement "
                    "to the other at a switch (0: a step, as A.1 writes it)", ge=0) = 0.0
    plant_shift_scale: Q("dimensionless", "The plant's shift rate relative to the "
                         "controller's model (1: the same model; 0.7: the variator shifts 30 % "
                         "slower than the controller thinks)", gt=0) = 1.0
    shift_fallback: Literal["hold"] = Field(
        "hold", description="What stands in where the shift model does not hold (not "
        "physical, or outside its fitted ratio range): 'hold', its constants held at their "
        "last valid value (docs/models.md §5.1); the hydraulics stage's shift pressures use "
        "the same")
    floor_margin: Q("dimensionless", "How far above the required safety factor the "
                    "controller commands the speed-side floor (its pressure loop follows a "
                    "moving force with a lag)", ge=0, lt=1) = 0.0
    acceleration_sensor: AccelerationSensor = AccelerationSensor()
    envelope: EnvelopeSpec = EnvelopeSpec()
    uncertainty: Optional[UncertaintySpec] = None


class WaiverSpec(Section):
    """An accepted finding: a check (id or fnmatch pattern, e.g. ``clamping.kappa_range.*``)
    that may fail without failing the run, with the reason it is accepted. Shown as waived in
    every output; past ``expires`` the waiver is itself a failure; one that matches no failing
    check is a warning."""

    check: str = Field(min_length=1, description="Check id or pattern (* ? [..]) it waives")
    reason: str = Field(min_length=3, description="Why the finding is accepted (shown with it)")
    expires: Optional[datetime.date] = Field(None, description="Date after which the waiver "
                                             "fails the run (YYYY-MM-DD)")
    owner: Optional[str] = Field(None, description="Who accepted it")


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


def _clamping_spec():
    """ClampingSpec: eq. 2.27's constants, the κ model by name and a section per model."""
    kappa = {}
    for cls in KAPPA_MODELS:
        if cls.section:
            kappa[cls.section] = ((Optional[cls.Params], None) if cls.params_required
                                  else (cls.Params, cls.Params()))
    return create_model(
        "ClampingSpec", __base__=Section,
        __doc__="Absolute safety strategy, eq. 2.27: F_κ,d = cos β (τ_s + c_s τ_max) / (2 μ R_s).",
        c_s=(Q("dimensionless", "Safety constant c_s", ge=0), ...),
        tau_max=(Q("torque", "Torque τ_max of the absolute reserve (secondary shaft)", gt=0), ...),
        required_safety_factor=(Q("dimensionless", "Least safety factor s_f on every pulley: a "
                                  "margin on top of the physical s_f ≥ 1", ge=1,
                                  why="a pulley below s_f = 1 slips; the factor is a margin "
                                      "on top of that, never a replacement",
                                  usual=(1.1, 2.0), source="CVT practice: 1.2 … 1.5; at 1.0 the "
                                  "clamped pulley sits at the slip limit itself (Ψ = 1), where any "
                                  "deviation of its force from the command slips it"), ...),
        kappa_model=(Literal[KAPPA_MODELS.names()], "fit"),
        **kappa,
        speed_side_floor=(bool, Field(
            False, description="Never command the speed-controlled (σ) side below "
            "required_safety_factor · F_min; raise the other side to keep the ratio")))


def _shift_model_params():
    """Per-variator constants of every registered shift model (series CVT)."""
    fields = {}
    for cls in SHIFT_MODELS:
        fields.update(cls.scvt_fields)
    return create_model(
        "ShiftModelParams", __base__=Section,
        __doc__="Per-variator constants of the shift models (eq. 2.14, 4.14–4.20).  A constant "
                "left out is identified from the Ide model at ``shift_models.calibrate_at`` (the "
                "models then agree there and their spread elsewhere is their structural "
                "difference).", **fields)


def _control_spec():
    """ControlSpec: the shift model by name (those with a single-variator form) and a section
    per such model, then the loop design's settings."""
    models = [cls for cls in SHIFT_MODELS if cls.section]
    sections = {cls.section: (Optional[cls.Params], Field(
        None, description=f"Parameters of shift model {cls.name!r} ({cls.equation})"))
        for cls in models}
    return create_model(
        "ControlSpec", __base__=Section,
        __doc__="Shift dynamics and controller design (section 2.4, appendix A).",
        shift_model=(Literal[tuple(c.name for c in models)], Field(
            "ide", description="Shift model linearized in the speed loop (by name)")),
        **sections,
        grid=(OperatingGrid, OperatingGrid()),
        valve=(list[ValveSpec], Field(min_length=1, max_length=50)),
        bounds=(Bounds, Bounds()),
        margins=(Margins, Margins()),
        inner=(ControllerSpec, ControllerSpec()),
        outer=(ControllerSpec, ControllerSpec()),
        gains=(Optional[Gains], None),
        frequency_points=(int, Field(100, ge=20, le=2000, description="Frequencies per decade "
                                     "(log part; the bands' edges are added exactly)")))


def _build() -> SimpleNamespace:
    ClampingSpec = _clamping_spec()
    ShiftModelParams = _shift_model_params()

    class ShiftModelsSpec(Section):
        """Shift-model comparison (section 4.3–4.4): the overall ṙ each model predicts."""

        A: ShiftModelParams
        B: ShiftModelParams
        calibrate_at: ShiftPoint
        evaluate_at: list[ShiftPoint] = Field(min_length=1, max_length=200)
        force_offset: Q("force", "Actuated primary force above its equilibrium (the shift force)")
        load_case: Optional[str] = None

    ControlSpec = _control_spec()

    class PtoSpec(Section):
        """Layout 'pto': engine → belt drive → variator → belt drive → generator (ch. 2)."""

        REQUIRED: ClassVar[tuple] = ("load", "variator")
        SHAFTS: ClassVar[tuple] = ("engine", "primary", "secondary", "generator", "electric")

        name: str = ""
        layout: Literal["pto"] = "pto"
        engine: EngineSpec
        load: LoadSpec = Field(description="The driven load")
        load_cases: list[LoadCase] = Field(min_length=1, max_length=50)
        drive: DriveSpec = DriveSpec()
        variator: VariatorSpec = Field(description="The variator")
        clamping: ClampingSpec
        actuation: ActuationSpec
        requirements: RequirementsSpec = RequirementsSpec()
        hydraulics: Optional[HydraulicsSpec] = None
        control: Optional[ControlSpec] = None
        simulation: Optional[SimulationSpec] = None
        waive: list[WaiverSpec] = Field([], description="Accepted findings, each with its reason")

    class ScvtSpec(Section):
        """Layout 'scvt': engine → variator A → intermediate shaft → variator B (ch. 4)."""

        REQUIRED: ClassVar[tuple] = ("variators",)
        SHAFTS: ClassVar[tuple] = ()

        name: str = ""
        layout: Literal["scvt"]
        engine: EngineSpec
        load: Optional[LoadSpec] = Field(None, description="A constant-speed load (or a driveline)")
        load_cases: list[LoadCase] = Field(min_length=1, max_length=50)
        variators: SeriesVariators = Field(description="Variators A and B")
        driveline: Optional[DrivelineSpec] = Field(None, description="The application (or a load)")
        servo_pumps: Optional[ServoPumps] = Field(None, description="Servo-pump actuation")
        shift_models: Optional[ShiftModelsSpec] = Field(None, description="Shift-model spread")
        clamping: ClampingSpec
        actuation: ActuationSpec
        requirements: RequirementsSpec = RequirementsSpec()
        waive: list[WaiverSpec] = Field([], description="Accepted findings, each with its reason")

    layouts = {"pto": PtoSpec, "scvt": ScvtSpec}
    Spec = Annotated[Union[PtoSpec, ScvtSpec], Field(discriminator="layout")]
    return SimpleNamespace(ClampingSpec=ClampingSpec, ShiftModelParams=ShiftModelParams,
                           ShiftModelsSpec=ShiftModelsSpec, ControlSpec=ControlSpec,
                           PtoSpec=PtoSpec, ScvtSpec=ScvtSpec, layouts=layouts, Spec=Spec)


_CURRENT: tuple | None = None


def current() -> SimpleNamespace:
    """The spec models for the models registered now (rebuilt after a registration)."""
    global _CURRENT
    key = (KAPPA_MODELS.version, SHIFT_MODELS.version)
    if _CURRENT is None or _CURRENT[0] != key:
        _CURRENT = (key, _build())
    return _CURRENT[1]


def layout_of(data) -> str:
    """The layout a spec's data asks for ('pto' when it does not say)."""
    return data.get("layout", "pto") if isinstance(data, dict) else "pto"


def __getattr__(name):   # Spec, PtoSpec, ClampingSpec, …: the current ones
    ns = current()
    if hasattr(ns, name):
        return getattr(ns, name)
    raise AttributeError(name)
