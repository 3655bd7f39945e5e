"""Dataclasses whose generated methods are compiled when first used.

``dataclass`` takes what ``dataclasses.dataclass`` takes and makes the same class.  The
standard library itself collects the fields — ``dataclasses.fields()``, ``asdict()``,
``replace()``, ``is_dataclass()``, field metadata, the class attributes of defaults,
``__match_args__``, ``__dataclass_fields__`` and ``__dataclass_params__`` are its own — and
the methods it would generate (``__init__``, ``__repr__``, ``__eq__``, ``__hash__``, a frozen
class's ``__setattr__`` and ``__delattr__``, the docstring ``Name(signature)`` of a class
without one) are written from the same source as CPython 3.10–3.12's dataclasses write them,
each compiled the first time it is looked up (then the class holds the plain function).

Why: before 3.13, CPython compiles every generated method with an ``exec`` of its own
(~0.1–0.4 ms each on this machine); a cold ``cvtsize check`` defines ~80 dataclasses, ~460
methods, and calls a fraction of them — ~60 ms of its start-up (issue 22,
tests/benchmarks/cold_start.py).  What it does not make lazily it hands to
``dataclasses.dataclass`` unchanged: ``order``, ``unsafe_hash``, ``slots``, ``weakref_slot``,
a dataclass base class, ``ClassVar``/``InitVar`` annotations, and Python ≥ 3.13 (whose
dataclasses compile a class's methods in one go).

The one difference a program can see: before its first use a method is, in the class's own
``__dict__``, the ``Compiled`` object that makes it (``getattr``, calls, ``inspect`` and the
operators all see the function).  tests/test_records.py compares the classes with the
standard library's on random field lists.

This module imports nothing of cvtsize.
"""

import abc
import dataclasses
import functools
import inspect
import sys
import threading

#: CPython 3.13's dataclasses compile a class's methods with one exec: nothing to gain
STANDARD = sys.version_info >= (3, 13)
#: options only dataclasses.dataclass itself handles (passed through when any is true)
PASSED_ON = ("order", "unsafe_hash", "slots", "weakref_slot")
MISSING = dataclasses.MISSING


class _Factory:
    """The default of a parameter whose field has a default_factory (dataclasses' marker)."""

    def __repr__(self):
        return "<factory>"


HAS_DEFAULT_FACTORY = _Factory()


class Compiled:
    """A generated method of ``owner``, compiled when first looked up: ``make()`` returns the
    function, which then replaces this object in the class."""

    __slots__ = ("owner", "name", "make")

    def __init__(self, owner, name, make):
        self.owner, self.name, self.make = owner, name, make

    def __get__(self, obj, objtype=None):
        fn = self.make()
        if self.name != "__doc__":
            fn.__qualname__ = f"{self.owner.__qualname__}.{fn.__name__}"
        setattr(self.owner, self.name, fn)
        return fn if self.name == "__doc__" else fn.__get__(obj, objtype)


def dataclass(cls=None, /, **options):
    """``dataclasses.dataclass`` with the generated methods compiled on first use."""

    def wrap(cls):
        if STANDARD or any(options.get(k) for k in PASSED_ON) or _needs_standard(cls):
            return dataclasses.dataclass(cls, **options)
        return _process(cls, options)

    return wrap if cls is None else wrap(cls)


def _needs_standard(cls) -> bool:
    """A dataclass base, or an annotation that may be a ClassVar or an InitVar (pseudo-fields
    the standard library keeps apart): left to dataclasses.dataclass."""
    if any(hasattr(b, "__dataclass_fields__") for b in cls.__mro__[1:]):
        return True
    for t in cls.__dict__.get("__annotations__", {}).values():
        text = t if isinstance(t, str) else repr(t)
        if "ClassVar" in text or "InitVar" in text or isinstance(t, dataclasses.InitVar):
            return True
    return False


