"""The valve FRF reader's one-pass route (spec/frf.py ``_fast``: numpy's C reader, the rules
checked on whole columns) against its line-by-line route (``_rows``, every row through
``_check_row``): where the fast route gives an array it is the line-by-line route's, bit for
bit; where the line-by-line route finds an error the fast route gives none (so the error, at
its line, comes from ``_rows``)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.spec import frf
from cvtsize.spec.errors import SpecErrors


def _slow(text, magnitude):
    try:
        return frf._rows("f.csv", text, magnitude)
    except SpecErrors as exc:
        return exc


def _same(fast, slow):
    assert not isinstance(slow, SpecErrors), slow.errors[:3]
    assert fast[:, :3].shape == slow.shape and fast[:, :3].tobytes() == slow.tobytes()


#: a stray value: out of range, not finite, or not a number to one of the two readers
_stray = st.one_of(st.floats(allow_infinity=True), st.sampled_from(
    ["", "nan", "inf", "1_0", "1e", "abc", "1 2", "0x10", "--1", "1.5e+", "1e999", "-0", "1e-400"]))
#: numbers as people and programs write them: repr, %g, %e, with spaces, a plus sign
_forms = st.sampled_from(["{!r}", "{:g}", "{:.3e}", " {!r} ", "+{!r}", "{:.17g}"])


@st.composite
def frf_texts(draw):
    """CSV texts near the format, valid more often than not: a header or none, comments,
    blank lines, 3/4/6 columns, increasing frequencies, magnitudes and phases in range — and
    now and then a row of another width, a repeated frequency or a stray value."""
    n = draw(st.sampled_from([0, 1, 2, 3, 5, 8, 8, 8]))
    magnitude = draw(st.sampled_from(["dB", "abs"]))
    level = st.floats(-150, 150) if magnitude == "dB" else st.floats(1e-6, 1e6)
    cols = draw(st.sampled_from([3, 3, 4, 6]))
    f = np.cumsum(draw(st.lists(st.floats(1e-3, 1e3), min_size=n, max_size=n)))
    lines = [draw(st.sampled_from(["frequency_hz,magnitude_db,phase_deg", "# a comment", ""]))]
    odd = draw(st.integers(0, 3)) == 0           # a file with something wrong in it, or not
    for i in range(n):
        vals = [float(f[i]), draw(level), draw(st.floats(-720, 720))] + \
            [draw(st.floats(0, 10)) for _ in range(cols - 3)]
        parts = [draw(_forms).format(v) for v in vals]
        if odd and draw(st.integers(0, 3)) == 0:
            kind = draw(st.integers(0, 2))
            if kind == 0:
                parts = parts[:draw(st.sampled_from([2, 5, 7]))] + ["1"] * 2
            elif kind == 1 and i:
                parts[0] = lines[-1].split(",")[0]                   # not increasing
            else:
                parts[draw(st.integers(0, cols - 1))] = str(draw(_stray))
        lines.append(",".join(parts))
        if not draw(st.integers(0, 10)):
            lines.append(draw(st.sampled_from(["", "  ", "# note", "\t"])))
    return "\n".join(lines) + draw(st.sampled_from(["", "\n", "\r\n", "\n\n"])), magnitude


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(case=frf_texts())
def test_the_fast_route_is_the_line_by_line_route(case):
    text, magnitude = case
    fast, slow = frf._fast(text, magnitude), _slow(text, magnitude)
    if isinstance(slow, SpecErrors):
        assert fast is None, slow.errors[:3]
    elif fast is not None:
        _same(fast, slow)


def _measured(points=4000):
    """A measured FRF as tests/conftest.write_valve_frf writes it (shortest round-trip numbers, a header)."""
    f = np.geomspace(1e-6, 2e4, points)
    s = 2j * np.pi * f
    h = 1e5 / (s / (2 * np.pi * 5) + 1) * np.exp(-s * 2e-3)
    rows = ["frequency_hz,magnitude_db,phase_deg"] + [
        f"{float(a)!r},{float(20 * np.log10(abs(b)))!r},{float(np.degrees(np.angle(b)))!r}"
        for a, b in zip(f, h)]
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize("magnitude", ["dB", "abs"])
def test_a_measured_file_takes_the_fast_route_and_reads_the_same(magnitude, tmp_path):
    text = _measured()
    if magnitude == "abs":     # absolute magnitudes: the dB column turned back
        head, *rows = text.splitlines()
        rows = [r.split(",") for r in rows]
        text = "\n".join([head] + [f"{r[0]},{10 ** (float(r[1]) / 20)!r},{r[2]}"
                                   for r in rows]) + "\n"
    fast = frf._fast(text, magnitude)
    assert fast is not None                       # the common file is read in one pass
    _same(fast, _slow(text, magnitude))
    (tmp_path / "v.csv").write_text(text)
    w, g = frf.read_frf(tmp_path / "v.csv", magnitude)
    assert w[0] == pytest.approx(2 * np.pi * 1e-6) and len(g) == 4000


@pytest.mark.parametrize("rows, bad, where, magnitude", [
    ("1.0,-1.0,0.0\n2.0,-2.0,5.0", "2.0,-3.0,10.0", "frequency", "dB"),   # not increasing
    ("1.0,-1.0,0.0\n2.0,-2.0,5.0", "1e30,-3.0,10.0", "frequency", "dB"),  # beyond any valve
    ("1.0,-1.0,0.0\n2.0,-2.0,5.0", "3.0,1e30,10.0", "magnitude", "dB"),   # none that large
    ("1.0,-1.0,0.0\n2.0,-2.0,5.0", "3.0,-3.0,1e7", "phase", "dB"),
    ("1.0,-1.0,0.0\n2.0,-2.0,5.0", "3.0,-3.0", "row", "dB"),
    ("1.0,1.0,0.0,0.1\n2.0,2.0,5.0,0.1", "3.0,3.0,10.0,-1", "sigma", "abs"),
    ("1.0,1.0,0.0\n2.0,2.0,5.0", "3.0,0.0,10.0", "magnitude", "abs"),     # |G| > 0
    ("1.0,1.0,0.0\n2.0,2.0,5.0", "3.0,1e30,10.0", "magnitude", "abs"),
])
def test_an_error_is_the_line_by_line_routes_at_its_line(rows, bad, where, magnitude, tmp_path):
    text = "frequency_hz,magnitude_db,phase_deg\n" + rows + "\n" + bad + "\n"
    assert frf._fast(text, magnitude) is None
    (tmp_path / "v.csv").write_text(text)
    with pytest.raises(SpecErrors) as exc:
        frf.read_frf(tmp_path / "v.csv", magnitude)
    e = exc.value.errors[0]
    assert (e.line, e.path) == (4, where)
