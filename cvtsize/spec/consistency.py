"""Values that are valid one by one but contradict each other.

``consistency(spec)`` → [(path tuple, message)]: the rules of the spec's layout (``RULES``),
each a small function of the validated spec.  A model family's own parameters are checked
by the model (``check_params``), so a new κ or shift model brings its rules with it.

Over a batch of designs (cvtsize.study.batch: numeric values as (N, 1) arrays) the numeric
rules of layout 'pto' are evaluated element-wise: a problem is then (path tuple, mask[N]) —
the designs it holds for — and its message is the rule's own, for one design on demand.
``flag`` and ``first`` are how a rule says it for both.
"""
from __future__ import annotations

import math

import numpy as np

from ..units import fmt, num


def flag(bad, path, message) -> list:
    """[(path, message())] where ``bad`` holds for one design; over a batch (``bad`` an array)
    [(path, mask)] of the designs it holds for; [] where it holds for none."""
    if np.ndim(bad) == 0:
        return [(path, message())] if bad else []
    mask = np.asarray(bad, dtype=bool).reshape(-1)
    return [(path, mask)] if mask.any() else []


def first(*rules) -> list:
    """The first of ``rules`` — (condition thunk, path, message thunk) — that holds, as
    ``flag`` says it: for one design its problem alone; over a batch each rule's designs where
    no earlier rule holds (a rule that returns at its first problem)."""
    out, taken = [], False
    for cond, path, message in rules:
        bad = cond()
        if np.ndim(bad) == 0 and np.ndim(taken) == 0:
            if bad:
                return flag(True, path, message)
            continue
        out += flag(np.asarray(bad) & ~np.asarray(taken), path, message)
        taken = np.asarray(taken) | np.asarray(bad)
    return out


def unflagged(problems, shape_like=None):
    """The designs none of ``problems`` (``flag``'s) holds for: True for one design without
    problems, a mask over a batch."""
    masks = [m for _, m in problems if not isinstance(m, str)]
    if not masks:
        return not problems
    return ~np.logical_or.reduce(masks)


def _band_order(spec):
    """Engine bands must be ordered (fig. 2.8)."""
    out = []
    sp = spec.engine.speeds
    order = [(n, getattr(sp, n)) for n in ("idle", "cruise", "nominal", "overspeed", "peak", "misuse")
             if getattr(sp, n) is not None]
    for (n1, v1), (n2, v2) in zip(order, order[1:]):
        strict = n2 in ("cruise", "nominal", "overspeed")
        out += flag((v1 >= v2) if strict else (v1 > v2), ("engine", "speeds", n1),
                    lambda n1=n1, v1=v1, n2=n2, v2=v2, strict=strict:
                    f"{n1} ({fmt(v1, 'rpm', '.0f')}) must be "
                    f"{'below' if strict else 'at most'} {n2} ({fmt(v2, 'rpm', '.0f')})")
    return out


def _load_cases(spec):
    out = []
    for i, case in enumerate(spec.load_cases):
        p = ("load_cases", i)
        if (case.power is None) == (case.torque is None):
            out.append((p, "give either 'power' or 'torque' (with 'shaft'), not both or neither"))
        if case.torque is not None and case.shaft is None:
            out.append((p + ("torque",), "a torque needs 'shaft' (engine, primary, secondary, generator)"))
        if case.power is not None and case.shaft is not None:
            out.append((p + ("shaft",), "'shaft' applies to a torque; a power acts at the generator"))
    names = [c.name for c in spec.load_cases]
    for i, n in enumerate(names):
        if names.index(n) != i:
            out.append((("load_cases", i, "name"), f"load case name {n!r} is used twice"))
    return out


