"""Shift models: the ratio rate ṙ of a variator from its clamping forces (eq. 2.14, 4.14–4.20).

``ide``     Ide, eq. 2.14: ṙ = ω_p σ_Ide(r) (F_p − κ F_s)                (ide.py)
``shafai``  Shafai, eq. 4.14: ẋ_p = (F_p − κ F_s)/b_s                   (shafai.py)
``cmm``     CMM, eq. 4.16/4.17: ṙ = ω_p Δ(F_s) σ ln(F_p/(κ F_s))         (cmm.py)
``new``     eq. 4.20: ṙ = σ_n r (c_ω + ω_min + c_p F_def)(F_p − κ F_s)  (new.py)

The control stage linearizes the one named by ``control.shift_model``; the series CVT compares
all of them; the simulation integrates the control stage's, compiling the model's own
``kernel`` (its ``time_domain``).  Every module of this package registers one model in
``REGISTRY``, except ``validity`` (where a model holds, and the fallback a spec chooses for
where it does not: shared by the simulation and the hydraulics stage).
"""
from __future__ import annotations

from .. import Registry, load_package
from ._base import Partials, ShiftModel, ShiftState, TimeDomain

REGISTRY = Registry("shift model", "control.shift_model")

__all__ = ["REGISTRY", "Partials", "ShiftModel", "ShiftState", "TimeDomain"]

load_package(__name__, __path__)
