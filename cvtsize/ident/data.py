"""Measured data and excitation descriptions for `cvtsize identify`, read with file:line
errors (exit 2), never a traceback.

Functions
---------
read_data(path, columns)        → Data: time [s] and the named columns, checked
segments(data, desc, ...)       → [Segment]: the periods of each realization and experiment
discarded(data, segs, N, …)     → Discarded: the samples no segment uses, in words
check_period(data, segs, N, …)  the inputs repeat with the period (energy off its harmonics)

Data CSV: a header line naming the columns (``time_s`` and any others, each once), then one
row per sample, comma-separated; ``#`` starts a comment line. Time strictly increasing and
uniform; every value a finite number, 0 or of magnitude 1e-100 … 1e100 (beyond, the
spectra's squares overflow or vanish). Read by numpy's C reader in one pass when the body
has no comments or blank lines (else the kept rows in one pass); only when that fails are
the rows checked one by one, for the first bad row's line.
"""
from __future__ import annotations

import io
from dataclasses import field
from pathlib import Path

import numpy as np

from ..records import dataclass
from ..results import quantity
from ..spec.csvnum import loadtxt
from ..spec.errors import SpecError, SpecErrors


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
    origin: int = 0            # the segment's first sample before --discard
    total: int = 0             # periods the segment has (before --discard and --periods)


MAX_MAGNITUDE = 1e100    # |sample| beyond (or nonzero below its inverse): spectra would overflow
PERIOD_FIT_LIMIT = 0.10  # largest share of an input's energy between the period's harmonics


class OptionError(ValueError):
    """A command-line option that does not fit the data: ``option`` and the message."""

    def __init__(self, option: str, message: str):
        self.option = option
        super().__init__(message)


def _fail(file, line, path, msg):
    raise SpecErrors([SpecError(file, line, path, msg)])


def _header(file, raw: bytes):
    """(header line number, column names, byte offset after it): the first line that is
    neither blank nor a comment."""
    pos, n = 0, 0
    while pos < len(raw):
        nl = raw.find(b"\n", pos)
        nl = len(raw) if nl < 0 else nl
        n += 1
        try:
            s = raw[pos:nl].decode("utf-8").strip()
        except UnicodeDecodeError as exc:
            _fail(file, 0, "<document>", f"cannot read: {exc}")
        if s and not s.startswith("#"):
            cols = [c.strip() for c in s.split(",")]
            _check_names(file, n, cols)
            return n, cols, nl + 1
        pos = nl + 1
    _fail(file, 1, "header", "empty file: needs a header (time_s, …) and rows")


def _check_names(file, n, cols):
    """Every column named, and each name once (a second `u` would be read for the first)."""
    for j, c in enumerate(cols):
        if not c:
            _fail(file, n, "header", f"column {j + 1} has no name")
        if c in cols[:j]:
            _fail(file, n, "header", f"column {c!r} appears twice (columns {cols.index(c) + 1} "
                                     f"and {j + 1}): name each column once")


def _fast(raw: bytes, at: int, hline: int):
    """The rows after the header (at byte ``at``, line ``hline``) in one C pass when there
    are no comments or blank lines among them: (array, lines), else None."""
    end = len(raw)
    while end > at and raw[end - 1] in b" \t\r\n":      # trailing blank lines are fine
        end -= 1
    if end == at or any(raw.find(m, at, end) >= 0 for m in (b"#", b"\n\n", b"\n\r\n")):
        return None
    arr = loadtxt(io.BytesIO(raw), skip=hline)          # BytesIO shares raw: no copy
    if arr is None:
        return None
    return arr, hline + 1 + np.arange(arr.shape[0])


def _rows(body, first):
    """[(line number, text)] of the body's rows (comments and blank lines left out)."""
    out = []
    for n, line in enumerate(body.splitlines(), first):
        s = line.strip()
        if s and not s.startswith("#"):
            out.append((n, s))
    return out


def _number(p):
    """A plain decimal number as numpy's reader takes it (Python's float also takes '1_0')."""
    p = p.strip()
    if not p or not p.isascii() or "_" in p:
        return False
    try:
        float(p)
    except ValueError:
        return False
    return True


def _parse(file, cols, rows):
    """The rows as a float array (the C reader on the rows kept); if it fails, the first bad
    row is an error at its line."""
    arr = loadtxt([r for _, r in rows]) if rows else None
    if arr is not None and arr.shape[1] == len(cols):
        return arr
    for n, r in rows:
        parts = r.split(",")
        if len(parts) != len(cols):
            _fail(file, n, "row", f"{len(parts)} values for {len(cols)} columns")
        if not all(_number(p) for p in parts):
            _fail(file, n, "row", f"not numbers: {r!r}")
    _fail(file, rows[0][0] if rows else 1, "row", "unreadable rows")


def _table(file, raw, columns):
    """(header line, columns, values (rows, columns), the line number of every row)."""
    hline, cols, at = _header(file, raw)
    for c in ["time_s", *columns]:
        if c not in cols:
            _fail(file, hline, "header", f"missing column {c!r} (the header has: {', '.join(cols)})")
    fast = _fast(raw, at, hline)
    if fast is not None and fast[0].shape[1] == len(cols):
        return hline, cols, fast[0], fast[1]
    try:
        text = raw[at:].decode("utf-8")
    except UnicodeDecodeError as exc:
        _fail(file, 0, "<document>", f"cannot read: {exc}")
    rows = _rows(text, hline + 1)
    if len(rows) < 4:
        _fail(file, hline, "<document>", f"{len(rows)} rows: too few to identify anything")
    return hline, cols, _parse(file, cols, rows), np.array([n for n, _ in rows])


