"""Stage 4 — hydraulic actuation: shift speeds, flows, pump, line pressure, power.

Runs when the spec has a ``hydraulics`` section (section 2.3.2; docs/models.md §6, §9).

* Shift demand: ṙ = −r ω̇_e/ω_e holds the generator speed; ẋ = 2 tan β (dR/dr) ṙ
  with dR/dr from the solved geometry.  An accelerating engine down-shifts: the
  secondary piston fills (A_s ẋ_s) while the primary empties; a decelerating
  one up-shifts and fills the primary.  The pump supplies the filling chamber.
* Flows: shift flow + clutch + lubrication + leakage; a fixed-displacement pump
  Q = V_d n η_vol on the shaft that drives it; 'auto' displacement is the
  smallest that covers the demand with the margin at every operating point.
* Pressures (stages/pressure_needs.py): every design point's chamber pressures — holding
  in both arrangements (the clamping stage's), shifting in both directions over the same
  acceleration envelope (the shift forces of eq. A.5/A.6 from the control section's shift
  model), the clutch — against what the line gives: a fixed line its value, a regulated one
  (highest need + margin) up to the pump and component ratings.  No saving is claimed for a
  line that does not serve every need.
* Power: P_act = p_line Q_pump / η_pump (eq. 2.39), efficiency loss P_act / P_in
  (eq. 2.40), against the baseline system and the saving.

Checks: hydraulics.axial_speed, hydraulics.pump_flow, hydraulics.line_pressure,
hydraulics.hold_pressure.<case>, hydraulics.shift_pressure.<case> (a warning
hydraulics.shift_pressure without a shift model), hydraulics.clutch_pressure,
hydraulics.power (when a limit is given).
"""
from __future__ import annotations

import numpy as np

from ..physics import hydraulics as hy
from ..records import dataclass
from ..units import fmt, num
from ..results import StageOutput, StageResult, quantity
from . import pressure_needs as pn
from .build import (Verdict, at_point, filled, grid_all, grid_max, grid_min, interp, one, series_most,
                    series_most_value, stack_series)
from .clamping import ClampingResult
from .geometry import GeometryResult
from .kinematics import KinematicsResult

NAME = "hydraulics"
TITLE = "Hydraulic actuation (section 2.3.2, eq. 2.39–2.40)"
TWO_PI = 2 * np.pi


def applies(spec) -> bool:
    return spec.hydraulics is not None


@dataclass
class HydraulicCase:
    name: str
    kind: str
    pressure_need: np.ndarray = quantity("bar", "highest of primary, secondary, clutch")
    line_pressure: np.ndarray = quantity("bar")
    power: np.ndarray = quantity("W", "P_act = p_line Q_pump / η_pump")
    input_power: np.ndarray = quantity("kW")
    efficiency_loss: np.ndarray = quantity("%", "η_v − η_t = P_act / P_in")
    saving: np.ndarray = quantity("W", "baseline power − P_act")
    power_max: float = quantity("W")
    saving_min: float = quantity("W")


@dataclass
class HydraulicsResult(StageResult):
    acceleration_source: str
    axial_speed_peak_pulley: str
    pump_drive: str
    displacement_source: str
    band_labels: list[str]
    cases: list[HydraulicCase]
    needs: list[pn.NeedSeries]            # every design point's pressures (hold, shift)
    shift_basis: pn.ShiftBasis            # where the shift increments come from
    line_served: bool                     # the line gives every need (else no saving claimed)
    line_what: str                        # what the line gives, in words
    baseline_name: str
    engine_speed: np.ndarray = quantity("rpm")
    ratio: np.ndarray = quantity("-")
    acceleration: np.ndarray = quantity("rpm/s")
    deceleration: np.ndarray = quantity("rpm/s")
    ratio_rate_accelerating: np.ndarray = quantity("1/s", "ṙ while the engine accelerates (< 0)")
    ratio_rate_decelerating: np.ndarray = quantity("1/s", "ṙ while the engine decelerates (> 0)")
    axial_speed_primary_acc: np.ndarray = quantity("mm/s")
    axial_speed_secondary_acc: np.ndarray = quantity("mm/s")
    axial_speed_primary_dec: np.ndarray = quantity("mm/s")
    axial_speed_secondary_dec: np.ndarray = quantity("mm/s")
    shift_flow: np.ndarray = quantity("L/min", "flow into the filling piston")
    demand_flow: np.ndarray = quantity("L/min", "shift + clutch + lubrication + leakage")
    pump_speed: np.ndarray = quantity("rpm")
    pump_flow: np.ndarray = quantity("L/min", "delivered, Q = V_d n η_vol")
    axial_speed_peak: float = quantity("mm/s")
    axial_speed_peak_engine_speed: float = quantity("rpm")
    demand_flow_peak: float = quantity("L/min")
    demand_flow_peak_engine_speed: float = quantity("rpm")
    displacement: float = quantity("cm^3", "per revolution")
    displacement_min: float = quantity("cm^3", "smallest that covers the demand with the margin")
    clutch_flow: float = quantity("L/min")
    lubrication_flow: float = quantity("L/min")
    leakage_flow: float = quantity("L/min")
    flow_margin: float = quantity("%")
    baseline_flow: float = quantity("L/min")
    baseline_pressure: float = quantity("bar")
    baseline_power: float = quantity("W")
    max_axial_speed: float = quantity("mm/s")
    clutch_pressure: float = quantity("bar")
    line_available: float = quantity("bar", "fixed value, or the ratings a regulated line "
                                            "reaches up to")


