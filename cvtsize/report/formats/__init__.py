"""Output formats of every command: one module per format in this package.

A command builds a report.document.Document (its ``kind`` says what its body is) and the
format chosen with ``--format`` renders it.  A format module declares

    NAME                    the --format value
    ORDER                   its place in the help and in the list of choices
    HELP                    one line
    SPEC_ERRORS_ON_STDERR   False when the format carries the spec errors itself (GitHub
                            annotations); else the command prints them on stderr as well
    RENDERS                 {kind: write(doc, opts, out)}: the kinds of document it renders,
                            each written to the text stream ``out``; ``opts`` is an Options
    reads_results(opts)     optional: False when, with these options, it reads only the
                            checks of the runs (never a stage's result): `check` then loads
                            a cached run without its results (default: True)

A command offers, for ``--format``, the formats that render its document's kind
(``names(kind)``).  Every module of this package is a format (docs/architecture.md: "add an
output format"); a new kind of document is one renderer more in the formats that draw it.

Functions
---------
formats(kind=None)         name → module, in ORDER (only those that render ``kind``)
names(kind)                the --format choices for documents of ``kind``
get(name)                  the module of a format
reads_results(name, opts)  whether format ``name`` reads the stage results (see above)
write(doc, name, opts, out)   render ``doc`` in format ``name``
"""
from __future__ import annotations

import pkgutil
from importlib import import_module

from ...records import dataclass


@dataclass(frozen=True)
class Options:
    strict: bool = False        # model-validity warnings fail the run
    verbosity: int = 0          # -1: -q (verdict and failures), 0: summary, 1: -v (every table)
    color: str = "auto"         # auto | always | never
    width: int | None = None    # text: the width to lay out at (None: the terminal's, COLUMNS)
    summary: bool = False       # markdown: the short form that fits a PR comment (--summary)

_FORMATS: dict | None = None


def formats(kind: str | None = None) -> dict:
    global _FORMATS
    if _FORMATS is None:
        mods = [import_module(f"{__name__}.{m.name}") for m in pkgutil.iter_modules(__path__)
                if not m.name.startswith("_")]
        _FORMATS = {m.NAME: m for m in sorted(mods, key=lambda m: (m.ORDER, m.NAME))}
    if kind is None:
        return _FORMATS
    return {n: m for n, m in _FORMATS.items() if kind in m.RENDERS}


def names(kind: str) -> tuple:
    return tuple(formats(kind))


def get(name: str):
    return formats()[name]


def reads_results(name: str, opts: Options) -> bool:
    fn = getattr(get(name), "reads_results", None)
    return True if fn is None else bool(fn(opts))


def write(doc, name: str, opts: Options, out) -> None:
    """Render ``doc`` in format ``name`` to ``out`` (a ValueError for a kind it does not draw)."""
    render = get(name).RENDERS.get(doc.kind)
    if render is None:
        raise ValueError(f"format {name!r} does not render {doc.kind!r} documents")
    render(doc, opts, out)
