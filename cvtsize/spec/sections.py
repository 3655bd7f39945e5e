"""Spec sections of a cvtsize file that the layouts share or the PTO declares: engine,
load, load cases, belt drives, variator, actuation, requirements, hydraulics, waivers.  SI
after loading; every number a quantity field (cvtsize/fields.py).  The model families' and
the layouts' sections are built in spec/model.py."""
# no `from __future__ import annotations`: the sections read their annotations as objects

import datetime
from typing import Literal, Optional, Union

from ..section import Field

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
