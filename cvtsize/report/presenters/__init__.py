"""Presenters: how each result type is shown — its tables, figures and data files.

One module per result type in this package; a module registers its functions for the result
class it presents::

    @register(ControlResult)
    class _(Presenter):                      # or: register(ControlResult, tables=…, plots=…)
        ...

``tables(result)``, ``plots(result)`` and ``files(result)`` look the result's type (and its
bases) up in the registry; a type nothing presents has no tables, figures or files.  Result
classes never import this package: the dependency points from report/ to the results
(docs/architecture.md, cvtsize/layers.py).

Functions
---------
register(result_type, *, tables=None, plots=None, files=None)   add a presenter
tables(result) → [report.tables.Table]
plots(result)  → [report.plots.Plot]
files(result)  → [(file name, text)]   data files shipped next to a report (a time series CSV)
"""
from __future__ import annotations

import pkgutil
from importlib import import_module
from typing import Callable

from ...records import dataclass


@dataclass(frozen=True)
class Presenter:
    tables: Callable | None = None
    plots: Callable | None = None
    files: Callable | None = None


_REGISTRY: dict[type, Presenter] = {}
_LOADED = False


def register(result_type: type, *, tables=None, plots=None, files=None) -> Presenter:
    """Present ``result_type`` with these functions (each takes the result)."""
    if result_type in _REGISTRY:
        raise ValueError(f"{result_type.__name__} has a presenter already")
    p = _REGISTRY[result_type] = Presenter(tables, plots, files)
    return p


def _load() -> None:
    global _LOADED
    if not _LOADED:
        _LOADED = True
        for m in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
            if not m.name.startswith("_"):
                import_module(f"{__name__}.{m.name}")


def presenter(result) -> Presenter:
    """The presenter of ``result``'s type (or of its nearest registered base)."""
    _load()
    for cls in type(result).__mro__:
        if cls in _REGISTRY:
            return _REGISTRY[cls]
    return Presenter()


def tables(result) -> list:
    f = presenter(result).tables
    return f(result) if f else []


def plots(result) -> list:
    f = presenter(result).plots
    return f(result) if f else []


def files(result) -> list:
    f = presenter(result).files
    return f(result) if f else []
