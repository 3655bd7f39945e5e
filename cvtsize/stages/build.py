"""Spec → the physics objects that several stages share (one place, one convention).

Objects / functions
-------------------
Actuator                    a pulley's piston: area [m²], c_f [N·s²], spring [N, N/m]; its spring,
                            zero-pressure floor and pressure at (ω, R) (eq. 2.8–2.10)
actuator(side, pulley, rho, closed_radius, beta)
                            the Actuator of ``actuation.primary`` / ``.secondary`` (C.1 for c_f)
pto_secondary_torque(case, spec, kin, r)
                            τ_s [N·m] of a load case on the CS-PTO's secondary, and how
Valve(valve, base)          G_h(jω) of one control.valve[] entry: parametric or measured FRF
provenance_check(...)       warning: a κ model used on a variator it was not fitted on (type,
                            name, geometry: FittedOn.differences)
Verdict                     a check's numbers (id, passed, value, limit, unit, path, severity,
                            present) for one design or a batch; .check(stage, message, fail)

Over designs
------------
The static stages compute one design or a batch of N designs with the same code
(cvtsize.study.batch): a spec value is a float for one design, an (N, 1) array over a batch;
a quantity over a stage's grid is (M,) or (N, M) — (M,) where it depends on no varied value;
a reduction over the grid (``grid_max`` …) gives a float or an (N, 1) array.

one(x)                      a float for one design, the array over designs
bands(values)               design values stacked on a last axis: (B,) or (N, B)
column(x, i)                item i of the last axis: a float, or (N, 1)
filled(like, value)         an array of ``like``'s grid shape holding a design value
grid_max, grid_min, grid_all, grid_any, grid_sum, grid_least(_value), grid_most   over the
                            grid (series_most_value: over several series)
at_point(x, i)              x at grid index i (an int or (N, 1))
stack_series, series_most, series_count, per_series   series of grid points (S, M), (N, S, M)
interp(x, xp, fp)           np.interp with a table of design values
"""
from __future__ import annotations

import numpy as np

from ..defaults import CONTROL_FRF_LOW_PHASE
from ..physics import clamping as cl
from ..records import dataclass
from ..results import make_check, quantity
from ..units import fmt


@dataclass
class Actuator:
    """A pulley's piston and spring, with the one convention both layouts use (eq. 2.8–2.10):

        F = A p + c_f ω² + F_k,   F_k = F_k,0 + k x_open,   x_open = 2 tan β (R_closed − R)

    the spring holds its preload with the sheaves closed (the pulley's largest running
    radius R_closed) and is compressed as the sheave opens.  A chamber pressure cannot be
    negative, so the least force the pulley can have is ``floor(ω, R)`` = c_f ω² + F_k (at
    p = 0); a force below it is not commanded but raised to it (and the partner follows).
    """

    side: str
    area_source: str
    centrifugal_source: str
    piston_area: float = quantity("cm^2")
    centrifugal_coefficient: float = quantity("N*s^2")
    spring_preload: float = quantity("N")
    spring_stiffness: float = quantity("N/mm")
    closed_radius: float = quantity("mm", "running radius with the sheaves closed: the spring "
                                          "holds its preload there")
    half_sheave_angle: float = quantity("deg")

    def spring(self, R):
        """Spring force F_k [N] at running radius R [m] (eq. 2.10)."""
        x_open = 2 * np.tan(self.half_sheave_angle) * (self.closed_radius - np.asarray(R))
        return cl.spring_force(self.spring_preload, self.spring_stiffness, x_open)

    def floor(self, w, R):
        """The force at zero chamber pressure [N]: c_f ω² + F_k (ω [rad/s], R [m])."""
        return self.centrifugal_coefficient * np.asarray(w) ** 2 + self.spring(R)

    def floor_slopes(self, w, R):
        """(∂/∂ω [N·s/rad], ∂/∂R [N/m]) of floor(w, R): 2 c_f ω and −2 tan β k."""
        return (2 * self.centrifugal_coefficient * np.asarray(w),
                -2 * np.tan(self.half_sheave_angle) * self.spring_stiffness
                * np.ones_like(np.asarray(R, float)))

    def pressure(self, F, w, R):
        """Chamber pressure [Pa] that makes the total force F (eq. 2.8/2.9 solved for p)."""
        return cl.pressure(F, self.piston_area, self.centrifugal_coefficient, w, self.spring(R))


