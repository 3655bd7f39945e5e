"""Waivers: accepted findings, each with its reason (the spec's ``waive:``, or ``--ignore``).

A waiver names a check id or an fnmatch pattern (``clamping.kappa_range.*``). A failing
check it matches is *waived*: it stays failed (``passed`` false) and carries the waiver,
every output shows it as waived with the reason, and it no longer fails the run. Two
findings about the waivers themselves, in a ``waivers`` stage after the others:

* ``waive.<n>.in_force`` (error): fails when the waiver's ``expires`` date has passed; the
  checks it matches are then not waived;
* ``waive.<n>.used`` (warning): fails when it matches no failing check (a stale waiver).

"Today" is the date the run starts, or ``CVTSIZE_TODAY`` (YYYY-MM-DD) when set (a pinned
date for reproducible CI runs and tests).

Functions
---------
today()                         → datetime.date
collect(loaded, ignore)         → [Waiver]   the spec's, then the command line's
apply(stages, waivers, today)   → (stages with waived checks, the waivers StageOutput or None)
"""
from __future__ import annotations

import dataclasses
import datetime
import fnmatch
import os
from dataclasses import dataclass, field

from .results import StageOutput, StageResult, make_check


@dataclass(frozen=True)
class Waiver:
    pattern: str
    reason: str
    expires: datetime.date | None = None
    owner: str | None = None
    source: str = "spec"            # "spec" (waive[i]) or "--ignore"
    spec_path: str = ""             # waive[i] in the spec
    line: int = 0

    def matches(self, check_id: str) -> bool:
        return fnmatch.fnmatchcase(check_id, self.pattern)

    def record(self) -> dict:
        """What a waived check carries (JSON: ``waiver``)."""
        return {"pattern": self.pattern, "reason": self.reason,
                "expires": self.expires.isoformat() if self.expires else None,
                "owner": self.owner, "source": self.source, "line": self.line or None}


def today() -> datetime.date:
    pinned = os.environ.get("CVTSIZE_TODAY")
    return datetime.date.fromisoformat(pinned) if pinned else datetime.date.today()


def collect(loaded, ignore=()) -> list[Waiver]:
    out = []
    for i, w in enumerate(getattr(loaded.spec, "waive", []) or []):
        path = f"waive[{i}]"
        out.append(Waiver(w.check, w.reason, w.expires, w.owner, "spec", path,
                          loaded.line(("waive", i))))
    out += [Waiver(p, "--ignore on the command line", source="--ignore") for p in ignore]
    return out


@dataclass
class WaiversResult(StageResult):
    """The run's waivers and what each one waived."""
    rows: list = field(default_factory=list)     # (pattern, reason, expires, owner, source, ids)


def _finding(kind, i, w, passed, message):
    cid = f"waive.{i}.{kind}"
    c = make_check(cid, "waivers", passed=passed, value=None, limit=None, unit="-",
                   severity="error" if kind == "in_force" else "warning", message=message,
                   spec_path=w.spec_path)
    return dataclasses.replace(c, spec_line=w.line or 1)


def apply(stages, waivers, day):
    """Mark the failing checks the live waivers match; the waivers stage (None without any)."""
    if not waivers:
        return stages, None
    live = [w for w in waivers if w.expires is None or w.expires >= day]
    hits = {id(w): [] for w in waivers}
    out = []
    for s in stages:
        checks = []
        for c in s.checks:
            w = next((w for w in live if not c.passed and w.matches(c.id)), None)
            if w is not None:
                hits[id(w)].append(c.id)
                c = dataclasses.replace(c, waiver=w.record())
            checks.append(c)
        out.append(dataclasses.replace(s, checks=checks))
    findings, rows = [], []
    for i, w in enumerate(waivers):
        expired = w not in live
        findings.append(_finding("in_force", i, w, not expired,
                                 f"waiver '{w.pattern}' ({w.reason}) expired on {w.expires}: "
                                 "the checks it matches fail again" if expired else
                                 f"waiver '{w.pattern}' is in force"
                                 + (f" until {w.expires}" if w.expires else "")))
        if not expired:
            findings.append(_finding("used", i, w, bool(hits[id(w)]),
                                     f"waiver '{w.pattern}' waives {len(hits[id(w)])} failing "
                                     "check(s)" if hits[id(w)] else
                                     f"waiver '{w.pattern}' matches no failing check: remove "
                                     "it, or correct its pattern"))
        rows.append((w.pattern, w.reason, w.expires.isoformat() if w.expires else None, w.owner,
                     w.source if w.source != "spec" else f"spec line {w.line}", hits[id(w)]))
    return out, StageOutput("waivers", "Waivers", WaiversResult(rows), findings)
