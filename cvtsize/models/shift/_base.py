"""The shift-model interface: the ratio rate ṙ of one variator from its forces.

ShiftState   one variator's state: r [-], ω_p, ω_s [rad/s], F_p, F_s [N], κ [-], dr/dx_p [1/m]
             (and d(dr/dx_p)/dr [1/m], for derivatives along r)
ShiftModel   name, label, equation, basis, validity, fitted_on, order;
             rate(state) → ṙ [1/s]; partials(state) → ∂ṙ/∂(F_p, F_s, κ, r, ω_p, ω_s);
             linear_gain(state) → G where ṙ = G (F_p − κ F_s) with G free of the forces
             (None for a model of another form); SCVT: scvt_fields, constant, from_scvt,
             calibrated; PTO control: section, Params, from_control; time domain:
             time_domain, constants(r)
TimeDomain   rate(c, s) → ṙ and gain(c, s) → G (or None): the model's arithmetic as plain
             functions the simulation compiles (cvtsize/sim/kernel.py)

Each model's arithmetic is a module-level ``kernel(c, s)`` function of plain numbers or
arrays (no branches on values): ``s`` a state with ShiftState's fields, ``c`` the model's
constants at s.r (``constants``).  The control stage runs it on numpy arrays (``rate`` and
``linear_gain`` call it), the time-domain simulation compiles it into its kernel: both run
the same code, and a model is one file down to the kernel.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, ClassVar, Optional

import numpy as np

from .. import FittedOn
from ...records import dataclass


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


@dataclass(frozen=True)
class TimeDomain:
    """A shift model's time-domain form: what the simulation compiles into its kernel.

    ``rate(c, s)`` → ṙ [1/s]; ``gain(c, s)`` → G [1/(s·N)] of ṙ = G (F_p − κ F_s), free of the
    forces (the feedforward's shift force F_Δ = ṙ_d/G), or None for a model of another form.
    Both are plain module-level functions of scalars that numba compiles (numpy runs the same
    functions on arrays): ``s`` has ShiftState's fields, ``c`` is indexable c[0] … c[k−1], the
    model's constants at s.r in the order ``ShiftModel.constants`` gives them (k ≥ 0).  No
    Python objects, no branches on arrays (``1.0 * (a <= b)`` selects), nothing but numpy's
    scalar maths.
    """

    rate: Callable
    gain: Optional[Callable] = None


class ShiftModel:
    """Base of the shift models; a subclass sets the class attributes and either a
    ``time_domain`` with ``constants`` (``rate`` and ``linear_gain`` follow from them) or its
    own ``rate`` (then it has no time-domain form: no simulation)."""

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

    #: the model's time-domain form (None: the simulation cannot run it)
    time_domain: ClassVar[Optional[TimeDomain]] = None

    def constants(self, r) -> tuple:
        """The model's constants at ratios r [-], in the order its time-domain form reads them
        (c[0], c[1], …): numbers, or arrays of r's shape where a constant depends on r."""
        return ()

    def rate(self, s: ShiftState):
        """ṙ [1/s] at the state: the time-domain form's rate on arrays."""
        if self.time_domain is None:  # pragma: no cover - interface
            raise NotImplementedError(f"shift model {self.name!r} gives no rate")
        return self.time_domain.rate(self.constants(s.r), s)

    def linear_gain(self, s: ShiftState):
        """G [1/(s·N)] with ṙ = G (F_p − κ F_s) and G independent of F_p and F_s, or None."""
        td = self.time_domain
        return None if td is None or td.gain is None else td.gain(self.constants(s.r), s)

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
