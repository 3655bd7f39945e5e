"""``--format markdown``: the markdown report per spec (a summary table first for several)."""
from __future__ import annotations

NAME = "markdown"
ORDER = 2
HELP = "markdown report"
SPEC_ERRORS_ON_STDERR = True


def write(outcomes, opts, out) -> None:
    strict = opts.strict
    from .. import markdown
    from ..tables import summary_table

    parts = []
    if len(outcomes) > 1:
        parts.append("# cvtsize check\n\n" + markdown.md_table(summary_table(outcomes, strict))
                     + "\n")
    parts += [markdown.render(o.run, strict=strict) for o in outcomes if o.run is not None]
    out.write("\n".join(parts))
