"""Help as click, ruff and pytest write it: the usage line, the help text rewrapped to the
terminal (at most 100 columns), the Arguments and Options as definition lists, each option
with its metavar (or its name in capitals, never a Python type) and ``[default: …]``,
``[x>=1]``, ``[required]`` — the layout and the wrapping rules of click's HelpFormatter
(``wrap_text``, ``write_dl``: a first column of at most 30 characters, two spaces), which the
command line used before it dropped typer (cli/params.py says why).  ``wrap``,
``definitions`` and ``usage_line`` follow click 8's ``formatting.py`` (BSD-3-Clause,
© Pallets), rewritten on the standard library's textwrap; tests/test_parse.py and
tests/test_review.py read the help they write.

Functions
---------
width()                                   the help's width: the terminal's (COLUMNS) less 2,
                                          at most 98, at least 50
command_help(prog, name, fn, params)      the help of one command
group_help(prog, commands, doc, params)   ``cvtsize -h``: its options and every command's
                                          first sentence
usage_line(prog, pieces, w)               ``Usage: PROG PIECES``, wrapped to ``w``
pieces(params)                            ``[OPTIONS]`` and a command's arguments
first_sentence(text)                      a command's summary in ``cvtsize -h``
"""
from __future__ import annotations

import inspect
import textwrap

MAX_WIDTH = 100
HELP_ROW = ("-h, --help", "Show this message and exit.")
GROUP_PIECES = "[OPTIONS] COMMAND [ARGS]..."   # `cvtsize`'s own usage line


def width() -> int:
    import shutil

    return max(min(shutil.get_terminal_size().columns, MAX_WIDTH) - 2, 50)


def _wrapper(w, first, rest):
    return textwrap.TextWrapper(w, initial_indent=first, subsequent_indent=rest,
                                replace_whitespace=False)


def wrap(text: str, w: int, indent: str = "") -> str:
    """click's ``wrap_text(preserve_paragraphs=True)``: paragraphs (blank-line separated)
    rewrapped, each keeping its first line's indentation; a paragraph after a line of ``\\b``
    is indented only."""
    paragraphs, buf, lead = [], [], None
    for line in text.expandtabs().splitlines() + [""]:
        if line:
            if lead is None:
                lead = len(line) - len(line.lstrip())
                line = line.lstrip()
            buf.append(line)
            continue
        if buf:
            raw = buf[0].strip() == "\b"
            paragraphs.append((lead or 0, raw, "\n".join(buf[1:]) if raw else " ".join(buf)))
        buf, lead = [], None
    out = []
    for lead, raw, body in paragraphs:
        first = indent + " " * lead
        if raw:
            out.append("\n".join(first + ln for ln in body.splitlines()))
        else:
            out.append(_wrapper(w, first, first).fill(body))
    return "\n\n".join(out)


def definitions(rows, w: int, indent: int = 2) -> list:
    """click's ``write_dl``: the lines of a two-column list."""
    first_col = min(max(len(a) for a, _ in rows), 30) + 2
    lines = []
    for first, second in rows:
        head = " " * indent + first
        if not second:
            lines.append(head)
            continue
        wrapped = wrap(second, max(w - first_col - 2, 10)).splitlines() or [""]
        if len(first) <= first_col - 2:
            head += " " * (first_col - len(first))
        else:
            lines.append(head)
            head = " " * (first_col + indent)
        lines.append(head + wrapped[0])
        lines.extend(" " * (first_col + indent) + ln for ln in wrapped[1:])
    return lines


def usage_line(prog: str, pieces: str, w: int) -> str:
    """click's ``write_usage``: ``Usage: PROG PIECES``, wrapped under itself."""
    prefix = f"Usage: {prog} "
    if w >= len(prefix) + 20:
        return _wrapper(w, prefix, " " * len(prefix)).fill(pieces)
    pad = " " * (len("Usage: ") + 4)
    return prefix + "\n" + _wrapper(w, pad, pad).fill(pieces)


