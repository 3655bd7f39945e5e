"""The simulation kernel's typed records: what it reads and what it writes (numpy only).

Parameters — named tuples of numbers, grouped by what they describe; the kernel reads
``p.<group>.<field>``:

    Params(run, drive, variator, clamping, strategy, primary, secondary, loops, pump, grid)

Tables and inputs — named tuples of arrays: ``Inputs`` (the cycle per step), ``Plant`` (what
the variator and its valves are: geometry, the shift model's constants, κ maps, the valve's
state space), ``Controller`` (what the controller believes: the shift model's constants for
its feedforward, the κ maps its strategy reads).  A plant that is not the controller's model
(issue 20's uncertainty corners) is another Plant for the same Controller.

Outputs — ``Out(series, metrics, state)``: the time series (CHANNELS), the metrics of the
whole run (a structured record, METRICS its fields) and the loop's state at the end (STATE).

``make(cls, **values)`` builds a record with every field given exactly once, each cast to its
declared type: a field whose type changed (an int where a float was) would compile another
kernel.
"""
from __future__ import annotations

from typing import NamedTuple, get_type_hints

import numpy as np


class Run(NamedTuple):
    dt: float            # [s] the fixed step
    every: int           # a time-series row every this many steps
    r_init: float        # [-] the ratio at the start
    plant_scale: float   # the plant's shift rate / the model's (simulation.plant_shift_scale)


class Drive(NamedTuple):
    r_bi: float          # initial belt ratio [-]
    r_bf: float          # final belt ratio [-]
    eta_bf: float        # final belt efficiency [-]
    w_ref: float         # generator target speed [rad/s]
    tol: float           # its tolerance [-]
    idle: float          # engine idle … [rad/s]
    over: float          # … long-term over-speed [rad/s]


class Variator(NamedTuple):
    ud: float            # ratio end stops [-]
    od: float
    t2: float            # 2 tan β [-] (β the half sheave angle): axial travel per radius
    cb: float            # cos β / (2 μ) [-] (eq. 2.5) with the design's μ: the controller's F_min
    slip_scale: float    # μ_plant / μ_design: the plant's s_f = the design's × this (slip, Ψ_s)


class Clamping(NamedTuple):
    cstm: float          # c_s τ_max [N·m], the shift margin of eq. 2.27
    s_req: float         # required safety factor [-]
    s_cmd: float         # the factor the speed-side floor is commanded at (≥ s_req)
    floor_on: bool       # the speed-side floor (§6)


class Strategy(NamedTuple):
    feedforward: bool    # A.1's shift-force feedforward, live
    deadband: float      # [rad/s²] of the arrangement switch
    blend: float         # [s] of the commanded forces after a switch
    ideal: bool          # the controller reads the cycle's exact ω̇_e (else its sensor's)
    sense_d: float       # the speed sensor's delay in steps (a fraction interpolated)
    sense_a: float       # the derivative filter's step coefficient 1 − exp(−h/τ_f) (1: none)


class Pulley(NamedTuple):
    A: float             # piston area [m²]
    cf: float            # centrifugal coefficient [N·s²]
    k0: float            # spring preload [N]
    kk: float            # spring stiffness [N/m]
    Rc: float            # running radius with the sheave closed [m]


class Loops(NamedTuple):
    Kh: float            # pressure loop PI [1/N · N]
    Ti_h: float          # [s] (0: P only)
    Kv: float            # speed loop PI [N·s/rad]
    Ti_v: float          # [s] (0: P only)
    delay_n: int         # the valve delay in whole steps
    p_cap: float         # the highest chamber pressure [Pa]
    p_min: float         # the lowest (0: a chamber cannot pull; −inf only to measure the
                         # effect of that limit)