def variator(v, p: tuple):
    """Radii, centre distance and belt length of one variator (eq. 2.2, 2.3)."""
    from ..physics import geometry

    a, rmin, rmax = v.centre_distance, v.radius_min, v.radius_max

    def length_bounds():
        with np.errstate(all="ignore"):
            return geometry.belt_length(a, rmin, rmin), geometry.belt_length(a, rmax, rmax)

    def bad_length():
        lo, hi = length_bounds()
        return np.logical_not((lo < v.belt_length) & (v.belt_length < hi))

    def length_message():
        lo, hi = (float(x) for x in length_bounds())
        return (f"no running radii within {num(rmin, 'mm')} … {fmt(rmax, 'mm')} give a "
                f"{fmt(v.belt_length, 'mm')} belt at {fmt(a, 'mm')} centre distance "
                f"(needs {num(lo, 'mm', '.1f')} < L < {fmt(hi, 'mm', '.1f')}, eq. 2.2)")

    return first(
        (lambda: rmin >= rmax, p + ("radius_min",),
         lambda: f"radius_min ({fmt(rmin, 'mm')}) must be below radius_max ({fmt(rmax, 'mm')})"),
        (lambda: rmax - rmin >= a, p + ("centre_distance",),
         lambda: f"a belt cannot wrap pulleys of {num(rmax, 'mm')} and {fmt(rmin, 'mm')} at "
                 f"{fmt(a, 'mm')} centre distance (needs a > r_max - r_min, eq. 2.3)"),
        (lambda: 2 * rmax >= a, p + ("centre_distance",),
         lambda: f"sheaves of radius_max {fmt(rmax, 'mm')} collide at {fmt(a, 'mm')} centre "
                 f"distance (needs a > 2 r_max = {fmt(2 * rmax, 'mm')})"),
        (lambda: False if v.belt_length is None else bad_length(), p + ("belt_length",),
         length_message))


def _kappa_section(spec):
    """The κ model named needs its section (if it has parameters without defaults)."""
    from ..models.kappa import REGISTRY

    c = spec.clamping
    cls = REGISTRY.get(c.kappa_model)
    if not cls.section:
        return []
    params = getattr(c, cls.section)
    if params is None:
        return [(("clamping", "kappa_model"),
                 f"kappa_model {cls.name!r} needs a {cls.section!r}")]
    return [(("clamping", cls.section) + sub, msg) for sub, msg in cls.check_params(params)]


def _kappa_use(spec):
    """The κ model's constants against each variator they are used on: κ > 0 over its ratio
    range UD … OD (eq. 2.2 from its radii and belt length) and Ψ_s 0 … 1."""
    from ..models.kappa import REGISTRY
    from ..physics import geometry

    c = spec.clamping
    cls = REGISTRY.get(c.kappa_model)
    params = getattr(c, cls.section) if cls.section else None
    if params is None:
        return []
    if spec.layout == "scvt":
        used = [(spec.variators.A, ("variators", "A"), "variator A"),
                (spec.variators.B, ("variators", "B"), "variator B")]
    else:
        used = [(spec.variator, ("variator",), "the variator")]
    out = []
    for v, p, where in used:
        geometry_ok = unflagged(variator(v, p))
        if not np.any(geometry_ok):
            continue                     # its geometry is reported; no range to judge
        with np.errstate(all="ignore"):
            L = v.belt_length if v.belt_length is not None else \
                geometry.belt_length(v.centre_distance, v.radius_max, v.radius_min)
            ud, od = geometry.ratio_limits(v.centre_distance, L, v.radius_min, v.radius_max)
        for sub, msg in cls.check_use(params, (ud, od), where):
            if not isinstance(msg, str):
                msg = msg & geometry_ok
                if not msg.any():
                    continue
            out.append((("clamping", cls.section) + sub, msg))
            break                        # one variator is enough to refuse the constants
        if out:
            break
    return out


def _actuators(spec):
    out = []
    for side in ("primary", "secondary"):
        pa = getattr(spec.actuation, side)
        p = ("actuation", side)
        g = pa.piston_geometry
        radii = flag(False if g is None else g.inner_radius >= g.outer_radius,
                     p + ("piston_geometry", "inner_radius"),
                     lambda: "inner_radius must be below outer_radius")
        out += radii
        rest_ok = unflagged(radii)
        if not np.any(rest_ok):
            continue
        if pa.piston_area is None and g is None:
            out.append((p, "give piston_area or piston_geometry"))
        if pa.centrifugal_coefficient is None and g is None:
            out.append((p, "give centrifugal_coefficient or piston_geometry (appendix C.1)"))
        if pa.piston_area is not None and g is not None:
            ag = math.pi * (g.outer_radius ** 2 - g.inner_radius ** 2)
            out += flag((abs(ag - pa.piston_area) > 0.01 * pa.piston_area) & rest_ok,
                        p + ("piston_area",),
                        lambda pa=pa, ag=ag: f"piston_area {fmt(pa.piston_area, 'cm^2', '.1f')} "
                                             f"differs from the {fmt(ag, 'cm^2', '.1f')} of "
                                             "piston_geometry by more than 1 %")
    return out


