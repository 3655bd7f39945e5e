"""The envelope set: the runs besides the drive cycle that take the design where it is
stressed (docs/models.md §11.4), built from the spec and the stages' results.

* ``band, <case>`` — every load case: held at idle, up the served band to the long-term
  over-speed at the acceleration envelope's rate, held, down at the deceleration's, held;
  the envelope is the hydraulics table's (the one the pump is sized on), at most
  engine.max_acceleration, or engine.max_acceleration throughout without a table;
* ``slow ramp, <case>`` — the control grid's load case up and down the band at
  ``envelope.slow_rate`` (≤ 100 rpm/s): the band's steady tracking, the shift model's
  validity edge and its fallback included;
* ``load steps at idle`` / ``… at over-speed`` — every load case to every other one
  (each ordered pair once), each held, a step taking ``envelope.load_step_time`` (at least one
  simulation step).

Each run is a cycle of straight lines between breakpoints (sim/build.py: no overshoot of the
acceleration at a corner); ``envelope.corner_time`` spreads a ramp's start and end (ω̇_e
changes linearly over it: an engine's acceleration does not step).  The load power of a case at an engine speed is the clamping
stage's, so a torque case is what the static stages sized.

Functions
---------
rates(spec, w)                 → (acceleration, deceleration) magnitudes at engine speeds w
ramp(w0, w1, rate_fn)          → (t, ω): breakpoints of a ramp at ω̇ = rate_fn(ω)
rounded(t, ω, corner)          → (t, ω) with the acceleration's steps spread over ``corner``
runs(spec, clamp, setup)       → [Run]
"""
from __future__ import annotations

import numpy as np

from ...records import dataclass
from ...units import fmt

#: the ramps' breakpoints: at most this far apart in engine speed [rad/s] (10 rpm), so the
#: lines' slopes follow the envelope's rate to 0.1 %
_RAMP_DW = 10 * 2 * np.pi / 60
#: [s] the sampling of a run whose corners are rounded (``rounded``)
_CORNER_H = 0.002


@dataclass(frozen=True)
class Run:
    """One run of the envelope set: its name, kind (band, slow, steps), the load case(s) it
    holds, its cycle (a spec.cycle.Cycle with the load power)."""
    name: str
    kind: str
    cycle: object


def rates(spec, w) -> tuple[np.ndarray, np.ndarray]:
    """(ω̇_acc, ω̇_dec) magnitudes [rad/s²] at engine speeds ``w``: the hydraulics
    acceleration table (linear in ω_e, as the hydraulics stage reads it), each at most
    engine.max_acceleration; engine.max_acceleration where there is no table."""
    e, h = spec.engine, spec.hydraulics
    w = np.asarray(w, float)
    top = np.full_like(w, e.max_acceleration)
    t = h.acceleration if h is not None else None
    if t is None:
        return top, top.copy()
    return (np.minimum(np.interp(w, t.engine_speed, t.acceleration), top),
            np.minimum(np.interp(w, t.engine_speed, t.deceleration), top))