def read_data(path, columns) -> Data:
    """The named columns of a data CSV (module docstring); SpecErrors at file:line."""
    file = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        _fail(file, 0, "<document>", f"cannot read: {exc}")
    hline, cols, arr, lines = _table(file, raw, columns)
    if len(lines) < 4:
        _fail(file, hline, "<document>", f"{len(lines)} rows: too few to identify anything")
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


def check_rate(data: Data, fs: float, where: str):
    if abs(data.step * fs - 1) > 1e-6:
        _fail(data.file, int(data.lines[1]), "time_s",
              f"a step of {data.step:.9g} s, but {where} says {fs:g} Hz "
              f"({1 / fs:.9g} s)")


@dataclass
class Discarded:
    """What of the record no estimate uses, and why."""
    samples: int                # samples of the record in no period used
    time: float = quantity("s", "the duration of those samples")
    periods_at_start: int = 0   # per segment (--discard)
    periods_unused: int = 0     # per segment, after --periods
    notes: list = field(default_factory=list)   # the parts, in words


def segments(data: Data, desc: dict | None, N: int, discard: int, use: int | None,
             desc_file: str = "") -> list[Segment]:
    """The segments to identify from: the description's (each of its promised periods in the
    data), or without one the whole record as one segment of whole periods."""
    n = len(data.time)
    if desc is None:
        P = n // N
        return [_segment(data, (0, 0, 0, P), N, discard, use, "--period")]
    out = []
    for s in desc["segments"]:
        start, P = int(s["start_sample"]), int(s["periods"])
        if start + P * N > n:
            have = max(0, n - start) / N
            _fail(data.file, int(data.lines[-1]), "<document>",
                  f"the data ends after {have:.3g} of the {P} periods of realization "
                  f"{s['realization'] + 1}, experiment {s['experiment'] + 1} that {desc_file} "
                  f"promises ({start + P * N} samples needed, {n} given)")
        out.append(_segment(data, (s["realization"], s["experiment"], start, P), N, discard,
                            use, desc_file))
    return out


def _segment(data, where, N, discard, use, source) -> Segment:
    m, e, start, P = where
    left = P - discard if use is None else min(use, P - discard)
    if left < 2:
        _fail(data.file, int(data.lines[min(start, len(data.lines) - 1)]), "<document>",
              f"{max(left, 0)} period(s) left after discarding {discard} of {P} ({source}): the "
              "Fast LPM needs at least two")
    first = start + discard * N
    return Segment(m, e, first, left, int(data.lines[first]), start, P)


def discarded(data: Data, segs, N: int, described: bool) -> Discarded:
    """The samples no segment uses (module docstring of identify: always reported)."""
    n, dt = len(data.time), data.step
    used = sum(s.periods * N for s in segs)
    d = max(s.start - s.origin for s in segs) // N if segs else 0
    unused = max(s.total - d - s.periods for s in segs)
    notes = []
    if d:
        notes.append(f"the first {d} period(s) of each segment (--discard {d}): {d * N * len(segs)} "
                     "samples")
    if unused:
        notes.append(f"the last {unused} period(s) of each segment (--periods): "
                     f"{sum((s.total - d - s.periods) * N for s in segs)} samples")
    rest = n - sum(s.total * N for s in segs)
    if rest and not described:
        notes.append(f"the last {rest} samples ({rest / N:.3g} of a period, {rest * dt:.6g} s) "
                     f"after the last whole period of {N} samples")
    elif rest:
        notes.append(f"{rest} samples ({rest * dt:.6g} s) outside the description's segments")
    return Discarded(n - used, (n - used) * dt, d, unused, notes)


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
    option = "--period" if period is not None else "--f0"
    if not n >= 4:
        raise OptionError(option, f"a period of {T:g} s is {n:.6g} samples at {fs:g} Hz: "
                                  "needs at least 4")
    if abs(n - round(n)) > 1e-6 * n:
        raise OptionError(option, f"a period of {T:g} s is {n:.6g} samples at {fs:g} Hz: "
                                  "not whole")
    return int(round(n))


def off_harmonic(u, N: int, P: int) -> float:
    """The share of the AC energy of u (P N samples) at DFT bins that are not harmonics of the
    period N: 0 for a signal that repeats every N samples, ~(P − 1)/P for noise."""
    e = np.abs(np.fft.rfft(u - np.mean(u))) ** 2
    total = float(e.sum())
    return float(e[np.arange(e.size) % P != 0].sum()) / total if total > 0 else 0.0


def check_period(data: Data, segs, N: int, inputs, option: str | None):
    """Every input repeats with the period of N samples in every segment, or an error: an
    OptionError for ``option`` (--period/--f0), else a data error at the segment's line."""
    for s in segs:
        for c in inputs:
            u = data.columns[c][s.start:s.start + s.periods * N]
            share = off_harmonic(u, N, s.periods)
            if share <= PERIOD_FIT_LIMIT:
                continue
            msg = (f"{100 * share:.0f} % of the energy of input {c!r} lies between the harmonics "
                   f"of a period of {N} samples ({N * data.step:.6g} s; at most "
                   f"{100 * PERIOD_FIT_LIMIT:g} % for a periodic input): the input does not "
                   "repeat with it")
            if option is not None:
                raise OptionError(option, msg + "; give the period the excitation was "
                                                "generated with")
            _fail(data.file, s.first_line, c, msg + " (is this the data the description was "
                                                    "written for?)")
