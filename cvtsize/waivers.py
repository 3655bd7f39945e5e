"""Waivers: accepted findings, each with its reason (the spec's ``waive:``, or ``--ignore``).

A waiver names a check id or an fnmatch pattern (``clamping.kappa_range.*``) that writes
out its stage and the start of its family (``clamping.k…``), so that no waiver accepts
everything (``*``, model-validity warnings included) or a whole stage (``clamping.*``); such
a pattern is a spec error at its line (``--ignore``: a usage error). A failing
check it matches is *waived*: it stays failed (``passed`` false) and carries the waiver,
every output shows it as waived with the reason, and it no longer fails the run. Two
findings about the waivers themselves, in a ``waivers`` stage after the others:

* ``waive.<n>.in_force`` (error): fails when the waiver's ``expires`` date has passed; the
  checks it matches are then not waived;
* ``waive.<n>.used`` (warning): fails when it matches no failing check (a stale waiver, or a
  mistyped pattern: the message names the closest check ids of the run).

"Today" is the date the run starts, or ``CVTSIZE_TODAY`` (YYYY-MM-DD) when set (a pinned
date for reproducible CI runs and tests).

Functions
---------
today()                         → datetime.date
pattern_problem(pattern)        → why ``pattern`` may not be a waiver's (None when it may)
collect(loaded, ignore)         → [Waiver]   the spec's, then the command line's (SpecErrors
                                  for a pattern that names no check or family)
apply(stages, waivers, today)   → (stages with waived checks, the waivers StageOutput or None)
"""
from __future__ import annotations

import dataclasses
import datetime
import difflib
import fnmatch
import os
import re
from dataclasses import field

from .records import dataclass
from .results import StageOutput, StageResult, make_check


@dataclass(frozen=True)
class Waiver:
    pattern: str
    reason: str
    expires: datetime.date | None = None
    owner: str | None = None
    source: str = "spec"            # "spec" (waive[i]), "--ignore" or "pyproject.toml [tool.cvtsize]"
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


#: a check id's stage and the start of its family, written out (``clamping.rated_*``)
_FAMILY = re.compile(r"^[^*?\[\].]+\.[^*?\[\].]")


def pattern_problem(pattern: str) -> str | None:
    """Why ``pattern`` may not waive (it names no check or family), or None."""
    if _FAMILY.match(pattern):
        return None
    return (f"'{pattern}' names no check or family: write the check id, or a pattern that "
            "writes out its stage and the start of its family (e.g. 'clamping.kappa_range.*', "
            "'control.outer.*_sensitivity'); a waiver never accepts everything or a whole stage")


def collect(loaded, ignore=()) -> list[Waiver]:
    """The spec's waivers, then the command line's; SpecErrors (at the waiver's line) for a
    pattern that names no check or family."""
    from .spec.errors import SpecError, SpecErrors

    out, errors = [], []
    for i, w in enumerate(getattr(loaded.spec, "waive", []) or []):
        path = f"waive[{i}]"
        line = loaded.line(("waive", i, "check"))
        bad = pattern_problem(w.check)
        if bad:
            errors.append(SpecError(loaded.path, line, f"{path}.check", bad))
        out.append(Waiver(w.check, w.reason, w.expires, w.owner, "spec", path,
                          loaded.line(("waive", i))))
    if errors:
        raise SpecErrors(errors)
    for p in ignore:    # a pattern (--ignore), or (pattern, source) ([tool.cvtsize] ignore)
        pattern, source = (p, "--ignore") if isinstance(p, str) else tuple(p)
        reason = ("--ignore on the command line" if source == "--ignore" else
                  f"ignore in {source}")
        out.append(Waiver(pattern, reason, source=source))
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
    return dataclasses.replace(c, spec_line=w.line)   # --ignore: no line of the spec


def _unused(w, ids) -> str:
    """What a waiver that matches no failing check should do, with the closest ids."""
    who = {"spec": f"waiver '{w.pattern}'", "--ignore": f"--ignore '{w.pattern}'"}.get(
        w.source, f"ignore '{w.pattern}' ({w.source})")
    matched = [c for c in ids if w.matches(c)]
    if matched:
        return (f"{who} matches {len(matched)} check(s) that pass: remove it (nothing left to "
                "accept)")
    close = difflib.get_close_matches(w.pattern, sorted(ids), n=3, cutoff=0.6)
    hint = (" (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)") if close else ""
    return f"{who} matches no check of this run{hint}: correct its pattern, or remove it"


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
    ids = [c.id for s in stages for c in s.checks]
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
                                     "check(s)" if hits[id(w)] else _unused(w, ids)))
        rows.append((w.pattern, w.reason, w.expires.isoformat() if w.expires else None, w.owner,
                     w.source if w.source != "spec" else f"spec line {w.line}", hits[id(w)]))
    return out, StageOutput("waivers", "Waivers", WaiversResult(rows), findings)
