"""Running specs for the commands: one spec's outcome, never raising.

Functions
---------
outcome(spec, strict, ignore)   → results.Outcome: the run, or the spec errors (code 2), or
                                  an internal error (code 3)
"""
from __future__ import annotations

import os
from pathlib import Path

from .common import EXIT_FAIL, EXIT_INTERNAL, EXIT_PASS, EXIT_SPEC


def outcome(spec: Path, strict: bool = False, ignore=()):
    """Load and run one spec; never raises (bad spec → code 2, a crash → code 3)."""
    from ..pipeline import run
    from ..results import Outcome
    from ..spec import SpecError, SpecErrors, load_spec

    try:
        loaded = load_spec(spec)
    except SpecErrors as exc:
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    try:
        result = run(loaded, ignore)
    except SpecErrors as exc:   # a stage found the spec unrunnable (a derived size …)
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    except Exception as exc:  # noqa: BLE001 - reported per spec, the others still run
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        msg = f"internal error: {type(exc).__name__}: {exc} (set CVTSIZE_DEBUG=1 for the traceback)"
        return Outcome(str(spec), None, [SpecError(str(spec), 0, "<document>", msg)], EXIT_INTERNAL)
    return Outcome(str(spec), result, [], EXIT_PASS if result.passed(strict) else EXIT_FAIL)
