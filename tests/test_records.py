"""cvtsize/records.py: its dataclasses are the standard library's — the same fields, params,
docstrings, signatures, reprs, equality, hashes, frozenness, errors and class attributes —
compared with ``dataclasses.dataclass`` on random field lists; its methods are compiled when
first used."""
from __future__ import annotations

import copy
import dataclasses
import inspect
import math
import pickle
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize import records

NAMES = st.sampled_from(["a", "b", "c", "x", "y", "self", "name", "value", "other", "cls"])
VALUES = st.one_of(st.integers(-3, 3), st.sampled_from([0.5, math.nan, -0.0, "s", None]),
                   st.tuples(st.integers(0, 2)))
FIELD = st.fixed_dictionaries({
    "type": st.sampled_from([int, "float", "list[int] | None", object]),
    "default": st.sampled_from(["none", "value", "factory"]),
    "value": VALUES,
    "repr": st.booleans(), "compare": st.booleans(),
    "hash": st.sampled_from([None, True, False]),
    "kw_only": st.sampled_from([None, None, True]),
    "metadata": st.sampled_from([None, {"unit": "N"}]),
})
OPTIONS = st.fixed_dictionaries({}, optional={
    "frozen": st.booleans(), "eq": st.booleans(), "repr": st.booleans(),
    "init": st.booleans(), "kw_only": st.booleans(), "match_args": st.booleans()})


def _field(spec):
    kw = {"repr": spec["repr"], "compare": spec["compare"], "hash": spec["hash"]}
    if spec["kw_only"] is not None:
        kw["kw_only"] = spec["kw_only"]
    if spec["metadata"] is not None:
        kw["metadata"] = spec["metadata"]
    if spec["default"] == "value":
        kw["default"] = spec["value"]
    elif spec["default"] == "factory":
        kw["default_factory"] = list
    return dataclasses.field(**kw)


def _make(deco, specs, options, doc, extra=None):
    """A class Rec of the fields ``specs`` made by ``deco`` (a fresh namespace each time)."""
    ns = {"__annotations__": {}, "__module__": __name__, "__qualname__": "Rec"}
    if doc:
        ns["__doc__"] = "A record."
    for name, spec in specs.items():
        ns["__annotations__"][name] = spec["type"]
        ns[name] = _field(spec)
    ns.update(extra or {})
    return deco(**options)(type("Rec", (), ns))


def _outcome(fn):
    """(True, the value's repr) or (False, the exception's type and message)."""
    try:
        return True, re.sub(r" at 0x[0-9a-f]+>", ">", repr(fn()))   # no addresses
    except Exception as exc:  # noqa: BLE001 - compared between the two
        return False, (type(exc).__name__, str(exc))


def _describe(cls):
    """Everything about a class that the standard library decides."""
    fields = [(f.name, f.type, f.default, f.default_factory, f.init, f.repr, f.hash,
               f.compare, dict(f.metadata), f.kw_only) for f in dataclasses.fields(cls)]
    attrs = {k: getattr(cls, k) for k in vars(cls) if not k.startswith("__")}
    dunder = sorted(k for k in vars(cls) if k.startswith("__") and k not in ("__dict__",
                                                                            "__weakref__"))
    return (fields, repr(cls.__dataclass_params__), getattr(cls, "__match_args__", None),
            cls.__doc__, _outcome(lambda: str(inspect.signature(cls))), attrs, dunder,
            cls.__hash__ is None, getattr(cls.__init__, "__annotations__", None),
            cls.__init__.__qualname__.replace("Rec.", ""), cls.__repr__.__qualname__)


def _args(specs, values):
    """Positional and keyword arguments for every field in __init__ (kw_only by field)."""
    return {name: v for name, v in zip(specs, values)}