# --- layout pto --------------------------------------------------------------------------
def _pto_variator(spec):
    return variator(spec.variator, ("variator",))


def _pump(spec, h):
    out = []
    shafts = type(spec).SHAFTS
    if h.pump.drive not in shafts:
        out.append((("hydraulics", "pump", "drive"),
                    f"layout {spec.layout!r} has no shaft {h.pump.drive!r} to drive the pump "
                    f"(choose {', '.join(shafts)})"))
    if h.pump.drive == "electric" and h.pump.speed is None:
        out.append((("hydraulics", "pump", "speed"), "an electric pump drive needs 'speed'"))
    if h.pump.drive != "electric" and h.pump.speed is not None:
        out.append((("hydraulics", "pump", "speed"),
                    "'speed' is for an electric drive; a shaft drive uses speed_ratio"))
    lp = h.line_pressure
    if lp.strategy == "fixed" and lp.value is None:
        out.append((("hydraulics", "line_pressure", "value"), "a 'fixed' line pressure needs 'value'"))
    if lp.strategy == "regulated" and lp.value is not None:
        out.append((("hydraulics", "line_pressure", "value"),
                    "'value' is for strategy 'fixed'; 'regulated' follows the highest need"))
    return out


def _hydraulics(spec):
    h = spec.hydraulics
    if h is None:
        return []
    out = _pump(spec, h)
    t = h.acceleration
    if t is not None:
        n = len(t.engine_speed)
        for key in ("acceleration", "deceleration"):
            if len(getattr(t, key)) != n:
                out.append((("hydraulics", "acceleration", key),
                            f"needs {n} values, one per engine_speed"))
        falling = False
        for a, b in zip(t.engine_speed, t.engine_speed[1:]):
            falling = falling | (b <= a)
        out += flag(falling, ("hydraulics", "acceleration", "engine_speed"),
                    lambda: "must be strictly increasing")
        sp = spec.engine.speeds
        out += flag((t.engine_speed[0] > sp.idle) | (t.engine_speed[-1] < sp.overspeed),
                    ("hydraulics", "acceleration", "engine_speed"),
                    lambda: "must span the served band idle … overspeed")
    return out


def _control_grid(spec, c):
    names = [lc.name for lc in spec.load_cases]
    if c.grid.load_case is not None and c.grid.load_case not in names:
        return [(("control", "grid", "load_case"),
                 f"no load case {c.grid.load_case!r} (have: {', '.join(names)})")]
    if c.grid.load_case is None and not any(lc.kind == "continuous" for lc in spec.load_cases):
        return [(("control", "grid", "load_case"), "name the load case (none is continuous)")]
    return []


def _control_valves(c):
    out, seen = [], set()
    for i, v in enumerate(c.valve):
        vp = ("control", "valve", i)
        if v.name in seen:
            out.append((vp + ("name",), f"duplicate valve name {v.name!r}"))
        seen.add(v.name)
        given = [k for k in ("gain", "integrator_gain", "frf_file") if getattr(v, k) is not None]
        if len(given) != 1:
            out.append((vp, "give exactly one of gain, integrator_gain (parametric) or "
                            f"frf_file (measured){'; got ' + ', '.join(given) if given else ''}"))
        if v.frf_file is not None and (v.zeros or v.poles or v.resonances or v.delay):
            out.append((vp + ("frf_file",), "measured data already contain the dynamics and "
                                            "delay; drop zeros/poles/resonances/delay"))
        if c.inner.structure == "PI" and v.integrator_gain is not None:
            out.append((("control", "inner", "structure"),
                        f"valve {v.name!r} integrates; a PI inner controller would put a "
                        "double pole at s = 0 (not supported: use 'P')"))
    return out


def _control_controllers(c):
    out = []
    for side in ("inner", "outer"):
        ctl = getattr(c, side)
        if ctl.structure == "P" and ctl.integral_times:
            out.append((("control", side, "integral_times"), "only for structure 'PI'"))
        g = c.gains
        if g is not None:
            ti = getattr(g, f"{side}_integral_time")
            if (ti is not None) != (ctl.structure == "PI"):
                out.append((("control", "gains", f"{side}_integral_time"),
                            f"give it exactly when control.{side}.structure is 'PI'"))
    return out


