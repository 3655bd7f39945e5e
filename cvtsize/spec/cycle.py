"""Engine-speed cycles from data files: the bundled WHTC (UN GTR No. 4) or a CSV of one's own.

Functions
---------
whtc()                          → (time [s], normalized speed [%]) of cvtsize/data/whtc.tsv
whtc_engine_speed(norm, idle, n_lo, n_pref, n_hi)   the GTR's denormalization [rad/s]
read_cycle(path)                → Cycle from a CSV; raises SpecErrors at file:line

CSV format: a header line naming the columns ``time_s`` and ``engine_speed_rpm`` (and
optionally ``load_power_kw``), then one row per sample, comma-separated; ``#`` starts a
comment line.  Time strictly increasing, at any spacing: a sampled trace or breakpoints
(0, 5, 5.1, 15 s), joined by straight lines (sim/build.py); speeds ≥ 0; power ≥ 0; every
number finite.  Each error names its own row; a time out of order names the row before it.
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np

from ..records import dataclass
from ..units import PHYSICAL, si_factor, to_unit
from .errors import SpecError, SpecErrors

RPM = si_factor("rpm")


@dataclass(frozen=True)
class Cycle:
    source: str                 # what it is, for the report
    time: np.ndarray            # [s], strictly increasing
    engine_speed: np.ndarray    # [rad/s]
    load_power: np.ndarray | None = None   # [W] at the generator shaft, or None


def whtc():
    """(time [s], normalized engine speed [%]) of the bundled WHTC schedule."""
    text = resources.files("cvtsize").joinpath("data/whtc.tsv").read_text("utf-8")
    rows = [ln.split("\t") for ln in text.splitlines()[2:] if ln.strip()]
    return (np.array([float(r[0]) for r in rows]), np.array([float(r[1]) for r in rows]))


def whtc_engine_speed(norm, idle, n_lo, n_pref, n_hi):
    """UN GTR No. 4: n = n_norm/100 (0.45 n_lo + 0.45 n_pref + 0.1 n_hi − n_idle) 2.0327 + n_idle."""
    return np.asarray(norm) / 100 * (0.45 * n_lo + 0.45 * n_pref + 0.1 * n_hi - idle) * 2.0327 + idle


def _header(file, n, s):
    cols = [c.strip() for c in s.split(",")]
    missing = [c for c in ("time_s", "engine_speed_rpm") if c not in cols]
    if missing:
        raise SpecErrors([SpecError(file, n, "header", f"missing column {missing[0]!r} (the header "
                                    "needs time_s, engine_speed_rpm and may have load_power_kw)")])
    unknown = [c for c in cols if c not in ("time_s", "engine_speed_rpm", "load_power_kw")]
    if unknown:
        raise SpecErrors([SpecError(file, n, "header", f"unknown column {unknown[0]!r} (known: "
                                    "time_s, engine_speed_rpm, load_power_kw)")])
    return cols


# The largest magnitudes a cycle column can hold: units.PHYSICAL, in the column's unit.
_LIMITS = {"time_s": PHYSICAL["time"],
           "engine_speed_rpm": to_unit(PHYSICAL["angular_speed"], "rpm"),
           "load_power_kw": to_unit(PHYSICAL["power"], "kW")}


def _row(file, n, s, cols, rows, last):
    """Row ``n`` (text ``s``) into ``rows``, or its SpecError.  ``last`` holds [line, time] of
    the latest row whose numbers were read (accepted or not): time must increase over it."""
    parts = [p.strip() for p in s.split(",")]
    if len(parts) != len(cols):
        return SpecError(file, n, "row", f"{len(parts)} values for {len(cols)} columns")
    try:
        vals = dict(zip(cols, (float(p) for p in parts)))
    except ValueError:
        return SpecError(file, n, "row", f"not numbers: {s!r}")
    bad = [c for c, v in vals.items() if not math.isfinite(v)]
    if bad:
        return SpecError(file, n, bad[0], "must be a finite number (NaN and infinity are not allowed)")
    big = [c for c, v in vals.items() if abs(v) > _LIMITS[c]]
    if big:
        return SpecError(file, n, big[0], f"{vals[big[0]]:g} is beyond what a cycle can hold "
                                          f"(|value| ≤ {_LIMITS[big[0]]:g})")
    before = list(last)
    last[:] = [n, vals["time_s"]]
    if before and vals["time_s"] <= before[1]:
        return SpecError(file, n, "time_s", f"must increase: {vals['time_s']:.10g} s here, "
                                            f"{before[1]:.10g} s at line {before[0]}")
    if vals["engine_speed_rpm"] < 0 or vals.get("load_power_kw", 0.0) < 0:
        col = "engine_speed_rpm" if vals["engine_speed_rpm"] < 0 else "load_power_kw"
        return SpecError(file, n, col, f"must not be negative (got {vals[col]:g})")
    rows.append((n, vals))
    return None


def read_cycle(path) -> Cycle:
    """A cycle CSV (module docstring); raises SpecErrors with the file and line of each error."""
    file = str(path)
    try:
        text = Path(path).read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"cannot read: {exc}")]) from None
    cols, rows, errors, last = None, [], [], []
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if cols is None:
            cols = _header(file, n, s)
            continue
        err = _row(file, n, s, cols, rows, last)
        if err:
            errors.append(err)
            if len(errors) >= 20:
                break
    if cols is None:
        errors.append(SpecError(file, 1, "header", "empty file: needs a header and rows"))
    elif not errors and len(rows) < 2:
        errors.append(SpecError(file, 1, "<document>", "needs at least two rows"))
    if errors:
        raise SpecErrors(errors)
    col = lambda c: np.array([r[1][c] for r in rows])   # noqa: E731
    power = col("load_power_kw") * si_factor("kW") if "load_power_kw" in cols else None
    return Cycle(f"{Path(path).name} ({len(rows)} samples)", col("time_s"),
                 col("engine_speed_rpm") * RPM, power)
