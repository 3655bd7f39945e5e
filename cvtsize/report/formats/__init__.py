"""Output formats of ``cvtsize check``: one module per format in this package.

A format module declares ``NAME`` (the ``--format`` value), ``ORDER`` (its place in the
help), ``HELP`` (one line), ``SPEC_ERRORS_ON_STDERR`` (False when the format carries the
spec errors itself, e.g. as annotations) and ``write(outcomes, opts, out)``, which writes
the outcomes (results.Outcome, one per spec) to the text stream ``out``; ``opts`` is an
Options (``strict``, ``verbosity`` −1 quiet / 0 / 1 details, ``color``).  Every module of
this package is a format (docs/architecture.md: "add an output format").

Functions
---------
formats()     name → module, in ORDER
get(name)     the module of a format
"""
from __future__ import annotations

import pkgutil
from dataclasses import dataclass
from importlib import import_module


@dataclass(frozen=True)
class Options:
    strict: bool = False        # model-validity warnings fail the run
    verbosity: int = 0          # -1: -q (verdict and failures), 0: summary, 1: -v (every table)
    color: str = "auto"         # auto | always | never

_FORMATS: dict | None = None


def formats() -> dict:
    global _FORMATS
    if _FORMATS is None:
        mods = [import_module(f"{__name__}.{m.name}") for m in pkgutil.iter_modules(__path__)
                if not m.name.startswith("_")]
        _FORMATS = {m.NAME: m for m in sorted(mods, key=lambda m: (m.ORDER, m.NAME))}
    return _FORMATS


def get(name: str):
    return formats()[name]
