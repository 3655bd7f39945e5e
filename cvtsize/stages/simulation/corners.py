"""The uncertainty set: plants that are not the controller's model (docs/models.md §11.5),
and the plants whose limits are lifted to measure what a saturation cost.

A corner is the design's Setup with another plant — the same compiled kernel, the same
controller (its gains, its κ maps and shift-model constants for the feedforward and the
strategy), another ``plant`` or ``params``:

``plant_shift_scale``     the plant's ṙ × the value (Params.run.plant_scale)
``kappa_error``           the plant's κ maps × (1 + e) (Plant.kappa; the controller's stay)
``valve_gain``            the plant's valves × 10^(dB/20) (their input and direct gains)
``valve_delay``           the valves' delay, in whole steps: lo rounded down, hi up
                          (Params.loops.delay_n; the label says what ran)
``traction_coefficient``  the plant's μ: its s_f against slip and its Ψ_s (κ) are the
                          plant's, the controller still clamps for the design's μ
                          (Params.variator.slip_scale; κ tables of that μ where the κ model
                          depends on it)

Every corner of the box of the ranges given (2^k for k ranges) runs; the nominal plant is
the spec's (simulation.plant_shift_scale, the design's valve, κ and μ).

Functions
---------
corners(spec, setup)   → [Corner]   the nominal plant first, then the box's corners
lifted(setup, what)    → Setup      the plant without one limit ("pressure_line",
                                    "pressure_zero", "flow")
"""
from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np

from ...records import dataclass
from ...units import fmt

#: the uncertainty's parameters, in the order corners are named
PARAMETERS = ("plant_shift_scale", "kappa_error", "valve_gain", "valve_delay",
              "traction_coefficient")
NOMINAL = "nominal"


@dataclass(frozen=True)
class Corner:
    """One plant: its label ("nominal", or "plant_shift_scale = 0.5, valve_delay = 3 ms (5
    steps: 3.33 ms)"), its values by parameter, its Setup."""
    label: str
    values: dict
    setup: object


def _c(a):
    return np.ascontiguousarray(a, dtype=np.float64)


def _delay_steps(delay, step, up):
    n = delay / step
    return int(math.ceil(n - 1e-9)) if up else int(math.floor(n + 1e-9))


def _label(name, value, setup, steps=None) -> str:
    if name == "kappa_error":
        return f"κ error = {fmt(value, '%', '+.3g')}"
    if name == "valve_gain":
        return f"valve gain = {value:+.3g} dB"
    if name == "valve_delay":
        ran = steps * setup.step
        exact = abs(ran - value) <= 1e-9 * max(value, 1e-12)
        return (f"valve delay = {fmt(value, 'ms', '.3g')}" + ("" if exact else
                f" (run as {steps} steps: {fmt(ran, 'ms', '.3g')})"))
    if name == "traction_coefficient":
        return f"μ = {value:.3g}"
    return f"{name} = {value:.3g}"


def _with(setup, name, value, hi, kappa_cache):
    """``setup`` with one parameter of the plant at ``value`` (the range's hi end: ``hi``);
    returns (Setup, label part)."""
    p, pl = setup.params, setup.plant
    if name == "plant_shift_scale":
        return replace(setup, params=p._replace(run=p.run._replace(plant_scale=value))), \
            _label(name, value, setup)
    if name == "kappa_error":
        return replace(setup, plant=pl._replace(kappa=_scaled(pl.kappa, value, kappa_cache))), \
            _label(name, value, setup)
    if name == "valve_gain":
        g, v = 10.0 ** (value / 20.0), pl.valve
        valve = v._replace(Bd=_c(v.Bd * g), Dd=v.Dd * g, dc=v.dc * g)
        return replace(setup, plant=pl._replace(valve=valve)), _label(name, value, setup)
    if name == "valve_delay":
        n = _delay_steps(value, setup.step, hi)
        return replace(setup, params=p._replace(loops=p.loops._replace(delay_n=n))), \
            _label(name, value, setup, n)
    return _traction(setup, value, kappa_cache), _label(name, value, setup)


def _scaled(kappa, error, cache):
    """The κ map × (1 + error), made once per map and error (the corners share it)."""
    key = ("kappa_error", id(kappa), error)
    if key not in cache:      # the map is held beside its scaled copy: its id stays its own
        cache[key] = (kappa, _c(kappa * (1.0 + error)))
    return cache[key][1]


def _traction(setup, mu, cache):
    """The plant of traction coefficient ``mu``: s_f against slip scaled by μ/μ_design, and
    its κ maps at that μ where the κ model depends on μ (tabulated once per μ;
    Setup.kappa_at gives None where it does not)."""
    p = setup.params
    out = replace(setup, params=p._replace(
        variator=p.variator._replace(slip_scale=mu / setup.mu)))
    if mu not in cache:
        cache[mu] = setup.kappa_at(mu) if setup.kappa_at is not None else None
    tab = cache[mu]
    if tab is None:
        return out
    k, k_ok, _, k_in, _ = tab
    return replace(out, plant=out.plant._replace(kappa=_c(k), kappa_ok=_c(k_ok),
                                                 kappa_in=_c(k_in)))


def corners(spec, setup) -> list[Corner]:
    """The nominal plant, then every corner of the uncertainty box (module docstring)."""
    out = [Corner(NOMINAL, {}, setup)]
    u = spec.simulation.uncertainty
    if u is None:
        return out
    given = [(n, getattr(u, n)) for n in PARAMETERS if getattr(u, n) is not None]
    cache: dict = {}
    for ends in itertools.product((0, 1), repeat=len(given)):
        s, labels, values = setup, {}, {}
        # μ first: its κ tables replace the plant's, which κ's error then scales
        for (name, rng), end in sorted(zip(given, ends), key=lambda g: g[0][0] != _MU):
            s, labels[name] = _with(s, name, rng[end], bool(end), cache)
            values[name] = rng[end]
        out.append(Corner(", ".join(labels[n] for n, _ in given), values, s))
    return out


_MU = "traction_coefficient"


#: what a counterfactual run lifts, and how
LIFTS = ("pressure_line", "pressure_zero", "flow")


def lifted(setup, what: str):
    """``setup`` without one of its limits — the chambers' upper pressure (the line's),
    their lower (0: they may pull), the pump's flow — to measure what that limit cost."""
    p = setup.params
    if what == "pressure_line":
        return replace(setup, params=p._replace(loops=p.loops._replace(p_cap=math.inf)))
    if what == "pressure_zero":
        return replace(setup, params=p._replace(loops=p.loops._replace(p_min=-math.inf)))
    return replace(setup, params=p._replace(pump=p.pump._replace(limit_flow=False)))
