"""Markdown rendering: a jinja2 template (sandboxed) filled with pipe tables (pipetable.py).

The default template ships inside the package (cvtsize/templates/report.md.j2,
also reachable as templates/ at the repository top); ``--template`` renders a
user's own in the same sandbox.  The context holds only read-only views of the
RunResult: ``run``, ``stages`` (title, tables, checks), ``checks``,
``summary``, ``strict``, ``provenance`` (defaults and assumptions table),
``plots_note`` and the ``table`` filter that turns a Table into markdown.  Each
stage has ``plots``: (title, relative image path) pairs, empty when the report
goes to stdout or plots are switched off.
"""
from __future__ import annotations

from importlib import resources
from functools import lru_cache
from pathlib import Path

from .pipetable import pipe_table
from .tables import Table, check_value, checks_table, provenance_table, stage_tables


def md_table(t: Table) -> str:
    """``t`` as a GitHub pipe table, pipes in its cells escaped: report/pipetable.py's writer,
    which prints what tabulate prints (tabulate itself where that writer declines)."""
    headers = [str(h).replace("|", "\\|") for h in t.headers]
    rows = [[str(c).replace("|", "\\|") for c in r] for r in t.rows]
    body = pipe_table(headers, rows)
    if body is None:
        from tabulate import tabulate

        body = tabulate(rows, headers=headers, tablefmt="github", disable_numparse=True)
    return body


def default_template() -> str:
    return resources.files("cvtsize").joinpath("templates/report.md.j2").read_text("utf-8")


def template_context(run, strict: bool = False, plots: dict | None = None,
                     plots_note: str = "", data: dict | None = None) -> dict:
    """Every variable a report template sees (docs/templates.md lists them)."""
    from .hints import hint

    failed = run.failed(strict)
    warnings = run.warnings()
    plots, data = plots or {}, data or {}
    stages = [{"name": s.name, "title": s.title, "tables": stage_tables(s), "checks": s.checks,
               "plots": plots.get(s.name, []), "data": data.get(s.name, [])} for s in run.stages]
    summary = {
        "passed": not failed, "n_checks": len(run.checks), "n_failed": len(failed),
        "n_warnings": len(warnings), "failed": failed, "warnings": warnings,
        "waived": run.waived(), "n_waived": len(run.waived()),
        "value": check_value,
        "hint": lambda c: hint(c, run),
    }
    return dict(run=run, stages=stages, checks=checks_table(run), summary=summary,
                strict=strict, provenance=provenance_table(run), plots_note=plots_note)


def render(run, template: str | None = None, strict: bool = False,
           plots: dict | None = None, plots_note: str = "", data: dict | None = None) -> str:
    """Render the report; ``template`` is a path to a user template (or None).

    ``plots``: stage name → [(title, image path relative to the report)];
    ``data``: stage name → [(file name, path relative to the report)] (e.g. a time series).
    """
    source = Path(template).read_text("utf-8") if template else default_template()
    return _compiled(source).render(**template_context(run, strict, plots, plots_note, data))


@lru_cache(maxsize=8)
def _compiled(source: str):
    """The sandboxed template of ``source``, compiled once per process (a template's text is
    its key: an edited file is compiled anew)."""
    from jinja2 import StrictUndefined
    from jinja2.sandbox import SandboxedEnvironment

    env = SandboxedEnvironment(undefined=StrictUndefined, keep_trailing_newline=True,
                               trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["table"] = md_table
    return env.from_string(source)
