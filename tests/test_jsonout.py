"""report/jsonout.py writes the JSON without the standard library's indented encoder (issue 22:
that encoder is Python's, ~1 µs per element).  The judge is that encoder: ``json.dumps(doc,
indent=2, ensure_ascii=False, allow_nan=False)`` with every array of numbers (a list of
numbers, booleans and nulls, or a OneLine) put on one line — what ``dumps`` did before, written
out below — on the documents of the bundled specs and on random documents (hypothesis)."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT, SPEC

from cvtsize.report import jsonout
from cvtsize.report.jsonout import OneLine, dumps

_SCALARS = (float, int, bool, type(None))


def _stdlib(doc) -> str:
    """The standard library's indented JSON with the arrays of numbers on one line (each
    array replaced by a marker string, the encoder run, the markers replaced by the arrays)."""
    arrays = []

    def hold(o):
        if isinstance(o, dict):
            return {k: hold(v) for k, v in o.items()}
        if isinstance(o, list):
            if o and all(type(x) in _SCALARS for x in o):
                arrays.append(json.dumps(o, allow_nan=False))
                return f"\ue000{len(arrays) - 1}\ue000"
            return [hold(v) for v in o]
        if isinstance(o, OneLine):
            arrays.append(o.text())
            return f"\ue000{len(arrays) - 1}\ue000"
        return o

    text = json.dumps(hold(doc), indent=2, ensure_ascii=False, allow_nan=False)
    parts = text.split('"\ue000')
    out = [parts[0]]
    for part in parts[1:]:
        n, rest = part.split('\ue000"', 1)
        out.append(arrays[int(n)] + rest)
    return "".join(out) + "\n"


def test_the_bundled_specs_documents_are_written_as_the_standard_library_writes_them():
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    for spec in (SPEC, ROOT / "specs" / "cs-pto-thesis-gains.yaml",
                 ROOT / "specs" / "scvt-truck.yaml"):
        doc = jsonout.document(run(load_spec(spec)))
        assert dumps(doc) == _stdlib(doc), spec.name


_TEXT = st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\ue000"),
                max_size=8)
_LEAF = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20),
                  st.floats(allow_nan=False, allow_infinity=False), _TEXT,
                  st.floats(-1e9, 1e9).map(np.float64))
_KEY = st.one_of(_TEXT, _TEXT, st.integers(-5, 5), st.floats(-2, 2), st.booleans(), st.none())
_ARRAY = st.one_of(st.lists(st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                                      st.integers(-9, 9), st.booleans(), st.none()),
                            min_size=1, max_size=5),
                   st.lists(st.floats(), max_size=5).map(OneLine))
_DOC = st.recursive(st.one_of(_LEAF, _ARRAY),
                    lambda inner: st.one_of(st.lists(inner, max_size=4),
                                            st.lists(inner, max_size=3).map(tuple),
                                            st.dictionaries(_KEY, inner, max_size=4)),
                    max_leaves=25)


@settings(max_examples=200, deadline=None)
@given(doc=st.dictionaries(_TEXT, _DOC, max_size=5))
def test_a_random_document_is_written_as_the_standard_library_writes_it(doc):
    """Nested dicts (keys of every kind JSON accepts), lists, tuples (written as lists, and
    never on one line), strings of any character, numbers (numpy's too), booleans, nulls,
    empty containers, one-line arrays (inside a tuple the standard library refuses one)."""
    try:
        expected = _stdlib(doc)
    except TypeError:
        with pytest.raises(TypeError):
            dumps(doc)
        return
    assert dumps(doc) == expected


def test_what_json_cannot_hold_is_refused_as_the_standard_library_refuses_it():
    for bad in ({"x": math.nan}, {"x": [1, {"y": math.inf}]}, {"x": ["a", -math.inf]},
                {"x": {"y": object()}}, {(1, 2): 1}):
        with pytest.raises((ValueError, TypeError)) as mine:
            dumps(bad)
        with pytest.raises((ValueError, TypeError)) as theirs:
            _stdlib(bad)
        assert mine.type is theirs.type, bad


def test_a_scalar_is_written_in_its_display_unit_by_the_published_factors():
    """A result's scalar leaves SI for its display unit by the units' definitions (rpm =
    2π/60 rad/s, bar = 1e5 Pa, kN = 1e3 N, mm = 1e-3 m, L/min = 1e-3/60 m³/s, kW = 1e3 W,
    deg = π/180 rad), rounded to 10 significant digits, whichever route the value takes
    (a float, a numpy float, an int)."""
    import math

    published = {"rpm": 2 * math.pi / 60, "bar": 1e5, "kN": 1e3, "mm": 1e-3,
                 "L/min": 1e-3 / 60, "kW": 1e3, "deg": math.pi / 180}
    for unit, factor in published.items():
        for si in (1.0, -3.7, 1234.5678, 1e-7):
            want = float("%.10g" % (si / factor))
            for v in (si, np.float64(si)):
                assert jsonout._value(v, unit, []) == want, (unit, si)
        assert jsonout._value(3, unit, []) == float("%.10g" % (3 / factor)), unit


def _printed(v) -> list:
    """``float("%.10g" % x)`` of each element: the 10 significant digits as text, read back."""
    return [float("%.10g" % x) for x in np.asarray(v, dtype=float).tolist()]


_NEAR = st.builds(lambda e, d, s: float(np.nextafter(10.0 ** e, s * np.inf, dtype=float)
                                        if d else 10.0 ** e) * s,
                  st.integers(-40, 40), st.booleans(), st.sampled_from([-1.0, 1.0]))
_TIES = st.integers(-2**40, 2**40).map(lambda i: i / 2.0 ** np.random.default_rng(abs(i))
                                       .integers(0, 12))
_DECIMAL = st.builds(lambda x, k: round(x, k), st.floats(-1e12, 1e12), st.integers(0, 12))


@settings(max_examples=300, deadline=None)
@given(v=st.lists(st.one_of(st.floats(), st.floats(-1e6, 1e6), _NEAR, _TIES, _DECIMAL),
                  min_size=1, max_size=40))
def test_ten_digit_rounding_at_once_is_printing_and_reading_back(v):
    """jsonout._round10 (scale by an exact power of ten, round, scale back: two correctly
    rounded operations) gives, bit for bit, what formatting each number to 10 significant
    digits and reading it back gives: on any double (subnormal, huge, NaN, ±inf, ±0), on
    powers of ten and their neighbours (where ⌊log₁₀⌋ is off by one), on exact halves (ties
    at the tenth digit) and on short decimals."""
    mine = jsonout._round10(np.array(v, dtype=float)).tolist()
    theirs = _printed(v)
    same = [a == b or (math.isnan(a) and math.isnan(b)) for a, b in zip(mine, theirs)]
    assert all(same), [(x, a, b) for x, a, b, s in zip(v, mine, theirs, same) if not s][:3]
    assert [math.copysign(1, a) for a in mine] == [math.copysign(1, b) for b in theirs]


def test_a_result_s_arrays_are_the_numbers_of_the_number_function():
    """serialize: every element of an array is ``number(x)`` of it, null where undefined,
    in arrays of every length and of two dimensions."""
    @dataclasses.dataclass
    class R:
        a: np.ndarray
        b: np.ndarray = dataclasses.field(metadata={"unit": "rpm"})
        c: list = dataclasses.field(default_factory=list)

    from cvtsize.units import to_unit

    rng = np.random.default_rng(3)
    x = rng.normal(size=57) * 10.0 ** rng.integers(-15, 30, size=57)
    x[[3, 9]] = [math.nan, math.inf]
    y = rng.normal(size=(3, 4))
    out = jsonout.serialize(R(x, y, [R(np.array([]), np.array([1.5]))]))
    assert out["a"] == [None if not math.isfinite(n) else jsonout.number(n) for n in x]
    assert out["b_rpm"] == [[jsonout.number(to_unit(n, "rpm")) for n in r] for r in y]
    assert out["c"] == [{"a": [], "b_rpm": [jsonout.number(to_unit(1.5, "rpm"))],
                         "c": []}]