def _control(spec):
    from ..models.shift import REGISTRY

    c = spec.control
    if c is None:
        return []
    model = REGISTRY.get(c.shift_model)
    params = getattr(c, model.section)
    if params is None:
        shift = [(("control", "shift_model"),
                  f"shift model {model.name!r} needs its section 'control.{model.section}'")]
    else:
        shift = [(("control", model.section) + sub, msg)
                 for sub, msg in model.check_params(params)]
    return (shift + _control_grid(spec, c) + _control_valves(c) + _control_controllers(c)
            + _control_sizes(c))


MAX_FREQUENCIES = 20_000         # the control stage's grid: ~1 100 for the reference spec
MAX_SIM_STEPS = 50_000_000       # ~20 s of the kernel: the WHTC at 0.67 ms is 2.7 million


def _control_sizes(c):
    """The control stage's frequency grid reaches from below the lowest band edge to past
    every bound's band edge (physics.control.grid_start / past_band: the stage's own span), in
    steps that resolve the longest valve delay (physics.control.grid_size counts it): bounded,
    so that a bound 'below: 1e9 Hz' is an error at its line and not a run that never ends (the
    stage guards the rest of the grid)."""
    from ..physics.control import grid_size, grid_start, past_band

    T = max((v.delay for v in c.valve), default=0.0)
    names = ("inner_sensitivity", "speed_sensitivity", "disturbance_sensitivity")
    w_lo = grid_start([getattr(c.bounds, name).below for name in names])
    out = []
    for name in names:
        b = getattr(c.bounds, name)
        n = grid_size(w_lo, past_band(b.below), T, c.frequency_points)
        if n > MAX_FREQUENCIES:
            out.append((("control", "bounds", name, "below"),
                        f"a bound up to {b.below / (2 * math.pi):.3g} Hz with a "
                        f"{T * 1e3:.3g} ms valve delay needs {n} frequencies (limit "
                        f"{MAX_FREQUENCIES}): a sensitivity bound that high is not a design "
                        "requirement"))
    return out


#: the shortest valve delay that is not zero: a pressure wave in oil (~1 400 m/s) needs about
#: 1 µs per 1.4 mm, and a valve's delay is its oil path's and more (fig. 2.14: ms)
MIN_VALVE_DELAY = 1e-6     # [s]


def _valve_delays(spec):
    """A valve delay is none (0) or a physical one (≥ MIN_VALVE_DELAY): a 1e-308 s delay
    would ask the simulation for steps no run can take."""
    c = spec.control
    if c is None:
        return []
    return [problem for i, v in enumerate(c.valve) for problem in flag(
        (0 < v.delay) & (v.delay < MIN_VALVE_DELAY), ("control", "valve", i, "delay"),
        lambda v=v: f"a delay of {v.delay:g} s is shorter than any valve's: give 0 (none) or at "
                    f"least {MIN_VALVE_DELAY * 1e6:g} µs (a pressure wave in oil needs about 1 µs "
                    "per 1.4 mm)")]


def _simulation_size(spec, sim):
    """The number of fixed steps a run takes, bounded (MAX_SIM_STEPS)."""
    if sim.step is None or spec.control is None:
        return []
    if sim.duration is not None:
        T = sim.duration
    elif sim.cycle == "whtc":
        T = 1800.0
    else:
        return []     # a CSV's length is checked when it is read
    n = T / sim.step
    return flag(n > MAX_SIM_STEPS, ("simulation", "step"),
                lambda: f"{T:g} s at a step of {sim.step:g} s is {n:.3g} steps (limit "
                        f"{MAX_SIM_STEPS:g}): a longer step, or a shorter duration")


def _no_time_domain(name) -> str:
    """Why shift model ``name`` cannot be simulated ("" if it can: it has a time-domain form)."""
    from ..models.shift import REGISTRY

    if REGISTRY.get(name).time_domain is not None:
        return ""
    return (f"shift model {name!r} has no time-domain form (ShiftModel.time_domain), so the "
            "'simulation' section cannot run it: choose a model with one, or drop the section")


