"""Measured frequency-response data (a valve's G_h, fig. 2.14) from CSV.

Functions
---------
read_frf(path, magnitude)  → (ω [rad/s], complex response); raises SpecErrors at file:line

Format: a header line, then ``frequency [Hz], magnitude, phase [deg]`` rows with
strictly increasing frequency; ``magnitude`` is in dB (``dB``) or absolute (``abs``,
force per unit command [N]).  ``#`` starts a comment line.  Rows may carry three more
columns, the standard deviations σ_noise, σ_NL, σ_total of the response (absolute, in the
unit of |G|, ≥ 0) as `cvtsize identify -o` writes them, or σ_noise alone (where the data
do not separate the distortions); they are checked and not used.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..units import PHYSICAL
from .errors import SpecError, SpecErrors


MAX_FREQUENCY_HZ = 1e9    # beyond any valve
MAX_DB = PHYSICAL["level"]   # |magnitude| in dB (1e20 as an absolute value)


def _check_row(file, n, vals, rows, magnitude):
    """The SpecError of one numeric row, or None."""
    if len(vals) not in (3, 4, 6) or not all(math.isfinite(v) for v in vals):
        return SpecError(file, n, "row", "needs frequency, magnitude, phase (finite), and "
                                         "optionally σ_noise, σ_NL, σ_total")
    if len(vals) > 3 and min(vals[3:]) < 0:
        return SpecError(file, n, "sigma", "a standard deviation must be ≥ 0")
    if vals[0] <= 0 or (rows and vals[0] <= rows[-1][1][0]):
        return SpecError(file, n, "frequency", "must be positive and increasing")
    if vals[0] > MAX_FREQUENCY_HZ:
        return SpecError(file, n, "frequency", f"{vals[0]:g} Hz: beyond any valve (limit "
                                               f"{MAX_FREQUENCY_HZ:g} Hz)")
    if magnitude == "dB" and abs(vals[1]) > MAX_DB:
        return SpecError(file, n, "magnitude", f"{vals[1]:g} dB: no response is that large or "
                                               f"small (limit ±{MAX_DB:g} dB)")
    if magnitude == "abs" and vals[1] > 10 ** (MAX_DB / 20):
        return SpecError(file, n, "magnitude", f"{vals[1]:g}: no response is that large "
                                               f"(limit {10 ** (MAX_DB / 20):g})")
    if abs(vals[2]) > 1e6:
        return SpecError(file, n, "phase", f"{vals[2]:g}°: not a phase (limit ±1e6°)")
    if magnitude == "abs" and vals[1] <= 0:
        return SpecError(file, n, "magnitude", "an absolute magnitude must be > 0")
    return None


def read_frf(path: str | Path, magnitude: str = "dB"):
    file = str(path)
    try:
        text = Path(path).read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"cannot read: {exc}")]) from None
    rows, errors, header = [], [], False
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        parts = [p.strip() for p in s.split(",")]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if not header and not rows:
                header = True
                continue
            errors.append(SpecError(file, n, "row", f"not three numbers: {s!r}"))
            continue
        err = _check_row(file, n, vals, rows, magnitude)
        if err:
            errors.append(err)
            continue
        rows.append((n, vals))
    if not errors and len(rows) < 2:
        errors.append(SpecError(file, 1, "<document>", "needs at least two data rows"))
    if errors:
        raise SpecErrors(errors)
    f, mag, ph = (np.array([r[1][i] for r in rows]) for i in range(3))   # σ columns unused
    amp = 10 ** (mag / 20) if magnitude == "dB" else mag
    return 2 * np.pi * f, amp * np.exp(1j * np.radians(ph))
