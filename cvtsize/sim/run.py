"""Run the CS-PTO through a cycle: the kernel fed from the stages' results.

Functions
---------
setup(spec, needs, loop, kmodel) → Setup     every model, table and record, built once
run(setup, cycle, ...)           → Outcome   one cycle through the shift model's kernel
batch(jobs, threads)             → [Outcome] many runs, on ``threads`` threads (the kernel
                                             runs without the GIL: the same results)

A Setup is reused for every cycle of a batch (tests/benchmarks/simulation.py); building it is
the expensive part outside the kernel (the κ tables).  Its records (sim/records.py) are the
kernel's whole input: a run of another plant (the uncertainty corners, sim/plants.py) is the
same Setup with another ``plant`` or ``params``, through the same compiled kernel.
"""
from __future__ import annotations

import contextlib
import math
import sys
import time

import numpy as np

from . import build, records
from ..records import dataclass
from .records import (Clamping, Controller, Drive, Grid, Loops, Params, Plant, Pulley, Pump,
                      Run, Strategy, Variator, make)

PUMP_DRIVES = {"engine": 0, "primary": 1, "secondary": 2, "generator": 3, "electric": 4}


@dataclass
class Setup:
    params: Params           # the kernel's parameters (run.every and run.r_init set per run)
    plant: Plant             # the variator, its κ maps and valves as the run simulates them
    ctrl: Controller         # what the controller's feedforward and strategy read
    form: object             # the shift model's TimeDomain: which kernel runs
    model: str               # the shift model's name
    valve_name: str
    step: float              # [s]
    load_power: float        # [W] at the generator shaft, when the cycle gives none
    load_case: str
    gains: dict              # the controllers simulated (SI)
    delay: float = 0.0       # [s] the valve's delay (delay_n steps)
    kappa_at: object = None  # μ → the κ tables of a plant of that μ (build.kappa_tables), or
                             # None where the κ model does not depend on μ
    validity: str = ""       # where the shift model is left and what stands in (or "")
    mu: float = 0.0          # the design's traction coefficient


@dataclass
class Outcome:
    metrics: dict            # records.METRICS by name (SI)
    series: np.ndarray       # (samples, records.CHANNELS), every output interval
    time: np.ndarray         # [s] every step's time (the cycle segment run)
    duration: float          # [s]
    engine: tuple = ()       # (least, largest ω_e [rad/s], largest |ω̇_e| [rad/s²]) fed in
    kernel_cpu: float = 0.0  # [s] the kernel call's CPU time on its thread (benchmarks only)


def _valve(spec, ctl):
    c, sim = spec.control, spec.simulation
    name = sim.valve or c.valve[0].name
    v = next(x for x in c.valve if x.name == name)
    vp = next(x for x in ctl.valves if x.name == name)
    return v, vp


def _pump(spec, hyd) -> Pump:
    h = spec.hydraulics
    if h is None or hyd is None:
        return make(Pump, has_pump=False, drive=0, ratio=1, speed=0, vd_eta=0, q_fixed=0, eta=1,
                    line_fixed=False, line_value=0, line_margin=0, clutch_p=0,
                    rating=spec.actuation.max_pressure, limit_flow=True)
    lp = h.line_pressure
    return make(Pump, has_pump=True, drive=PUMP_DRIVES[h.pump.drive], ratio=h.pump.speed_ratio,
                speed=h.pump.speed or 0.0, vd_eta=hyd.displacement * h.pump.volumetric_efficiency,
                q_fixed=h.clutch_flow + h.lubrication_flow + h.leakage_flow,
                eta=h.pump.efficiency, line_fixed=lp.strategy == "fixed",
                line_value=lp.value or 0.0,
                line_margin=lp.margin if lp.strategy == "regulated" else 0.0,
                clutch_p=h.clutch_pressure,
                rating=min(h.pump.max_pressure, h.component_max_pressure), limit_flow=True)


