"""What a cvtsize process does first: pydantic without its plugin loader.

The first time pydantic builds a validator (the sections' pydantic twins build theirs when a
bad spec's errors are worded or the schema is written: cvtsize/section/twin.py; a good spec is
validated without pydantic), it loads its plugins: it imports ``importlib.metadata`` (with email,
zipfile, csv, …) and reads the entry points of every installed distribution, looking for the
``pydantic`` group — ~40 ms of a cold ``cvtsize check`` when the spec models were all
pydantic's (issue 22; tests/benchmarks/cold_start.py), for plugins that cvtsize does not use.

A plugin is an observer that another installed package registers on *every* pydantic
validation in the process (an observability tool's tracing, say).  The command line runs
without them, which is safe: cvtsize's spec models are its own and no plugin is part of
them; a result must not depend on which unrelated packages happen to be installed (the
determinism rule).  Only cvtsize's own processes are
affected — the command line (cli.entry) and its worker processes: a program that imports
cvtsize as a library keeps its plugins, and nothing is written to the environment, so no
child process inherits the setting.

Functions
---------
without_pydantic_plugins()   pydantic finds no plugins, without importing importlib.metadata
"""
from __future__ import annotations

import sys
import types

LOADER = "pydantic.plugin._loader"   # pydantic's plugin discovery (get_plugins), imported lazily


def _real(name: str):
    """Any name other than get_plugins: the real loader's (a pydantic that imports more from
    it than get_plugins still works; it then loads its plugins as usual)."""
    import importlib

    if name.startswith("__"):
        raise AttributeError(name)
    sys.modules.pop(LOADER, None)
    return getattr(importlib.import_module(LOADER), name)


def _no_plugins():
    return ()


def without_pydantic_plugins() -> None:
    """From now on in this process pydantic sees no plugins; a no-op once pydantic has looked
    for them (its loader is imported)."""
    if LOADER in sys.modules:
        return
    stub = types.ModuleType(LOADER, "cvtsize: pydantic plugins are not loaded (cli/startup.py)")
    stub.get_plugins = _no_plugins
    stub.__getattr__ = _real
    sys.modules[LOADER] = stub
