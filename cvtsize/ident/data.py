"""Measured data and excitation descriptions for `cvtsize identify`, read with file:line
errors (exit 2), never a traceback.

Functions
---------
read_data(path, columns)        → Data: time [s] and the named columns, checked
read_description(path)          → dict: what `cvtsize excite` wrote (lines, segments, …)
segments(data, desc, ...)       → [Segment]: the periods of each realization and experiment

Data CSV: a header line naming the columns (``time_s`` and any others), then one row per
sample, comma-separated; ``#`` starts a comment line. Time strictly increasing and uniform;
every value a finite number, 0 or of magnitude 1e-100 … 1e100 (beyond, the spectra's
squares overflow or vanish).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..spec.errors import SpecError, SpecErrors
from . import multisine


@dataclass
class Data:
    file: str
    columns: dict              # name → samples
    time: np.ndarray           # [s]
    lines: np.ndarray          # the file's line number of every sample
    step: float                # [s]


@dataclass
class Segment:
    realization: int
    experiment: int
    start: int                 # first sample used
    periods: int               # periods used (after the discarded ones)
    first_line: int            # the data file's line of the segment's first sample


MAX_MAGNITUDE = 1e100    # |sample| beyond (or nonzero below its inverse): spectra would overflow


def _fail(file, line, path, msg):
    raise SpecErrors([SpecError(file, line, path, msg)])


def _rows(file, text):
    """(header line number, header, [(line number, text)]) without comments and blanks."""
    head, rows = None, []
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if head is None:
            head = (n, [c.strip() for c in s.split(",")])
        else:
            rows.append((n, s))
    if head is None:
        _fail(file, 1, "header", "empty file: needs a header (time_s, …) and rows")
    return head[0], head[1], rows


def _parse(file, cols, rows):
    """The rows as a float array; the first bad row is an error at its line."""
    try:
        arr = np.array([r.split(",") for _, r in rows], dtype=float)
        if arr.ndim == 2 and arr.shape[1] == len(cols):
            return arr
    except ValueError:
        pass
    for n, r in rows:
        parts = r.split(",")
        if len(parts) != len(cols):
            _fail(file, n, "row", f"{len(parts)} values for {len(cols)} columns")
        try:
            [float(p) for p in parts]
        except ValueError:
            _fail(file, n, "row", f"not numbers: {r!r}")
    _fail(file, rows[0][0] if rows else 1, "row", "unreadable rows")


def read_data(path, columns) -> Data:
    """The named columns of a data CSV (module docstring); SpecErrors at file:line."""
    file = str(path)
    try:
        text = Path(path).read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        _fail(file, 0, "<document>", f"cannot read: {exc}")
    hline, cols, rows = _rows(file, text)
    for c in ["time_s", *columns]:
        if c not in cols:
            _fail(file, hline, "header", f"missing column {c!r} (the header has: {', '.join(cols)})")
    if len(rows) < 4:
        _fail(file, hline, "<document>", f"{len(rows)} rows: too few to identify anything")
    arr = _parse(file, cols, rows)
    lines = np.array([n for n, _ in rows])
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        _fail(file, int(lines[i]), cols[j], "must be a finite number (NaN and infinity are not allowed)")
    mag = np.abs(arr)
    big = (mag > MAX_MAGNITUDE) | ((mag > 0) & (mag < 1 / MAX_MAGNITUDE))
    if big.any():
        i, j = np.argwhere(big)[0]
        _fail(file, int(lines[i]), cols[j], f"{arr[i, j]:g} is outside what a measurement "
              f"holds (|value| 0 or {1 / MAX_MAGNITUDE:g} … {MAX_MAGNITUDE:g}): rescale the column")
    t = arr[:, cols.index("time_s")]
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0)) + 1
        _fail(file, int(lines[i]), "time_s", f"must increase (got {t[i]:g} after {t[i - 1]:g})")
    step = float(np.median(dt))
    off = np.abs(dt - step) > 1e-6 * step
    if off.any():
        i = int(np.argmax(off)) + 1
        _fail(file, int(lines[i]), "time_s", f"must be uniformly spaced: a step of {dt[i - 1]:.9g} s "
                                             f"among steps of {step:.9g} s")
    return Data(file, {c: arr[:, cols.index(c)] for c in columns}, t, lines, step)


def read_description(path) -> dict:
    """An excitation description (`cvtsize excite`); SpecErrors at file:line."""
    file = str(path)
    try:
        text = Path(path).read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        _fail(file, 0, "<document>", f"cannot read: {exc}")
    try:
        desc = json.loads(text)
    except json.JSONDecodeError as exc:
        _fail(file, exc.lineno, "<document>", f"not JSON: {exc.msg}")
    if not isinstance(desc, dict) or desc.get("format") != multisine.FORMAT:
        _fail(file, 1, "format", f"not a cvtsize excitation description (format "
                                 f"{multisine.FORMAT!r} expected)")
    for key in ("sampling_rate_hz", "samples_per_period", "lines", "segments", "inputs"):
        if key not in desc:
            _fail(file, 1, key, "missing")
    return desc


def check_rate(data: Data, fs: float, where: str):
    if abs(data.step * fs - 1) > 1e-6:
        _fail(data.file, int(data.lines[1]), "time_s",
              f"a step of {data.step:.9g} s, but {where} says {fs:g} Hz "
              f"({1 / fs:.9g} s)")


def segments(data: Data, desc: dict | None, N: int, discard: int, use: int | None,
             desc_file: str = "") -> list[Segment]:
    """The segments to identify from: the description's (each of its promised periods in the
    data), or without one the whole record as one segment of whole periods."""
    n = len(data.time)
    if desc is None:
        P = n // N
        return [_segment(data, 0, 0, 0, P, N, discard, use, "--period")]
    out = []
    for s in desc["segments"]:
        start, P = int(s["start_sample"]), int(s["periods"])
        if start + P * N > n:
            have = max(0, n - start) / N
            _fail(data.file, int(data.lines[-1]), "<document>",
                  f"the data ends after {have:.3g} of the {P} periods of realization "
                  f"{s['realization'] + 1}, experiment {s['experiment'] + 1} that {desc_file} "
                  f"promises ({start + P * N} samples needed, {n} given)")
        out.append(_segment(data, s["realization"], s["experiment"], start, P, N, discard, use,
                            desc_file))
    return out


def _segment(data, m, e, start, P, N, discard, use, where) -> Segment:
    left = P - discard if use is None else min(use, P - discard)
    if left < 2:
        _fail(data.file, int(data.lines[min(start, len(data.lines) - 1)]), "<document>",
              f"{max(left, 0)} period(s) left after discarding {discard} of {P} ({where}): the "
              "Fast LPM needs at least two")
    first = start + discard * N
    return Segment(m, e, first, left, int(data.lines[first]))


def lines_from_input(U, P: int, threshold_db: float = -40.0) -> np.ndarray:
    """Excited lines of data from another generator: the harmonics k (of the period) where
    some input's period-averaged spectrum is within ``threshold_db`` of its largest line."""
    mags = np.abs(U[:, ::P][:, 1:])           # (inputs, harmonics 1 …)
    top = mags.max(axis=1, keepdims=True)
    hit = (mags >= top * 10 ** (threshold_db / 20)).any(axis=0)
    return np.nonzero(hit)[0] + 1


def period_samples(fs: float, period: float | None, f0: float | None) -> int:
    T = period if period is not None else 1 / f0
    n = T * fs
    if abs(n - round(n)) > 1e-6 * n:
        raise ValueError(f"a period of {T:g} s is {n:.6g} samples at {fs:g} Hz: not whole")
    return int(round(n))