def _envelope(spec, w_e):
    h, e = spec.hydraulics, spec.engine
    if h.acceleration is None:
        a = filled(w_e, e.max_acceleration)
        return a, a.copy(), "engine.max_acceleration at every engine speed"
    t = h.acceleration
    return (interp(w_e, t.engine_speed, t.acceleration),
            interp(w_e, t.engine_speed, t.deceleration),
            "hydraulics.acceleration table (linear interpolation)")


def _pump_speed(spec, kin, clamp, w_e):
    p = spec.hydraulics.pump
    if p.drive == "electric":
        return filled(w_e, p.speed)
    shaft = {"engine": w_e, "primary": clamp.primary_speed, "secondary": clamp.secondary_speed,
             "generator": filled(w_e, kin.load_speed)}
    return shaft[p.drive] * p.speed_ratio


@dataclass(frozen=True)
class Needs:
    kinematics: KinematicsResult
    geometry: GeometryResult
    clamping: ClampingResult


def _demand(spec, clamp):
    """Shift demand over the band: ṙ, axial sheave speeds and the filling flows."""
    h, beta = spec.hydraulics, spec.variator.half_sheave_angle
    w_e, r = clamp.engine_speed, clamp.ratio
    acc, dec, acc_src = _envelope(spec, w_e)
    rd_acc = hy.shift_rate(r, w_e, acc)            # < 0: down-shift
    rd_dec = hy.shift_rate(r, w_e, -dec)           # > 0: up-shift
    dp, ds = clamp.dradius_primary_dratio, clamp.dradius_secondary_dratio
    x = dict(xp_acc=hy.axial_speed(beta, dp, rd_acc), xs_acc=hy.axial_speed(beta, ds, rd_acc),
             xp_dec=hy.axial_speed(beta, dp, rd_dec), xs_dec=hy.axial_speed(beta, ds, rd_dec))
    a_p, a_s = clamp.actuator("primary").piston_area, clamp.actuator("secondary").piston_area
    q_fill = np.maximum(hy.piston_flow(a_s, np.maximum(x["xs_acc"], 0)),
                        hy.piston_flow(a_p, np.maximum(x["xp_dec"], 0)))
    q_dem = q_fill + (h.clutch_flow + h.lubrication_flow + h.leakage_flow)
    return dict(acc=acc, dec=dec, acc_src=acc_src, rd_acc=rd_acc, rd_dec=rd_dec, q_fill=q_fill,
                q_dem=q_dem, **x)


def _cases(h, clamp, q_pump, p_base, served):
    """Line pressure, actuation power and saving per load case (eq. 2.39–2.40) while holding;
    no saving (NaN) when the line does not serve every need of the design."""
    cases = []
    for cr in clamp.cases:
        p_need = np.maximum.reduce(np.broadcast_arrays(
            *[np.maximum(a.pressure_primary, a.pressure_secondary) for a in cr.arrangements],
            filled(clamp.ratio, h.clutch_pressure)))
        p_line = hy.line_pressure(p_need, h.line_pressure.strategy, h.line_pressure.margin,
                                  h.line_pressure.value)
        power = hy.actuation_power(p_line, q_pump, h.pump.efficiency)
        p_in = cr.power_secondary
        saving = np.where(served, p_base - power, np.nan)
        cases.append(HydraulicCase(cr.name, cr.kind, p_need, p_line, power, p_in, power / p_in,
                                   saving, one(grid_max(power)), one(grid_min(saving))))
    return cases


def _line_pressure(h, series, where=True):
    """(the line's own pressure [Pa], the series and point of the highest need (``where``) or
    None, what set it): a fixed value, or the highest a regulated line is asked for (every
    judged need + margin, holding and shifting; at least the clutch's)."""
    lp = h.line_pressure
    if lp.strategy == "fixed":
        return lp.value, None, "fixed"
    needs = [np.where(s.judged, s.need, np.nan) for s in series]
    if where:
        need, j, i = series_most(stack_series(needs))
    else:
        need, j, i = series_most_value(needs), None, None
    clutch = np.isfinite(need) & (need < h.clutch_pressure)
    need = np.where(clutch, h.clutch_pressure, need)
    return one(need + lp.margin), (j, i), clutch