def _simulation(spec):
    sim = spec.simulation
    if sim is None:
        return []
    out = []
    p = ("simulation",)
    if spec.control is None:
        out.append((p, "a simulation runs the control stage's design: the spec needs a "
                       "'control' section"))
    elif _no_time_domain(spec.control.shift_model):
        out.append((("control", "shift_model"), _no_time_domain(spec.control.shift_model)))
    elif sim.valve is not None and sim.valve not in [v.name for v in spec.control.valve]:
        out.append((p + ("valve",), f"no control.valve named {sim.valve!r}"))
    else:
        v = next(x for x in spec.control.valve if sim.valve in (None, x.name))
        if v.frf_file is not None or v.integrator_gain is not None:
            out.append((p + ("valve",), f"valve {v.name!r} is {'measured data' if v.frf_file else 'integrating'}: "
                                        "the time domain needs a parametric valve with a 'gain' "
                                        "(poles, zeros, resonances, delay)"))
    if sim.cycle == "whtc":
        w = sim.whtc
        if w is None:
            out.append((p + ("whtc",), "the WHTC's denormalization (UN GTR No. 4) needs "
                                       "simulation.whtc: low_speed, preferred_speed, high_speed"))
        else:
            out += flag(np.logical_not((spec.engine.speeds.idle < w.low_speed)
                                       & (w.low_speed <= w.preferred_speed)
                                       & (w.preferred_speed <= w.high_speed)),
                        p + ("whtc",), lambda: "needs idle < low_speed ≤ preferred_speed ≤ "
                                               "high_speed")
    elif sim.whtc is not None:
        out.append((p + ("whtc",), "only for cycle 'whtc'"))
    return out + _simulation_size(spec, sim) + _uncertainty(sim)


def _uncertainty(sim):
    """Each range of simulation.uncertainty is [lo, hi] with lo ≤ hi."""
    u = sim.uncertainty
    if u is None:
        return []
    unit = {"kappa_error": "%", "valve_gain": "dB", "valve_delay": "ms"}
    return [(("simulation", "uncertainty", name),
             "a range is [lo, hi] with lo ≤ hi (got [" + ", ".join(
                 fmt(x, unit.get(name, "-"), "g") for x in rng) + "])")
            for name, rng in u if rng is not None and rng[0] > rng[1]]


# --- layout scvt -------------------------------------------------------------------------
def _scvt_application(spec):
    out = []
    if (spec.driveline is None) == (spec.load is None):
        out.append((("driveline",), "layout 'scvt' needs exactly one application: a "
                                    "'driveline' or a constant-speed 'load'"))
    for i, case in enumerate(spec.load_cases):
        if case.torque is not None and case.shaft != "engine":
            out.append((("load_cases", i, "shaft"), "an SCVT load case's torque acts on the "
                                                    "'engine' shaft"))
    sm = spec.shift_models
    if sm is not None and sm.load_case is not None and \
            sm.load_case not in [c.name for c in spec.load_cases]:
        out.append((("shift_models", "load_case"), f"no load case {sm.load_case!r}"))
    return out


def _scvt_driveline(spec):
    """The engine delivers its maximum torque at a running speed (idle … over-speed), so its
    maximum power lies between T_max ω_idle and T_max ω_overspeed."""
    d = spec.driveline
    if d is None:
        return []
    sp = spec.engine.speeds
    lo, hi = d.max_torque * sp.idle, d.max_torque * sp.overspeed
    if lo <= d.max_power <= hi:
        return []
    return [(("driveline", "max_power"),
             f"{fmt(d.max_power, 'kW', '.4g')} is not an engine of {fmt(d.max_torque, 'N*m', '.4g')}"
             f" running {fmt(sp.idle, 'rpm', '.0f')} … {fmt(sp.overspeed, 'rpm', '.0f')}: its "
             f"maximum torque at a running speed gives at least {fmt(lo, 'kW', '.4g')}, and no "
             f"more than {fmt(hi, 'kW', '.4g')} at the over-speed (T_max ω)")]


def _scvt_variators(spec):
    return (variator(spec.variators.A, ("variators", "A"))
            + variator(spec.variators.B, ("variators", "B")))


_COMMON = (_band_order, _load_cases, _kappa_section, _kappa_use, _actuators)
#: the rules of each layout
RULES = {
    "pto": _COMMON + (_pto_variator, _hydraulics, _control, _valve_delays, _simulation),
    "scvt": _COMMON + (_scvt_application, _scvt_driveline, _scvt_variators),
}


def consistency(spec) -> list[tuple[tuple, str]]:
    """Every contradiction of the spec's layout rules, as (path tuple, message)."""
    return [problem for rule in RULES[spec.layout] for problem in rule(spec)]
