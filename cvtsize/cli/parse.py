"""The command line's parser: a command's arguments → the keyword arguments of its function,
by click's rules (what the command line did under typer): options anywhere among the
arguments, ``--`` ends them; ``--name VALUE``, ``--name=VALUE``, ``-n VALUE``, ``-nVALUE``,
``-qv`` (flags together); an option's value is the next word even when it starts with ``-``;
a flag given twice keeps the last; ``-h``/``--help`` anywhere shows the help (unless a word
before it is wrong).  Values are converted after parsing, in the signature's order: the
declared type, ``min``, then the option's callback.

Errors are Usage(message): cli/__init__.py prints the usage line, ``Try '… -h' for help.``
and ``Error: message``, and exits 2 — the messages are click's ("No such option: --bogus",
"Missing argument 'SPEC...'.", "Invalid value for '--jobs' / '-j': 0 is not in the range
x>=1.").

Functions
---------
parse(params, argv)   → {name: value}; raises Help (``-h`` given) or Usage
"""
from __future__ import annotations

from .params import BadParameter

HELP = ("-h", "--help")


class Usage(Exception):
    """A usage error: the message after ``Error:``."""


class Help(Exception):
    """``-h``/``--help`` was given."""


def _lookup(params) -> dict:
    """option name → (Param, the value a flag name sets)."""
    names = {}
    for p in params:
        for o in p.opts:
            names[o] = (p, True)
        for o in p.secondary:
            names[o] = (p, False)
    return names


def _no_such(name: str, names) -> Usage:
    import difflib

    close = difflib.get_close_matches(name, [n for n in list(names) + ["--help"]
                                             if n.startswith("--")])
    msg = f"No such option: {name}"
    if len(close) == 1:
        msg += f" Did you mean {close[0]}?"
    elif close:
        msg += f" (Possible options: {', '.join(sorted(close))})"
    return Usage(msg)


def _take(p, name, attached, words) -> tuple:
    """The words an option takes: its attached value (``--x=v``, ``-xv``) or the next ones."""
    if attached is not None:
        if p.arity != 1:
            raise Usage(f"Option '{name}' requires {p.arity} arguments.")
        return (attached,)
    if len(words) < p.arity:
        need = "an argument" if p.arity == 1 else f"{p.arity} arguments"
        raise Usage(f"Option '{name}' requires {need}.")
    taken = tuple(words[:p.arity])
    del words[:p.arity]
    return taken


def _option(word, words, names, given) -> None:
    """Record one option word (and the values it takes) in ``given``."""
    if word.startswith("--"):
        name, eq, attached = word.partition("=")
        if name not in names:
            raise _no_such(name, names)
        p, flag = names[name]
        if p.arity == 0:
            if eq:
                raise Usage(f"Option '{name}' does not take a value.")
            given[p.name] = flag
            return
        _store(p, _take(p, name, attached if eq else None, words), given)
        return
    for i, ch in enumerate(word[1:], 1):   # -qv, -fjson
        name = "-" + ch
        if name not in names:
            raise _no_such(name, names)
        p, flag = names[name]
        if p.arity == 0:
            given[p.name] = flag
            continue
        rest = word[i + 1:]
        _store(p, _take(p, name, rest or None, words), given)
        return


def _store(p, values, given) -> None:
    if p.multiple:
        given.setdefault(p.name, []).append(values)
    else:
        given[p.name] = values


def _split(params, argv) -> tuple:
    """(options given: name → words, the positional words); Help when -h was given."""
    names, given, positional = _lookup(params), {}, []
    words, helped = list(argv), False
    while words:
        word = words.pop(0)
        if word == "--":
            positional += words
            break
        if word in HELP:
            helped = True
        elif word.startswith("-") and len(word) > 1:
            _option(word, words, names, given)
        else:
            positional.append(word)
    if helped:
        raise Help()
    return given, positional


def _arguments(params, positional) -> dict:
    """The positional words, by argument: one each, the rest to a list argument."""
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
    if rest:
        s = "" if len(rest) == 1 else "s"
        raise Usage(f"Got unexpected extra argument{s} ({' '.join(rest)})")
    return out


def _convert(p, words):
    """One occurrence's words → its value (a tuple for an option of two values)."""
    try:
        values = tuple(p.convert(w) for w in words)
    except ValueError as exc:
        raise Usage(f"Invalid value for {p.label}: {exc}") from None
    if p.decl.min is not None and any(v < p.decl.min for v in values):
        bad = next(v for v in values if v < p.decl.min)
        raise Usage(f"Invalid value for {p.label}: {bad} is not in the range x>={p.decl.min}.")
    return values if p.arity > 1 else values[0]


def _value(p, given):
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
    given, positional = _split(params, argv)
    given.update(_arguments(params, positional))
    out = {}
    for p in sorted(params, key=lambda q: not q.decl.is_eager):
        value = _value(p, given)
        if p.decl.callback is not None:
            try:
                value = p.decl.callback(value)
            except BadParameter as exc:
                raise Usage(f"Invalid value for {p.label}: {exc}") from None
        out[p.name] = value
    return out

