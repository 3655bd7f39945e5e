"""Kinematics of the CS-PTO drive chain (eq. 2.1, fig. 2.8; docs/models.md §1).

Speeds [rad/s], ratios [-] (output/input: UD is the smallest ratio).

Functions
---------
ratio_needed(w_g, w_e, r_bi, r_bf)       r_ω = ω_g / (r_bi r_bf ω_e)           eq. 2.1
required_coverage(w_e_min, w_e_max)      c_req = ω_e,max / ω_e,min
auto_initial_ratio(w_p_max, w_e_max, step)
    highest r_bi, rounded down to ``step``, with r_bi ω_e,max ≤ ω_p,max
auto_final_ratio(w_g, w_e_max, r_bi, r_ud, margin, step)
    highest r_bf, rounded down to ``step``, for which the long-term over-speed
    needs a ratio of at least r_UD (1 + margin): the served band ends at UD
load_speed(w_e, r_bi, r_bf, r, ud, od)   ω_g with the variator held inside [UD, OD]
"""
from __future__ import annotations

import numpy as np

#: Statement of the rule used for 'auto' belt ratios (printed in the report).
AUTO_RULE = (
    "r_bi: the highest ratio (rounded down to the step) that keeps the primary speed at the "
    "long-term over-speed within the variator's max input speed (higher primary speed, lower "
    "variator torque); r_bf: the highest ratio (rounded down) for which the long-term "
    "over-speed still needs at least UD·(1 + ratio margin), so the served band starts at the "
    "variator's UD end and the rest of the coverage is left at OD."
)


def ratio_needed(w_g, w_e, r_bi, r_bf):
    """Variator speed ratio r_ω = ω_s/ω_p that holds ω_g at engine speed ω_e [-] (eq. 2.1)."""
    return w_g / (r_bi * r_bf * np.asarray(w_e))


def required_coverage(w_e_min, w_e_max):
    """Ratio coverage c_req = r_max / r_min = ω_e,max / ω_e,min [-] for a constant output."""
    return w_e_max / w_e_min


def _round_down(x, step):
    """x rounded down to ``step``, then to 12 decimals (floats for floats, arrays for arrays)."""
    # guard against 2.4 / 0.01 = 239.99999999999997
    y = np.round(np.floor(np.asarray(x) / step + 1e-9) * step, 12)
    return float(y) if np.ndim(y) == 0 else y


def auto_initial_ratio(w_p_max, w_e_max, step):
    """Highest r_bi [-] (rounded down to ``step``) with r_bi · ω_e,max ≤ ω_p,max; at least one
    step (a ratio below the rounding step leaves the checks to say it does not fit)."""
    return _at_least(_round_down(w_p_max / w_e_max, step), step)


def auto_final_ratio(w_g, w_e_max, r_bi, r_ud, margin, step):
    """Highest r_bf [-] (rounded down) with ω_g / (r_bi r_bf ω_e,max) ≥ r_UD (1 + margin); at
    least one step."""
    return _at_least(_round_down(w_g / (r_bi * w_e_max * r_ud * (1 + margin)), step), step)


def _at_least(x, step):
    y = np.maximum(x, step)
    return float(y) if np.ndim(y) == 0 else y


def load_speed(w_e, r_bi, r_bf, r_target, ud, od):
    """Generator speed ω_g [rad/s] when the variator runs r_target clipped to [UD, OD]."""
    r = np.clip(r_target, ud, od)
    return r_bf * r * r_bi * np.asarray(w_e)