def _behaviour(cls, specs, values, other_values):
    """What instances do: construction, repr, ==, hash, setattr/delattr, asdict, replace."""
    out = []
    made = _outcome(lambda: cls(**_args(specs, values)))
    out += [made, _outcome(lambda: cls()) if specs else None]
    if not made[0]:
        return out
    a, b, c = (cls(**_args(specs, v)) for v in (values, other_values, values))
    out += [_outcome(lambda: a == b), _outcome(lambda: a == c), a == a,
            a.__eq__(object()) is NotImplemented if "__eq__" in vars(cls) else None,
            _outcome(lambda: hash(a) == hash(c)), _outcome(lambda: "identity" if hash(a) == object.__hash__(a) else hash(a)),
            _outcome(lambda: setattr(a, next(iter(specs), "zz"), 1)),
            _outcome(lambda: delattr(c, next(iter(specs), "zz"))),
            _outcome(lambda: setattr(a, "not_a_field", 1)),
            _outcome(lambda: dataclasses.asdict(b)), _outcome(lambda: dataclasses.astuple(b)),
            _outcome(lambda: dataclasses.replace(b)), _outcome(lambda: copy.deepcopy(b))]
    return out


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.dictionaries(NAMES, FIELD, max_size=5), OPTIONS, st.booleans(),
       st.lists(VALUES, min_size=5, max_size=5), st.lists(VALUES, min_size=5, max_size=5))
def test_a_record_is_the_standard_librarys_dataclass(specs, options, doc, values, other):
    made = {}

    def make(deco):
        made[deco] = _make(deco, specs, options, doc)

    std = _outcome(lambda: make(dataclasses.dataclass))
    assert _outcome(lambda: make(records.dataclass)) == std   # the same error, or none
    if not std[0]:
        return
    ours, std = made[records.dataclass], made[dataclasses.dataclass]
    # the behaviour first: the description's getattr compiles every method
    assert _behaviour(ours, specs, values, other) == _behaviour(std, specs, values, other)
    assert _describe(ours) == _describe(std)


@pytest.mark.parametrize("options", [{}, {"frozen": True}])
def test_methods_are_compiled_on_first_use_and_then_plain_functions(options):
    @records.dataclass(**options)
    class P:
        x: float
        y: list = dataclasses.field(default_factory=list)

    lazy = ("__init__", "__repr__", "__eq__", "__doc__") + (
        ("__setattr__", "__delattr__", "__hash__") if options else ())
    assert all(type(vars(P)[k]) is records.Compiled for k in lazy)
    p = P(1.0)
    assert inspect.isfunction(vars(P)["__init__"]) and type(vars(P)["__repr__"]) is \
        records.Compiled
    assert repr(p) == "test_methods_are_compiled_on_first_use_and_then_plain_functions." \
        "<locals>.P(x=1.0, y=[])"
    assert p == P(1.0, []) and p != P(2.0)
    assert P.__doc__ == "P(x: 'float', y: 'list' = <factory>)" == p.__doc__
    assert isinstance(vars(P)["__doc__"], str)
    assert pickle.loads(pickle.dumps(P.__name__)) == "P"


def test_a_recursive_repr_is_cut_as_the_standard_librarys():
    def make(deco):
        @deco
        class Node:
            children: list

        n = Node([])
        n.children.append(n)
        return repr(n).replace(".<locals>", "")

    assert make(records.dataclass) == make(dataclasses.dataclass) == \
        "test_a_recursive_repr_is_cut_as_the_standard_librarys.make.Node(children=[...])"


def test_own_methods_a_subclass_and_the_options_it_passes_on():
    @records.dataclass(frozen=True)
    class Base:
        x: int

        def __repr__(self):
            return "mine"

    assert repr(Base(1)) == "mine" and Base(1) == Base(1) and hash(Base(1)) == hash((1,))

    @dataclasses.dataclass(frozen=True)
    class Child(Base):           # a standard dataclass on a record: its base checks hold
        y: int = 2

    assert Child(1) == Child(1, 2) and dataclasses.fields(Child)[1].name == "y"
    with pytest.raises(TypeError, match="non-frozen dataclass from a frozen"):
        dataclasses.dataclass(type("Thawed", (Base,), {"__annotations__": {"z": int}}))
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'x'"):
        Base(1).x = 2

    @records.dataclass(frozen=True, order=True)
    class Ordered:               # order: dataclasses.dataclass itself
        x: int

    assert Ordered(1) < Ordered(2) and inspect.isfunction(vars(Ordered)["__init__"])
    with pytest.raises(TypeError, match="Cannot overwrite attribute __setattr__"):
        records.dataclass(frozen=True)(type("S", (), {"__annotations__": {"x": int},
                                                      "__setattr__": lambda s, n, v: None}))
