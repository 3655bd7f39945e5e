"""The simulation stage's checks: each the worst over every run of the verdict — the drive
cycle, the envelope set, each under the nominal plant and every uncertainty corner — naming
the run and the plant that decided it (docs/models.md §11.6).

Errors: simulation.tolerance (every run's time outside load.tolerance within
simulation.allowed_time_outside), simulation.no_slip (s_f ≥ 1 with the plant's μ, and κ
has an equilibrium: physics), simulation.safety (s_f ≥ clamping.required_safety_factor with
the design's μ, a ≥ comparison without tolerance), simulation.saturation.{pressure_line,
pressure_zero, flow} (judged by effect: what lifting the limit gives back, an error from
SIM_SATURATION_COST of the tolerance band or of the margin s_f,req − 1), simulation.defined.
Warnings: simulation.served_band, simulation.model_validity; information:
simulation.saturation.end_stop (its effect is the tolerance's).

Functions
---------
checks(spec, res, effects) → [Check]
cost(run, free, spec)      → (deviation given back [-], s_f given back [-])
"""
from __future__ import annotations

from ...defaults import SIM_SATURATION_COST
from ...records import dataclass
from ...results import make_check
from ...units import fmt

NAME = "simulation"
#: the saturations judged by effect: (result field, spec path, what)
SATURATIONS = {
    "pressure_line": ("time_pressure_line", "hydraulics.line_pressure",
                      "a valve asking for more than the line gives (the chamber at the line)"),
    "pressure_zero": ("time_pressure_zero", "actuation",
                      "a valve asking for a negative chamber pressure (held at 0)"),
    "flow": ("time_flow_limited", "hydraulics.pump.displacement",
             "the shift rate limited by the pump's flow"),
}


@dataclass(frozen=True)
class Effect:
    """What one saturation cost in the run where it cost most: the run (a RunSummary), the
    deviation and safety factor it took, measured against the same run without the limit."""
    run: object
    deviation: float        # [-] of generator speed
    safety: float           # [-] of s_f (the least of the design's and the slip s_f)


def cost(run, free) -> tuple[float, float]:
    """(deviation, s_f) a limit cost: ``run`` with it against ``free`` without (≥ 0)."""
    sf = min(run.safety_min, run.slip_safety_min)
    sf_free = min(free.safety_min, free.slip_safety_min)
    return max(run.max_deviation - free.max_deviation, 0.0), max(sf_free - sf, 0.0)


def _secs(t: float) -> str:
    """A duration for a message: 0.1 s resolution from 1 s on, three digits below."""
    return fmt(t, "s", ".1f" if abs(t) >= 1 else ".3g")


def _where(r) -> str:
    """Which run, under which plant: "'band, rated' (nominal plant)"."""
    plant = "the nominal plant" if r.corner == "nominal" else r.corner
    return f"'{r.name}' ({plant})"


def _tolerance(spec, runs):
    sim, tol = spec.simulation, spec.load.tolerance
    worst = max(runs, key=lambda r: (r.time_outside, r.max_deviation))
    ok = all(r.time_outside <= sim.allowed_time_outside for r in runs)
    n_plants = len({r.corner for r in runs})
    what = (f"largest deviation {fmt(worst.max_deviation, '%', '.3g')} in {_where(worst)} at "
            f"{fmt(worst.max_deviation_time, 's', '.2f')}")
    return make_check(
        "simulation.tolerance", NAME, passed=ok, value=worst.time_outside,
        limit=sim.allowed_time_outside, unit="s", spec_path="load.tolerance",
        message=f"generator speed within ±{fmt(tol, '%', '.3g')} in all {len(runs)} runs of "
                f"{n_plants} plant(s) (allowed outside: {_secs(sim.allowed_time_outside)}); "
                f"{what}",
        fail=f"generator speed {_secs(worst.time_outside)} outside ±{fmt(tol, '%', '.3g')} "
             f"(allowed {_secs(sim.allowed_time_outside)}): {what}; would pass with a "
             "faster loop or shift, a slower envelope, or a wider load.tolerance")


def _no_slip(runs):
    worst = min(runs, key=lambda r: (r.slip_safety_min, -r.time_slipping))
    slipping = [r for r in runs if r.time_slipping > 0]
    longest = max(slipping, key=lambda r: r.time_slipping) if slipping else worst
    return make_check(
        "simulation.no_slip", NAME, passed=not slipping, value=longest.time_slipping,
        limit=0.0, unit="s", spec_path="clamping.required_safety_factor",
        message=f"both pulleys hold the torque (s_f ≥ 1 with the plant's μ) at every step of "
                f"all {len(runs)} runs; the least s_f {worst.slip_safety_min:.4g} in "
                f"{_where(worst)}",
        fail=f"a pulley slips (s_f < 1 with the plant's μ, or no κ equilibrium) for "
             f"{_secs(longest.time_slipping)} in {_where(longest)}; least s_f "
             f"{worst.slip_safety_min:.4g} in {_where(worst)}: more clamping (c_s, "
             "required_safety_factor) or faster pressure loops would pass")


