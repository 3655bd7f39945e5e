"""report/jsonout.py writes the JSON without the standard library's indented encoder (issue 22:
that encoder is Python's, ~1 µs per element).  The judge is that encoder: ``json.dumps(doc,
indent=2, ensure_ascii=False, allow_nan=False)`` with every array of numbers (a list of
numbers, booleans and nulls, or a OneLine) put on one line — what ``dumps`` did before, written
out below — on the documents of the bundled specs and on random documents (hypothesis)."""
from __future__ import annotations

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


@settings(max_examples=400, deadline=None)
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
