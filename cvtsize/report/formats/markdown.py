"""``--format markdown``: check: the markdown report per spec (a summary table first for
several); a tables document: ``## title``, its lead paragraphs and a ``### title`` section
per table, under the document's character budget if it has one."""
from __future__ import annotations

NAME = "markdown"
ORDER = 2
HELP = "markdown report"
SPEC_ERRORS_ON_STDERR = True

#: characters kept free under a budget for the line that says what was left out
MARGIN = 200


def write_outcomes(doc, opts, out) -> None:
    from .. import markdown
    from ..tables import summary_table

    outcomes, strict = doc.body, doc.strict
    if opts.summary:                          # the form that fits a PR comment
        from ..summary_md import render

        out.write(render(outcomes, strict))
        return
    parts = []
    if len(outcomes) > 1:
        parts.append("# cvtsize check\n\n" + markdown.md_table(summary_table(outcomes, strict))
                     + "\n")
    parts += [markdown.render(o.run, strict=strict) for o in outcomes if o.run is not None]
    out.write("\n".join(parts))


def write_tables(doc, opts, out) -> None:
    from ..markdown import md_table

    body = doc.body
    if body is None:
        return
    parts = [f"## {body.title}\n"]
    if body.verdict:
        first, *more = body.verdict.split("\n")
        word, _, rest = first.partition(" ")
        parts.append(f"**{word}** {rest.strip()}\n" + "".join(f"\n- {m.strip()}" for m in more)
                     + ("\n" if more else ""))
    parts += [f"{p}\n" for p in body.lead]
    used = sum(len(p) for p in parts)
    for i, t in enumerate(body.tables):
        block = f"### {t.title}\n\n{md_table(t)}\n" + (f"\n{t.note}\n" if t.note else "")
        if body.budget is not None and used + len(block) > body.budget - MARGIN:
            left = sum(len(x.rows) for x in body.tables[i:])
            parts.append(f"… {len(body.tables) - i} more tables, {left} more rows: the comment "
                         f"would pass {body.budget} characters; run `cvtsize {doc.command}` "
                         "locally for all.\n")
            break
        parts.append(block)
        used += len(block)
    out.write("\n".join(parts))


RENDERS = {"outcomes": write_outcomes, "tables": write_tables}