def actuator(side: str, pa, rho: float, closed_radius: float, beta: float) -> Actuator:
    """The Actuator of one pulley section (``piston_area`` or ``piston_geometry``, C.1), the
    pulley's sheaves closed at ``closed_radius`` [m], half sheave angle ``beta`` [rad]."""
    g = pa.piston_geometry
    if pa.piston_area is not None:
        area, a_src = pa.piston_area, "given"
    else:
        area, a_src = np.pi * (g.outer_radius ** 2 - g.inner_radius ** 2), "piston_geometry"
    if pa.centrifugal_coefficient is not None:
        cf, c_src = pa.centrifugal_coefficient, "given"
    else:
        cf = one(cl.centrifugal_coefficient(rho, g.outer_radius, g.inner_radius, g.feed_radius,
                                              g.compensation_radius))
        c_src = ("appendix C.1, compensated" if g.compensation_radius is not None
                 else "appendix C.1, no compensation chamber")
    sp = pa.spring
    return Actuator(side, a_src, c_src, area, cf, sp.preload if sp else 0.0,
                    sp.stiffness if sp else 0.0, closed_radius, beta)


def pto_secondary_torque(case, spec, kin, r):
    """τ_s [N·m] on the grid ``r`` for a load case of the CS-PTO, and a statement of how ("" over
    a batch of designs: build.one)."""
    load, drive = spec.load, spec.drive
    eta_bf, eta_bi = drive.final_belt.efficiency, drive.initial_belt.efficiency
    w_s = kin.secondary_speed
    ones = np.ones_like(r)
    if case.power is not None:
        if isinstance(case.power, str):     # "rated"
            p = load.power / (load.efficiency if load.power_basis == "electrical" else 1.0)
            basis = _said(lambda: f"rated {fmt(load.power, 'kW')} ({load.power_basis})", p)
        else:
            p, basis = case.power, _said(lambda: fmt(case.power, "kW"), case.power)
        return ones * p / (eta_bf * w_s), basis and basis + (" at the generator shaft ÷ "
                                                             "final-belt efficiency")
    t = case.torque
    named = _said(lambda: fmt(t, "N*m"), t)
    if case.shaft == "secondary":
        return ones * t, named and f"{named} on the secondary shaft"
    if case.shaft == "generator":
        return ones * t * kin.final_belt_ratio / eta_bf, named and f"{named} on the generator shaft"
    tau_p = t if case.shaft == "primary" else t * eta_bi / kin.initial_belt_ratio
    return tau_p / r, named and f"{named} on the {case.shaft} shaft (lossless variator)"


def _said(text, *values) -> str:
    """``text()`` for one design; "" over a batch (the values are arrays)."""
    return text() if all(np.ndim(v) == 0 for v in values) else ""


@dataclass(frozen=True)
class Verdict:
    """A check's numbers in SI — floats and bools for one design, (N, 1) arrays over a batch.
    ``present``: the check is in the design's run (a check made only where it fails, e.g.
    ``clamping.kappa_solved.*``)."""

    id: str
    passed: object
    value: object
    limit: object
    unit: str
    spec_path: str = ""
    severity: str = "error"
    present: object = True

    def check(self, stage: str, message: str, fail: str | None = None):
        """The Check of one design, with its message (``fail``: the message when it fails)."""
        return make_check(self.id, stage, passed=self.passed, value=self.value,
                          limit=self.limit, unit=self.unit, message=message,
                          severity=self.severity, spec_path=self.spec_path, fail=fail)


def one(x):
    """A float for one design (a 0-d value), the array unchanged over designs."""
    return float(x) if np.ndim(x) == 0 else x


def bands(values):
    """Design values stacked on a new last axis: (B,) for one design, (N, B) over a batch."""
    shape = np.broadcast_shapes(*(np.shape(v) for v in values))
    if shape == ():
        return np.array(values, dtype=float)
    return np.concatenate([np.broadcast_to(np.asarray(v, float), shape) for v in values], axis=-1)


def column(x, i):
    """Item ``i`` of the last axis as a design value: a float (1-D ``x``), or (N, 1)."""
    return float(x[i]) if np.ndim(x) == 1 else x[:, i:i + 1]


def filled(like, value):
    """An array of the grid shape of ``like`` (and of ``value``) holding ``value``."""
    out = np.empty(np.broadcast_shapes(np.shape(like), np.shape(value)))
    out[...] = value
    return out


def _over_grid(f, x):
    x = np.asarray(x)
    return f(x.reshape(-1), axis=-1) if x.ndim <= 1 else f(x, axis=-1, keepdims=True)


# the reductions as the ufuncs' own reduce (what np.max, np.sum, np.all, np.any call, without
# their Python wrappers: the same results, a few µs less each, ~150 calls a run)
def grid_max(x):
    """Largest value over the grid (NaN propagates): a float-like, or (N, 1)."""
    return _over_grid(np.maximum.reduce, x)


def grid_min(x):
    """Smallest value over the grid (NaN propagates)."""
    return _over_grid(np.minimum.reduce, x)


def grid_all(x):
    return _over_grid(np.logical_and.reduce, x)


def grid_any(x):
    return _over_grid(np.logical_or.reduce, x)


