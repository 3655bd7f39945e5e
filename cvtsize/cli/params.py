"""A command's parameters, declared in its signature: ``name: type = Option(default, "--name",
"-n", metavar=…, help=…)`` or ``= Argument(default, metavar=…, help=…)`` (``...`` as the
default: required), as typer declares them — read by cli/parse.py (the parser) and cli/help.py
(the help), with the standard library only.

Why not typer: a command line built with typer imports typer, its own copy of click and
pydantic (typer builds a pydantic validator per option) before a command runs — ~50 ms of
every ``cvtsize`` process, and ~150 ms (~1.3× a whole ``python -c "import numpy"`` on this
machine) of a result-cache hit, which needs no pydantic (issue 22;
tests/benchmarks/cold_start.py, check_cache.py).
What cvtsize's commands declare is small: flags and ``--x/--no-x`` pairs; str, int, float,
Path and Enum values; two-value tuples; repeatable options; single, optional and variadic
arguments; ``min`` for whole numbers; a callback.

Types and records
-----------------
Exit(code)            ends a command with an exit code (cli.run returns it)
BadParameter(msg)     a callback's refusal: "Invalid value for '--x': msg", exit 2
echo(message, err)    a line on stdout (or stderr), flushed
Option / Argument     the declarations; Param the resolved parameter (kind, converter, arity)
params_of(fn)         → the Params of a command function, in signature order
"""
from __future__ import annotations

import enum
import sys
from pathlib import Path

from ..records import dataclass

REQUIRED = ...   # a declaration's default when the parameter must be given


class Exit(Exception):
    """End the command with ``code`` (0 unless given)."""

    def __init__(self, code: int = 0):
        super().__init__(code)
        self.exit_code = code


class BadParameter(Exception):
    """A value a callback refuses; the parser names the option."""


def echo(message="", err: bool = False) -> None:
    """``message`` and a newline on stdout (``err``: stderr), flushed; to a stream that is no
    terminal without ANSI escape sequences (as click.echo: a spec path or a value the user
    wrote may hold them)."""
    stream = sys.stderr if err else sys.stdout
    text = str(message)
    if "\x1b" in text and not _is_tty(stream):
        import re

        text = re.sub(r"\x1b\[[;?0-9]*[a-zA-Z]", "", text)
    stream.write(f"{text}\n")
    stream.flush()


def _is_tty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


@dataclass(frozen=True)
class Declared:
    """What a signature's default says (Option / Argument)."""

    kind: str                 # "option" or "argument"
    default: object
    decls: tuple = ()
    metavar: str | None = None
    help: str = ""
    callback: object = None
    min: int | None = None


def Option(default=None, *decls, metavar=None, help="", callback=None, min=None  # noqa: N802
           ) -> Declared:
    """An option: ``--name VALUE``, a flag (bool), or ``--x/--no-x``; ``callback(value)``
    may return another value or raise BadParameter."""
    return Declared("option", default, decls, metavar, help, callback, min)


def Argument(default=None, *, metavar=None, help="") -> Declared:  # noqa: N802
    """A positional argument; a list type takes the rest of them."""
    return Declared("argument", default, (), metavar, help)


@dataclass(frozen=True)
class Param:
    """A parameter as the parser and the help read it."""

    name: str                 # the function's parameter
    decl: Declared
    item: object              # the type of one value (bool, int, float, str, Path, an Enum)
    convert: object           # str → value (one item)
    arity: int                # values per occurrence (0: a flag)
    multiple: bool            # an option given again adds (a list); an argument takes the rest
    opts: tuple = ()          # option names that set it (for a flag: to True)
    secondary: tuple = ()     # --no-x: set a flag to False

    @property
    def choices(self) -> tuple:
        """An Enum's values (else none)."""
        enumerated = isinstance(self.item, type) and issubclass(self.item, enum.Enum)
        return tuple(m.value for m in self.item) if enumerated else ()

    @property
    def required(self) -> bool:
        return self.decl.default is REQUIRED

    @property
    def label(self) -> str:
        """How an error names it: ``'--jobs' / '-j'``, or the argument's metavar."""
        if self.decl.kind == "argument":
            return repr(self.decl.metavar or self.name.upper())
        return " / ".join(repr(o) for o in self.opts)


def _unwrap(tp):
    """(the item type, arity, multiple) of an annotation: Optional[X] is X; list[X] repeats;
    tuple[X, Y] takes two values (of one type)."""
    import types
    import typing

    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Union or origin is getattr(types, "UnionType", None):
        rest = [a for a in args if a is not type(None)]
        return _unwrap(rest[0])
    if origin in (list, tuple) and args:
        if origin is list:
            return args[0], 1, True
        return args[0], len(args), False
    return tp, 1, False


def _converter(tp):
    """str → value for one item of type ``tp`` (ValueError with the message otherwise)."""
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        def choice(text, _tp=tp):
            try:
                return _tp(text)
            except ValueError:
                raise ValueError(f"{text!r} is not one of "
                                 + ", ".join(repr(m.value) for m in _tp) + ".") from None
        return choice
    if tp is int:
        return _number(int, "integer")
    if tp is float:
        return _number(float, "float")
    if tp in (str, Path):
        return tp
    raise TypeError(f"a command-line value of type {tp!r}: declare str, int, float, Path, "
                    "an Enum, or a list, tuple or Optional of one")


def _number(kind, word):
    def convert(text):
        try:
            return kind(text)
        except ValueError:
            raise ValueError(f"{text!r} is not a valid {word}.") from None
    return convert


def _param(name, tp, decl: Declared) -> Param:
    item, arity, multiple = _unwrap(tp)
    if decl.kind == "argument":
        return Param(name, decl, item, _converter(item), 1, multiple)
    names = decl.decls or ("--" + name.replace("_", "-"),)
    first = names[0].split("/")
    opts = tuple(o.strip() for o in first[:1]) + tuple(names[1:])
    secondary = tuple(o.strip() for o in first[1:])
    if item is bool:
        return Param(name, decl, bool, bool, 0, False, opts, secondary)
    return Param(name, decl, item, _converter(item), arity, multiple, opts)


def params_of(fn) -> tuple:
    """The Params of a command function, in the order of its signature."""
    import inspect
    import typing

    hints = typing.get_type_hints(fn)
    out = []
    for name, p in inspect.signature(fn).parameters.items():
        if not isinstance(p.default, Declared):
            raise TypeError(f"{fn.__name__}({name}): declare it with Option() or Argument()")
        out.append(_param(name, hints.get(name, str), p.default))
    return tuple(out)
