"""Presenter of the waivers' result: each waiver, its reason and what it waived.
Registered for ``WaiversResult``; reads the result only."""
from __future__ import annotations

from ...waivers import WaiversResult
from ..tables import Table
from . import register


def tables(res) -> list[Table]:
    body = [[p, r, e or "–", o or "–", s, ", ".join(ids) if ids else "(nothing)"]
            for p, r, e, o, s, ids in res.rows]
    return [Table("Waivers: accepted findings", ["check", "reason", "expires", "owner",
                                                 "source", "waived"], body)]


register(WaiversResult, tables=tables)
