"""The spec's two validation engines against each other (cvtsize/section/): the fast one that
a good spec's check runs, and the pydantic twin that decides everything the fast one leaves
open (and words every error).

The fast engine may leave a value to the twin, never accept one the twin refuses, and what
it accepts must be what the twin makes of it: the same values bit for bit, the same sections,
the same keys given (model_fields_set, which the report's defaults table reads).  Random
specs: each bundled spec and starter, with random values put at random places (a value of
any YAML type, a quantity string, a key dropped, an unknown key, a value moved from
elsewhere)."""
from __future__ import annotations

import copy
import datetime
import math
import pickle

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError

import fuzz
from cvtsize.section import Invalid, Section
from cvtsize.section.twin import twin
from cvtsize.spec import model
from cvtsize.spec.loader import load_yaml

#: each bundled spec and starter as the fuzz profile holds them (tests/fuzz.py BASES: the
#: reference with and without a short cycle, the starters as `cvtsize init` writes them)
DATA = {name: load_yaml(f"{name}.yaml", text.encode())[0]
        for name, text in fuzz.BASES.items()}


def _tree(v):
    """A value as plain data with each section's class and keys given (pydantic or ours)."""
    if isinstance(v, (Section, BaseModel)):
        fields = type(v).model_fields
        return (type(v).__name__, frozenset(v.model_fields_set),
                tuple((k, _tree(getattr(v, k))) for k in fields))
    if isinstance(v, list):
        return ("list", tuple(_tree(x) for x in v))
    if isinstance(v, float):
        return ("float", v.hex() if math.isfinite(v) else repr(v))
    return (type(v).__name__, v)


def _both(data):
    """(the fast engine's result or None, the twin's result or None) for ``data``."""
    cls = model.current().layouts[model.layout_of(data)]
    try:
        fast = cls.fast_validate(data)
    except Invalid:
        fast = None
    try:
        slow = twin(cls).model_validate(data)
    except ValidationError:
        slow = None
    return fast, slow


WORDS = ["auto", "rated", "3000 rpm", "40 bar", "5 %", "1e-3", "-2", "", "abc", "piecewise",
         "table", "P", "PI", "dB", "abs", "chain", "pushbelt", "pto", "scvt", "generator",
         "2024-01-01", "0x10", " 12 ", "1_000", "inf", "nan", "-inf", "12 kg", "true", "yes",
         "11 deg", "120 N*m", "0.5", "1,5", "2", "2.0", "hold", "filtered", "whtc", "1e400"]
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.integers(),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(WORDS), st.text(max_size=6),
    st.dates(), st.datetimes(min_value=datetime.datetime(1990, 1, 1)))
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=4),
                   st.dictionaries(st.sampled_from(["a", "name", "value", "max", "below", "kind"]),
                                   SCALARS, max_size=3))


@st.composite
def mutated(draw):
    base = copy.deepcopy(DATA[draw(st.sampled_from(sorted(DATA)))])
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, _ in fuzz.walk(base)]
        path = draw(st.sampled_from(paths))
        parent, key = fuzz.at(base, path[:-1]), path[-1]
        action = draw(st.sampled_from(["value", "value", "scale", "scale", "drop", "unknown",
                                       "move", "shorten", "nonfinite"]))
        old = parent[key]
        if action == "shorten" and (lists := [p for p, v in fuzz.walk(base)
                                              if isinstance(v, list)]):
            where = draw(st.sampled_from(lists))    # any list: at, below its min_length?
            shorter = fuzz.at(base, where)[:draw(st.integers(0, 1))]
            fuzz.at(base, where[:-1])[where[-1]] = shorter
        elif action == "nonfinite":
            parent[key] = draw(st.sampled_from([math.nan, math.inf, -math.inf, "nan rpm", "inf"]))
        elif action == "scale" and isinstance(old, (int, float)) and not isinstance(old, bool):
            parent[key] = draw(st.sampled_from([int(old) if math.isfinite(old) else old, -old,
                                                old * 0.5, old * 3, 0, 0.0, float(old)]))
        elif action == "scale" and isinstance(old, str) and old[:1].isdigit():
            number, _, unit = old.partition(" ")   # '1200 rpm/s' → '-1200 rpm/s', '0 rpm/s' …
            parent[key] = draw(st.sampled_from([f"-{old}", f"0 {unit}", f"{number}e3 {unit}",
                                                f"{number} {unit}".strip(), number]))
        elif action == "value":
            parent[key] = draw(VALUES)
        elif action == "drop" and isinstance(parent, dict):
            del parent[key]
        elif action == "unknown" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["nmae", "extra", "Name", "1", "max_acceleratio"]))] = 1
        elif action == "move":
            parent[key] = copy.deepcopy(fuzz.at(base, draw(st.sampled_from([()] + paths))))
    return base


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_the_fast_engine_accepts_only_what_the_twin_accepts_and_gives_its_values(data):
    layout = model.layout_of(data)
    assume(isinstance(layout, str) and layout in model.current().layouts)  # validate_data's own
    fast, slow = _both(data)
    if fast is not None:
        assert slow is not None, "the fast engine accepted what pydantic refuses"
        assert _tree(fast) == _tree(slow)


@pytest.mark.parametrize("name", sorted(DATA))
def test_every_bundled_spec_takes_the_fast_path_to_the_twin_s_values(name):
    """A good spec's check never needs pydantic: each bundled spec and starter is accepted by
    the fast engine, with the values, sections and given keys the twin makes of it."""
    fast, slow = _both(DATA[name])
    assert fast is not None and slow is not None
    assert _tree(fast) == _tree(slow)