def at_point(x, i):
    """The value of grid array ``x`` at grid index ``i`` (an int, or (N, 1) over a batch)."""
    if np.ndim(i) == 0:
        return float(np.asarray(x)[..., i]) if np.ndim(x) <= 1 else np.asarray(x)[..., i:i + 1]
    return np.take_along_axis(np.broadcast_to(x, np.shape(i)[:1] + np.shape(x)[-1:]), i, -1)


def grid_sum(x):
    """How many / how much over the grid: an int-like, or (N, 1)."""
    return _over_grid(np.add.reduce, x)


def grid_least(x):
    """(smallest finite value, its index) over the grid; (NaN, 0) where nothing is finite
    (results.least, per design)."""
    a = np.asarray(x, dtype=float)
    ok = np.isfinite(a)
    i = _over_grid(np.argmin, np.where(ok, a, np.inf))
    v = np.take_along_axis(a, i, -1) if a.ndim > 1 else a[i]
    found = _over_grid(np.any, ok)
    if a.ndim <= 1:
        return (float(v), int(i)) if found else (float("nan"), 0)
    return np.where(found, v, np.nan), np.where(found, i, 0)


def grid_least_value(x):
    """The smallest finite value over the grid (NaN where nothing is finite): grid_least's value
    without its index."""
    a = np.asarray(x, dtype=float)
    v = _over_grid(np.fmin.reduce, np.where(np.isfinite(a), a, np.nan))
    return float(v) if a.ndim <= 1 else v


def series_most_value(arrays):
    """The largest finite value over several series of grid points (``series_most``'s value
    without its place, no stacked copy): a float, or (N, 1)."""
    best = np.nan
    for a in arrays:
        a = np.asarray(a, dtype=float)
        best = np.fmax(best, _over_grid(np.fmax.reduce, np.where(np.isfinite(a), a, np.nan)))
    return float(best) if np.ndim(best) == 0 else best


def grid_most(x):
    """(largest finite value, its index) over the grid (results.most, per design)."""
    v, i = grid_least(-np.asarray(x, dtype=float))
    return -v, i


def interp(x, xp, fp):
    """np.interp over designs: ``x`` (M,) or (N, M); ``xp`` (increasing), ``fp`` sequences of
    design values — linear between the nodes, the end values outside."""
    if np.ndim(x) <= 1 and all(np.ndim(v) == 0 for v in list(xp) + list(fp)):
        return np.interp(x, xp, fp)
    X, F = bands(xp), bands(fp)
    x = np.asarray(x, dtype=float)
    shape = np.broadcast_shapes(x.shape[:-1] + (1,), X.shape[:-1] + (1,), F.shape[:-1] + (1,))
    X, F = np.broadcast_to(X, shape[:-1] + X.shape[-1:]), np.broadcast_to(F, shape[:-1] + F.shape[-1:])
    x = np.broadcast_to(x, shape[:-1] + x.shape[-1:])
    j = np.clip(np.sum(X[..., None, :] <= x[..., :, None], axis=-1) - 1, 0, X.shape[-1] - 2)
    x0, x1 = np.take_along_axis(X, j, -1), np.take_along_axis(X, j + 1, -1)
    f0, f1 = np.take_along_axis(F, j, -1), np.take_along_axis(F, j + 1, -1)
    y = (f1 - f0) / (x1 - x0) * (x - x0) + f0
    return np.where(x < X[..., :1], F[..., :1], np.where(x >= X[..., -1:], F[..., -1:], y))


def stack_series(arrays):
    """Grid arrays of several series on a new axis −2: (S, M) for one design, (N, S, M) over a
    batch (each broadcast to the common shape)."""
    return np.stack(np.broadcast_arrays(*arrays), axis=-2)


def per_series(x):
    """A design value to compare with a ``stack_series`` array: (N, 1, 1) over a batch."""
    return x[..., None] if np.ndim(x) == 2 else x


def series_most(a):
    """(largest finite value, its series, its point) of a ``stack_series`` array (results.most
    over both axes, per design): ints for one design, (N, 1) arrays over a batch."""
    if a.ndim == 2:
        v, k = grid_most(a.ravel())
        return v, k // a.shape[-1], k % a.shape[-1]
    v, k = grid_most(a.reshape(a.shape[0], -1))
    return v, k // a.shape[-1], k % a.shape[-1]


def series_count(mask):
    """How many points of a ``stack_series`` mask (S, M) or (N, S, M) hold: an int, or (N, 1)."""
    mask = np.asarray(mask)
    return int(mask.sum()) if mask.ndim <= 2 else mask.sum(axis=(-2, -1))[:, None]