def _pressure_cap(spec, pump: Pump):
    """The highest chamber pressure the pulleys can get: the actuation limit, and the line's."""
    line = pump.line_value if pump.line_fixed else pump.rating - pump.line_margin
    return min(spec.actuation.max_pressure, line)


def _pulley(a) -> Pulley:
    return make(Pulley, A=a.piston_area, cf=a.centrifugal_coefficient, k0=a.spring_preload,
                kk=a.spring_stiffness, Rc=a.closed_radius)


def _loops(ctl, delay_n, p_cap) -> Loops:
    Ti = lambda d: 0.0 if not np.isfinite(d.integral_time) else d.integral_time   # noqa: E731
    return make(Loops, Kh=ctl.inner.gain, Ti_h=Ti(ctl.inner), Kv=ctl.outer.gain,
                Ti_v=Ti(ctl.outer), delay_n=delay_n, p_cap=p_cap, p_min=0.0)


def _strategy(sim, step) -> Strategy:
    """The strategy's switch and blend, and how the controller reads ω̇_e (its sensor)."""
    sensor = sim.acceleration_sensor
    tau = sensor.time_constant
    return make(Strategy, feedforward=sim.feedforward, deadband=sim.shift_deadband,
                blend=sim.switch_blend, ideal=sensor.kind == "ideal",
                sense_d=sensor.delay / step,
                sense_a=1.0 if tau <= 0 else -math.expm1(-step / tau))


def _params(spec, needs, step, delay_n, t: build.Tables) -> Params:
    """Every parameter of the kernel (sim/records.py), from the spec and the stages' results."""
    sim, v, kin, c = spec.simulation, spec.variator, needs.kinematics, spec.clamping
    pump = _pump(spec, needs.hydraulics)
    beta = v.half_sheave_angle
    return Params(
        run=make(Run, dt=step, every=1, r_init=kin.ud, plant_scale=sim.plant_shift_scale),
        drive=make(Drive, r_bi=kin.initial_belt_ratio, r_bf=kin.final_belt_ratio,
                   eta_bf=spec.drive.final_belt.efficiency, w_ref=spec.load.speed,
                   tol=spec.load.tolerance, idle=spec.engine.speeds.idle,
                   over=spec.engine.speeds.overspeed),
        variator=make(Variator, ud=kin.ud, od=kin.od, t2=2.0 * math.tan(beta),
                      cb=math.cos(beta) / (2 * v.traction_coefficient), slip_scale=1.0),
        clamping=make(Clamping, cstm=c.c_s * c.tau_max, s_req=c.required_safety_factor,
                      s_cmd=c.required_safety_factor * (1.0 + sim.floor_margin),
                      floor_on=c.speed_side_floor),
        strategy=_strategy(sim, step),
        primary=_pulley(needs.clamping.actuator("primary")),
        secondary=_pulley(needs.clamping.actuator("secondary")),
        loops=_loops(needs.control, delay_n, _pressure_cap(spec, pump)), pump=pump,
        grid=make(Grid, r0=t.r[0], r_step=t.r[1] - t.r[0], n_r=len(t.r), psi_step=t.psi_step,
                  n_psi=t.kappa.shape[1]))


def _c(a):
    return np.ascontiguousarray(a, dtype=np.float64)