def _process(cls, options):
    init, repr_, eq = (options.get(k, True) for k in ("init", "repr", "eq"))
    frozen = options.get("frozen", False)
    documented = bool(getattr(cls, "__doc__"))
    if not documented:
        cls.__doc__ = "-"        # the standard library's signature comes later, from ours
    dataclasses.dataclass(cls, **{**options, "init": False, "repr": False, "eq": False,
                                  "frozen": False})
    params = cls.__dataclass_params__
    params.init, params.repr, params.eq, params.frozen = init, repr_, eq, frozen
    fields = dataclasses.fields(cls)
    module = sys.modules.get(cls.__module__)
    env = module.__dict__ if module is not None else {}
    class_hash = cls.__dict__.get("__hash__", MISSING)
    explicit_hash = not (class_hash is MISSING
                         or (class_hash is None and "__eq__" in cls.__dict__))
    if init:
        _lazy(cls, "__init__", _init_maker(cls, fields, frozen, env))
    if repr_:
        _lazy(cls, "__repr__", lambda: _recursive_repr(_repr_fn(
            [f for f in fields if f.repr], env)))
    if eq:
        _lazy(cls, "__eq__", lambda: _eq_fn([f for f in fields if f.compare], env))
    if frozen:
        for name in ("__setattr__", "__delattr__"):
            if name in cls.__dict__:
                raise TypeError(f"Cannot overwrite attribute {name} in class {cls.__name__}")
        _lazy(cls, "__setattr__", lambda: _frozen_fn(cls, fields, env, "__setattr__"))
        _lazy(cls, "__delattr__", lambda: _frozen_fn(cls, fields, env, "__delattr__"))
    if eq and not explicit_hash:   # dataclasses' _hash_action without unsafe_hash
        cls.__hash__ = Compiled(cls, "__hash__", lambda: _hash_fn(
            [f for f in fields if (f.compare if f.hash is None else f.hash)], env)) \
            if frozen else None
    if not documented:
        cls.__doc__ = Compiled(cls, "__doc__", lambda: cls.__name__ + _signature(cls))
    abc.update_abstractmethods(cls)   # what the generated methods implement (as dataclasses)
    return cls


def _lazy(cls, name, make) -> None:
    """Set a generated method unless the class defines its own (dataclasses'
    _set_new_attribute)."""
    if name not in cls.__dict__:
        setattr(cls, name, Compiled(cls, name, make))


def _signature(cls) -> str:
    try:
        return str(inspect.signature(cls)).replace(" -> None", "")
    except (TypeError, ValueError):
        return ""


def _create_fn(name, args, body, env, local=None, return_type=MISSING):
    """The function ``name(args): body``, made as dataclasses._create_fn makes it (the same
    text, closed over ``local``, with the module's globals)."""
    local = {} if local is None else local
    annotation = ""
    if return_type is not MISSING:
        local["_return_type"] = return_type
        annotation = "->_return_type"
    lines = "\n".join(f"  {b}" for b in body)
    txt = f" def {name}({','.join(args)}){annotation}:\n{lines}"
    txt = f"def __create_fn__({', '.join(local.keys())}):\n{txt}\n return {name}"
    ns: dict = {}
    exec(txt, env, ns)   # noqa: S102 - generated from field names, as dataclasses does
    return ns["__create_fn__"](**local)


