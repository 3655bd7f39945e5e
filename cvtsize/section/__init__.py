"""Spec sections: frozen, validated records declared by annotations, without pydantic on the
check path.

Section            base class: unknown keys are errors, frozen, NaN/±inf refused; the same
                   surface as the pydantic models the spec was written with (model_fields,
                   model_fields_set, model_validate, model_copy, model_dump, model_json_schema)
Field(default, *, description=, min_length=, max_length=, ge=, gt=, le=, lt=,
      json_schema_extra=)      a field's default and constraints
FieldInfo          what a declared field carries (annotation, metadata, default, description)
Quantity           the marker of a quantity field (fields.Q): its parser, description, schema;
                   quantity_of(metadata) finds it
create_model(name, __base__=, __doc__=, **fields)   a section class built from (annotation,
                   default or Field) pairs (the model registries' sections)

Two engines read one declaration.  The fast one here (Section.fast_validate) accepts the
plain values a YAML file holds (a dict per section, lists, str, bool, int, float, dates,
quantity strings) and gives the values pydantic gives them; anything it does not take for
certain — every invalid spec, and the rare valid input it leaves to pydantic (60.0 or "60" for
a whole number, a quoted date, a tuple for a list) — goes to the section's pydantic twin
(section/twin.py), which decides: its errors are the spec's errors, word for word, and what it
accepts is converted back.  So a spec written in the plain forms (every bundled spec and
starter) is checked without importing pydantic; a bad spec, the JSON Schema, studies' value
checks and those rare forms import it.  tests/test_section.py holds the fast engine to the
twin on random specs.
"""
import datetime
import math
import sys
import typing
from typing import Annotated, ClassVar, Literal, Union

REQUIRED = Ellipsis   # a field without a default (pydantic's `...`)


class Invalid(Exception):
    """The fast engine does not accept a value for certain: the twin decides."""


#: metadata of a field that neither engine acts on carries ``section_inert = True`` (fields.py:
#: Usual, Bounds); any other item beside a Quantity sends the field to the twin
INERT = "section_inert"


class Quantity:
    """The marker of a quantity field in its ``Annotated[float, Quantity(…), …]``: ``func``
    reads a value into SI (raising ValueError with the spec's message), ``description`` and
    ``json_schema`` are the field's."""

    __slots__ = ("func", "description", "json_schema")

    def __init__(self, func, description: str, json_schema: dict):
        self.func, self.description, self.json_schema = func, description, json_schema


def quantity_of(metadata):
    """The Quantity among a field's metadata items, or None."""
    return next((m for m in metadata if isinstance(m, Quantity)), None)


_CONSTRAINTS = ("min_length", "max_length", "ge", "gt", "le", "lt")


class FieldInfo:
    """A declared field: ``annotation`` (the outer ``Annotated`` unwrapped, as pydantic
    keeps it), ``metadata`` (that Annotated's items), ``default`` (REQUIRED when none),
    ``description``, ``json_schema_extra``, ``constraints`` ({name: bound}) and ``raw``, the
    annotation as written."""

    __slots__ = ("annotation", "metadata", "default", "description", "json_schema_extra",
                 "constraints", "raw")

    def __init__(self, default=REQUIRED, description=None, json_schema_extra=None,
                 constraints=None):
        self.default, self.description = default, description
        self.json_schema_extra, self.constraints = json_schema_extra, constraints or {}
        self.annotation, self.metadata, self.raw = None, [], None

    def is_required(self) -> bool:
        """Whether the field has no default (a spec must give it)."""
        return self.default is REQUIRED


def Field(default=REQUIRED, *, description=None, json_schema_extra=None, **constraints):
    """A field's default and constraints (``min_length``/``max_length`` of a list or str,
    ``ge``/``gt``/``le``/``lt`` of a number), as pydantic's Field."""
    unknown = set(constraints) - set(_CONSTRAINTS)
    if unknown:
        raise TypeError(f"Field() got unknown constraints {sorted(unknown)}")
    return FieldInfo(default, description, json_schema_extra,
                     {k: v for k, v in constraints.items() if v is not None})


def _field(cls, name, annotation):
    """The FieldInfo of ``name: annotation = <class attribute>`` on ``cls``."""
    given = next((k.__dict__[name] for k in cls.__mro__ if name in k.__dict__), REQUIRED)
    info = given if isinstance(given, FieldInfo) else FieldInfo(given)
    out = FieldInfo(info.default, info.description, info.json_schema_extra, info.constraints)
    out.raw, out.annotation = annotation, annotation
    if typing.get_origin(annotation) is Annotated:
        out.annotation, out.metadata = annotation.__origin__, list(annotation.__metadata__)
        q = quantity_of(out.metadata)
        if out.description is None and q is not None:
            out.description = q.description
    return out