def setup(spec, needs, loop, kmodel) -> Setup:
    """Everything cycle-independent: the models' tables, the controllers, the plant constants.
    ``needs``: the simulation stage's Needs; ``loop``, ``kmodel``: the control stage's speed
    loop (its shift model) and κ model."""
    from ..models.shift import validity

    sim, v, ctl = spec.simulation, spec.variator, needs.control
    valve, vp = _valve(spec, ctl)
    step = step_of(sim, valve.delay, vp.crossover)
    geo, beta = needs.geometry.solved, v.half_sheave_angle
    t = build.tables(geo, kmodel, loop.model, v.traction_coefficient, beta, sim.shift_fallback)
    params = _params(spec, needs, step, round(valve.delay / step), t)
    plant = Plant(_c(t.geo), _c(t.coeff), _c(t.bad), _c(t.kappa), _c(t.kappa_ok),
                  _c(t.kappa_in), build.valve(valve, step))
    ctrl = Controller(plant.coeff, plant.kappa, _c(t.kappa_p))
    kin = needs.kinematics
    load_power = ctl.torque_secondary * kin.secondary_speed * spec.drive.final_belt.efficiency
    lp = params.loops
    gains = dict(Kh=lp.Kh, Ti_h=lp.Ti_h, Kv=lp.Kv, Ti_v=lp.Ti_v)
    return Setup(params, plant, ctrl, loop.model.time_domain, loop.model.name, valve.name, step,
                 load_power, ctl.load_case, gains, valve.delay,
                 lambda mu: build.kappa_for(geo, kmodel, t.r, (v.traction_coefficient, mu), beta,
                                           (t.geo[1], t.geo[0])),
                 validity.describe(loop.model, t.r, sim.shift_fallback), v.traction_coefficient)


def step_of(sim, delay, crossover) -> float:
    """The fixed step [s]: the spec's, rounded to the nearest whole fraction of the valve
    delay (the delay line is exact: the assumptions say so when it moved), or the default."""
    if sim.step is None:
        return build.default_step(delay, crossover)
    if delay <= 0:
        return sim.step
    return delay / max(1, round(delay / sim.step))


#: what numba probes for and the kernels never use: scipy (scipy.linalg's BLAS, for np.dot
#: and np.linalg in compiled code: ~0.4 s of a check) and cffi (its typing context builds a
#: cffi.FFI() — a C parser — for calls of cffi functions when it is refreshed, i.e. when a
#: kernel compiles: a load from the cache skips the refresh, sim/kernel.py; ~0.1 s; cffi comes
#: with pymoo)
_PROBED = ("scipy", "cffi")


class _NoScipy:
    """An import finder that refuses scipy and cffi (as if they were not installed)."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        if name.split(".")[0] in _PROBED:
            raise ModuleNotFoundError(f"no {name} for the simulation kernel", name=name)
        return None


@contextlib.contextmanager
def without_scipy():
    """numba probes scipy and cffi on import and when it sets up its compiler (``_PROBED``).
    The kernels use neither, so the probes find none: numba runs as it does where they are
    not installed (a supported setup).  One already imported stays; imports work again after
    the block (numba's own cffi support stays off in a process whose first kernel loaded
    here, unless cffi had been imported before)."""
    sys.meta_path.insert(0, _NoScipy)
    try:
        yield
    finally:
        sys.meta_path.remove(_NoScipy)


def _kernel(s: Setup):
    """The Setup's compiled kernel, imported (and loaded or compiled) without scipy."""
    return _form_kernel(s.form)


def _form_kernel(form):
    with without_scipy():
        from . import kernel

        return kernel, kernel.compiled(form)


def preload(form, model_name: str, k: int) -> None:
    """Import numba and load (or compile) the kernel of ``form`` (``k`` constants) by a call
    of no steps with records of the real types: what a first run pays, done ahead (a thread
    may do it while the Setup is built: the first run then finds it loaded)."""
    kernel, compiled = _form_kernel(form)
    z1, z2 = np.zeros(1), np.zeros((1, 1))
    valve = records.Valve(z2, z1, z1, 0.0, z2, 1.0)
    plant = Plant(z2, np.zeros((k, 1)), z1, z2, z2, z2, valve)
    ctrl = Controller(np.zeros((k, 1)), z2, z2)
    none = np.zeros(0)
    args = (np.zeros(1, records.PARAMS_DTYPE), records.Inputs(none, none, none), plant, ctrl,
            records.outputs(1, plant, ctrl, 1))
    if not compiled.signatures:
        with without_scipy():
            kernel.run(compiled, model_name, args)


