"""Holding a ratio with the least clamping forces that meet every lower bound.

At steady ratio (ṙ = 0) the forces lie on the thrust-ratio equilibrium (eq. 2.13)

    F_p = h(F_s) = κ(r, Ψ_s) F_s,   Ψ_s = F_min/F_s,

and h rises with F_s (dh/dF_s = κ − κ_Ψ Ψ_s > 0 for the κ models used).  A clamping
strategy gives each pulley a lower bound — the force the strategy commands there (F_κ of
eq. 2.27 on the torque side), the speed-side floor s_f,req F_min when it is on, and the
zero-pressure floor c_f ω² + F_k that a chamber cannot go below.  The least pair on the
equilibrium meeting both bounds is

    F_s = max(lower_s, h⁻¹(lower_p)),   F_p = h(F_s)

(h⁻¹ by the κ model's primary-clamped solve), so raising one pulley raises its partner:
the ratio is held, nothing is clipped after the fact.

Shifting, a shift model of the form ṙ = G (F_p − κ F_s) (Ide's eq. 2.14, Shafai's 4.14)
needs the force difference D = ṙ/G on top of the equilibrium, F_p = κ F_s + D (A.5/A.6 with
A.25's steady F_σ).  The least pair with the same lower bounds is the same construction on
F_p − D: ``hold_ratio(…, offset=D)``.  Up-shifting (D > 0) the primary carries D; down-shifting
(D < 0) the secondary is above the equilibrium by −D/κ.

Functions
---------
hold_ratio(model, inp, F_min, lower_p, lower_s, offset=0) → HeldForces
"""
from __future__ import annotations

import numpy as np

from ..records import dataclass


@dataclass(frozen=True)
class HeldForces:
    F_p: np.ndarray        # [N]
    F_s: np.ndarray        # [N]
    kappa: np.ndarray      # [-] (NaN where the κ model has no equilibrium)
    p_binds: np.ndarray    # True where the primary's bound sets the pair, False: the secondary's


def hold_ratio(model, inp, F_min, lower_p, lower_s, offset=0.0) -> HeldForces:
    """The least (F_p, F_s) [N] with F_p − κ(r, F_min/F_s) F_s = ``offset`` [N] (0: holding the
    ratio; D = ṙ/G shifting), F_p ≥ lower_p and F_s ≥ lower_s (module docstring); ``model`` a
    κ model, ``inp`` its KappaInputs, all arrays over the grid (or a batch of designs × grid).

    The primary's bound can set the pair only where it is above the offset and above the
    equilibrium of the secondary at its bound, h(lower_s) = κ_s lower_s + offset (h rises), or
    where that equilibrium is undefined: h⁻¹ is solved there alone (compressed)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        k_s = model.kappa(inp, np.asarray(F_min, float) / lower_s)    # secondary at its bound
        F_min, lower_p, lower_s, offset, k_s = np.broadcast_arrays(
            *(np.asarray(x, float) for x in (F_min, lower_p, lower_s, offset, k_s)))
        eq_p = lower_p - offset               # the primary's bound on the equilibrium part
        ask = (eq_p > 0) & ((eq_p > k_s * lower_s) | ~np.isfinite(k_s))
        k_p = np.full(F_min.shape, np.nan)
        if ask.any():
            k_p[ask] = model.take(ask).kappa_primary_clamped(inp.take(ask),
                                                              F_min[ask] / eq_p[ask])[0]
        Fs_from_p = np.where(ask, eq_p / k_p, 0.0)                    # h⁻¹(lower_p − D)
    p_binds = np.asarray(Fs_from_p > lower_s)                         # NaN compares False
    F_s = np.where(p_binds, Fs_from_p, lower_s)
    F_p = np.where(p_binds, lower_p, k_s * lower_s + offset)
    kappa = np.where(p_binds, k_p, k_s)
    return HeldForces(F_p, F_s, kappa, p_binds)