def _fields_of(cls) -> dict:
    """{name: FieldInfo} of a section class, from the annotations of its bases and its own
    (a string annotation evaluated in its module), read once and kept on the class."""
    fields = cls.__dict__.get("_section_fields")
    if fields is None:
        fields = {}
        for k in reversed(cls.__mro__):
            for name, ann in k.__dict__.get("__annotations__", {}).items():
                if isinstance(ann, str):    # a module with `from __future__ import annotations`
                    ann = eval(ann, vars(sys.modules[k.__module__]), dict(vars(k)))
                if ann is ClassVar or typing.get_origin(ann) is ClassVar or name.startswith("_"):
                    continue
                fields[name] = ann
        fields = {name: _field(cls, name, ann) for name, ann in fields.items()}
        type.__setattr__(cls, "_section_fields", fields)
    return fields


class _Fields:
    """``model_fields`` on a class and on its instances: {name: FieldInfo}, in order."""

    def __get__(self, obj, cls):
        return _fields_of(cls)


# --- the fast engine ---------------------------------------------------------------------
def _finite(x):
    """A finite float (an int converted, as pydantic's float), or Invalid."""
    if type(x) is int:
        try:
            x = float(x)
        except OverflowError:        # beyond a float: the twin says so
            raise Invalid from None
    if type(x) is not float or not math.isfinite(x):
        raise Invalid
    return x


def _bounded(check, constraints):
    """``check`` followed by the field's constraints (on a value that is not None)."""
    if not constraints:
        return check
    lo_len, hi_len = constraints.get("min_length"), constraints.get("max_length")
    ge, gt, le, lt = (constraints.get(k) for k in ("ge", "gt", "le", "lt"))

    def bounded(v):
        x = check(v)
        if x is None:
            return x
        if lo_len is not None or hi_len is not None:
            n = len(x)
            if (lo_len is not None and n < lo_len) or (hi_len is not None and n > hi_len):
                raise Invalid
        if ((ge is not None and not x >= ge) or (gt is not None and not x > gt)
                or (le is not None and not x <= le) or (lt is not None and not x < lt)):
            raise Invalid
        return x
    return bounded


def _exactly(t):
    def check(v):
        if type(v) is not t:
            raise Invalid
        return v
    return check


def _quantity(q):
    parse = q.func

    def check(v):
        try:
            return _finite(parse(v))
        except Exception:          # the twin runs the parser again and reports it
            raise Invalid from None
    return check


def _literal(choices):
    if not all(type(c) is str for c in choices):
        return _never
    allowed = frozenset(choices)

    def check(v):
        if type(v) is not str or v not in allowed:
            raise Invalid
        return v
    return check


def _never(v):
    raise Invalid


def _union(args):
    """Optional and Union: None where allowed, else the one branch that accepts the value;
    two that accept it are left to the twin (pydantic's smart union ranks them)."""
    none = type(None) in args
    branches = [_checker(a) for a in args if a is not type(None)]

    def check(v):
        if v is None and none:
            return None
        found = []
        for b in branches:
            try:
                found.append(b(v))
            except Invalid:
                pass
        if len(found) != 1:
            raise Invalid
        return found[0]
    return check


def _list(item):
    check_item = _checker(item)

    def check(v):
        if type(v) is not list:
            raise Invalid
        return [check_item(x) for x in v]
    return check


def _section(cls):
    def check(v):
        if type(v) is dict:
            return cls.fast_validate(v)
        if isinstance(v, cls):
            return v
        raise Invalid
    return check


def _str(v):
    """A str that is valid Unicode (pydantic refuses a lone surrogate, which PyYAML's Python
    loader can produce from a "\\ud800" escape, in a field with a length)."""
    if type(v) is not str:
        raise Invalid
    if not v.isascii():
        try:
            v.encode("utf-8")
        except UnicodeEncodeError:
            raise Invalid from None
    return v


_PLAIN = {str: _str, bool: _exactly(bool), int: _exactly(int),
          datetime.date: _exactly(datetime.date), float: _finite}


def _checker(ann):
    """The fast check of one annotation: value → validated value, or Invalid."""
    origin = typing.get_origin(ann)
    if origin is Annotated:
        q = quantity_of(ann.__metadata__)
        if q is None or ann.__origin__ is not float or not all(
                m is q or getattr(m, INERT, False) for m in ann.__metadata__):
            return _never            # a constraint or anything pydantic acts on: the twin's
        return _quantity(q)
    if origin is Union:
        return _union(typing.get_args(ann))
    if origin is Literal:
        return _literal(typing.get_args(ann))
    if origin is list:
        return _list(typing.get_args(ann)[0])
    if isinstance(ann, type) and issubclass(ann, Section):
        return _section(ann)
    return _PLAIN.get(ann, _never)


