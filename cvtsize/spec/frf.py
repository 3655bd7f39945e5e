"""Measured frequency-response data (a valve's G_h, fig. 2.14) from CSV.

Functions
---------
read_frf(path, magnitude)  → (ω [rad/s], complex response); raises SpecErrors at file:line

Format: a header line, then ``frequency [Hz], magnitude, phase [deg]`` rows with
strictly increasing frequency; ``magnitude`` is in dB (``dB``) or absolute (``abs``,
force per unit command [N]).  ``#`` starts a comment line.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import SpecError, SpecErrors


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
        if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
            errors.append(SpecError(file, n, "row", "needs frequency, magnitude, phase (finite)"))
            continue
        if vals[0] <= 0 or (rows and vals[0] <= rows[-1][1][0]):
            errors.append(SpecError(file, n, "frequency", "must be positive and increasing"))
            continue
        if magnitude == "abs" and vals[1] <= 0:
            errors.append(SpecError(file, n, "magnitude", "an absolute magnitude must be > 0"))
            continue
        rows.append((n, vals))
    if not errors and len(rows) < 2:
        errors.append(SpecError(file, 1, "<document>", "needs at least two data rows"))
    if errors:
        raise SpecErrors(errors)
    f, mag, ph = (np.array([r[1][i] for r in rows]) for i in range(3))
    amp = 10 ** (mag / 20) if magnitude == "dB" else mag
    return 2 * np.pi * f, amp * np.exp(1j * np.radians(ph))
