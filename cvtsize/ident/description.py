"""The excitation description `cvtsize excite` writes and `cvtsize identify` reads back,
checked field by field: every problem is an error at the file's line (exit 2), never an
IndexError or KeyError later.

Functions
---------
read_description(path)   → dict (checked; see problems())
problems(desc)           → [(path tuple, message)] for every way the description is unusable
line_of(text, path)      → the line of the JSON value at ``path`` (keys and indices)
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from ..spec.errors import SpecError, SpecErrors
from . import multisine

_DEC = json.JSONDecoder()
_WS = re.compile(r"[ \t\n\r]*")
SEGMENT_KEYS = ("realization", "experiment", "start_sample", "periods")
MAX_SAMPLES_PER_PERIOD = 10 ** 9   # beyond any measured period (and numpy's int range)


def _ws(s, i):
    return _WS.match(s, i).end()


def _member(s, i, key):
    """Offset of ``key``'s value in the object at s[i] == '{', or None."""
    i = _ws(s, i + 1)
    while s[i] != "}":
        k, i = _DEC.raw_decode(s, i)
        i = _ws(s, _ws(s, i) + 1)                 # past ':'
        if k == key:
            return i
        _, i = _DEC.raw_decode(s, i)
        i = _ws(s, i)
        if s[i] == ",":
            i = _ws(s, i + 1)
    return None


def _element(s, i, n):
    """Offset of element ``n`` of the array at s[i] == '[', or None."""
    i, j = _ws(s, i + 1), 0
    while s[i] != "]":
        if j == n:
            return i
        _, i = _DEC.raw_decode(s, i)
        i = _ws(s, i)
        if s[i] == ",":
            i = _ws(s, i + 1)
        j += 1
    return None


def line_of(text: str, path) -> int:
    """The line of the value at ``path`` in the JSON ``text`` (the deepest part found)."""
    i = _ws(text, 0)
    for step in path:
        if i >= len(text):
            break
        c = text[i]
        nxt = (_member(text, i, step) if c == "{" and isinstance(step, str) else
               _element(text, i, step) if c == "[" and isinstance(step, int) else None)
        if nxt is None:
            break
        i = nxt
    return text.count("\n", 0, i) + 1


def dotted(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _whole(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _rate_and_period(desc):
    fs, N = desc.get("sampling_rate_hz"), desc.get("samples_per_period")
    if (not isinstance(fs, (int, float)) or isinstance(fs, bool) or not math.isfinite(fs)
            or fs <= 0):
        return [(("sampling_rate_hz",), f"must be a rate > 0 Hz (got {fs!r})")]
    if not _whole(N) or not 4 <= N <= MAX_SAMPLES_PER_PERIOD:
        return [(("samples_per_period",), f"must be a whole number of samples, 4 … "
                                          f"{MAX_SAMPLES_PER_PERIOD:.0e} (got {N!r})")]
    return []


def _lines(desc, key, required=True):
    """The problems of a list of line numbers: whole, increasing, 1 … N/2 − 1."""
    fs, N = desc["sampling_rate_hz"], desc["samples_per_period"]
    ks = desc.get(key, None if required else [])
    if not isinstance(ks, list) or (required and not ks):
        return [((key,), "must be a list of one or more excited line numbers")]
    if not ks:
        return []
    whole = np.array([_whole(k) for k in ks])
    if not whole.all():
        j = int(np.argmin(whole))
        return [((key, j), f"{ks[j]!r}: a line number is a whole number ≥ 1 (f = k·fs/N)")]
    lo, hi = min(ks), max(ks)                    # Python ints: no overflow before the range
    if lo < 1 or 2 * hi >= N:
        j = next(j for j, k in enumerate(ks) if k < 1 or 2 * k >= N)
        k = ks[j]
        return [((key, j), f"{k}: a line number is a whole number ≥ 1 (f = k·fs/N)" if k < 1 else
                 f"line {k} ({k * fs / N:g} Hz) is not below the Nyquist frequency {fs / 2:g} Hz: "
                 f"with {N} samples per period the lines are 1 … {(N - 1) // 2}")]
    rising = np.diff(np.array(ks, dtype=np.int64)) > 0
    if not rising.all():
        j = int(np.argmin(rising)) + 1
        return [((key, j), f"line {ks[j]} after {ks[j - 1]}: the lines must increase")]
    return []


def _segments(desc):
    segs = desc.get("segments")
    if not isinstance(segs, list) or not segs:
        return [(("segments",), "must be a list of one or more segments")]
    N, seen, end = desc["samples_per_period"], {}, 0
    for j, s in enumerate(segs):
        if not isinstance(s, dict):
            return [(("segments", j), "must be an object {realization, experiment, "
                                      "start_sample, periods}")]
        for key in SEGMENT_KEYS:
            if key not in s:
                return [(("segments", j), f"missing {key!r} (a segment has "
                                          f"{', '.join(SEGMENT_KEYS)})")]
            least = 1 if key == "periods" else 0
            if not _whole(s[key]) or s[key] < least:
                return [(("segments", j, key), f"must be a whole number ≥ {least} "
                                               f"(got {s[key]!r})")]
        me = (s["realization"], s["experiment"])
        if me in seen:
            return [(("segments", j), f"realization {me[0]}, experiment {me[1]} again (also "
                                      f"segment {seen[me]})")]
        if s["start_sample"] < end:
            return [(("segments", j, "start_sample"), f"{s['start_sample']}: overlaps the "
                                                      f"segment before (it ends at {end})")]
        seen[me], end = j, s["start_sample"] + s["periods"] * N
    return _experiments(seen)


def _experiments(seen):
    """Every realization with the same experiments (the input matrix's columns)."""
    by_m: dict = {}
    for m, e in seen:
        by_m.setdefault(m, set()).add(e)
    first = min(by_m)
    for m in sorted(by_m):
        if by_m[m] != by_m[first]:
            j = min(seen[(m, e)] for e in by_m[m])
            return [(("segments", j), f"realization {m} has experiments {sorted(by_m[m])}, "
                                      f"realization {first} {sorted(by_m[first])}: each "
                                      "realization needs the same experiments")]
    return []


def _inputs(desc):
    ins = desc.get("inputs")
    if not isinstance(ins, list) or not ins:
        return [(("inputs",), "must be a list of one or more inputs {name, …}")]
    for j, x in enumerate(ins):
        if not isinstance(x, dict) or not isinstance(x.get("name"), str):
            return [(("inputs", j), "must be an object with a 'name'")]
    return []


def problems(desc) -> list:
    """[(path, message)]: the first problem of each part of the description."""
    for key in ("sampling_rate_hz", "samples_per_period", "lines", "segments", "inputs"):
        if key not in desc:
            return [((key,), "missing")]
    out = _rate_and_period(desc)
    if out:
        return out
    out = _lines(desc, "lines") + _lines(desc, "detection_lines", required=False)
    if not out and set(desc.get("detection_lines", [])) & set(desc["lines"]):
        both = sorted(set(desc["detection_lines"]) & set(desc["lines"]))
        out = [(("detection_lines",), f"line {both[0]} is both excited and a detection line")]
    return out + _segments(desc) + _inputs(desc)


def read_description(path) -> dict:
    """An excitation description (`cvtsize excite`); SpecErrors at file:line."""
    file = str(path)
    try:
        text = Path(path).read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecErrors([SpecError(file, 0, "<document>", f"cannot read: {exc}")]) from None
    try:
        desc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SpecErrors([SpecError(file, exc.lineno, "<document>",
                                    f"not JSON: {exc.msg}")]) from None
    if not isinstance(desc, dict) or desc.get("format") != multisine.FORMAT:
        raise SpecErrors([SpecError(file, 1, "format", f"not a cvtsize excitation description "
                                                       f"(format {multisine.FORMAT!r} expected)")])
    bad = problems(desc)
    if bad:
        raise SpecErrors([SpecError(file, line_of(text, p), dotted(p), m) for p, m in bad])
    return desc