class Valve:
    """One valve point's G_h(jω) [N per unit command] (``control.valve[]``): parametric with
    an exact delay, or measured FRF data read once (log-magnitude and unwrapped phase
    interpolated in log ω)."""

    def __init__(self, valve, base):
        from ..physics import control as ctl

        self.spec, self._ctl = valve, ctl
        self.data_end = None           # last measured frequency [rad/s] (FRF only)
        self.low_sign, self.low_why = 1.0, ""   # the static gain's sign (parametric: K > 0)
        self.low_note = ""
        if valve.frf_file is None:
            parts = [f"{'K' if valve.gain is not None else 'K/s'}"]
            parts += [f"{len(valve.poles)} pole(s)"] * bool(valve.poles)
            parts += [f"{len(valve.zeros)} zero(s)"] * bool(valve.zeros)
            parts += [f"{len(valve.resonances)} resonance(s)"] * bool(valve.resonances)
            self.source = f"parametric ({', '.join(parts)}, delay {fmt(valve.delay, 'ms')})"
            return
        from ..spec.frf import read_frf

        self.wd, hd = read_frf(base / valve.frf_file, valve.frf_magnitude)
        self.log_mag, self.phase = np.log(np.abs(hd)), np.unwrap(np.angle(hd))
        self.data_end = float(self.wd[-1])
        self.source = f"measured FRF {valve.frf_file} ({len(self.wd)} points)"
        self.low_sign, self.low_why = self._low_sign()
        if self.low_sign == -1.0:
            self.low_note = (f"the FRF's static gain is negative (its lowest line, "
                             f"{fmt(self.wd[0], 'Hz', '.3g')}, at "
                             f"{np.degrees(self.phase[0]):+.0f}°): "
                             "with C_h > 0 the pressure loop feeds back positively at low "
                             "frequency; reverse the sign of the valve command")

    def _low_sign(self):
        """The FRF's static sign from its lowest line (phase unwrapped from there, in
        (−180°, 180°]): +1 within CONTROL_FRF_LOW_PHASE of 0°, −1 of ±180°; else None and why."""
        tol = CONTROL_FRF_LOW_PHASE
        ph = float(self.phase[0])
        if abs(ph) <= tol:
            return 1.0, ""
        if abs(abs(ph) - np.pi) <= tol:
            return -1.0, ""
        return None, (f"its lowest line ({fmt(self.wd[0], 'Hz', '.3g')}) has a phase of "
                      f"{np.degrees(ph):.0f}°, more than {np.degrees(tol):.0f}° from 0° and from "
                      "±180°: the data do not show the response's low-frequency asymptote (its "
                      "static sign, and how the Nyquist curve closes towards ω = 0); measure down "
                      "to where the phase levels off, or give the valve parametrically")

    def response(self, w):
        v, ctl = self.spec, self._ctl
        if v.frf_file is None:
            k = v.gain if v.gain is not None else v.integrator_gain
            h = ctl.rational(w, k, v.zeros, v.poles, [(r.frequency, r.damping) for r in v.resonances],
                             integrators=0 if v.gain is not None else 1)
            return h * ctl.delay(w, v.delay)
        lw = np.log(w)
        return np.exp(np.interp(lw, np.log(self.wd), self.log_mag)
                      + 1j * np.interp(lw, np.log(self.wd), self.phase))


def provenance_verdict(stage: str, model, v, spec_path: str, tag: str = "") -> Verdict:
    """The numbers of ``provenance_check`` (a warning without value): passed where the variator
    ``v`` is within what the κ model was fitted on (one design or a batch)."""
    return Verdict(f"{stage}.kappa_provenance{tag}", ~np.asarray(model.fitted_on.differs(v)),
                   None, None, "-", spec_path, "warning")


def provenance_check(stage: str, model, v, spec_path: str, tag: str = "",
                     label: str = "the variator"):
    """Warning when a κ model is used on a variator other than the one it was fitted on: its
    FittedOn against the variator spec ``v`` — type, name, running radii, centre distance,
    β, as far as the declaration gives them (``FittedOn.differences``).  Its ratio and Ψ_s
    range are compared with the operating points (the stage's kappa_range checks)."""
    f = model.fitted_on
    diff = f.differences(v)
    said = [w for w, x in (("type", f.variator_type), ("name", f.variator),
                           ("radii", f.radius), ("centre distance", f.centre_distance),
                           ("β", f.half_sheave_angle)) if x is not None]
    named = f"{label}{' ' + repr(v.name) if v.name else ''}"
    return provenance_verdict(stage, model, v, spec_path, tag).check(
        stage, message=(f"κ model '{model.name}' ({f.source}) used on {named}: "
                        + (f"within what it was fitted on ({', '.join(said)} compared)" if said
                           else "no variator declared to compare with") if not diff else
                        f"κ model '{model.name}' ({f.source}) used on {named}, outside what it "
                        "was fitted on: " + "; ".join(diff)
                        + " — give the κ measured on this variator (clamping.kappa_table), or "
                          "clamping.kappa_fit.fitted_on if these constants were fitted on it"))