def _line_verdict(h, series) -> Verdict:
    """The line's own pressure within the pump and component ratings."""
    rating = np.minimum(h.pump.max_pressure, h.component_max_pressure)
    p = _line_pressure(h, series, where=False)[0]
    path = ("hydraulics.line_pressure.value" if h.line_pressure.strategy == "fixed" else
            "hydraulics.component_max_pressure" if np.all(h.component_max_pressure
                                                          <= h.pump.max_pressure)
            else "hydraulics.pump.max_pressure")
    return Verdict("hydraulics.line_pressure", p <= rating, p, one(rating), "bar", path)


def _line_check(h, series, w_e, v):
    """The message of ``_line_verdict`` for one design."""
    lp = h.line_pressure
    p, at, clutch = _line_pressure(h, series)
    if lp.strategy == "fixed":
        where = "the fixed line"
    elif not np.isfinite(p):
        where = "the regulated line"
    elif clutch:
        where = "the regulated line at the clutch's pressure"
    else:
        s = series[at[0]]
        where = (f"the regulated line at its highest ({s.load_case}, "
                 f"{pn.DIRECTION[(s.kind, s.direction)]} at "
                 f"{fmt(w_e[at[1]], 'rpm', '.0f')}, + {fmt(lp.margin, 'bar', '.1f')} "
                 "margin)")
    return v.check(
        NAME, (f"{where}, {fmt(p, 'bar', '.1f')}, within the pump and component ratings"
               if np.isfinite(p) else "line pressure undefined where the clamping stage "
               "found no κ equilibrium (see clamping.kappa_solved)"),
        fail=(f"{where} must reach {fmt(p, 'bar', '.1f')}, above the pump and component "
              f"rating of {fmt(v.limit, 'bar', '.1f')}" if np.isfinite(p) else None))


def verdicts(spec, res) -> list[Verdict]:
    """The stage's checks as numbers, in the order of its checks (one design or a batch)."""
    h = spec.hydraulics
    q_pump, q_dem = res.pump_flow, res.demand_flow
    # the displacement each point needs against the pump's: an exact ≥, also for 'auto' (its
    # displacement is the largest of these very numbers, hy.min_displacement)
    v_need = q_dem * (1 + 0.0) / (res.pump_speed / TWO_PI * h.pump.volumetric_efficiency)
    out = [
        Verdict("hydraulics.axial_speed", res.axial_speed_peak <= h.max_axial_speed,
                res.axial_speed_peak, h.max_axial_speed, "mm/s", "hydraulics.max_axial_speed"),
        Verdict("hydraulics.pump_flow", grid_all(res.displacement >= v_need),
                grid_min(q_pump / q_dem), 1.0, "-", "hydraulics.pump.displacement"),
        _line_verdict(h, res.needs),
    ]
    if h.max_actuation_power is not None:
        cont = [c.power_max for c in res.cases if c.kind == "continuous"]
        pmax = np.maximum.reduce(np.broadcast_arrays(*cont))
        out.append(Verdict("hydraulics.power", pmax <= h.max_actuation_power, pmax,
                           h.max_actuation_power, "W", "hydraulics.max_actuation_power"))
    return out + pn.verdicts(h, res.needs, res.shift_basis)


def _checks(h, res, w_e, vs):
    """The messages of the stage's own verdicts (``vs``: axial speed, pump flow, line, power)."""
    q_pump, q_dem = res.pump_flow, res.demand_flow
    i_w = int(np.argmin(q_pump / q_dem))
    checks = [
        vs[0].check(NAME, f"peak axial sheave speed ({res.axial_speed_peak_pulley}, at "
                          f"{fmt(res.axial_speed_peak_engine_speed, 'rpm', '.0f')} engine speed) "
                          "within the actuation limit",
                    fail=f"the sheaves must move at {fmt(res.axial_speed_peak, 'mm/s', '.3g')} "
                         f"({res.axial_speed_peak_pulley}, at "
                         f"{fmt(res.axial_speed_peak_engine_speed, 'rpm', '.0f')} engine speed), "
                         f"faster than the actuation's {fmt(h.max_axial_speed, 'mm/s', '.3g')}"),
        vs[1].check(NAME, f"pump delivers the demand everywhere in the band; weakest at "
                          f"{fmt(w_e[i_w], 'rpm', '.0f')} engine speed: "
                          f"{num(q_pump[i_w], 'L/min', '.2f')} of {fmt(q_dem[i_w], 'L/min', '.2f')}",
                    fail=f"the pump falls short of the demand: at {fmt(w_e[i_w], 'rpm', '.0f')} "
                         f"engine speed it gives {num(q_pump[i_w], 'L/min', '.2f')} of the "
                         f"{fmt(q_dem[i_w], 'L/min', '.2f')} needed"),
        _line_check(h, res.needs, w_e, vs[2]),
    ]
    if h.max_actuation_power is not None:
        pmax = vs[3].value
        checks.append(vs[3].check(
            NAME, "actuation power of the continuous load cases within the limit",
            fail=f"the actuation takes {fmt(pmax, 'W', '.0f')} in a continuous load case, more "
                 f"than the {fmt(h.max_actuation_power, 'W', '.0f')} allowed"))
    return checks


