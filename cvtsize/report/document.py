"""What a command hands to the output layer, and the one JSON envelope of every command.

A command builds a Document and the format chosen with ``--format`` renders it
(report/formats/: each format module lists the kinds it renders in ``RENDERS``).

Document
--------
command    the command that made it: check, simulate, identify, diff (sweep, size, …)
kind       what ``body`` is, which picks the renderer of the format:
             "outcomes"  list[results.Outcome], one per spec (check)
             "tables"    a Tables: one result as titled tables (simulate, identify, diff, …)
body       the kind's object; None when the command produced no result (errors only: text
           and markdown write nothing, JSON writes the envelope with the errors)
exit_code  the process's exit code
errors     every spec error the command reported (spec.SpecError: file, line, path, message)
strict     whether model-validity warnings fail the run (--strict)
payload    the command's own JSON keys (kind "tables"; "outcomes" makes its own from the runs)

Functions
---------
envelope(doc, payload)   → the JSON document: the payload's keys first, then the envelope's
                           ``strict``, ``errors``, ``exit_code``, ``command``, ``version`` (a key
                           the payload already has keeps its place and takes the envelope's value)
error_record(e)          → ``{file, line, path, message}`` (line null when unknown)
"""
from __future__ import annotations

from typing import Any

from .. import __version__
from ..records import dataclass


@dataclass(frozen=True)
class Tables:
    """One result as titled tables (report.tables.Table), as text and markdown show them."""

    title: str                     # markdown: the "## title" heading
    tables: list                   # report.tables.Table, in order
    lead: tuple = ()               # markdown: paragraphs under the heading
    text_lead: tuple = ()          # text: lines before the tables
    budget: int | None = None      # markdown: stay under this many characters (say what is left out)
    verdict: str | None = None     # "PASSED …" / "FAILED …": the first line of text and markdown


@dataclass(frozen=True)
class Document:
    """A command's output before it is rendered (see the module's doc)."""

    command: str
    kind: str
    body: Any
    exit_code: int
    errors: tuple = ()
    strict: bool = False
    payload: dict | None = None


def error_record(e) -> dict:
    return {"file": e.file, "line": e.line or None, "path": e.path, "message": e.message}


def envelope(doc: Document, payload: dict) -> dict:
    """The payload with the envelope's keys (the same for every command)."""
    out = dict(payload)
    out["strict"] = doc.strict
    out["errors"] = [error_record(e) for e in doc.errors]
    out["exit_code"] = doc.exit_code
    out["command"] = doc.command
    out["version"] = __version__
    return out
