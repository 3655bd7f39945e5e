"""The pydantic twin of each spec section (cvtsize/section/__init__.py): the engine that decides what
the fast one leaves open, writes the errors of a bad spec, and the JSON Schema.

twin(cls)            → the pydantic model of a Section class (built once per class)
annotation(ann)      → ``ann`` with every Section replaced by its twin and every Quantity by
                       pydantic's BeforeValidator, Field(description) and WithJsonSchema
validate(cls, data)  → an instance of ``cls``: pydantic validates, the result is converted
                       back; pydantic's ValidationError when ``data`` is not valid
adapter(ann)         → a pydantic TypeAdapter of an annotation (studies check one value)

Imported off the check path of a spec in the plain forms: for a bad spec, a value the fast
engine leaves open, ``cvtsize schema``, studies.
"""
import typing
from typing import Annotated, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, TypeAdapter, WithJsonSchema
from pydantic import create_model

from . import FieldInfo, Quantity, Section, construct, quantity_of


class _Base(BaseModel):
    # NaN and ±inf are refused in every float field; defer_build: a twin's validator is built
    # when it is first used on its own
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              defer_build=True)


ORIGIN = "__section__"   # a twin's attribute: the Section class it is the twin of


def twin(cls):
    """The pydantic model of the Section class ``cls``, with its name, docstring, fields,
    descriptions, constraints and defaults (built once, kept on the class)."""
    model = cls.__dict__.get("section_twin")
    if model is None:
        fields = {name: (annotation(info.raw), _field(info))
                  for name, info in cls.model_fields.items()}
        model = create_model(cls.__name__, __base__=_Base, __doc__=cls.__doc__,
                             __module__=cls.__module__, **fields)
        type.__setattr__(model, ORIGIN, cls)
        type.__setattr__(cls, "section_twin", model)
    return model


def _field(info):
    """A FieldInfo as pydantic's Field: its default (sections as twins), description,
    json_schema_extra and constraints."""
    kw = dict(info.constraints)
    if info.description is not None and not _quantity_at_top(info):
        kw["description"] = info.description
    if info.json_schema_extra is not None:
        kw["json_schema_extra"] = info.json_schema_extra
    if info.is_required():
        return Field(**kw)
    return Field(_twin_value(info.default), **kw)


def _quantity_at_top(info) -> bool:
    """A Q field whose description is its quantity's own (pydantic takes it from there)."""
    q = quantity_of(info.metadata)
    return q is not None and info.description == q.description


def annotation(ann):
    """``ann`` for pydantic: Sections → twins, Quantity → its validator, description, schema."""
    if isinstance(ann, type) and issubclass(ann, Section):
        return twin(ann)
    origin = typing.get_origin(ann)
    if origin is Annotated:
        meta = []
        for m in ann.__metadata__:
            if isinstance(m, Quantity):
                meta += [BeforeValidator(m.func), Field(description=m.description),
                         WithJsonSchema(m.json_schema)]
            else:    # a section.Field's constraints, or what pydantic ignores (Usual, Bounds)
                meta.append(Field(**m.constraints) if isinstance(m, FieldInfo) else m)
        return Annotated[(annotation(ann.__origin__), *meta)]
    if origin is Union:
        return Union[tuple(annotation(a) for a in typing.get_args(ann))]
    if origin is list:
        return list[annotation(typing.get_args(ann)[0])]
    return ann


def _twin_value(v):
    """A value as pydantic holds it: Section instances as twin instances (not validated), in
    lists and dicts too (a default, or a section given inside data)."""
    if isinstance(v, Section):
        model = twin(type(v))
        return model.model_construct(_fields_set=set(v.model_fields_set),
                                     **{k: _twin_value(x) for k, x in v.__dict__.items()})
    if isinstance(v, list):
        return [_twin_value(x) for x in v]
    if isinstance(v, dict):
        return {k: _twin_value(x) for k, x in v.items()}
    return v


def _ours(v):
    """A pydantic value as the Section tree holds it."""
    if isinstance(v, BaseModel):
        cls = getattr(type(v), ORIGIN)
        return construct(cls, {k: _ours(getattr(v, k)) for k in cls.model_fields},
                         v.model_fields_set)
    if type(v) is list:
        return [_ours(x) for x in v]
    return v


def validate(cls, data):
    """``data`` validated by the twin of ``cls``, as an instance of ``cls``."""
    return _ours(twin(cls).model_validate(_twin_value(data)))   # a section given inside as is


def adapter(ann) -> TypeAdapter:
    """A TypeAdapter of an annotation written for the sections (studies check one value)."""
    return TypeAdapter(annotation(ann))


__all__ = ["adapter", "annotation", "twin", "validate"]
