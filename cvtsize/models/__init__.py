"""Model families chosen by name in the spec: κ models (``clamping.kappa_model``) and shift
models (``control.shift_model``, and every one of them in the series CVT's comparison).

Each family is a package with a ``REGISTRY``; each model is one module of that package
holding one class that declares its name, its parameters (a spec section: a
cvtsize.section.Section), what it was fitted on (provenance and validity range) and its
derivatives.  The
family's ``__init__`` imports every module of its package, so a new model is one new file
(docs/architecture.md walks through it).

Classes
-------
Registry        name → model class; ``register`` (a class decorator), ``get``, ``names``
FittedOn        a model's provenance: source, variator type and name, ratio and Ψ range,
                the geometry it was measured on; ``differences(variator)``
"""
from __future__ import annotations

import difflib
import pkgutil
from importlib import import_module

from ..fields import FittedOn

__all__ = ["FittedOn", "Registry", "load_package"]


class Registry:
    """Models of one family by spec name.  ``version`` counts changes (spec models rebuild)."""

    def __init__(self, family: str, spec_key: str):
        self.family, self.spec_key = family, spec_key
        self._entries: dict[str, type] = {}
        self.version = 0

    def register(self, cls):
        """Class decorator: add ``cls`` under ``cls.name`` (a name may be registered once)."""
        if cls.name in self._entries and self._entries[cls.name] is not cls:
            raise ValueError(f"{self.family} {cls.name!r} is registered twice")
        self._entries[cls.name] = cls
        self.version += 1
        return cls

    def unregister(self, name: str) -> None:
        self._entries.pop(name, None)
        self.version += 1

    def get(self, name: str):
        try:
            return self._entries[name]
        except KeyError:
            close = difflib.get_close_matches(name, self._entries, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise KeyError(f"no {self.family} {name!r}{hint}; have: {', '.join(self.names())}") \
                from None

    def names(self) -> tuple[str, ...]:
        """Spec names, bundled models first (their ``order``), then the rest by name."""
        return tuple(sorted(self._entries,
                            key=lambda n: (getattr(self._entries[n], "order", 100), n)))

    def __iter__(self):
        return iter(self._entries[n] for n in self.names())


def load_package(package: str, path) -> None:
    """Import every module of a model family's package (each registers its model)."""
    for info in sorted(pkgutil.iter_modules(path), key=lambda m: m.name):
        if not info.name.startswith("_"):
            import_module(f"{package}.{info.name}")
