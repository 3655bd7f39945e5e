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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..defaults import CONTROL_FRF_LOW_PHASE
from ..physics import clamping as cl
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
        cf = float(cl.centrifugal_coefficient(rho, g.outer_radius, g.inner_radius, g.feed_radius,
                                              g.compensation_radius))
        c_src = ("appendix C.1, compensated" if g.compensation_radius is not None
                 else "appendix C.1, no compensation chamber")
    sp = pa.spring
    return Actuator(side, a_src, c_src, area, cf, sp.preload if sp else 0.0,
                    sp.stiffness if sp else 0.0, closed_radius, beta)


def pto_secondary_torque(case, spec, kin, r):
    """τ_s [N·m] on the grid ``r`` for a load case of the CS-PTO, and a statement of how."""
    load, drive = spec.load, spec.drive
    eta_bf, eta_bi = drive.final_belt.efficiency, drive.initial_belt.efficiency
    w_s = kin.secondary_speed
    ones = np.ones_like(r)
    if case.power is not None:
        if case.power == "rated":
            p = load.power / (load.efficiency if load.power_basis == "electrical" else 1.0)
            basis = f"rated {fmt(load.power, 'kW')} ({load.power_basis})"
        else:
            p, basis = case.power, fmt(case.power, "kW")
        return ones * p / (eta_bf * w_s), basis + " at the generator shaft ÷ final-belt efficiency"
    t = case.torque
    if case.shaft == "secondary":
        return ones * t, f"{fmt(t, 'N*m')} on the secondary shaft"
    if case.shaft == "generator":
        return ones * t * kin.final_belt_ratio / eta_bf, f"{fmt(t, 'N*m')} on the generator shaft"
    tau_p = t if case.shaft == "primary" else t * eta_bi / kin.initial_belt_ratio
    return tau_p / r, f"{fmt(t, 'N*m')} on the {case.shaft} shaft (lossless variator)"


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
    return make_check(
        f"{stage}.kappa_provenance{tag}", stage, passed=not diff, value=None, limit=None,
        unit="-", severity="warning", spec_path=spec_path,
        message=(f"κ model '{model.name}' ({f.source}) used on {named}: "
                 + (f"within what it was fitted on ({', '.join(said)} compared)" if said else
                    "no variator declared to compare with") if not diff else
                 f"κ model '{model.name}' ({f.source}) used on {named}, outside what it was "
                 "fitted on: " + "; ".join(diff)
                 + " — give the κ measured on this variator (clamping.kappa_table), or "
                   "clamping.kappa_fit.fitted_on if these constants were fitted on it"))