def _safety(spec, res, runs):
    s_req = res.required_safety_factor
    worst = min(runs, key=lambda r: r.safety_min)
    below = max(runs, key=lambda r: r.time_below_required)
    cmd = (f"; the floor is commanded at s_f {res.floor_command:.4g}"
           if res.floor_command != s_req else "")
    what = (f"least s_f {worst.safety_min:.4g} ({worst.safety_min_pulley} pulley, in "
            f"{_where(worst)} at {fmt(worst.safety_min_time, 's', '.2f')})")
    return make_check(
        "simulation.safety", NAME, passed=worst.safety_min >= s_req, value=worst.safety_min,
        limit=s_req, unit="-", spec_path="clamping.required_safety_factor",
        message=f"{what} ≥ the required {s_req:g} at every step of all {len(runs)} runs{cmd}",
        fail=f"{what} < the required {s_req:g}; {_secs(below.time_below_required)} below it in "
             f"{_where(below)}{cmd}: a larger simulation.floor_margin, slower envelope "
             "corners or a better damped pressure loop would pass")


def _saturation(spec, kind, runs, effect):
    field_, path, what = SATURATIONS[kind]
    hit = [r for r in runs if getattr(r, field_) > 0]
    cid = f"simulation.saturation.{kind}"
    if not hit:
        return make_check(cid, NAME, passed=True, value=0.0, limit=SIM_SATURATION_COST,
                          unit="%", spec_path=path, message=f"no time with {what} in any run")
    longest = max(hit, key=lambda r: getattr(r, field_))
    when = (f"{_secs(getattr(longest, field_))} with {what} in {_where(longest)} "
            f"({len(hit)} of {len(runs)} runs)")
    tol, margin = spec.load.tolerance, res_margin(spec)
    e = effect
    share = max(e.deviation / tol, e.safety / margin if margin > 0 else 0.0)
    told = (f"lifting the limit in {_where(e.run)} gives back "
            f"{fmt(e.deviation, '%', '.3g')} of generator speed ({fmt(e.deviation / tol, '%', '.3g')} "
            f"of the ±{fmt(tol, '%', '.3g')} band) and {e.safety:.3g} of s_f "
            f"({fmt(e.safety / margin if margin > 0 else 0.0, '%', '.3g')} of the margin "
            f"s_f,req − 1)")
    return make_check(
        cid, NAME, passed=share < SIM_SATURATION_COST, value=share,
        limit=SIM_SATURATION_COST, unit="%", spec_path=path,
        message=f"{when}: it costs little — {told} (an error from "
                f"{fmt(SIM_SATURATION_COST, '%', '.3g')})",
        fail=f"{when}: it costs tolerance or safety margin — {told}; a design whose "
             f"{kind.replace('_', ' ')} limit is not reached would pass")


def res_margin(spec) -> float:
    """The safety margin s_f,req − 1 a saturation's cost is measured in."""
    return spec.clamping.required_safety_factor - 1.0


def _information(cid, runs, field_, path, what):
    longest = max(runs, key=lambda r: getattr(r, field_))
    t = getattr(longest, field_)
    return make_check(f"simulation.{cid}", NAME, passed=True, value=t, limit=None, unit="s",
                      spec_path=path, message=(f"no time {what}" if t <= 0 else
                                               f"{_secs(t)} {what} in {_where(longest)} "
                                               "(its effect is the tolerance check's)"))


def _warning(cid, runs, field_, path, what):
    longest = max(runs, key=lambda r: getattr(r, field_))
    t = getattr(longest, field_)
    return make_check(f"simulation.{cid}", NAME, passed=t <= 0, value=t, limit=0.0, unit="s",
                      severity="warning", spec_path=path,
                      message=(f"no time {what}" if t <= 0 else
                               f"{_secs(t)} ({fmt(t / longest.duration, '%', '.1f')} of the "
                               f"run) {what} in {_where(longest)}"))


def _validity(res, runs):
    nominal = [r for r in runs if r.corner == "nominal"]
    t = sum(r.time_outside_models for r in nominal)
    total = sum(r.duration for r in nominal)
    sm, k = sum(r.time_shift_model_out for r in nominal), sum(r.time_kappa_out for r in nominal)
    fb = res.shift_fallback or "the shift model holds over the whole ratio range"
    return make_check(
        "simulation.model_validity", NAME, passed=t <= 0, value=t, limit=0.0, unit="s",
        severity="warning", spec_path="control.shift_model",
        message=(f"{_secs(t)} of the nominal plant's {_secs(total)} ({fmt(t / total, '%', '.1f')}) "
                 f"outside the models' range: the shift model outside its validity for "
                 f"{_secs(sm)} ({fb}); κ outside its fitted range for {_secs(k)}, the model "
                 "extrapolated" if t > 0 else "both models inside their range throughout"))


def checks(spec, res, effects: dict) -> list:
    """Every check of the stage from the result's runs (``res.every_run``) and the measured
    effect of each saturation that happened (``effects``: kind → Effect)."""
    runs = res.every_run
    out = [_tolerance(spec, runs), _no_slip(runs), _safety(spec, res, runs)]
    out += [_saturation(spec, k, runs, effects.get(k)) for k in SATURATIONS]
    out += [_information("saturation.end_stop", runs, "time_end_stop", "variator",
                         "at a ratio end stop"),
            _warning("served_band", runs, "time_out_of_band", "engine.speeds",
                     "with the engine outside idle … long-term over-speed"),
            _validity(res, runs)]
    bad = [r for r in runs if not r.defined]
    if bad:
        out.insert(0, make_check(
            "simulation.defined", NAME, passed=False, value=None, limit=None, unit="-",
            spec_path="simulation", message=f"{len(bad)} run(s) became undefined (a division "
            f"by zero or an overflow on the way: NaN or infinite values), first "
            f"{_where(bad[0])}: their other checks mean nothing"))
    return out