def _plan(cls):
    """[(name, check, default)] of a section class, built on its first validation."""
    plan = cls.__dict__.get("_section_plan")
    if plan is None:
        plan = [(name, _bounded(_checker(info.raw), info.constraints), info.default)
                for name, info in _fields_of(cls).items()]
        type.__setattr__(cls, "_section_plan", plan)
    return plan


def _default(d):
    """A default as each instance gets it: its own copy of a list or a section (as pydantic's
    deep copy of a mutable default)."""
    if type(d) is list or isinstance(d, Section):
        import copy

        return copy.deepcopy(d)
    return d


def construct(cls, values: dict, fields_set):
    """An instance of ``cls`` holding ``values`` as they are (no validation)."""
    obj = object.__new__(cls)
    object.__setattr__(obj, "__dict__", values)
    object.__setattr__(obj, "_fields_set", frozenset(fields_set))
    return obj


class Section:
    """A spec section: unknown keys are errors, frozen, every float finite (NaN and ±inf are
    refused in quantities and plain numbers alike)."""

    __slots__ = ("__dict__", "_fields_set")
    model_fields = _Fields()

    def __init__(self, **data):
        other = type(self).model_validate(data)
        object.__setattr__(self, "__dict__", other.__dict__)
        object.__setattr__(self, "_fields_set", other._fields_set)

    @classmethod
    def fast_validate(cls, data: dict):
        """``data`` (a dict) validated by the fast engine alone: an instance, or Invalid when it
        does not accept the data for certain (model_validate then asks the twin)."""
        values, given = {}, []
        for name, check, default in _plan(cls):
            if name in data:
                values[name] = check(data[name])
                given.append(name)
            elif default is REQUIRED:
                raise Invalid
            else:
                values[name] = _default(default)
        if len(given) != len(data):        # an unknown key (or one that is not a str)
            raise Invalid
        return construct(cls, values, given)

    @classmethod
    def model_validate(cls, data):
        """``data`` (a dict, or an instance) validated; pydantic's ValidationError if it is
        not valid, with the twin's errors."""
        if isinstance(data, cls):
            return data
        if type(data) is dict:
            try:
                return cls.fast_validate(data)
            except Invalid:
                pass
        from .twin import validate

        return validate(cls, data)

    @classmethod
    def model_json_schema(cls) -> dict:
        """The section's JSON Schema, pydantic's of its twin."""
        from .twin import twin

        return twin(cls).model_json_schema()

    @property
    def model_fields_set(self) -> set:
        """The fields the data gave (the others hold their defaults)."""
        return set(self._fields_set)

    def model_copy(self, *, update: dict | None = None):
        """A copy with ``update`` put in place as given (not validated), as pydantic's."""
        values = dict(self.__dict__)
        values.update(update or {})
        return construct(type(self), values, self._fields_set | set(update or ()))

    def model_dump(self) -> dict:
        """The values as plain data: each section a dict, recursively."""
        return {k: _dump(v) for k, v in self.__dict__.items()}

    def __iter__(self):
        """(name, value) of each field, as pydantic's models iterate."""
        yield from self.__dict__.items()

    def __setattr__(self, name, value):
        raise TypeError(f"{type(self).__name__} is frozen: {name} cannot be set")

    def __delattr__(self, name):
        raise TypeError(f"{type(self).__name__} is frozen: {name} cannot be deleted")

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return self.__dict__ == other.__dict__

    def __hash__(self):
        return hash((type(self), *self.__dict__.values()))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.__dict__.items())})"

    def __reduce__(self):
        return construct, (type(self), self.__dict__, self._fields_set)

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        import copy

        return construct(type(self), copy.deepcopy(self.__dict__, memo), self._fields_set)


def _dump(v):
    if isinstance(v, Section):
        return v.model_dump()
    if type(v) is list:
        return [_dump(x) for x in v]
    return v


def create_model(name: str, *, __base__=Section, __doc__=None, __module__=None, **fields):
    """A section class ``name`` from ``field=(annotation, default or Field(…) or ...)``, in
    ``__module__`` (spec/model.py names its own: its classes pickle through its __getattr__)."""
    module = __module__ or __base__.__module__
    ns = {"__annotations__": {k: a for k, (a, _) in fields.items()}, "__doc__": __doc__,
          "__module__": module, "__qualname__": name}
    ns.update({k: d for k, (_, d) in fields.items() if d is not REQUIRED})
    return type(name, (__base__,), ns)
