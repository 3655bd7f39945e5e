"""κ fit of the CS-PTO chain variator, eq. A.16/A.18 (the constants printed in eq. 2.15
are mislabelled: they would raise a negative number to a fractional power; A.18's set
matches fig. 2.11).

    κ ≈ c_k ((r − 1)/(r + 1))^c_i + c_l Ψ_s^c_j + c_h

Valid where it was measured: r_ω 0.5 … 2, Ψ_s 0.2 … 0.5 (fig. 2.11), on a chain variator.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from typing import Optional

from .. import FittedOn
from ...fields import FittedOnSpec, Q, Section
from ...physics.grids import union
from . import REGISTRY
from ...records import dataclass
from ._base import KappaInputs, KappaModel

#: where the constants' usual ranges come from (a value outside is a plausibility warning)
_USUAL = ("eq. A.18's constants (0.45, 1, 0.38, 0.73, 1.2) and the measured κ of fig. 2.11 and "
          "4.7 (about 0.8 … 2): κ of a few tenths around 1, a smooth, rising map")
_EXPONENT = ("an exponent ≤ 0 makes κ infinite (or undefined) at r = 1 or Ψ_s → 0, where the "
             "thrust ratio of a real variator is finite (κ₀ = φ_p/φ_s, eq. 4.12/4.13)")


class KappaFit(Section):
    """Constants of the fitted thrust-ratio map, eq. A.18 (defaults: the thesis's).  Over the
    variator's ratio range and Ψ_s 0 … 1 they must give κ > 0 (spec.consistency)."""

    c_k: Q("dimensionless", "c_k: weight of the ratio term", usual=(-2.0, 2.0),
           source=_USUAL) = 0.45
    c_i: Q("dimensionless", "c_i: exponent of the ratio term", gt=0, why=_EXPONENT,
           usual=(0.2, 5.0), source=_USUAL) = 1.0
    c_l: Q("dimensionless", "c_l: weight of the torque term", usual=(-2.0, 2.0),
           source=_USUAL) = 0.38
    c_j: Q("dimensionless", "c_j: exponent of the torque term", gt=0, why=_EXPONENT,
           usual=(0.2, 5.0), source=_USUAL) = 0.73
    c_h: Q("dimensionless", "c_h: κ at r = 1 and Ψ_s → 0", usual=(0.2, 5.0),
           source=_USUAL) = 1.2
    fitted_on: Optional[FittedOnSpec] = None   # omit: A.18's (a chain, r 0.5 … 2, Ψ_s 0.2 … 0.5)


#: what A.18 was fitted on: fig. 2.11's measurements of the CS-PTO's chain variator, the PIV
#: RHVF 143 (section 2.3.2), over r_ω 0.5 … 2 and Ψ_s 0.2 … 0.5.  The thesis gives no drawing
#: of it; its geometry is the one A.13's R_s map implies (docs/models.md §10): running radii
#: 27.7 … 67.6 mm, a centre distance the map holds within 0.2 % for, 120 … 160 mm.  β is not
#: given (not compared).
A18 = FittedOn("eq. A.18, fitted to fig. 2.11's measurements of the CS-PTO's chain variator "
               "(PIV RHVF 143; geometry from A.13, docs/models.md §10)", "chain", (0.5, 2.0),
               (0.2, 0.5), variator="PIV RHVF 143", radius=(0.0277, 0.0676),
               centre_distance=(0.120, 0.160))


#: Newton steps of the primary-clamped solve: quadratic convergence from κ = f(r, Ψ_p) — with
#: A.18's constants the error is 2e-8 after 2, at rounding (3e-16) after 3 over r 0.3 … 3.3,
#: Ψ_p 0 … 1 (tests/test_batch.py); a point whose last step is above NEWTON_TOL κ (its error
#: then above NEWTON_TOL² κ: other constants, a Ψ_p far beyond 1) is left to the fixed point
NEWTON_STEPS = 4
NEWTON_MORE = 30
NEWTON_TOL = 1e-8


@REGISTRY.register
@dataclass(frozen=True)
class FitKappa(KappaModel):
    """κ ≈ c_k ((r−1)/(r+1))^c_i + c_l Ψ_s^c_j + c_h (eq. A.18).

    For a non-integer c_i the first term is taken as an odd power
    (sign(x)|x|^c_i) so that r < 1 stays defined; with the thesis's c_i = 1 the
    two readings coincide.
    """

    name = "fit"
    section = "kappa_fit"
    Params = KappaFit
    order = 0

    c_k: float = 0.45
    c_i: float = 1.0
    c_l: float = 0.38
    c_j: float = 0.73
    c_h: float = 1.2
    source: str = "fitted map of the CS-PTO chain variator, eq. A.18 (fig. 2.11)"
    fitted_on: FittedOn = A18

    @classmethod
    def from_spec(cls, params):
        fitted = params.fitted_on.as_fitted_on() if params.fitted_on else A18
        return cls(params.c_k, params.c_i, params.c_l, params.c_j, params.c_h,
                   fitted_on=fitted)

    @classmethod
    def check_use(cls, params, ratio, where):
        """κ > 0 over the variator's ratio range × Ψ_s 0 … 1.  Each term of the fit is
        monotone in its variable (c_i, c_j > 0), so the least κ is at a corner of that
        rectangle (exact: judged there); the region where κ ≤ 0 is reported on a 401 × 201 grid
        of it.  Over a batch of designs (constants or ratio range as arrays) the problem holds
        a mask of the designs instead of the message."""
        m = cls(params.c_k, params.c_i, params.c_l, params.c_j, params.c_h)
        lo, hi = ratio
        given = sorted(params.model_fields_set & {"c_k", "c_i", "c_l", "c_j", "c_h"})
        path = (given[0],) if len(given) == 1 else ()
        with np.errstate(all="ignore"):      # the corners: exact (each term monotone)
            corners = [m.kappa(SimpleNamespace(r=x), y) for x in (lo, hi) for y in (0.0, 1.0)]
        bad = np.logical_or.reduce([~(k > 0) for k in np.broadcast_arrays(*corners)])
        if np.ndim(bad) > 0:                 # a batch of designs: where, not why
            bad = np.asarray(bad).reshape(-1)
            return [(path, bad)] if bad.any() else []
        if not bad:
            return []
        r = union(np.linspace(lo, hi, 401), [1.0] if lo < 1.0 < hi else [])
        psi = np.linspace(0.0, 1.0, 201)
        R, P = np.meshgrid(r, psi, indexing="ij")
        with np.errstate(all="ignore"):
            k = m.kappa(SimpleNamespace(r=R), P)
        bad = ~(k > 0)                                    # NaN (an overflow) counts as bad
        i, j = np.unravel_index(int(np.nanargmin(np.where(np.isfinite(k), k, -np.inf))), k.shape)
        rs, ps = R[bad], P[bad]
        return [(path, f"κ = c_k ((r − 1)/(r + 1))^c_i + c_l Ψ_s^c_j + c_h ≤ 0 over r "
                       f"{_span(rs)}, Ψ_s {_span(ps)} (least κ = {k[i, j]:.3g} at r = {R[i, j]:.3g}, "
                       f"Ψ_s = {P[i, j]:.3g}); κ = F_p/F_s must be > 0 over {where}'s ratio "
                       f"range r {lo:.3g} … {hi:.3g} and Ψ_s 0 … 1: a κ ≤ 0 is a pulley force "
                       "≤ 0, which cannot clamp the belt")]

    @property
    def validity(self):
        f = self.fitted_on
        r = f"r_ω {f.ratio[0]:g} … {f.ratio[1]:g}" if f.ratio else "any r_ω"
        psi = f"Ψ_s {f.psi[0]:g} … {f.psi[1]:g}" if f.psi else "any Ψ_s"
        return f"{r}, {psi} ({f.source})"

    @property
    def r_range(self):
        return self.fitted_on.ratio

    @property
    def psi_range(self):
        return self.fitted_on.psi

    def kappa(self, inp, psi_s):
        x = (inp.r - 1.0) / (inp.r + 1.0)
        first = np.sign(x) * np.abs(x) ** self.c_i
        return self.c_k * first + self.c_l * np.abs(psi_s) ** self.c_j + self.c_h

    def kappa_primary_clamped(self, inp, psi_p):
        """κ and Ψ_s [-] with the primary's Ψ_p known: the root of g(κ) = κ − f(r, Ψ_p κ),
        f the fit, by Newton's method from κ = f(r, Ψ_p) with a fixed number of steps
        (NEWTON_STEPS; g' = 1 − c_j c_l |Ψ_p κ|^c_j / κ in closed form), vectorized over any
        shape; a point not converged then (constants far from A.18's, a Ψ_p far beyond 1) starts
        again from above the root (``_above``) for NEWTON_MORE steps.  Kept where the base class's fixed point κ ← f(r, Ψ_p κ)
        converges to it too (|∂f/∂κ| < 1 there) and the last step ≤ NEWTON_TOL κ; elsewhere the
        fixed point itself decides (NaN where it does not converge, and for a NaN Ψ_p)."""
        psi_p = np.asarray(psi_p, dtype=float)
        x = (inp.r - 1.0) / (inp.r + 1.0)
        base = self.c_k * (np.sign(x) * np.abs(x) ** self.c_i) + self.c_h
        k, ok = self._newton(base, psi_p, base + self.c_l * np.abs(psi_p) ** self.c_j,
                             NEWTON_STEPS)
        rest = ~ok & np.isfinite(psi_p)
        if np.any(rest):     # not yet converged: more steps there, then the fixed point
            k = np.array(np.broadcast_to(k, ok.shape))
            ok = np.array(np.broadcast_to(ok, rest.shape))
            sub = self.take(rest)
            b, p = (np.broadcast_to(v, rest.shape)[rest] for v in (base, psi_p))
            k[rest], ok[rest] = sub._newton(b, p, sub._above(b, p), NEWTON_MORE)
            rest = ~ok & np.isfinite(np.broadcast_to(psi_p, rest.shape))
            if np.any(rest):
                r = KappaInputs(np.broadcast_to(inp.r, rest.shape)[rest], None, None, None, None)
                k[rest] = KappaModel.kappa_primary_clamped(
                    self.take(rest), r, np.broadcast_to(psi_p, rest.shape)[rest])[0]
        k = np.where(ok | rest, k, np.nan)
        return k, psi_p * k

    def _above(self, base, psi_p):
        """A κ above the root for c_j < 1, c_l ≥ 0 (there g is convex: Newton falls onto the
        root from it): with κ ≥ 2 base and κ ≥ (2 c_l Ψ_p^c_j)^(1/(1 − c_j)), both parts of f
        are at most κ/2, so g(κ) ≥ 0."""
        with np.errstate(all="ignore"):
            grow = (2 * np.abs(self.c_l) * np.abs(psi_p) ** self.c_j) ** (1 / (1 - self.c_j))
        return np.maximum(2 * np.abs(base), np.where(np.isfinite(grow), grow, 0.0))

    def _newton(self, base, psi_p, k, steps):
        """(κ after ``steps`` Newton steps on κ = base + c_l |Ψ_p κ|^c_j, converged there)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            for _ in range(steps):
                t = self.c_l * np.abs(psi_p * k) ** self.c_j
                step = (k - t - base) / (1 - self.c_j * t / k)
                k = k - step
            # the last step is the error of the one before; quadratic: this one's is its square
            ok = (np.abs(step) <= NEWTON_TOL * np.abs(k)) & (np.abs(self.c_j * t / k) < 1)
        return k, ok

    def in_range(self, inp, psi_s):
        r0, r1 = self.r_range or (0.0, np.inf)
        p0, p1 = self.psi_range or (0.0, np.inf)
        return (inp.r >= r0) & (inp.r <= r1) & (psi_s >= p0) & (psi_s <= p1)

    def derivatives(self, inp, psi_s):
        """(κ, ∂κ/∂r, ∂κ/∂Ψ_s) in closed form: d/dr of ((r−1)/(r+1)) is 2/(r+1)²."""
        r = np.asarray(inp.r, float)
        x = (r - 1) / (r + 1)
        k = self.kappa(inp, psi_s)
        k_r = self.c_k * self.c_i * np.abs(x) ** (self.c_i - 1) * 2 / (r + 1) ** 2
        k_psi = self.c_l * self.c_j * np.abs(psi_s) ** (self.c_j - 1)
        return k, k_r, k_psi


def _span(x) -> str:
    lo, hi = float(np.min(x)), float(np.max(x))
    return f"{lo:.3g}" if f"{lo:.3g}" == f"{hi:.3g}" else f"{lo:.3g} … {hi:.3g}"
