"""Presenter of the plausibility stage's result: the values outside their usual range, or how
many were compared.  Registered for ``PlausibilityResult``; reads the result only."""
from __future__ import annotations

from ...stages.plausibility import PlausibilityResult
from ..tables import Table
from . import register


def tables(res) -> list[Table]:
    if not res.rows:
        return [Table("Usual ranges", ["spec values compared", "outside their usual range"],
                      [[res.compared, 0]])]
    return [Table("Values outside their usual range", ["spec path", "value", "usual range",
                                                       "source"], [list(r) for r in res.rows])]


register(PlausibilityResult, tables=tables)
