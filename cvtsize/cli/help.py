"""Help as click, ruff and pytest write it, through the command class typer takes (``cls=``).

typer writes a required argument as ``{SPEC...}...`` in the usage line and adds its Python
type next to it in the help (``SPEC... <list[str]>``); PlainCommand writes the argument's
metavar (``SPEC...``, ``[PATH]``) or its name in capitals, and no type.  An option shows its
metavar (every option of cvtsize declares one); one without a metavar shows its name in
capitals (``--slip-lines SLIP_LINES``), never a Python type.
"""
from __future__ import annotations

import typer.core


def argument_label(param) -> str:
    """``SPEC...`` / ``[PATH]``: the metavar, else the name in capitals (optional in brackets,
    ``...`` when it takes several values)."""
    if param.metavar:
        return param.metavar
    name = (param.name or "").upper()
    name = name if param.required else f"[{name}]"
    return name + ("..." if param.nargs != 1 else "")


def _option_record(param, record):
    """An option's help record with its metavar, or its name in capitals, as the value."""
    if param.metavar or getattr(param, "is_flag", False) or getattr(param, "count", False):
        return record
    opts = sorted(param.opts, key=lambda o: len(o) - len(o.lstrip("-")))
    label = " ".join([(param.name or "").upper()] * max(param.nargs, 1))
    return f"{', '.join(opts)} {label}", record[1]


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


class PlainCommand(typer.core.TyperCommand):
    """A typer command whose usage line and help read as click's (see the module's doc); its
    summary in ``cvtsize -h`` is its first sentence, never cut (click cuts at 45 characters
    or at the first period, "(eq." included)."""

    def get_short_help_str(self, limit: int = 45) -> str:
        return self.short_help or first_sentence(self.help or "")

    def collect_usage_pieces(self, ctx):
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                pieces.append(argument_label(param))
            else:
                pieces.extend(param.get_usage_pieces(ctx))
        return pieces

    def format_options(self, ctx, formatter) -> None:
        args, opts = [], []
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None:
                continue
            if param.param_type_name == "argument":
                args.append((argument_label(param), record[1]))
            elif param.param_type_name == "option":
                opts.append(_option_record(param, record))
        for title, rows in (("Arguments", args), ("Options", opts)):
            if rows:
                with formatter.section(title):
                    formatter.write_dl(rows)
