"""Run the CS-PTO through a cycle: the kernel fed from the stages' results.

Functions
---------
setup(spec, kin, geo, clamp, ctl, hyd, base) → Setup   every model, table and parameter, built once
run(setup, cycle, ...)                          → Outcome  one cycle through the kernel

A Setup is reused for every cycle of a batch (tests/benchmarks/simulation.py); building it is
the expensive part outside the kernel (the κ tables).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import build

PUMP_DRIVES = {"engine": 0, "primary": 1, "secondary": 2, "generator": 3, "electric": 4}


@dataclass
class Setup:
    params: dict             # kernel parameter values by name (the cycle-independent ones)
    tables: build.Tables
    valve: tuple             # (Ad, Bd, Cd, Dd)
    valve_name: str
    step: float              # [s]
    load_power: float        # [W] at the generator shaft, when the cycle gives none
    load_case: str
    gains: dict              # the controllers simulated (SI)


@dataclass
class Outcome:
    metrics: dict            # kernel.METRICS by name (SI)
    series: np.ndarray       # (samples, kernel.CHANNELS), every output interval
    time: np.ndarray         # [s] every step's time (the cycle segment run)
    duration: float          # [s]


def _valve(spec, ctl):
    c, sim = spec.control, spec.simulation
    name = sim.valve or c.valve[0].name
    v = next(x for x in c.valve if x.name == name)
    vp = next(x for x in ctl.valves if x.name == name)
    return v, vp


def _pump(spec, hyd):
    h = spec.hydraulics
    if h is None or hyd is None:
        return dict(has_pump=0, pump_drive=0, pump_ratio=1, pump_speed=0, vd_eta=0, q_fixed=0,
                    eta_pump=1, line_fixed=0, line_value=0, line_margin=0, clutch_p=0,
                    rating=spec.actuation.max_pressure)
    lp = h.line_pressure
    return dict(has_pump=1, pump_drive=PUMP_DRIVES[h.pump.drive], pump_ratio=h.pump.speed_ratio,
                pump_speed=h.pump.speed or 0.0, vd_eta=hyd.displacement * h.pump.volumetric_efficiency,
                q_fixed=h.clutch_flow + h.lubrication_flow + h.leakage_flow,
                eta_pump=h.pump.efficiency, line_fixed=float(lp.strategy == "fixed"),
                line_value=lp.value or 0.0, line_margin=lp.margin if lp.strategy == "regulated" else 0.0,
                clutch_p=h.clutch_pressure, rating=min(h.pump.max_pressure, h.component_max_pressure))


def _pressure_cap(spec, pump):
    """The highest chamber pressure the pulleys can get: the actuation limit, and the line's."""
    line = pump["line_value"] if pump["line_fixed"] else pump["rating"] - pump["line_margin"]
    return min(spec.actuation.max_pressure, line)


def setup(spec, kin, geo, clamp, ctl, hyd, loop, kmodel, tau_s) -> Setup:
    """Everything cycle-independent: the models' tables, the controllers, the plant constants."""
    sim, v = spec.simulation, spec.variator
    valve, vp = _valve(spec, ctl)
    step = sim.step or build.default_step(valve.delay, vp.crossover)
    a_p, a_s = clamp.actuator("primary"), clamp.actuator("secondary")
    pump = _pump(spec, hyd)
    Ti = lambda d: 0.0 if not np.isfinite(d.integral_time) else d.integral_time   # noqa: E731
    gains = dict(Kh=ctl.inner.gain, Ti_h=Ti(ctl.inner), Kv=ctl.outer.gain, Ti_v=Ti(ctl.outer))
    cb = math.cos(v.half_sheave_angle) / (2 * v.traction_coefficient)
    params = dict(
        dt=step, r_bi=kin.initial_belt_ratio, r_bf=kin.final_belt_ratio,
        eta_bf=spec.drive.final_belt.efficiency, w_ref=spec.load.speed, tol=spec.load.tolerance,
        beta=v.half_sheave_angle, cb=cb, cstm=spec.clamping.c_s * spec.clamping.tau_max,
        s_req=spec.clamping.required_safety_factor, floor_on=float(spec.clamping.speed_side_floor),
        ud=kin.ud, od=kin.od, idle=spec.engine.speeds.idle, over=spec.engine.speeds.overspeed,
        A_p=a_p.piston_area, cf_p=a_p.centrifugal_coefficient, k0_p=a_p.spring_preload,
        kk_p=a_p.spring_stiffness, Rc_p=a_p.closed_radius, A_s=a_s.piston_area,
        cf_s=a_s.centrifugal_coefficient, k0_s=a_s.spring_preload, kk_s=a_s.spring_stiffness,
        Rc_s=a_s.closed_radius, p_cap=_pressure_cap(spec, pump),
        delay_n=round(valve.delay / step), feedforward=float(sim.feedforward),
        deadband=sim.shift_deadband, model=loop.model.sim_id, blend=sim.switch_blend, **gains,
        **pump)
    t = build.tables(geo, kmodel, loop.model, v.traction_coefficient, v.half_sheave_angle,
                     sim.plant_shift_scale)
    params.update(r0=t.r[0], r_step=t.r[1] - t.r[0], n_r=len(t.r), psi_step=t.psi_step,
                  n_psi=t.kappa.shape[1], kr_lo=0, kr_hi=0, kpsi_lo=0, kpsi_hi=0)
    load_power = tau_s * kin.secondary_speed * spec.drive.final_belt.efficiency
    return Setup(params, t, build.valve_state_space(valve, step), valve.name, step, load_power,
                 ctl.load_case, gains)


def run(s: Setup, cycle, start=0.0, duration=None, output_interval=0.01) -> Outcome:
    """One cycle (or its segment) through the kernel."""
    from . import kernel

    t, we, dwe, P = build.cycle_inputs(cycle, s.step, start, duration, s.load_power)
    every = max(1, round(output_interval / s.step))
    r_bi, r_bf = s.params["r_bi"], s.params["r_bf"]
    r_init = min(max(s.params["w_ref"] / (r_bi * r_bf * we[0]), s.params["ud"]), s.params["od"])
    p = build.pack(**s.params, every=every, r_init=r_init)
    out = np.zeros((len(t) // every + 1, len(kernel.CHANNELS)))
    m = np.zeros(len(kernel.METRICS))
    Ad, Bd, Cd, Dd = s.valve
    tb = s.tables
    kernel.simulate(p, we, dwe, P, tb.geo, tb.coeff, tb.coeff_ff, tb.bad, tb.kappa, tb.kappa_ok,
                    tb.kappa_p,
                    tb.kappa_in, np.ascontiguousarray(Ad), np.ascontiguousarray(Bd),
                    np.ascontiguousarray(Cd), float(Dd), out, m)
    out[:, 0] += t[0]
    n_out = (len(t) - 1) // every + 1
    return Outcome(dict(zip(kernel.METRICS, m)), out[:n_out], t, float(t[-1] - t[0] + s.step))