def _init_maker(cls, fields, frozen, env):
    """What makes __init__; the order of defaults is checked now, as dataclasses does."""
    std = [f for f in fields if f.init and not f.kw_only]
    kw = [f for f in fields if f.init and f.kw_only]
    seen_default = False
    for f in std:
        if not (f.default is MISSING and f.default_factory is MISSING):
            seen_default = True
        elif seen_default:
            raise TypeError(f"non-default argument {f.name!r} follows default argument")
    post_init = hasattr(cls, "__post_init__")
    self_name = "__dataclass_self__" if "self" in cls.__dataclass_fields__ else "self"

    def make():
        local = {f"_type_{f.name}": f.type for f in fields}
        local.update({"MISSING": MISSING, "_HAS_DEFAULT_FACTORY": HAS_DEFAULT_FACTORY,
                      "__dataclass_builtins_object__": object})
        body = [line for line in (_field_init(f, frozen, local, self_name) for f in fields)
                if line]
        if post_init:
            body.append(f"{self_name}.__post_init__()")
        params = [_init_param(f) for f in std] + (["*"] + [_init_param(f) for f in kw]
                                                  if kw else [])
        return _create_fn("__init__", [self_name] + params, body or ["pass"], env, local,
                          return_type=None)

    return make


def _field_init(f, frozen, local, self_name):
    """The line of __init__ that sets field ``f`` (dataclasses._field_init, without slots and
    InitVars), or None for a field __init__ leaves to its class attribute."""
    default_name = f"_dflt_{f.name}"
    if f.default_factory is not MISSING:
        local[default_name] = f.default_factory
        value = (f"{default_name}() if {f.name} is _HAS_DEFAULT_FACTORY else {f.name}"
                 if f.init else f"{default_name}()")
    elif f.init:
        if f.default is not MISSING:
            local[default_name] = f.default
        value = f.name
    else:
        return None
    if frozen:
        return f"__dataclass_builtins_object__.__setattr__({self_name},{f.name!r},{value})"
    return f"{self_name}.{f.name}={value}"


def _init_param(f) -> str:
    if f.default is not MISSING:
        default = f"=_dflt_{f.name}"
    elif f.default_factory is not MISSING:
        default = "=_HAS_DEFAULT_FACTORY"
    else:
        default = ""
    return f"{f.name}:_type_{f.name}{default}"


def _tuple_str(obj_name, fields) -> str:
    if not fields:
        return "()"
    return f'({",".join([f"{obj_name}.{f.name}" for f in fields])},)'


def _repr_fn(fields, env):
    return _create_fn("__repr__", ("self",),
                      ['return self.__class__.__qualname__ + f"('
                       + ", ".join([f"{f.name}={{self.{f.name}!r}}" for f in fields])
                       + ')"'], env)


def _recursive_repr(user_function):
    """'...' for an object already being repr'd in this thread (reprlib.recursive_repr, as
    dataclasses wraps its __repr__)."""
    running = set()

    @functools.wraps(user_function)
    def wrapper(self):
        key = id(self), threading.get_ident()
        if key in running:
            return "..."
        running.add(key)
        try:
            result = user_function(self)
        finally:
            running.discard(key)
        return result

    return wrapper


def _eq_fn(fields, env):
    return _create_fn("__eq__", ("self", "other"),
                      ["if other.__class__ is self.__class__:",
                       f" return {_tuple_str('self', fields)}=={_tuple_str('other', fields)}",
                       "return NotImplemented"], env)


def _hash_fn(fields, env):
    return _create_fn("__hash__", ("self",), [f"return hash({_tuple_str('self', fields)})"],
                      env)


def _frozen_fn(cls, fields, env, name):
    """A frozen class's __setattr__ or __delattr__ (dataclasses._frozen_get_del_attr)."""
    local = {"cls": cls, "FrozenInstanceError": dataclasses.FrozenInstanceError}
    names = "(" + ",".join(repr(f.name) for f in fields) + ",)" if fields else "()"
    if name == "__setattr__":
        return _create_fn(name, ("self", "name", "value"),
                          (f"if type(self) is cls or name in {names}:",
                           ' raise FrozenInstanceError(f"cannot assign to field {name!r}")',
                           "super(cls, self).__setattr__(name, value)"), env, local)
    return _create_fn(name, ("self", "name"),
                      (f"if type(self) is cls or name in {names}:",
                       ' raise FrozenInstanceError(f"cannot delete field {name!r}")',
                       "super(cls, self).__delattr__(name)"), env, local)
