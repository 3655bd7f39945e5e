"""The control stage's grids: the operating grid of eq. 2.18 (ω_e × ω̇_e at the grid's
generator speed and load case) and the frequency grid of the loop analysis (every band, and
past the last crossover of every gain searched, in steps that resolve the valve delay).

Defaults (cvtsize/defaults.py): CONTROL_GRID_BELOW_BAND, CONTROL_GRID_PAST_BAND (the grid's
span around the bands, physics.control.grid_start / past_band), CONTROL_COARSE_TOP,
CONTROL_COARSE_POINTS (the coarse search grid).
"""
from __future__ import annotations

import math

import numpy as np

from ...defaults import CONTROL_COARSE_POINTS, CONTROL_COARSE_TOP, CONTROL_ROLL_OFF
from ...models.shift import REGISTRY as SHIFT_MODELS
from ...physics import control as ctl
from ...records import dataclass
from ..build import Valve, pto_secondary_torque


# --- the operating grid ------------------------------------------------------------------
@dataclass
class Grid:
    w_g: float               # generator speed [rad/s]
    case: object             # the load case
    tau_s: float             # its secondary torque [N·m]
    we: np.ndarray           # engine speed per point [rad/s]
    ae: np.ndarray           # engine acceleration per point [rad/s²]
    r: np.ndarray            # ratio needed per point [-]
    in_ratio: np.ndarray     # inside UD … OD


def operating_grid(spec, kin, loop) -> Grid:
    """The operating grid of eq. 2.18 at the grid's generator speed and load case."""
    c = spec.control
    w_g = c.grid.load_speed or spec.load.speed
    case = (next(lc for lc in spec.load_cases if lc.name == c.grid.load_case)
            if c.grid.load_case else next(lc for lc in spec.load_cases if lc.kind == "continuous"))
    tau_s = float(pto_secondary_torque(case, spec, kin, np.ones(1))[0][0])
    if case.power is not None:     # a power case: the torque at this grid's generator speed
        tau_s *= spec.load.speed / w_g
    we, ae = np.meshgrid(np.asarray(c.grid.engine_speed), np.asarray(c.grid.engine_acceleration),
                         indexing="ij")
    we, ae = we.ravel(), ae.ravel()
    r = loop.ratio(w_g, we)
    in_ratio = (r >= kin.ud * (1 - 1e-9)) & (r <= kin.od * (1 + 1e-9))
    return Grid(w_g, case, tau_s, we, ae, r, in_ratio)


# --- the frequency grid -------------------------------------------------------------------
@dataclass
class Freq:
    """The frequency grid and the valve responses on it (and on a coarse search grid)."""

    valves: list             # build.Valve per valve point
    coarse: np.ndarray       # [rad/s] coarse log grid for the caps and the grid's top
    Hc: np.ndarray           # G_h on it (valves, coarse)
    w_lo: float
    w_top: float
    t_max: float             # largest valve delay [s]
    edges: list              # the bounds' band edges (on the grid exactly)
    data_end: list           # last measured frequency of every FRF valve
    inner_cap: float
    w: np.ndarray = None
    H: np.ndarray = None

    def regrid(self, w_top, points):
        self.w_top = w_top
        self.w = ctl.frequency_grid(self.w_lo, w_top, self.t_max, points, anchors=self.edges)
        self.H = np.array([v.response(self.w) for v in self.valves])


def frequencies(c, base) -> Freq:
    """Every band, and past the last crossover of every gain searched.

    The gains searched are capped at CONTROL_STABILITY_HEADROOM× the largest gain of the
    first two crossings of the negative real axis (beyond them a delayed loop is unstable) and
    at CONTROL_GAIN_HEADROOM× the bounds' need; a coarse log grid finds where
    K_cap |L0| < CONTROL_ROLL_OFF.
    """
    b = c.bounds
    bands = [b.inner_sensitivity, b.speed_sensitivity, b.disturbance_sensitivity]
    w_lo = ctl.grid_start([x.below for x in bands])
    w_band = max(ctl.past_band(x.below) for x in bands)
    coarse = np.geomspace(w_lo, CONTROL_COARSE_TOP, CONTROL_COARSE_POINTS)
    valves = [Valve(v, base) for v in c.valve]
    Hc = np.array([v.response(coarse) for v in valves])
    data_end = [v.data_end for v in valves if v.data_end is not None]
    need_h = 1 / (10 ** (b.inner_sensitivity.max / 20))
    inner_cap = ctl.search_cap(Hc, coarse, need_h, b.inner_sensitivity.below)
    w_top = max(ctl.grid_top(Hc, coarse, inner_cap), w_band)
    if data_end:   # measured data: the grid ends with the data; gains still loud there are unproven
        w_top = min(w_top, min(data_end))
        inner_cap = min(inner_cap, CONTROL_ROLL_OFF / float(np.max(np.abs(
            np.array([v.response(np.array([w_top])) for v in valves])))))
    t_max = max((v.delay for v in c.valve), default=0.0)
    bounded_grid(c, w_lo, w_top, t_max)
    fq = Freq(valves, coarse, Hc, w_lo, w_top, t_max, [x.below for x in bands], data_end,
               inner_cap)
    fq.regrid(w_top, c.frequency_points)
    return fq


def bounded_grid(c, w_lo, w_top, t_max, outer=False):
    """The grid must reach where the loop has lost its gain, in steps that resolve the delay:
    a valve that never rolls off (a pure gain with a delay), or a shift model whose constants
    make the speed loop far faster than any variator, would need hundreds of thousands of
    frequencies — a spec problem at control.valve or at the shift model's section, with the
    limit in the message."""
    from ...spec.consistency import MAX_FREQUENCIES   # one limit, checked there first
    from ...spec.errors import SpecProblem

    n = ctl.grid_size(w_lo, w_top, t_max, c.frequency_points)
    if n <= MAX_FREQUENCIES:
        return
    said = (f"the {'speed' if outer else 'pressure'} loop keeps its gain up to "
            f"{w_top / (2 * math.pi):.3g} Hz, so the frequency grid would need {n} points "
            f"(limit {MAX_FREQUENCIES}, the {t_max * 1e3:.3g} ms delay resolved)")
    if outer:
        section = SHIFT_MODELS.get(c.shift_model).section
        raise SpecProblem(("control", section), said + (
            f": the shift model's constants (control.{section}) make the ratio respond far "
            "faster than a variator does (σ_Ide of table 2.1: |c_m|, |c_n| ≤ 2e-6 1/(rad·N))"))
    raise SpecProblem(("control", "valve"), said + (
        ": give the valve the poles it has (fig. 2.14 rolls off from about 5 Hz)"))

