"""The shift-model interface: the ratio rate ṙ of one variator from its forces.

ShiftState   one variator's state: r [-], ω_p, ω_s [rad/s], F_p, F_s [N], κ [-], dr/dx_p [1/m]
             (and d(dr/dx_p)/dr [1/m], for derivatives along r)
ShiftModel   name, label, equation, basis, validity, fitted_on, order;
             rate(state) → ṙ [1/s]; partials(state) → ∂ṙ/∂(F_p, F_s, κ, r, ω_p, ω_s);
             linear_gain(state) → G where ṙ = G (F_p − κ F_s) with G free of the forces
             (None for a model of another form); SCVT: scvt_fields, constant, from_scvt,
             calibrated; PTO control: section, Params, from_control

Each model's arithmetic is a module-level ``kernel`` function of plain numbers or arrays (no
branches on values), so the control stage (numpy) and the time-domain simulation (compiled)
run the same code.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from .. import FittedOn


@dataclass(frozen=True)
class ShiftState:
    r: np.ndarray          # variator ratio ω_s/ω_p = R_p/R_s (no slip) [-]
    w_p: np.ndarray        # primary speed [rad/s]
    w_s: np.ndarray        # secondary speed [rad/s]
    F_p: np.ndarray        # primary clamping force [N]
    F_s: np.ndarray        # secondary clamping force [N]
    kappa: np.ndarray      # equilibrium thrust ratio κ = F_p*/F_s* at the point [-]
    dr_dxp: np.ndarray = 1.0     # dr/dx_p along the belt-length constraint [1/m]
    d_dr_dxp: np.ndarray = 0.0   # its derivative along r [1/m]


@dataclass(frozen=True)
class Partials:
    """∂ṙ/∂x of a shift model at a state (x held one at a time)."""

    F_p: np.ndarray
    F_s: np.ndarray
    kappa: np.ndarray
    r: np.ndarray          # along r, with the model's r-dependent constants and dr/dx_p moving
    w_p: np.ndarray
    w_s: np.ndarray


class ShiftModel:
    """Base of the shift models; a subclass sets the class attributes and ``rate``."""

    name: ClassVar[str] = ""          # spec name
    label: ClassVar[str] = ""         # as printed ("Ide")
    equation: ClassVar[str] = ""      # "eq. 2.14"
    basis: ClassVar[str] = ""         # the formula, as printed
    validity: ClassVar[str] = ""
    fitted_on: FittedOn = FittedOn("")     # what its constants were fitted on ("": not said)
    order: ClassVar[int] = 100
    # series CVT: the model's constants in shift_models.A/B and the one identified from Ide
    scvt_fields: ClassVar[dict] = {}  # spec key → (annotation, default)
    constant: ClassVar[str | None] = None
    # single variator (control stage): the spec section under ``control`` with its parameters
    section: ClassVar[str | None] = None
    Params: ClassVar[type | None] = None

    def rate(self, s: ShiftState):  # pragma: no cover - interface
        raise NotImplementedError

    def linear_gain(self, s: ShiftState):
        """G [1/(s·N)] with ṙ = G (F_p − κ F_s) and G independent of F_p and F_s, or None."""
        return None

    def partials(self, s: ShiftState) -> Partials:
        """Central differences of ``rate`` (relative step 1e-6), vectorized."""
        def d(name, h):
            up = self.rate(replace(s, **{name: getattr(s, name) + h}))
            dn = self.rate(replace(s, **{name: getattr(s, name) - h}))
            return (up - dn) / (2 * h)

        def step(x):
            return 1e-6 * np.maximum(np.abs(x), 1e-9)

        hr = step(s.r)
        up = self.rate(self._along_r(s, hr))
        dn = self.rate(self._along_r(s, -hr))
        return Partials(d("F_p", step(s.F_p)), d("F_s", step(s.F_s)), d("kappa", step(s.kappa)),
                        (up - dn) / (2 * hr), d("w_p", step(s.w_p)), d("w_s", step(s.w_s)))

    @staticmethod
    def _along_r(s, h):
        return replace(s, r=s.r + h, dr_dxp=s.dr_dxp + s.d_dr_dxp * h)

    # --- series CVT ------------------------------------------------------------------
    @classmethod
    def from_scvt(cls, params, constant=None) -> "ShiftModel":  # pragma: no cover
        """The model of one SCVT variator from ``shift_models.A``/``B`` (``constant``: the
        identified value of ``cls.constant`` when the spec left it out)."""
        raise NotImplementedError

    @classmethod
    def calibrated(cls, params, ide_rate, unit_rate) -> float:
        """The constant that makes this model's rate equal Ide's at the calibration point,
        from its rate with the constant set to 1 (every bundled model is linear in it)."""
        return ide_rate / unit_rate

    # --- single variator (control stage) ---------------------------------------------
    @classmethod
    def from_control(cls, params) -> "ShiftModel":  # pragma: no cover
        raise NotImplementedError(f"shift model {cls.name!r} has no single-variator form")

    @classmethod
    def check_params(cls, params) -> list[tuple[tuple, str]]:
        """Contradictions inside the model's control section: (path below it, message)."""
        return []

    @property
    def description(self) -> str:
        """How the model's constants are given (for the report)."""
        return f"{self.label} ({self.equation})"

    def shift_constant(self, r):
        """The model's shift constant at ratios r, for the report (NaN if it has none)."""
        return np.full(np.shape(r), np.nan)

    def not_physical(self, r):
        """Where the model makes no physical sense (e.g. a non-positive σ): a bool mask."""
        return np.zeros(np.shape(r), bool)

    def not_physical_reason(self, r) -> str:
        return f"{self.label} is not physical at r = {float(r):.3g}"

    def sign_changes(self, lo: float, hi: float) -> list[float]:
        """Ratios in [lo, hi] where the model's constant changes sign (none by default)."""
        return []

    # --- time domain (cvtsize/sim) ---------------------------------------------------
    #: the simulation kernel's code for this model's ``kernel`` (None: not in the simulation)
    sim_id: ClassVar[int | None] = None

    def sim_coefficients(self, r, rate_scale: float = 1.0) -> np.ndarray:
        """(3, len(r)) array of the model's constants at ratios r, in the order its kernel
        takes them (unused rows 0), scaled so that the rate is ``rate_scale`` times the
        model's; the simulation interpolates them per step."""
        return np.zeros((3, np.size(r)))