def _peak(xs, w_e):
    """(peak |ẋ| [m/s], its pulley, its engine speed) of the four axial speeds (primary and
    secondary, accelerating and decelerating): np.argmax's first largest (NaN first)."""
    ax = np.abs(stack_series(xs))
    if ax.ndim == 2:
        k, i = np.unravel_index(int(np.argmax(ax)), ax.shape)
        return float(ax.max()), ("primary", "secondary")[k % 2], float(w_e[i])
    flat = ax.reshape(ax.shape[0], -1)
    i = np.argmax(flat, axis=-1, keepdims=True) % ax.shape[-1]
    return flat.max(axis=-1, keepdims=True), "", at_point(w_e, i)


def solve(spec, kin, geometry, clamp) -> HydraulicsResult:
    """The stage's numbers for one design or a batch (stages/build.py: over designs)."""
    h = spec.hydraulics
    w_e, r = clamp.engine_speed, clamp.ratio
    d = _demand(spec, clamp)
    q_dem = d["q_dem"]
    n_pump = _pump_speed(spec, kin, clamp, w_e)    # [rad/s]
    v_min = hy.min_displacement(q_dem, n_pump / TWO_PI, h.pump.volumetric_efficiency, h.flow_margin)
    if isinstance(h.pump.displacement, str):        # "auto"
        v_d, v_src = v_min, "auto: smallest that covers the peak demand with the margin"
    else:
        v_d, v_src = h.pump.displacement, "given"
    q_pump = hy.pump_flow(v_d, n_pump / TWO_PI, h.pump.volumetric_efficiency)
    b = h.baseline
    p_base = one(hy.actuation_power(b.pressure, b.flow, b.efficiency))
    ax_peak, ax_pulley, ax_speed = _peak([d["xp_acc"], d["xs_acc"], d["xp_dec"], d["xs_dec"]], w_e)
    i_q = np.argmax(q_dem, axis=-1, keepdims=np.ndim(q_dem) > 1)
    series, basis = pn.needs(spec, clamp, geometry.solved, d["acc"], d["dec"])
    served = pn.served(pn.verdicts(h, series, basis))
    q_peak = grid_max(q_dem)
    return HydraulicsResult(
        acceleration_source=d["acc_src"], pump_drive=h.pump.drive, displacement_source=v_src,
        band_labels=clamp.band_labels, cases=_cases(h, clamp, q_pump, p_base, served),
        needs=series, shift_basis=basis, line_served=served, line_what=pn.line(h).what,
        baseline_name=b.name,
        engine_speed=w_e, ratio=r, acceleration=d["acc"],
        deceleration=d["dec"], ratio_rate_accelerating=d["rd_acc"],
        ratio_rate_decelerating=d["rd_dec"], axial_speed_primary_acc=d["xp_acc"],
        axial_speed_secondary_acc=d["xs_acc"], axial_speed_primary_dec=d["xp_dec"],
        axial_speed_secondary_dec=d["xs_dec"], shift_flow=d["q_fill"], demand_flow=q_dem,
        pump_speed=n_pump, pump_flow=q_pump, axial_speed_peak=ax_peak,
        axial_speed_peak_engine_speed=ax_speed, axial_speed_peak_pulley=ax_pulley,
        demand_flow_peak=one(q_peak),
        demand_flow_peak_engine_speed=at_point(w_e, i_q),
        displacement=v_d, displacement_min=v_min, clutch_flow=h.clutch_flow,
        lubrication_flow=h.lubrication_flow, leakage_flow=h.leakage_flow,
        flow_margin=h.flow_margin, baseline_flow=b.flow, baseline_pressure=b.pressure,
        baseline_power=p_base, max_axial_speed=h.max_axial_speed,
        clutch_pressure=h.clutch_pressure, line_available=one(pn.line(h).available))


def run(loaded, needs: Needs) -> StageOutput:
    spec = loaded.spec
    h = spec.hydraulics
    result = solve(spec, needs.kinematics, needs.geometry, needs.clamping)
    vs = verdicts(spec, result)
    n_own = 4 if h.max_actuation_power is not None else 3
    return StageOutput(NAME, TITLE, result, _checks(h, result, result.engine_speed, vs[:n_own])
                       + pn.checks(h, result.needs, result.shift_basis, result.engine_speed))
