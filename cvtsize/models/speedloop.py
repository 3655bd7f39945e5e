"""The CS-PTO's generator-speed loop (eq. 2.17, A.11) composed from any shift model, any κ
model and the exact geometry, under appendix A.1's clamping strategy; its steady state and
its linearization (eq. 2.19) by the chain rule through the models' own derivatives.

Units: speeds [rad/s], accelerations [rad/s²], forces [N], torques [N·m], radii [m].

    ω_g = r_bi r_bf ω_e r    ⇒    g = ω̇_g = ω̇_e ω_g/ω_e + c ṙ(r, ω_p, ω_s, F_p, F_s, κ),
    c = r_bi r_bf ω_e,  r = ω_g/c,  ω_p = r_bi ω_e,  ω_s = ω_g/r_bf                (eq. 2.17)

With Ide's model (eq. 2.14) c ṙ = r_bi² r_bf ω_e² σ (F_p − κ F_s), the thesis's form.

Arrangements (appendix A.1): the speed controller's force F_σ = u goes to one pulley, the
other is *held* at F_h = cos β (a τ_s + b)/(2 μ R_s):
``up``   (ṙ > 0): F_p = u, F_s = F_h;   ``down`` (ṙ < 0): F_s = u, F_p = F_h;
with (a, b) = (1, c_s τ_max) the absolute safety strategy F_κ of eq. 2.27.  With the
speed-side floor (clamping.speed_side_floor) a point whose F_σ would fall below
s_f,req F_min holds the σ side there instead, (a, b) = (s_f,req, 0), and the speed
controller acts on the other pulley (``up, floored``: F_p held, F_s = u; ``down, floored``:
F_s held, F_p = u) — the strategy the clamping stage sizes, in motion.  A chamber cannot go
below p = 0: with the pulleys' zero-pressure floors F_0 = c_f ω² + F_k(R) (eq. 2.8–2.10,
``floors``) every held force is F_h = max(law, F_0) (held at p = 0 where F_0 binds), and a
σ side whose F_σ would fall below its F_0 is held there (floored, (a, b) = (0, 0) without the
speed-side floor).
κ = κ(r, Ψ_s), Ψ_s = F_min/F_s, F_min = cos β τ_s/(2 μ R_s) (eq. 2.5): held secondary
Ψ_s = τ_s/(a τ_s + b) (A.17); controlled secondary Ψ_s = F_min/u, so κ depends on F_σ
(the thesis's A.26 keeps A.17's Ψ there — an approximation).

Linearization (M1 … M5 of eq. 2.19), ρ = ṙ and its partials ρ_x from the shift model:
    dρ/dr = ρ_r + ρ_Fp F_p' + ρ_Fs F_s' + ρ_κ (κ_r + κ_Ψ Ψ'),   (·)' = d/dr at fixed u, τ_s
    F_h' = −F_h R_s'/R_s,  Ψ' = Ψ (F_min'/F_min − F_s'/F_s),  F_min' = −F_min R_s'/R_s
    M1 = ω̇_e/ω_e + c (dρ/dr · r/ω_g + ρ_ωs/r_bf)
    M2 = −ω̇_e ω_g/ω_e² + r_bi r_bf ρ + c (−dρ/dr · r/ω_e + ρ_ωp r_bi)
    M3 = ω_g/ω_e                                                         (A.32)
    M4 = c (ρ_Fin + ρ_κ κ_Ψ ∂Ψ/∂u),          ∂Ψ/∂u = −Ψ/u for a controlled secondary
    M5 = c (ρ_Fh ∂F_h/∂τ_s + ρ_κ κ_Ψ ∂Ψ/∂τ_s), ∂F_h/∂τ_s = cos β a/(2 μ R_s),
         ∂Ψ/∂τ_s = Ψ (1/τ_s − ∂F_s/∂τ_s / F_s)
A held side at its floor: F_h' = ∂F_0/∂R · dR/dr (dR_p/dr = R_s + r R_s'), ∂F_h/∂τ_s = 0,
and F_h moves with its own shaft speed, ∂F_0/∂ω = 2 c_f ω: M1 gains
c (ρ_Fs − ρ_κ κ_Ψ Ψ/F_s) ∂F_0/∂ω_s / r_bf (held secondary, ω_s = ω_g/r_bf), M2 gains
c ρ_Fp ∂F_0/∂ω_p r_bi (held primary, ω_p = r_bi ω_e).

Classes
-------
Arrangement     which pulley takes F_σ, and the held force law (a, b)
LoopState       every intermediate of g at a point (radii, forces, Ψ_s, κ and its slopes)
SpeedLoop       .state, .g, .steady_force, .jacobian
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..physics.geometry import bisect
from ..records import dataclass
from .shift import ShiftModel, ShiftState


@dataclass(frozen=True)
class Arrangement:
    name: str
    input_side: str      # "p": F_σ on the primary (up-shift); "s": on the secondary
    a: float             # held force F_h = cos β (a τ_s + b)/(2 μ R_s)
    b: float


@dataclass(frozen=True)
class LoopState:
    r: np.ndarray
    w_p: np.ndarray
    w_s: np.ndarray
    R_s: np.ndarray
    dR_s: np.ndarray          # dR_s/dr [m]
    F_held: np.ndarray        # the held pulley's force F_h [N] (F_κ of eq. 2.27 for (1, c_s τ_max))
    F_min: np.ndarray
    F_p: np.ndarray
    F_s: np.ndarray
    psi: np.ndarray           # Ψ_s = F_min/F_s
    kappa: np.ndarray
    kappa_r: np.ndarray
    kappa_psi: np.ndarray
    shift: ShiftState
    F0_p: np.ndarray          # the zero-pressure floors c_f ω² + F_k [N] (−∞: none given)
    F0_s: np.ndarray
    at_floor: np.ndarray      # the held side is at its zero-pressure floor (p = 0) here

    @property
    def F_k(self):            # the thesis's name for the held force
        return self.F_held


@dataclass(frozen=True)
class SpeedLoop:
    """The generator-speed function g and its linearization (module docstring).

    ``geometry(r)`` → (R_s [m], dR_s/dr [m], dr/dx_p [1/m], d(dr/dx_p)/dr [1/m]);
    ``kappa(r, Ψ_s)`` → (κ, ∂κ/∂r, ∂κ/∂Ψ_s);  ``kappa_p(r, Ψ_p)`` → (κ, Ψ_s) with the primary's
    Ψ given (the κ model's primary-clamped solve).
    """

    r_bi: float
    r_bf: float
    beta: float
    mu: float
    c_s: float
    tau_max: float
    model: ShiftModel
    geometry: Callable
    kappa: Callable
    kappa_p: Callable
    s_req: float = 1.0    # the speed-side floor's s_f,req (floored arrangements)
    floors: tuple = None  # (primary, secondary): .floor(ω, R) [N] and .floor_slopes(ω, R)
    speed_floor: bool = True   # clamping.speed_side_floor (floored: at s_f,req F_min)

    def arrangement(self, name: str) -> Arrangement:
        """A.1's arrangements with the held side at F_κ of eq. 2.27 ('up', 'down'), or the
        floored ones ('up, floored', 'down, floored': the σ side held at s_f,req F_min, or
        at its zero-pressure floor alone without the speed-side floor)."""
        if name.endswith(", floored"):
            d = name.split(",")[0]
            return Arrangement(name, "s" if d == "up" else "p",
                               self.s_req if self.speed_floor else 0.0, 0.0)
        return Arrangement(name, "p" if name == "up" else "s", 1.0, self.c_s * self.tau_max)

    def zero_pressure(self, w_p, w_s, R_p, R_s):
        """(F_0,p, F_0,s) [N]: each pulley's force at p = 0 (−∞ without ``floors``)."""
        if self.floors is None:
            none = np.full(np.shape(R_s), -np.inf)
            return none, none
        return self.floors[0].floor(w_p, R_p), self.floors[1].floor(w_s, R_s)

    def ratio(self, w_g, w_e):
        return np.asarray(w_g) / (self.r_bi * self.r_bf * np.asarray(w_e))

    def state(self, w_g, w_e, F_sigma, tau_s, arr) -> LoopState:
        arr = self.arrangement(arr) if isinstance(arr, str) else arr
        r = self.ratio(w_g, w_e)
        Rs, dRs, dr_dxp, d_dr_dxp = self.geometry(r)
        cb = np.cos(self.beta) / (2 * self.mu)
        w_p = self.r_bi * np.asarray(w_e) * np.ones_like(r)
        w_s = np.asarray(w_g) / self.r_bf * np.ones_like(r)
        F0_p, F0_s = self.zero_pressure(w_p, w_s, r * Rs, Rs)
        law = cb * (arr.a * tau_s + arr.b) / Rs
        F0_h = F0_s if arr.input_side == "p" else F0_p
        at_floor = F0_h > law                          # the held chamber at p = 0
        F_h = np.where(at_floor, F0_h, law)
        F_min = cb * tau_s / Rs
        F_sigma = F_sigma * np.ones_like(r)
        F_p, F_s = (F_sigma, F_h) if arr.input_side == "p" else (F_h, F_sigma)
        if arr.input_side == "p":
            with np.errstate(divide="ignore", invalid="ignore"):
                psi = np.where(at_floor, F_min / F_h, tau_s / (arr.a * tau_s + arr.b))
        else:
            psi = F_min / F_sigma
        k, k_r, k_psi = self.kappa(r, psi)
        sh = ShiftState(r, w_p, w_s, F_p, F_s, k, dr_dxp, d_dr_dxp)
        return LoopState(r, w_p, w_s, Rs, dRs, F_h, F_min, F_p, F_s, psi, k, k_r, k_psi, sh,
                         F0_p, F0_s, at_floor)

    def g(self, w_g, w_e, dw_e, F_sigma, tau_s, arr):
        """ω̇_g [rad/s²] (eq. 2.17 / A.11)."""
        st = self.state(w_g, w_e, F_sigma, tau_s, arr)
        c = self.r_bi * self.r_bf * np.asarray(w_e)
        return dw_e * w_g / w_e + c * self.model.rate(st.shift)

    def steady_force(self, w_g, w_e, dw_e, tau_s, arr):
        """F_σ [N] with ω̇_g = 0: the shift rate ṙ* = −r ω̇_e/ω_e that holds ω_g.

        A model of the form ṙ = G (F_p − κ F_s) is solved directly: up-shifting
        F_σ = κ F_h + ṙ*/G (A.25); down-shifting κ(Ψ_s(F_σ)) F_σ = F_h − ṙ*/G, the κ model's
        primary-clamped solve at Ψ_p = F_min/(F_h − ṙ*/G).  Other models: bisection on ṙ(F_σ).
        NaN where no positive force holds the point (G ≤ 0, or the demand needs F_σ ≤ 0).
        """
        arr = self.arrangement(arr) if isinstance(arr, str) else arr
        w_g, w_e, dw_e, tau_s = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                      for v in (w_g, w_e, dw_e, tau_s)))
        r = self.ratio(w_g, w_e)
        target = -r * dw_e / w_e
        probe_arr = self.arrangement("up")
        probe = self.state(w_g, w_e, np.ones_like(r), tau_s, probe_arr)
        G = self.model.linear_gain(probe.shift)
        if G is None:
            return self._steady_bisect(w_g, w_e, tau_s, arr, target, probe)
        with np.errstate(divide="ignore", invalid="ignore"):
            D_star = np.where(G > 0, target / G, np.nan)
        held = (probe if arr == probe_arr else   # up-shifting: the probe is the held state
                self.state(w_g, w_e, np.ones_like(r), tau_s, arr))
        if arr.input_side == "p":
            F = held.kappa * held.F_held + D_star
        else:
            T = held.F_held - D_star            # κ(r, F_min/F) F = T
            ok = np.isfinite(T) & (T > 0)
            tgt = np.where(ok, T, np.inf)       # Ψ_p = 0 where there is nothing to solve
            k, _ = self.kappa_p(r, held.F_min / tgt)
            F = np.where(ok, tgt / k, np.nan)
        return np.where(F > 0, F, np.nan)

    def _steady_bisect(self, w_g, w_e, tau_s, arr, target, probe):
        """Steady F_σ for a model without a linear gain: ṙ is monotone in F_σ (rising with a
        controlled primary, falling with a controlled secondary)."""
        lo = np.full(probe.r.shape, 1e-3)
        hi = 1e3 * (probe.F_held + 1.0)
        sign = 1.0 if arr.input_side == "p" else -1.0

        def too_high(F):
            with np.errstate(divide="ignore", invalid="ignore"):
                rate = self.model.rate(self.state(w_g, w_e, F, tau_s, arr).shift)
            return ~(sign * (rate - target) < 0)

        F = bisect(too_high, lo, hi, iters=100)
        with np.errstate(divide="ignore", invalid="ignore"):
            res = self.model.rate(self.state(w_g, w_e, F, tau_s, arr).shift) - target
        ok = np.abs(res) <= 1e-9 * np.maximum(np.abs(target), 1e-12)
        return np.where(ok, F, np.nan)

    def jacobian(self, w_g, w_e, dw_e, F_sigma, tau_s, arr, *, state=None):
        """(M1, M2, M3, M4, M5) of eq. 2.19 at the point (module docstring); ``state``: this
        point's ``state(w_g, w_e, F_sigma, tau_s, arr)`` if at hand.

        Units: M1, M2 [1/s]; M3 [-]; M4 [rad/s² per N]; M5 [rad/s² per N·m].
        """
        arr = self.arrangement(arr) if isinstance(arr, str) else arr
        st = self.state(w_g, w_e, F_sigma, tau_s, arr) if state is None else state
        rho = self.model.rate(st.shift)
        d = self.model.partials(st.shift)
        ln_R = st.dR_s / st.R_s                                   # R_s'/R_s
        held_p = arr.input_side == "s"
        dFh_dr, dFh_dw = self._held_slopes(st, held_p)
        dFp_dr, dFs_dr = (dFh_dr, 0.0) if held_p else (0.0, dFh_dr)
        dpsi_dr = st.psi * (-ln_R - dFs_dr / st.F_s)
        drho_dr = (d.r + d.F_p * dFp_dr + d.F_s * dFs_dr
                   + d.kappa * (st.kappa_r + st.kappa_psi * dpsi_dr))
        cb = np.cos(self.beta) / (2 * self.mu)
        dFh_dtau = np.where(st.at_floor, 0.0, cb * arr.a / st.R_s)
        dFs_dtau = dFh_dtau if not held_p else 0.0
        dpsi_dtau = st.psi * (1 / tau_s - dFs_dtau / st.F_s)
        dpsi_du = -st.psi / st.F_s if held_p else 0.0
        rho_in, rho_held = (d.F_s, d.F_p) if held_p else (d.F_p, d.F_s)
        c = self.r_bi * self.r_bf * np.asarray(w_e)
        M1 = dw_e / w_e + c * (drho_dr * st.r / w_g + d.w_s / self.r_bf)
        M2 = (-dw_e * w_g / w_e ** 2 + self.r_bi * self.r_bf * rho
              + c * (-drho_dr * st.r / w_e + d.w_p * self.r_bi))
        M3 = w_g / w_e * np.ones_like(st.r)
        M4 = c * (rho_in + d.kappa * st.kappa_psi * dpsi_du)
        M5 = c * (rho_held * dFh_dtau + d.kappa * st.kappa_psi * dpsi_dtau)
        if np.any(st.at_floor):   # the held force moves with its own shaft speed
            if held_p:            # ω_p = r_bi ω_e
                M2 = M2 + c * np.where(st.at_floor, d.F_p * dFh_dw * self.r_bi, 0.0)
            else:                 # ω_s = ω_g/r_bf; Ψ_s = F_min/F_s moves with F_s
                M1 = M1 + c * np.where(st.at_floor, (d.F_s - d.kappa * st.kappa_psi * st.psi
                                                     / st.F_s) * dFh_dw / self.r_bf, 0.0)
        return M1, M2, M3, M4, M5

    def _held_slopes(self, st, held_p):
        """(dF_h/dr at fixed ω, ∂F_h/∂ω of the held shaft): the law's −F_h R_s'/R_s, or at
        the zero-pressure floor ∂F_0/∂R · dR/dr and 2 c_f ω (module docstring)."""
        law = -st.F_held * (st.dR_s / st.R_s)
        if not np.any(st.at_floor):
            return law, 0.0
        if held_p:
            dw, dR = self.floors[0].floor_slopes(st.w_p, st.r * st.R_s)
            dR_dr = st.R_s + st.r * st.dR_s
        else:
            dw, dR = self.floors[1].floor_slopes(st.w_s, st.R_s)
            dR_dr = st.dR_s
        return np.where(st.at_floor, dR * dR_dr, law), np.where(st.at_floor, dw, 0.0)