class Pump(NamedTuple):
    has_pump: bool
    drive: int           # what turns it: 0 engine, 1 primary, 2 secondary, 3 generator, 4 own
    ratio: float         # its speed / its shaft's [-]
    speed: float         # [rad/s] when it has a drive of its own
    vd_eta: float        # displacement × volumetric efficiency [m³/rad·2π]
    q_fixed: float       # clutch + lubrication + leakage [m³/s]
    eta: float           # pump efficiency [-]
    line_fixed: bool     # a fixed line pressure (else regulated)
    line_value: float    # [Pa] when fixed
    line_margin: float   # [Pa] above the highest need, when regulated
    clutch_p: float      # [Pa]
    rating: float        # [Pa] the line's limit
    limit_flow: bool     # the shift rate within the pump's flow (False only to measure the
                         # effect of that limit)


class Grid(NamedTuple):
    r0: float            # the ratio grid of the tables: first ratio, step, points
    r_step: float
    n_r: int
    psi_step: float      # the Ψ grid, from 0
    n_psi: int


class Params(NamedTuple):
    run: Run
    drive: Drive
    variator: Variator
    clamping: Clamping
    strategy: Strategy
    primary: Pulley
    secondary: Pulley
    loops: Loops
    pump: Pump
    grid: Grid


class State(NamedTuple):
    """A shift model's state in the kernel: ShiftState's fields, as plain numbers."""
    r: float
    w_p: float
    w_s: float
    F_p: float
    F_s: float
    kappa: float
    dr_dxp: float
    d_dr_dxp: float      # not known in the kernel (NaN): for derivatives along r only


class Inputs(NamedTuple):
    w_e: np.ndarray      # engine speed per step [rad/s]
    dw_e: np.ndarray     # its derivative [rad/s²]
    P_load: np.ndarray   # load power at the generator shaft [W]


class Valve(NamedTuple):
    Ad: np.ndarray       # (n, n) the valve's discrete state space (Tustin)
    Bd: np.ndarray       # (n,)
    Cd: np.ndarray       # (n,)
    Dd: float
    inv: np.ndarray      # (n, n) (I − Ad)⁻¹: the steady state of a held command
    dc: float            # its static gain Cd (I − Ad)⁻¹ Bd + Dd


class Plant(NamedTuple):
    geo: np.ndarray      # (5, n_r): R_s, R_p, dR_p/dr, dR_s/dr, dr/dx_p
    coeff: np.ndarray    # (k, n_r): the shift model's constants (ShiftModel.constants)
    bad: np.ndarray      # (n_r,): 1 outside the shift model's validity (not physical, or
                         # outside its fit): there ``coeff`` holds the fallback's constants
    kappa: np.ndarray    # (n_r, n_psi): κ(r, Ψ_s)
    kappa_ok: np.ndarray  # 1 where κ has an equilibrium
    kappa_in: np.ndarray  # 1 inside the κ model's fitted range
    valve: Valve


class Controller(NamedTuple):
    coeff: np.ndarray    # (k, n_r): the shift model's constants its feedforward uses
    kappa: np.ndarray    # (n_r, n_psi): κ(r, Ψ) of its strategy
    kappa_p: np.ndarray  # κ with the primary's Ψ_p (the clamped primary, §6)


#: metrics of the whole run, every step (fields of ``Out.metrics``)
METRICS = (
    "max_dev", "sum_dev2", "t_outside", "t_out_band", "sf_p_min", "t_sf_p_min", "sf_s_min",
    "t_sf_s_min", "p_p_max", "p_s_max", "t_p_zero", "t_p_line", "t_flow", "t_stop", "t_slip",
    "t_invalid", "t_kappa_out", "energy", "n_steps", "t_no_kappa", "line_max", "t_max_dev",
    "t_below_req", "t_models_out")
METRICS_DTYPE = np.dtype([(name, np.float64) for name in METRICS], align=True)

