"""The markdown summary of a check (``check -f markdown --summary``): what a pull-request
comment holds (GitHub takes 65 536 characters) — the verdict, the failed checks with what would
pass, the warnings by family, the waived checks by waiver, a count per stage; no stage tables.

Several specs: a table of their verdicts and a totals line first, then one section per spec.
The whole stays under ``BUDGET`` characters: a list longer than ``LIST_MAX`` entries ends with
how many more there are, and a spec section that would pass the budget is left out, with a
line that says how many and how to see them.

Functions
---------
render(outcomes, strict) → markdown
"""
from __future__ import annotations

#: characters a summary stays under (a GitHub comment holds 65 536; room for a heading of the
#: workflow's own)
BUDGET = 60_000
#: entries of one list (failed, warnings, waived) before "and n more"
LIST_MAX = 40


def _code(s) -> str:
    return f"`{s}`"


def _line(run, c) -> str:
    return f"line {c.spec_line}" if c.spec_line else "not in the spec"


def _capped(items, render, cap=LIST_MAX) -> list[str]:
    out = [render(x) for x in items[:cap]]
    if len(items) > cap:
        out.append(f"- and {len(items) - cap} more (`cvtsize check` shows every one)")
    return out


def _failed(cap, run, failed) -> list[str]:
    from .hints import hint
    from .tables import check_value

    def one(c):
        v = check_value(c)
        h = hint(c, run)
        return (f"- {_code(c.id)} ({_line(run, c)}): {v + ' — ' if v else ''}{c.message}"
                + (f"\n  - **what would pass:** {h}" if h else ""))

    return [f"### Failed ({len(failed)})", ""] + _capped(failed, one, cap) + [""]


def _warnings(cap, run, warns) -> list[str]:
    from .terminal import family

    groups: dict = {}
    for c in warns:
        groups.setdefault(family(c.id), []).append(c)

    def one(item):
        fam, cs = item
        n = f"{len(cs)} checks, " if len(cs) > 1 else ""
        return f"- {_code(fam)} ({n}{_line(run, cs[0])}): {cs[0].message}"

    return ([f"### Warnings ({len(warns)}): model validity, by family", ""]
            + _capped(list(groups.items()), one, cap) + [""])


def _waived(cap, run, waived) -> list[str]:
    groups: dict = {}
    for c in waived:
        groups.setdefault((c.waiver["pattern"], c.waiver["reason"], c.waiver.get("line")),
                          []).append(c)

    def one(item):
        (pattern, reason, line), cs = item
        n = f"{len(cs)} checks, " if len(cs) > 1 else ""
        where = f"line {line}" if line else "not in the spec"
        return f"- {_code(pattern)} ({n}{where}): {reason}"

    return ([f"### Waived ({len(waived)}), by waiver", ""]
            + _capped(list(groups.items()), one, cap) + [""])


def _stages(run, strict) -> list[str]:
    rows = ["| stage | checks | failed | warnings | waived |", "| --- | --- | --- | --- | --- |"]
    for s in run.stages:
        bad = sum(1 for c in s.checks if c.status == "FAIL" or (strict and c.status == "warn"))
        warn = sum(1 for c in s.checks if c.status == "warn")
        wv = sum(1 for c in s.checks if c.status == "waived")
        rows.append(f"| {s.name} | {len(s.checks)} | {bad} | {warn} | {wv} |")
    return rows + [""]


def spec_section(run, strict: bool, cap: int = LIST_MAX) -> str:
    failed, warns, waived = run.failed(strict), run.warnings(), run.waived()
    verdict = "FAILED" if failed else "PASSED"
    out = [f"## {verdict}: {run.spec_name or run.spec_path}", "",
           f"{_code(run.spec_path)} · {len(run.checks)} checks: {len(failed)} failed, "
           f"{len(warns)} warnings{' (failing: --strict)' if strict and warns else ''}, "
           f"{len(waived)} waived · cvtsize {run.version} · spec sha256 "
           f"{_code(run.spec_sha256[:12])}", ""]
    if failed:
        out += _failed(cap, run, failed)
    if warns and not strict:
        out += _warnings(cap, run, warns)
    if waived:
        out += _waived(cap, run, waived)
    out += _stages(run, strict)
    return "\n".join(out)


def render(outcomes, strict: bool = False) -> str:
    from .markdown import md_table
    from .tables import summary_table

    parts = []
    if len(outcomes) > 1:
        from .tables import totals

        parts.append("# cvtsize check\n\n" + md_table(summary_table(outcomes, strict))
                     + f"\n\n{totals(outcomes, strict)}\n")
    used = sum(len(p) + 1 for p in parts)
    runs = [o.run for o in outcomes if o.run is not None]
    for i, run in enumerate(runs):
        section = spec_section(run, strict)
        cap = LIST_MAX
        while len(section) > BUDGET - used - 300 and cap > 2 and i == 0:   # the first spec:
            cap //= 2                                                    # shorter lists
            section = spec_section(run, strict, cap)
        if used + len(section) + 300 > BUDGET:
            parts.append(f"{len(runs) - i} more specs are not shown: this comment would pass "
                         f"{BUDGET} characters; `cvtsize check` shows them.\n")
            break
        parts.append(section)
        used += len(section) + 1
    return "\n".join(parts)