def argument_label(p) -> str:
    """``SPEC...`` / ``[PATH]``: the metavar, else the name in capitals (optional in brackets,
    ``...`` when it takes the rest)."""
    if p.decl.metavar:
        return p.decl.metavar
    name = p.name.upper() if p.required else f"[{p.name.upper()}]"
    return name + ("..." if p.multiple else "")


def pieces(params) -> str:
    """The usage line after the command's name: ``[OPTIONS]`` and the arguments."""
    return " ".join(["[OPTIONS]"] + [argument_label(p) for p in params
                                     if p.decl.kind == "argument"])


def _default_text(p) -> str:
    d = p.decl.default
    if d is None or d is ... or (p.arity == 0 and not p.secondary and not d):
        return ""
    if p.arity == 0:   # --x/--no-x: the name that is the default; a lone flag on: True
        return (p.opts if d else p.secondary)[0].lstrip("-") if p.secondary else str(d)
    if isinstance(d, (list, tuple)):
        return ", ".join(str(getattr(x, "value", x)) for x in d)
    return '""' if d == "" else str(getattr(d, "value", d))


def _extra(p) -> str:
    """``[default: X; x>=1; required]`` (what click shows with typer's show_default)."""
    extra = []
    shown = _default_text(p)
    if shown:
        extra.append(f"default: {shown}")
    if p.decl.min is not None:
        extra.append(f"x>={p.decl.min}")
    if p.required:
        extra.append("required")
    return f"[{'; '.join(extra)}]" if extra else ""


def _help_cell(p) -> str:
    text, extra = p.decl.help, _extra(p)
    return f"{text}  {extra}" if text and extra else (text or extra)


def option_label(p) -> str:
    """``-f, --format FORMAT``, ``--strict / --no-strict``: short names first."""
    def names(opts):
        return ", ".join(sorted(opts, key=lambda o: len(o) - len(o.lstrip("-"))))

    label = names(p.opts)
    if p.secondary:
        label += " / " + names(p.secondary)
    if p.arity:
        meta = p.decl.metavar or " ".join([p.name.upper()] * p.arity)
        label += " " + meta
    return label


def command_help(prog: str, name: str, fn, params) -> str:
    """The whole ``cvtsize NAME -h``."""
    w = width()
    parts = [usage_line(f"{prog} {name}", pieces(params), w)]
    doc = inspect.getdoc(fn) or ""
    if doc:
        parts.append(wrap(doc.partition("\f")[0], w, "  "))
    args = [(argument_label(p), _help_cell(p)) for p in params if p.decl.kind == "argument"]
    for title, rows in (("Arguments", args), ("Options", _option_rows(params))):
        if rows:
            parts.append("\n".join([f"{title}:"] + definitions(rows, w)))
    return "\n\n".join(parts) + "\n"


def _option_rows(params) -> list:
    """The Options list: each option's label and help, then -h."""
    return [(option_label(p), _help_cell(p)) for p in params
            if p.decl.kind == "option"] + [HELP_ROW]


def group_help(prog: str, commands, doc: str, params) -> str:
    """``cvtsize -h``: the usage, the tool's line, its options (``params``) and the commands'
    summaries."""
    w = width()
    rows = [(c.__name__, first_sentence(inspect.getdoc(c) or "")) for c in commands]
    return "\n\n".join([usage_line(prog, GROUP_PIECES, w), wrap(doc, w, "  "),
                        "\n".join(["Options:"] + definitions(_option_rows(params), w)),
                        "\n".join(["Commands:"] + definitions(rows, w))]) + "\n"


def first_sentence(text: str) -> str:
    """The first sentence of ``text``'s first paragraph, whole: it ends at a period outside
    parentheses ("(eq. 2.23 / 3.30)" does not end it), wherever it ends."""
    para = " ".join((text or "").strip().split("\n\n")[0].split())
    depth = 0
    for i, ch in enumerate(para):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if ch == "." and depth <= 0 and (i + 1 == len(para) or para[i + 1] == " "):
            return para[:i + 1]
    return para
