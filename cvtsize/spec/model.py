"""The spec: the section models of a cvtsize YAML file (cvtsize/section/).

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
# no `from __future__ import annotations`: the sections read their annotations as objects

from types import SimpleNamespace
from typing import ClassVar, Literal, Optional, Union

from ..section import Field, create_model

from ..fields import RPM, Q, Section
from ..models.kappa import REGISTRY as KAPPA_MODELS
from ..models.shift import REGISTRY as SHIFT_MODELS
from ..defaults import (SIM_ENVELOPE_HOLD, SIM_ENVELOPE_SLOW, SIM_SENSOR_DELAY,
                        SIM_SENSOR_FILTER)
from .control_sections import (Bound, Bounds, ControllerSpec, Gains, Margins, OperatingGrid,  # noqa: F401
                               Resonance, ValveSpec)
from .scvt_sections import (SeriesVariators, DrivelineSpec, ServoPump, ServoPumps, ShiftPoint)  # noqa: F401
from .sections import (EngineSpeeds, EngineSpec, LoadSpec, LoadCase, BeltDrive, DriveSpec, VariatorSpec, PistonGeometry, Spring, PulleyActuation, ActuationSpec, RequirementsSpec, AccelerationTable, PumpSpec, LinePressure, Baseline, HydraulicsSpec, WaiverSpec, SLOW)  # noqa: F401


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


def _clamping_spec():
    """ClampingSpec: eq. 2.27's constants, the κ model by name and a section per model."""
    kappa = {}
    for cls in KAPPA_MODELS:
        if cls.section:
            kappa[cls.section] = ((Optional[cls.Params], None) if cls.params_required
                                  else (cls.Params, cls.Params()))
    return create_model(
        "ClampingSpec", __base__=Section, __module__=__name__,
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
        "ShiftModelParams", __base__=Section, __module__=__name__,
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
        "ControlSpec", __base__=Section, __module__=__name__,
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
    Spec = Union[PtoSpec, ScvtSpec]     # a union on ``layout`` (validate_data picks the branch)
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