def test_a_value_the_fast_engine_leaves_open_is_decided_by_the_twin():
    """An int field given as 2.0 and a list given as a tuple are valid for pydantic; the fast
    engine does not take them, the section's model_validate gives the twin's result."""
    cls = model.current().ControlSpec
    data = {"valve": ({"name": "v", "gain": 1.0},), "frequency_points": 40.0}
    with pytest.raises(Invalid):
        cls.fast_validate(data)
    got = cls.model_validate(data)
    assert type(got) is cls and got.frequency_points == 40 and type(got.frequency_points) is int
    assert type(got.valve[0]).__name__ == "ValveSpec" and isinstance(got.valve[0], Section)
    assert got.model_fields_set == {"valve", "frequency_points"}
    with pytest.raises(ValidationError):
        cls.model_validate({"valve": [], "frequency_points": 40})


def test_a_section_is_frozen_hashable_picklable_and_copies_as_pydantic_s():
    ns = model.current()
    spec = ns.PtoSpec.model_validate(DATA[sorted(DATA)[0]])
    with pytest.raises(TypeError):
        spec.engine.name = "x"
    speeds = spec.engine.speeds
    same = type(speeds).model_validate({k: f"{v} rad/s" for k, v in speeds})   # read again, SI
    assert same == speeds and same is not speeds and hash(same) == hash(speeds)
    assert pickle.loads(pickle.dumps(spec.engine)) == spec.engine   # (a layout's class is local)
    assert copy.deepcopy(spec) == spec
    moved = speeds.model_copy(update={"idle": 1.0})
    assert moved.idle == 1.0 and "idle" in moved.model_fields_set and speeds.idle != 1.0
    assert spec.model_dump()["engine"]["speeds"] == dict(speeds)


def test_the_twin_has_the_section_s_fields_defaults_and_descriptions():
    """One declaration, two engines: the twin of every section of both layouts has the same
    fields in the same order, the same defaults and the same descriptions."""
    seen, todo = set(), list(model.current().layouts.values())
    while todo:
        cls = todo.pop()
        if cls in seen:
            continue
        seen.add(cls)
        ours, theirs = cls.model_fields, twin(cls).model_fields
        assert list(ours) == list(theirs), cls
        for name, info in ours.items():
            other = theirs[name]
            assert info.is_required() == other.is_required(), (cls, name)
            assert info.description == other.description, (cls, name)
            if not info.is_required():
                assert _tree(info.default) == _tree(other.default), (cls, name)
        import typing

        for info in ours.values():
            stack = [info.raw]
            while stack:
                a = stack.pop()
                if isinstance(a, type) and issubclass(a, Section):
                    todo.append(a)
                stack += list(typing.get_args(a))
    assert len(seen) > 40


def test_what_the_review_found_is_left_to_the_twin_or_matches_it():
    """helper-29's cases: a lone surrogate in a str with a length (PyYAML's Python loader
    reads one from "\\ud800"; pydantic refuses it), a section instance given inside data, a
    constraint written inside Annotated next to a quantity — and what a generated section
    class must do as pydantic's did (pickle through its module) or hold (its own defaults)."""
    from typing import Annotated

    from cvtsize.fields import Q
    from cvtsize.section import Field, create_model
    from cvtsize.spec.sections import EngineSpec, EngineSpeeds, LoadCase

    with pytest.raises(Invalid):
        LoadCase.fast_validate({"name": "rated\ud800"})
    with pytest.raises(ValidationError):
        LoadCase.model_validate({"name": "rated\ud800"})
    assert LoadCase.fast_validate({"name": "Nennlast ü"}).name == "Nennlast ü"

    speeds = EngineSpeeds.model_validate({"idle": 100, "overspeed": 200})
    inside = {"speeds": speeds, "max_acceleration": 5, "name": ("tuple",)}   # the twin decides
    with pytest.raises(ValidationError, match="name"):          # only the name is wrong
        EngineSpec.model_validate(inside)
    got = EngineSpec.model_validate({**inside, "name": "e", "max_acceleration": 5.0})
    assert got.speeds == speeds and isinstance(got.speeds, EngineSpeeds)

    X = create_model("X", a=(Annotated[Q("dimensionless", "a"), Field(le=1)], ...))
    with pytest.raises(Invalid):
        X.fast_validate({"a": 0.5})
    with pytest.raises(ValidationError):
        X.model_validate({"a": 5})

    class Unknown:        # metadata the fast engine does not know: the twin's to judge
        pass

    Y = create_model("Y", a=(Annotated[Q("dimensionless", "a"), Unknown()], ...),
                     b=(float, 0.0))
    with pytest.raises(Invalid):
        Y.fast_validate({"a": 0.5})
    assert Y.model_validate({"a": 0.5}).a == 0.5
    with pytest.raises(ValidationError):              # beyond a float: refused, not a crash
        Y.model_validate({"a": 0.5, "b": 10**400})

    clamping = model.current().PtoSpec.model_validate(DATA["cs-pto"]).clamping
    assert type(clamping).__module__ == "cvtsize.spec.model"
    assert pickle.loads(pickle.dumps(clamping)) == clamping

    grid = model.current().ControlSpec.model_fields["grid"].default
    one = model.current().ControlSpec.model_validate({"valve": [{"name": "v", "gain": 1.0}]})
    assert one.grid == grid and one.grid is not grid and one.grid.engine_speed is not \
        grid.engine_speed