#: the loop's state (``Out.state``): the ratio and its last rate, the arrangement (and the one
#: it blends from, and for how long), the speed loop's integral, the pressure loops' integrals
#: and chamber forces (primary, secondary), the delay lines' position, the σ force and its κ
#: (eq, κ) of up and down: [2 a], [2 a + 1]; the next time-series row and its step;
#: whether the valves have their start (the steady state of the first commands); the
#: controller's ω̇_e (its filter's output)
STATE_DTYPE = np.dtype([
    ("r", np.float64), ("rdot_old", np.float64), ("a", np.int64), ("a_old", np.int64),
    ("blend_left", np.float64), ("I_v", np.float64), ("I_h", np.float64, (2,)),
    ("y", np.float64, (2,)), ("idx", np.int64), ("eqs", np.float64, (4,)),
    ("row", np.int64), ("next_row", np.int64), ("started", np.bool_),
    ("dw_c", np.float64)], align=True)

#: time-series channels (columns of ``Out.series``)
CHANNELS = ("time_s", "engine_speed", "engine_acceleration", "ratio", "generator_speed",
            "deviation", "force_primary", "force_secondary", "pressure_primary",
            "pressure_secondary", "line_pressure", "safety_primary", "safety_secondary",
            "arrangement", "power", "flags", "pump_flow", "acceleration_sensed",
            "command_primary", "command_secondary", "load_power")

#: flags (bit field of the time series)
F_SLIP, F_FLOW, F_STOP, F_ZERO, F_LINE, F_INVALID, F_KAPPA = 1, 2, 4, 8, 16, 32, 64


class Out(NamedTuple):
    series: np.ndarray   # (rows, CHANNELS)
    metrics: np.ndarray  # (1,) METRICS_DTYPE
    state: np.ndarray    # (1,) STATE_DTYPE
    ring: np.ndarray     # (2, max(delay_n, 1)) the delay lines (primary, secondary)
    x: np.ndarray        # (3, n) the valves' states (primary, secondary; a scratch row)
    c_plant: np.ndarray  # (k,) the plant's shift-model constants at a step (scratch)
    c_ctrl: np.ndarray   # (k,) the controller's


_NUMPY = {float: np.float64, int: np.int64, bool: np.bool_}


def _dtype(cls) -> np.dtype:
    """The structured dtype of a record class (a group: one sub-record per field)."""
    return np.dtype([(n, _NUMPY.get(t) or _dtype(t)) for n, t in get_type_hints(cls).items()],
                    align=True)


#: Params as one structured record: what the kernel receives (a pointer, cheap to pass on)
PARAMS_DTYPE = _dtype(Params)


def packed(params: Params) -> np.ndarray:
    """``params`` as a (1,) PARAMS_DTYPE array (the kernel reads p = its element 0)."""
    return np.array([tuple(tuple(group) for group in params)], dtype=PARAMS_DTYPE)


def make(cls, **values):
    """A ``cls`` record with every field given exactly once, cast to its declared type."""
    types = get_type_hints(cls)
    missing = [n for n in types if n not in values]
    extra = [n for n in values if n not in types]
    if missing or extra:
        raise KeyError(f"{cls.__name__}: missing {missing}, unknown {extra}")
    return cls(**{n: _cast(t, values[n]) for n, t in types.items()})


def _cast(t: type, v):
    """A field's value as its type (float, int, bool) says; a non-whole number for an int is
    an error, not a truncation."""
    if t is int and v != int(v):
        raise ValueError(f"{v!r} is not a whole number")
    return t(v)


def outputs(rows: int, plant: Plant, ctrl: Controller, delay_n: int) -> Out:
    """Zeroed output records for a run of ``plant`` and ``ctrl`` writing ``rows`` time-series
    rows, with a delay line of ``delay_n`` steps."""
    return Out(np.zeros((rows, len(CHANNELS))), np.zeros(1, METRICS_DTYPE),
               np.zeros(1, STATE_DTYPE), np.zeros((2, max(delay_n, 1))),
               np.zeros((3, plant.valve.Ad.shape[0])), np.zeros(plant.coeff.shape[0]),
               np.zeros(ctrl.coeff.shape[0]))