def ramp(w0: float, w1: float, rate_fn) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints (t from 0, ω) of a ramp from w0 to w1 [rad/s] at ω̇ = ±rate_fn(ω) > 0:
    between breakpoints ≤ 10 rpm apart the rate is taken linear in ω, and the time over each
    is exact for it (Δω times the log mean of 1/ω̇)."""
    n = max(2, int(np.ceil(abs(w1 - w0) / _RAMP_DW)) + 1)
    w = np.linspace(w0, w1, n)
    a = np.asarray(rate_fn(w), float)
    a0, a1, dw = a[:-1], a[1:], np.abs(np.diff(w))
    with np.errstate(divide="ignore", invalid="ignore"):
        logmean = np.where(np.abs(a1 - a0) > 1e-12 * a0, (a1 - a0) / np.log(a1 / a0), a0)
    return np.concatenate([[0.0], np.cumsum(dw / logmean)]), w


def _cycle(name, pieces, load_fn, corner=0.0):
    """A Cycle from (t, ω) pieces laid end to end (each from its own t = 0; a piece's first
    point is the previous one's last), its corners rounded over ``corner`` [s]
    (``rounded``), and the load power [W] as a function of (t, ω)."""
    from ...spec.cycle import Cycle

    ts, ws = [np.array([0.0])], [pieces[0][1][:1]]
    t_end = 0.0
    for t, w in pieces:
        ts.append(t_end + t[1:])
        ws.append(w[1:])
        t_end += t[-1]
    t, w = rounded(np.concatenate(ts), np.concatenate(ws), corner)
    return Cycle(name, t, w, load_fn(t, w))


def rounded(t, w, corner):
    """(t, ω) with the acceleration's steps spread over ``corner`` [s]: ω averaged over a
    moving window of that width (so ω̇ is the window's average of ω̇, changing linearly at a
    corner, jerk ω̇/corner), sampled every ``_CORNER_H``; unchanged for 0.  The ends hold."""
    if corner <= 0:
        return t, w
    h = _CORNER_H
    n = max(1, int(round(corner / h))) | 1          # odd: a centred window
    tf = np.arange(t[0], t[-1] + 0.5 * h, h)
    wf = np.interp(tf, t, w)
    k = n // 2
    pad = np.concatenate([np.full(k, wf[0]), wf, np.full(k, wf[-1])])
    c = np.concatenate([[0.0], np.cumsum(pad)])
    return tf, (c[n:] - c[:-n]) / n


def _hold(w, T):
    return np.array([0.0, T]), np.array([w, w])


def _case_power(clamp, eta):
    """load case name → P(ω_e) [W] at the generator shaft: the clamping stage's secondary
    power of the case at that engine speed (τ_s ω_s), times the final belt's η."""
    def fn(case):
        return lambda t, w: eta * np.interp(w, clamp.engine_speed, case.power_secondary)

    return {c.name: fn(c) for c in clamp.cases}


def _band(spec, power, name, env):
    idle, over = spec.engine.speeds.idle, spec.engine.speeds.overspeed
    acc = lambda w: rates(spec, w)[0]   # noqa: E731
    dec = lambda w: rates(spec, w)[1]   # noqa: E731
    pieces = [_hold(idle, env.hold), ramp(idle, over, acc), _hold(over, env.hold),
              ramp(over, idle, dec), _hold(idle, env.hold)]
    return Run(f"band, {name}", "band", _cycle(f"band, {name}", pieces, power[name],
                                               env.corner_time))


def _slow(spec, power, name, env):
    idle, over = spec.engine.speeds.idle, spec.engine.speeds.overspeed
    r = lambda w: np.full_like(w, env.slow_rate)   # noqa: E731
    pieces = [_hold(idle, env.hold), ramp(idle, over, r), _hold(over, env.hold),
              ramp(over, idle, r), _hold(idle, env.hold)]
    return Run(f"slow ramp {fmt(env.slow_rate, 'rpm/s', '.0f')}, {name}", "slow",
               _cycle(f"slow ramp, {name}", pieces, power[name], env.corner_time))


def _tour(n: int) -> list[int]:
    """An order of 0 … n−1 that steps from every one to every other exactly once (an Euler
    circuit of the complete directed graph, Hierholzer), starting and ending at 0."""
    left = {i: [j for j in range(n) if j != i] for i in range(n)}
    stack, out = [0], []
    while stack:
        v = stack[-1]
        if left[v]:
            stack.append(left[v].pop(0))
        else:
            out.append(stack.pop())
    return out[::-1]


def _steps(clamp, power, w, where, env, dt):
    """Load steps at engine speed w: the cases in an order that steps between every two."""
    names = [c.name for c in clamp.cases]
    order = [names[i] for i in _tour(len(names))]
    T, rise = env.hold, max(env.load_step_time, dt)
    t = [0.0]
    p = [power[order[0]](0.0, w)]
    for a, b in zip(order[:-1], order[1:]):
        t += [t[-1] + T, t[-1] + T + rise]
        p += [power[a](0.0, w), power[b](0.0, w)]
    t.append(t[-1] + T)
    p.append(power[order[-1]](0.0, w))
    from ...spec.cycle import Cycle

    t = np.array(t)
    return Run(f"load steps at {where}", "steps",
               Cycle(f"load steps at {where}: " + " → ".join(order), t, np.full_like(t, w),
                     np.array(p, float)))


def runs(spec, clamp, setup) -> list[Run]:
    """The envelope set of a spec (module docstring); ``setup`` gives the step and the
    control grid's load case (the slow ramp's)."""
    env = spec.simulation.envelope
    power = _case_power(clamp, spec.drive.final_belt.efficiency)
    out = [_band(spec, power, c.name, env) for c in clamp.cases]
    rated = setup.load_case if setup.load_case in power else clamp.cases[0].name
    out.append(_slow(spec, power, rated, env))
    if len(clamp.cases) > 1:
        s = spec.engine.speeds
        out += [_steps(clamp, power, s.idle, "idle", env, setup.step),
                _steps(clamp, power, s.overspeed, "over-speed", env, setup.step)]
    return out
