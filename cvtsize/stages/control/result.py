"""The control stage's result types: an operating point of the speed loop, a valve point of
the pressure loop, a loop's design, and the stage's result; how a point is named in messages.

Units are SI inside; ``quantity`` declares each field's display unit (results.py).
"""
from __future__ import annotations

from dataclasses import field

import numpy as np

from ...records import dataclass
from ...results import NOJSON, StageResult, quantity
from ...units import fmt

NAME = "control"
TITLE = "Control: shift dynamics, pressure and speed loops (section 2.4, eq. 2.17–2.38)"

INNER_UNIT, OUTER_UNIT = "1/N", "N/(rad/s)"
DIRECTIONS = ("up", "down")
NAN = float("nan")


@dataclass
class OperatingPoint:
    direction: str
    valid: bool
    excluded: str                          # why it is left out of the design ("" if not)
    kappa_in_range: bool
    open_loop_unstable: bool
    arrangement: str = ""                  # A.1's up/down, or floored (the σ side at its floor)
    arrangement_reason: str = ""           # why that arrangement at this point
    stable: bool | None = None             # at the chosen / as-built gains (evaluation)
    passed: bool | None = None
    worst_bound: str = ""                  # which outer bound has the least margin
    engine_speed: float = quantity("rpm", default=NAN)
    engine_acceleration: float = quantity("rpm/s", default=NAN)
    ratio: float = quantity("-", default=NAN)
    sigma: float = quantity("1/(rad*N)", "σ_Ide(r), table 2.1", default=NAN)
    kappa: float = quantity("-", default=NAN)
    psi_secondary: float = quantity("-", default=NAN)
    force_held: float = quantity("kN", "the held pulley's force: F_κ (eq. 2.27), or s_f,req "
                                       "F_min where floored, or its zero-pressure force "
                                       "c_f ω² + F_k where that is higher", default=NAN)
    force_sigma: float = quantity("kN", "the speed-controlled pulley's steady F_σ (A.25/A.26)",
                                  default=NAN)
    force_primary: float = quantity("kN", default=NAN)
    force_secondary: float = quantity("kN", default=NAN)
    safety_primary: float = quantity("-", "F_p/F_min", default=NAN)
    safety_secondary: float = quantity("-", "F_s/F_min", default=NAN)
    pressure_primary: float = quantity("bar", "commanded chamber pressure (eq. 2.8)", default=NAN)
    pressure_secondary: float = quantity("bar", "commanded chamber pressure (eq. 2.9)",
                                         default=NAN)
    m1: float = quantity("1/s", "∂ω̇_g/∂ω_g", default=NAN)
    m2: float = quantity("1/s", "∂ω̇_g/∂ω_e", default=NAN)
    m3: float = quantity("-", "∂ω̇_g/∂ω̇_e = ω_g/ω_e", default=NAN)
    m4: float = quantity("rad/s^2/N", "∂ω̇_g/∂F_σ", default=NAN)
    m5: float = quantity("rad/s^2/(N*m)", "∂ω̇_g/∂τ_s", default=NAN)
    speed_sensitivity: float = quantity("dB", "worst |S_v| in its band", default=NAN)
    speed_sensitivity_frequency: float = quantity("Hz", default=NAN)
    disturbance_sensitivity: float = quantity("dB", "worst |S_d| in its band", default=NAN)
    disturbance_sensitivity_frequency: float = quantity("Hz", default=NAN)
    speed_margin: float = quantity("dB", "bound − worst |S_v| (> 0: met)", default=NAN)
    disturbance_margin: float = quantity("dB", "bound − worst |S_d| (> 0: met)", default=NAN)
    gain_margin_upper: float = quantity("dB", "how far the gain may rise before a pole crosses "
                                              "(null: no limit)", default=NAN)
    gain_margin_lower: float = quantity("dB", "how far it may fall (null: no limit, the open "
                                              "loop is stable)", default=NAN)
    phase_margin: float = quantity("deg", default=NAN)
    crossover: float = quantity("Hz", default=NAN)


@dataclass
class ValvePoint:
    name: str
    source: str
    stable: bool | None
    passed: bool | None
    delay: float = quantity("ms")
    sensitivity: float = quantity("dB", "worst |S_h| in its band", default=NAN)
    sensitivity_frequency: float = quantity("Hz", default=NAN)
    margin: float = quantity("dB", "bound − worst |S_h| (> 0: met)", default=NAN)
    gain_margin_upper: float = quantity("dB", "null: no limit", default=NAN)
    gain_margin_lower: float = quantity("dB", "null: no limit", default=NAN)
    phase_margin: float = quantity("deg", default=NAN)
    crossover: float = quantity("Hz", default=NAN)
    # the Nyquist count's closed-loop RHP poles, and why a measured FRF cannot certify the
    # loop ("" if it can): in the checks' messages, not in the JSON result
    unstable_poles: int = field(default=0, metadata=NOJSON)
    unproven: str = field(default="", metadata=NOJSON)
    note: str = field(default="", metadata=NOJSON)     # e.g. a measured negative static gain


@dataclass
class LoopDesign:
    loop: str                  # inner | outer
    structure: str             # P | PI
    mode: str                  # design | check
    gain_unit: str
    feasible: bool
    reason: str                # why this gain (design) / where it falls short
    limits: list[str]          # what bounds the feasible set, or what makes it empty
    # feasible K intervals [lo, hi] (design) and the gain used (recommended or as built),
    # both SI, in the unit ``gain_unit`` names
    intervals: list[list[float]] = field(metadata={"unit_field": "gain_unit"})
    gain: float = field(default=float("nan"), metadata={"unit_field": "gain_unit"})
    integral_time: float = quantity("s", "PI only", default=float("nan"))
    shortfall: float = quantity("dB", "most-violated requirement at the best gain (design)",
                                default=float("nan"))


@dataclass
class ControlResult(StageResult):
    model: str
    strategy: str
    sigma_source: str
    sigma_zero_ratios: list[float]     # where σ_Ide changes sign inside UD … OD
    kappa_model: str
    load_case: str
    bounds: list[dict]
    frequency_count: int
    frequency_note: str
    valves: list[ValvePoint]
    points: list[OperatingPoint]
    inner: LoopDesign
    outer: LoopDesign
    load_speed: float = quantity("rpm")
    torque_secondary: float = quantity("N*m")
    frequency_min: float = quantity("Hz")
    frequency_max: float = quantity("Hz")
    gain_margin_required: float = quantity("dB")
    phase_margin_required: float = quantity("deg")
    # figures only (not in JSON): |S| over the grid
    freq: np.ndarray = field(default=None, metadata=NOJSON)
    s_h: np.ndarray = field(default=None, metadata=NOJSON)
    s_v: np.ndarray = field(default=None, metadata=NOJSON)
    s_d: np.ndarray = field(default=None, metadata=NOJSON)


def point_label(p) -> str:
    """"up 550 rpm -600 rpm/s": an operating point in messages."""
    return (f"{p.direction} {fmt(p.engine_speed, 'rpm', '.0f')} "
            f"{fmt(p.engine_acceleration, 'rpm/s', '+.0f')}")


def point_list(ps, n=6):
    """The first ``n`` points' labels, and how many more."""
    s = ", ".join(point_label(p) for p in ps[:n])
    return s + (f" … (+{len(ps) - n})" if len(ps) > n else "")


def least_gm(x) -> float:
    """The smaller of the upper and lower gain margins [dB] (of a point, valve or dict)."""
    get = x.get if isinstance(x, dict) else (lambda k: getattr(x, k))
    return min(get("gain_margin_upper"), get("gain_margin_lower"))
