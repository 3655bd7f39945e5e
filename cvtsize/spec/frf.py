"""Measured frequency-response data (a valve's G_h, fig. 2.14) from CSV.

Functions
---------
read_frf(path, magnitude)  → (ω [rad/s], complex response); raises SpecErrors at file:line
                             (plain decimal rows in one C pass, ``_fast``; anything else, and
                             every error, line by line, ``_rows``)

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
from .csvnum import loadtxt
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
    table = _fast(text, magnitude)
    if table is None:
        table = _rows(file, text, magnitude)
    f, mag, ph = table[:, 0], table[:, 1], table[:, 2]      # σ columns unused
    amp = 10 ** (mag / 20) if magnitude == "dB" else mag
    return 2 * np.pi * f, amp * np.exp(1j * np.radians(ph))


#: what a file of plain decimal numbers holds (beside its header): both Python's float and
#: numpy's reader read these alike, to the same double
_DECIMAL = frozenset("0123456789+-.eE,\t \r\n")


def _fast(text: str, magnitude: str):
    """The rows as an array in one pass of numpy's C reader, when the data lines are plain
    decimal numbers in one column count and every row passes ``_check_row``'s rules (then
    they are the rows ``_rows`` reads); None otherwise (``_rows`` says what is wrong where)."""
    lines = [s for s in (ln.strip() for ln in text.splitlines()) if s and not s.startswith("#")]
    if lines and _floats(lines[0]) is None:
        lines = lines[1:]                                    # the header
    if len(lines) < 2 or not _DECIMAL.issuperset("".join(lines)):
        return None
    a = loadtxt(lines)
    if a is None or a.shape[1] not in (3, 4, 6):
        return None
    f, mag, ph = a[:, 0], a[:, 1], a[:, 2]
    ok = (np.isfinite(a).all() and (a[:, 3:] >= 0).all()
          and f[0] > 0 and (np.diff(f) > 0).all() and f[-1] <= MAX_FREQUENCY_HZ
          and (np.abs(ph) <= 1e6).all())
    if magnitude == "dB":
        ok = ok and (np.abs(mag) <= MAX_DB).all()
    elif magnitude == "abs":
        ok = ok and (mag <= 10 ** (MAX_DB / 20)).all() and (mag > 0).all()
    return a if ok else None


def _floats(line: str) -> list | None:
    """The line's comma-separated numbers, or None when one is not a number (the first
    such line, before any row, is the header)."""
    try:
        return [float(p) for p in line.split(",")]
    except ValueError:
        return None


def _rows(file: str, text: str, magnitude: str):
    """The rows line by line, every one checked (``_check_row``): the array, or SpecErrors
    naming each bad row's line."""
    rows, errors, header = [], [], False
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        vals = _floats(s)
        if vals is None:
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
    return np.array([r[1][:3] for r in rows])
