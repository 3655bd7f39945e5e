"""The κ-model interface (κ = F_p*/F_s*, eq. 2.13) and what every model receives.

KappaInputs    r [-], φ_p, φ_s [rad], μ [-], β [rad], and dφ_p/dr, dφ_s/dr [rad] when known
KappaModel     name, section (spec key of its parameters under ``clamping``), Params,
               order, source, fitted_on, validity;  from_spec(params) → instance;
               check_params(params), check_use(params, ratio, where): spec contradictions;
               kappa, kappa_primary_clamped, in_range, derivatives; take(mask): the model
               at some points (its constants compressed where they vary over designs)
"""
from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

import numpy as np

from .. import FittedOn
from ...records import dataclass


@dataclass(frozen=True)
class KappaInputs:
    r: np.ndarray       # geometric ratio R_p/R_s [-]
    phi_p: np.ndarray   # wrapped angle, primary [rad]
    phi_s: np.ndarray   # wrapped angle, secondary [rad]
    mu: float           # traction coefficient [-]
    beta: float         # half sheave angle [rad]
    dphi_p: np.ndarray | None = None   # dφ_p/dr along the belt-length constraint [rad]
    dphi_s: np.ndarray | None = None   # dφ_s/dr [rad]

    def take(self, mask) -> "KappaInputs":
        """The inputs at the points of ``mask`` (a boolean array over the grid, or over a batch
        of designs × grid): every array broadcast to its shape and compressed; floats kept."""
        def pick(x):
            return x if x is None or np.ndim(x) == 0 else np.broadcast_to(x, mask.shape)[mask]

        return KappaInputs(*(pick(getattr(self, f)) for f in
                             ("r", "phi_p", "phi_s", "mu", "beta", "dphi_p", "dphi_s")))

    def shifted(self, h) -> "KappaInputs":
        """The inputs at r + h, the wrap angles moved along their slopes (first order)."""
        dp = 0.0 if self.dphi_p is None else self.dphi_p * h
        ds = 0.0 if self.dphi_s is None else self.dphi_s * h
        return replace(self, r=self.r + h, phi_p=_add(self.phi_p, dp), phi_s=_add(self.phi_s, ds))


def _add(x, dx):
    return None if x is None else x + dx


class KappaModel:
    """Base of the κ models.  A subclass sets the class attributes and ``kappa``.

    ``derivatives`` defaults to vectorized central differences (in r along the belt-length
    constraint, so the wrap angles move with r; and in Ψ_s); a model overrides it with its
    closed form where it has one.  ``kappa_primary_clamped`` defaults to the fixed point
    κ = f(r, Ψ_p κ).
    """

    name: ClassVar[str] = ""
    section: ClassVar[str | None] = None   # e.g. "kappa_fit": clamping.kappa_fit
    Params: ClassVar[type | None] = None   # the Section class of that section
    params_required: ClassVar[bool] = False   # the section has no defaults: the spec must give it
    order: ClassVar[int] = 100
    source: str = ""
    validity: str = ""
    fitted_on: FittedOn = FittedOn("")

    @classmethod
    def from_spec(cls, params) -> "KappaModel":
        """The model with the spec's parameters (``params``: its section, or None)."""
        return cls()

    @classmethod
    def check_params(cls, params) -> list[tuple[tuple, str]]:
        """Contradictions inside the model's section: (path below the section, message)."""
        return []

    @classmethod
    def check_use(cls, params, ratio: tuple[float, float], where: str) -> list[tuple[tuple, str]]:
        """Contradictions of the parameters with the variator they are used on (``where``
        names it, ``ratio`` its UD … OD [-]): κ must be positive at every ratio of the range
        and every Ψ_s in 0 … 1, a κ ≤ 0 is a pulley that cannot clamp.  (path below the
        section, message); a physical model (no constants) has none."""
        return []

    def take(self, mask) -> "KappaModel":
        """The model at the points of ``mask`` (KappaInputs.take): constants that are arrays
        over a batch of designs broadcast to its shape and compressed; the model itself where
        they are numbers."""
        import dataclasses

        changes = {f.name: np.broadcast_to(getattr(self, f.name), mask.shape)[mask]
                   for f in dataclasses.fields(self) if isinstance(getattr(self, f.name), np.ndarray)}
        return dataclasses.replace(self, **changes) if changes else self

    def kappa(self, inp: KappaInputs, psi_s):  # pragma: no cover - interface
        raise NotImplementedError

    def in_range(self, inp: KappaInputs, psi_s):
        return np.isfinite(self.kappa(inp, psi_s))

    def kappa_primary_clamped(self, inp: KappaInputs, psi_p):
        """κ and Ψ_s [-] when the primary's Ψ_p is known: κ = f(r, Ψ_p κ) (fixed point).

        Converges when |∂κ/∂Ψ_s| Ψ_p < 1, true for the fitted and tabulated maps
        (∂κ/∂Ψ_s ≈ 0.3 … 0.6).  Non-converged entries are returned as NaN.
        """
        psi_p = np.asarray(psi_p, dtype=float)
        k = np.ones(np.broadcast(inp.r, psi_p).shape)
        for _ in range(200):
            k_new = self.kappa(inp, psi_p * k)
            if np.all(np.abs(k_new - k) < 1e-13):
                k = k_new
                break
            k = k_new
        bad = np.abs(self.kappa(inp, psi_p * k) - k) > 1e-9
        k = np.where(bad, np.nan, k)
        return k, psi_p * k

    def derivatives(self, inp: KappaInputs, psi_s):
        """(κ, ∂κ/∂r, ∂κ/∂Ψ_s) [-] by central differences (relative step 1e-6), the five
        evaluations stacked into one call of ``kappa`` (one root find for an implicit model)."""
        shape = np.broadcast(np.asarray(inp.r), np.asarray(psi_s)).shape
        r = np.atleast_1d(np.broadcast_to(np.asarray(inp.r, float), shape)).ravel()
        psi = np.atleast_1d(np.broadcast_to(np.asarray(psi_s, float), shape)).ravel()
        flat = KappaInputs(r, *(None if v is None else
                                np.atleast_1d(np.broadcast_to(v, shape)).ravel()
                                for v in (inp.phi_p, inp.phi_s)), inp.mu, inp.beta,
                           *(None if v is None else np.atleast_1d(np.broadcast_to(v, shape)).ravel()
                             for v in (inp.dphi_p, inp.dphi_s)))
        hr, hp = 1e-6 * r, 1e-6 * np.maximum(psi, 1e-6)
        parts = [flat, flat.shifted(hr), flat.shifted(-hr), flat, flat]
        psis = [psi, psi, psi, psi + hp, psi - hp]

        def stack(name):
            vals = [getattr(q, name) for q in parts]
            if any(v is None for v in vals):
                return None
            return np.concatenate([np.broadcast_to(v, r.shape) for v in vals])
        big = KappaInputs(stack("r"), stack("phi_p"), stack("phi_s"), inp.mu, inp.beta)
        k0, kr1, kr2, kp1, kp2 = np.split(self.kappa(big, np.concatenate(psis)), 5)
        return tuple(x.reshape(shape) for x in (k0, (kr1 - kr2) / (2 * hr), (kp1 - kp2) / (2 * hp)))