def run(s: Setup, cycle, start=0.0, duration=None, output_interval=0.01) -> Outcome:
    """One cycle (or its segment) through the kernel."""
    return _run(s, build.cycle_inputs(cycle, s.step, start, duration, s.load_power),
                output_interval)


def _run(s: Setup, inputs, output_interval) -> Outcome:
    """One run of prepared inputs (time, ω_e, ω̇_e, P per step) through the kernel."""
    kernel, compiled = _kernel(s)
    t, we, dwe, P = inputs
    every = max(1, round(output_interval / s.step))
    d, vr = s.params.drive, s.params.variator
    r_init = min(max(d.w_ref / (d.r_bi * d.r_bf * we[0]), vr.ud), vr.od)
    p = s.params._replace(run=s.params.run._replace(dt=float(s.step), every=int(every),
                                                    r_init=float(r_init)))
    out = records.outputs(len(t) // every + 1, s.plant, s.ctrl, p.loops.delay_n)
    args = (records.packed(p), records.Inputs(_c(we), _c(dwe), _c(P)), s.plant, s.ctrl, out)
    cpu = time.thread_time()
    if compiled.signatures:
        compiled(*args)
    else:
        with without_scipy():
            kernel.run(compiled, s.model, args)
    cpu = time.thread_time() - cpu
    out.series[:, 0] += t[0]
    n_out = (len(t) - 1) // every + 1
    m = out.metrics[0]
    return Outcome({n: m[n] for n in records.METRICS}, out.series[:n_out], t,
                   float(t[-1] - t[0] + s.step),
                   (float(we.min()), float(we.max()), float(np.abs(dwe).max())), cpu)


@dataclass
class Job:
    """One run of a batch: a Setup (a plant of its own, or the design's), a cycle and its
    segment, the time series' spacing; ``inputs`` the cycle's per-step inputs when already
    built (build.cycle_inputs at the Setup's step: shared by the plants of one cycle)."""
    setup: Setup
    cycle: object
    start: float = 0.0
    duration: float | None = None
    output_interval: float = 0.01
    inputs: tuple | None = None

    def steps(self) -> int:
        """How many steps the run takes (its cost)."""
        if self.inputs is not None:
            return len(self.inputs[0])
        t0, t1 = build.span(self.cycle, self.start, self.duration)
        return int((t1 - t0) / self.setup.step) + 1


def run_job(j: Job) -> Outcome:
    """One Job through the kernel."""
    inputs = j.inputs if j.inputs is not None else build.cycle_inputs(
        j.cycle, j.setup.step, j.start, j.duration, j.setup.load_power)
    return _run(j.setup, inputs, j.output_interval)


def _loaded(jobs) -> bool:
    """Whether every kernel the jobs run is loaded (compiled or from the cache) already."""
    forms = {id(j.setup.form): j.setup for j in jobs}
    return all(_kernel(s)[1].signatures for s in forms.values())


def batch(jobs: list, threads: int = 2) -> list:
    """The Outcomes of ``jobs`` in their order, the longest runs first on ``threads`` threads,
    which share the cores (the longest, the drive cycle, is the critical path: it starts at
    once, the short runs fill the other cores): the kernel holds no GIL, and each run has its
    own records, so the results are those of a serial batch.  A kernel not loaded yet is
    loaded (or compiled) by the shortest run, alone."""
    if not jobs:
        return []
    order = sorted(range(len(jobs)), key=lambda i: -jobs[i].steps())
    out = [None] * len(jobs)
    if not _loaded(jobs):
        first = order.pop()
        out[first] = run_job(jobs[first])
    if threads <= 1 or len(order) <= 1:
        for i in order:
            out[i] = run_job(jobs[i])
        return out
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=threads) as pool:
        for i, o in zip(order, pool.map(run_job, [jobs[i] for i in order])):
            out[i] = o
    return out
