"""Clamping forces, safety and pulley pressures (eq. 2.5–2.10, 2.27, A.12, A.17, C.1).

Forces [N], torques [N·m], radii [m], speeds [rad/s], pressures [Pa].

Functions
---------
f_min(tau, R, mu, beta)                 F_min = |τ| cos β / (2 μ R)                eq. 2.5
normalized_torque(tau, R, F, mu, beta)  Ψ = τ cos β / (2 μ R F)  (= 1/s_f)         eq. 2.7
f_kappa(tau_s, R_s, c_s, tau_max, mu, beta)
                                        F_κ,d = cos β (τ_s + c_s τ_max)/(2 μ R_s)  eq. 2.27
psi_absolute(tau_s, c_s, tau_max)       Ψ = τ_s / (τ_s + c_s τ_max)               eq. A.17
centrifugal_coefficient(rho, R_po, R_pi, R_f, R_c=None)
                                        c_f [N·s²] of a rotating piston            appendix C.1
spring_force(F0, k, x_open)             F_k = F_k,0 + k x [N]                      eq. 2.10
pressure(F, A, c_f, w, F_spring=0)      p = (F − c_f ω² − F_k)/A [Pa]              eq. 2.8, 2.9
"""
from __future__ import annotations

import numpy as np


def f_min(tau, R, mu, beta):
    """Least clamping force that transmits τ at running radius R [N] (eq. 2.5)."""
    return np.abs(tau) * np.cos(beta) / (2 * mu * np.asarray(R))


def normalized_torque(tau, R, F, mu, beta):
    """Ψ = τ cos β / (2 μ R F) [-] (eq. 2.7): transmitted over transmittable torque."""
    return np.asarray(tau) * np.cos(beta) / (2 * mu * np.asarray(R) * F)


def f_kappa(tau_s, R_s, c_s, tau_max, mu, beta):
    """Clamping force of the absolute safety strategy F_κ,d [N] (eq. 2.27)."""
    return np.cos(beta) * (np.asarray(tau_s) + c_s * tau_max) / (2 * mu * np.asarray(R_s))


def psi_absolute(tau_s, c_s, tau_max):
    """Ψ on the clamped side under eq. 2.27: τ_s / (τ_s + c_s τ_max) [-] (eq. A.17)."""
    tau_s = np.asarray(tau_s)
    return tau_s / (tau_s + c_s * tau_max)


def centrifugal_coefficient(rho, R_po, R_pi, R_f, R_c=None):
    """c_f [N·s²] of F_cf = c_f ω² for an oil-filled rotating piston (appendix C.1).

    Without compensation chamber:
        c_f = ρπ [ (R_po⁴ − R_pi⁴)/4 − R_f² (R_po² − R_pi²)/2 ]
    With a compensation chamber open to atmosphere at radius R_c:
        c_f = ρπ (R_po² − R_pi²)(R_c² − R_f²)/2
    """
    if R_c is None:
        return rho * np.pi * ((R_po**4 - R_pi**4) / 4 - R_f**2 * (R_po**2 - R_pi**2) / 2)
    return rho * np.pi * (R_po**2 - R_pi**2) * (R_c**2 - R_f**2) / 2


def spring_force(F0, k, x_open):
    """Spring force F_k = F_k,0 + k x [N] (eq. 2.10).

    x is read as the opening travel of the secondary's movable sheave from the
    closed (UD, largest R_s) position, where the preload F_k,0 is given; the
    spring is compressed as the sheave opens toward OD.
    """
    return F0 + k * np.asarray(x_open)


def pressure(F, A, c_f, w, F_spring=0.0):
    """Pressure that makes the total force F [Pa] (eq. 2.8/2.9 solved for p).

    Negative where the centrifugal and spring terms alone exceed F: the
    caller decides how to report that (the realized force is then larger).
    """
    return (np.asarray(F) - c_f * np.asarray(w) ** 2 - F_spring) / A
