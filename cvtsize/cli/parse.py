"""The command line's parser: a command's arguments → the keyword arguments of its function,
by click's rules (what the command line did under typer): options anywhere among the
arguments (a group's options stop at the command's name), ``--`` ends them; ``--name VALUE``,
``--name=VALUE``, ``-n VALUE``, ``-nVALUE``, ``-qv`` (flags together, ``-h`` among them); an
option's value is the next word even when it starts with ``-``; an option given twice keeps
the last (a list option keeps each); ``-h``/``--help`` shows the help, unless a word is wrong
(an unknown option, a missing value).  Then the values, as click processes them: the
options given in the order they were given, the arguments, the parameters not given in the
signature's order (a required one missing is the error) — each converted to its declared
type, checked against ``min``, then passed to its callback — and last, words left over.

Errors are Usage(message): cli/__init__.py prints the usage line, ``Try '… -h' for help.``
and ``Error: message``, and exits 2 — click's messages ("No such option: --bogus", "Missing
argument 'SPEC...'.", "Invalid value for '--jobs' / '-j': 0 is not in the range x>=1."),
the words the user typed shown with their control characters escaped.

Functions
---------
parse(params, argv)        → {name: value}; raises Help (``-h`` given) or Usage
split(params, argv, stop)  → Given: the options' words by name, in order, and the positional
                             words (``stop``: options end at the first positional, a group's)
shown(word)                a word as an error message shows it
"""
from __future__ import annotations

from collections import deque

from ..records import dataclass
from .params import BadParameter

HELP = ("-h", "--help")
_HELP = object()   # the help option's entry among the names


class Usage(Exception):
    """A usage error: the message after ``Error:``."""


class Help(Exception):
    """``-h``/``--help`` was given."""


@dataclass(frozen=True)
class Given:
    """What the words said: each option's words by name (a list option: one entry per
    occurrence), the names in the order first given ("help" among them where -h came), and
    the positional words."""

    values: dict
    order: list
    positional: list

    @property
    def helped(self) -> bool:
        return "help" in self.order


def shown(word: str) -> str:
    """``word`` with its control characters escaped (an error message never writes them)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(word))


def _lookup(params) -> dict:
    """option name → (Param, the value a flag name sets); the help option's names too."""
    names = {h: (_HELP, True) for h in HELP}
    for p in params:
        for o in p.opts:
            names[o] = (p, True)
        for o in p.secondary:
            names[o] = (p, False)
    return names


def _no_such(name: str, names) -> Usage:
    """click's message: a long option's near names as its possible options."""
    import difflib

    msg = f"No such option: {shown(name)}"
    if name.startswith("--"):
        close = difflib.get_close_matches(name, [n for n in names if n.startswith("--")])
        if close:
            msg += f" (Possible options: {', '.join(sorted(close))})"
    return Usage(msg)


def _take(p, name, attached, words) -> tuple:
    """The words an option takes: its attached value (``--x=v``, ``-xv``) first, then the next
    words as many as it takes."""
    if attached is not None:
        words.appendleft(attached)
    if len(words) < p.arity:
        need = "an argument" if p.arity == 1 else f"{p.arity} arguments"
        raise Usage(f"Option '{name}' requires {need}.")
    return tuple(words.popleft() for _ in range(p.arity))


def _set(p, name, flag, attached, words, state) -> None:
    """One option name's effect on ``state`` (values, order)."""
    values, order = state
    if p is _HELP:
        if attached is not None:
            raise Usage(f"Option '{name}' does not take a value.")
        if "help" not in order:   # its place among the eager options (cli: --version)
            order.append("help")
        return
    if p.arity == 0:
        if attached is not None:
            raise Usage(f"Option '{name}' does not take a value.")
        values[p.name] = flag
    else:
        taken = _take(p, name, attached, words)
        if p.multiple:
            values.setdefault(p.name, []).append(taken)
        else:
            values[p.name] = taken
    if p.name not in order:
        order.append(p.name)


def _option(word, words, names, state) -> None:
    """Record one option word (and the values it takes)."""
    if word.startswith("--"):
        name, eq, attached = word.partition("=")
        if name not in names:
            raise _no_such(name, names)
        p, flag = names[name]
        _set(p, name, flag, attached if eq else None, words, state)
        return
    for i, ch in enumerate(word[1:], 1):   # -qv, -fjson, -qh
        name = "-" + ch
        if name not in names:
            raise _no_such(name, names)
        p, flag = names[name]
        if p is _HELP or p.arity == 0:
            _set(p, name, flag, None, words, state)
            continue
        _set(p, name, flag, word[i + 1:] or None, words, state)
        return


def split(params, argv, stop: bool = False) -> Given:
    """The words of ``argv`` sorted into options and positional words."""
    names, words = _lookup(params), deque(argv)
    state = ({}, [])
    positional = []
    while words:
        word = words.popleft()
        if word == "--":
            positional += words
            break
        if word.startswith("-") and len(word) > 1:
            _option(word, words, names, state)
        else:
            positional.append(word)
            if stop:
                positional += words
                break
    return Given(state[0], state[1], positional)


def _arguments(params, positional) -> tuple:
    """({argument: its words}, the words left over): one word each, the rest to a list
    argument."""
    args = [p for p in params if p.decl.kind == "argument"]
    out, rest = {}, list(positional)
    for k, p in enumerate(args):
        if p.multiple:
            after = sum(1 for q in args[k + 1:] if not q.multiple)
            n = max(len(rest) - after, 0)
            if n:
                out[p.name] = [(w,) for w in rest[:n]]
            rest = rest[n:]
        elif rest:
            out[p.name] = (rest.pop(0),)
    return out, rest


def _convert(p, words):
    """One occurrence's words → its value (a tuple for an option of two values)."""
    try:
        values = tuple(p.convert(w) for w in words)
    except ValueError as exc:
        raise Usage(f"Invalid value for {p.label}: {shown(exc)}") from None
    bad = next((v for v in values if v < p.decl.min), None) if p.decl.min is not None else None
    if bad is not None:
        raise Usage(f"Invalid value for {p.label}: {bad} is not in the range x>={p.decl.min}.")
    return values if p.arity > 1 else values[0]


def _value(p, given: dict):
    if p.name not in given:
        if p.required:
            what = "argument" if p.decl.kind == "argument" else "option"
            raise Usage(f"Missing {what} {p.label}.")
        d = p.decl.default
        return list(d) if isinstance(d, list) else d
    got = given[p.name]
    if p.arity == 0:
        return got
    if p.multiple:
        return [_convert(p, w) for w in got]
    return _convert(p, got)


def parse(params, argv) -> dict:
    """The keyword arguments of the command for ``argv`` (the words after its name)."""
    given = split(params, argv)
    if given.helped:
        raise Help()
    args, extra = _arguments(params, given.positional)
    values = {**given.values, **args}
    order = [n for n in given.order if n != "help"] + [p.name for p in params if p.name in args]
    rank = {name: i for i, name in enumerate(order)}
    out = {}
    for p in sorted(params, key=lambda q: rank.get(q.name, len(rank))):
        value = _value(p, values)
        if p.decl.callback is not None:
            try:
                value = p.decl.callback(value)
            except BadParameter as exc:
                raise Usage(f"Invalid value for {p.label}: {exc}") from None
        out[p.name] = value
    if extra:
        s = "" if len(extra) == 1 else "s"
        raise Usage(f"Got unexpected extra argument{s} ({' '.join(map(shown, extra))})")
    return {p.name: out[p.name] for p in params}
