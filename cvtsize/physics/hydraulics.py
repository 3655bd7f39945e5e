"""Hydraulic actuation (section 2.3.2, eq. 2.39–2.40; docs/models.md §6, §9).

Flows [m³/s], pressures [Pa], speeds [rad/s], axial speeds [m/s], power [W].

Functions
---------
shift_rate(r, w_e, dw_e)            ṙ = −r ω̇_e / ω_e [1/s]: holds the output speed     §6
axial_speed(beta, dR_dr, r_dot)     ẋ = 2 tan β (dR/dr) ṙ [m/s]                         §6, eq. 3.7
piston_flow(A, x_dot)               Q = A ẋ [m³/s]                                      §9
pump_flow(V_d, n, eta_vol)          Q = V_d n η_vol [m³/s]  (n in rev/s)                §9
min_displacement(Q, n, eta_vol, margin)
                                    V_d [m³/rev] that delivers Q (1 + margin) at speed n
line_pressure(p_needs, strategy, margin, fixed)
                                    regulated: max need + margin; fixed: the constant    §9
actuation_power(p, Q, eta)          P = p Q / η [W]                                     eq. 2.39
"""
from __future__ import annotations

import numpy as np


def shift_rate(r, w_e, dw_e):
    """Ratio rate [1/s] that keeps ω_g = r r_bi r_bf ω_e constant: ṙ = −r ω̇_e / ω_e."""
    return -np.asarray(r) * np.asarray(dw_e) / np.asarray(w_e)


def axial_speed(beta, dR_dr, r_dot):
    """Axial speed of a movable sheave [m/s]: ẋ = 2 tan β · (dR/dr) · ṙ (from eq. 3.7)."""
    return 2 * np.tan(beta) * np.asarray(dR_dr) * np.asarray(r_dot)


def piston_flow(A, x_dot):
    """Flow [m³/s] into (positive) or out of a piston of area A [m²] moving at ẋ [m/s]."""
    return A * np.asarray(x_dot)


def pump_flow(V_d, n, eta_vol):
    """Delivered flow of a fixed-displacement pump [m³/s]: V_d [m³/rev] · n [rev/s] · η_vol."""
    return V_d * np.asarray(n) * eta_vol


def min_displacement(Q, n, eta_vol, margin=0.0):
    """Smallest displacement [m³/rev] that delivers Q (1 + margin) at every speed n [rev/s] of
    the last axis: a float for one design, (N, 1) for a batch of designs ((N, M) arrays)."""
    v = np.asarray(Q) * (1 + margin) / (np.asarray(n) * eta_vol)
    return float(np.max(v)) if v.ndim <= 1 else np.max(v, axis=-1, keepdims=True)


def line_pressure(p_needs, strategy, margin=0.0, fixed=None):
    """Line pressure [Pa]: 'regulated' = highest need + margin; 'fixed' = the constant."""
    if strategy == "fixed":
        out = np.empty(np.broadcast_shapes(np.shape(p_needs), np.shape(fixed)))
        out[...] = fixed
        return out
    return np.asarray(p_needs) + margin


def actuation_power(p, Q, eta):
    """Hydraulic actuation power P = p Q / η [W] (eq. 2.39)."""
    return np.asarray(p) * np.asarray(Q) / eta
