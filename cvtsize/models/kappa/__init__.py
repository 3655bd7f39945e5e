"""κ models (``clamping.kappa_model``): the pulley thrust ratio κ = F_p*/F_s* (eq. 2.13).

``fit``    fitted map of the CS-PTO chain variator, eq. A.16/A.18 (fit.py)
``cft``    Clamping Force Theory (Eytelwein), eq. 4.10–4.13 (cft.py)
``table``  a measured κ(r, Ψ_s) grid, bilinear (table.py)

Every module of this package registers one model in ``REGISTRY`` (see models/__init__.py).
"""
from __future__ import annotations

from .. import Registry, load_package
from ._base import KappaInputs, KappaModel

REGISTRY = Registry("κ model", "clamping.kappa_model")

__all__ = ["REGISTRY", "KappaInputs", "KappaModel", "make_model"]


def make_model(clamping) -> KappaModel:
    """The κ model a ClampingSpec names, with its parameters."""
    cls = REGISTRY.get(clamping.kappa_model)
    return cls.from_spec(getattr(clamping, cls.section) if cls.section else None)


load_package(__name__, __path__)
