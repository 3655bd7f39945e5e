"""``cvtsize report SPEC...``: the markdown design report of each spec, with its figures."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Optional

from ..records import dataclass
from .common import (EXIT_PASS, EXIT_SPEC, check_ignore, echo_errors, guard, jobs_of, jobs_option,
                     spec_paths, write_output)
from .params import Argument, Exit, Option, echo


@dataclass(frozen=True)
class ReportOptions:
    """What `cvtsize report` does with each spec besides writing it."""
    template: Optional[Path]     # a jinja2 template of the user's (None: the built-in one)
    strict: bool                 # model-validity warnings fail too
    plots: bool                  # with an output file: draw the figures beside it
    ignore: tuple                # waived check ids or patterns
    jobs: Optional[int]          # processes drawing the figures (None: report/plots.py decides)


def report(
    specs: list[str] = Argument(..., metavar="SPEC...", help="Spec YAML files or folders."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="PATH",
                                    help="Markdown file to write (several specs: a folder, "
                                         "one <spec>.md each; default: stdout)."),
    template: Optional[Path] = Option(None, "--template", metavar="FILE",
                                      help="A jinja2 template of your own (sandboxed)."),
    strict: bool = Option(False, "--strict", help="Fail on model-validity warnings too."),
    ignore: list[str] = Option([], "--ignore", metavar="ID",
                               help="Waive a check (id or pattern; repeatable)."),
    plots: bool = Option(True, "--plots/--no-plots",
                         help="With -o: draw the figures into <report>_files/ next to it."),
    jobs: Optional[int] = jobs_option("Draw the figures on N processes (default: $CVTSIZE_JOBS, "
                                      "else one per core when there are enough; 1: this "
                                      "process alone)."),
):
    """Write the markdown design report of each SPEC; the exit code is that of `check`
    (0 pass, 1 a check failed, 2 a bad spec, file or option, 3 an internal error)."""

    def go():
        from .files import ensure_writable

        check_ignore("report", ignore)
        if template is not None and not template.is_file():
            echo(f"{template}: --template: file not found", err=True)
            raise Exit(EXIT_SPEC)
        opts = ReportOptions(template, strict, plots, tuple(ignore), jobs_of("report", jobs))
        paths = spec_paths(specs, False)
        several = len(paths) > 1
        if output is not None:
            ensure_writable(output, folder=several)
        codes = []
        for p in paths:
            target = (output / f"{p.stem}.md" if several else output) if output is not None else None
            codes.append(_report_one(p, target, opts))
        raise Exit(max(codes, default=EXIT_PASS))

    guard(go)


def _report_one(spec, output, opts: ReportOptions) -> int:
    """One spec's report to ``output`` (with its figures) or stdout; its exit code.  The text
    is rendered first (a template error costs no figure), then the figures are drawn into a
    temporary folder, then both are moved into place."""
    from .runs import outcome

    o = outcome(spec, opts.strict, opts.ignore)
    echo_errors(o.errors)
    if o.run is None:
        return o.code
    run = o.run
    assets = Path(output).parent / f"{Path(output).stem}_files" if output and opts.plots else None
    note = "" if assets is not None else ("Figures are drawn only when the report is written "
                                          "to a file (`cvtsize report SPEC -o report.md`).")
    files = None
    if assets is not None:
        from ..report.plots import data_files

        files = data_files(run)       # made once: linked in the text, written beside it
    text = _render_report(run, assets, opts, note, files)
    if output is None:
        write_output(None, lambda out: out.write(text), o.code)
        return o.code
    staged = _draw_plots(run, assets, files, opts.jobs) if assets is not None else None
    try:
        if staged:
            _replace_dir(staged[0], assets)
            staged = None
        write_output(output, lambda out: out.write(text), o.code)
    finally:
        if staged:
            import shutil

            shutil.rmtree(staged[0], ignore_errors=True)
    return o.code


def _render_report(run, assets, opts: ReportOptions, note, files):
    """The report's markdown; the figures' and data files' links are their known names in
    ``assets`` (report.plots.write_plots writes exactly those; ``files``: the data files)."""
    from ..report import markdown, presenters

    links = ({s.name: [(p.title, f"{assets.name}/{p.stem}.png") for p in presenters.plots(s.result)]
              for s in run.stages} if assets is not None else {})
    links = {k: v for k, v in links.items() if v}
    data = ({k: [(n, f"{assets.name}/{n}") for n, _ in v] for k, v in files.items()}
            if assets is not None else {})
    template = opts.template
    try:
        return markdown.render(run, template=str(template) if template else None,
                               strict=opts.strict, plots=links, plots_note=note, data=data)
    except Exception as exc:  # a user's template error is a usage error
        if template is None:
            raise
        line = getattr(exc, "lineno", 0) or 0
        echo(f"{template}:{line}: template: {type(exc).__name__}: {exc}", err=True)
        raise Exit(EXIT_SPEC)


def _draw_plots(run, assets: Path, files, jobs: Optional[int]):
    """Draw into a temporary folder beside ``assets``; (folder, links).  Nothing final yet."""
    from ..report.plots import write_plots
    from .files import UsageError

    try:
        assets.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{assets.name}.", dir=assets.parent))
    except OSError as exc:
        raise UsageError(f"{assets}: -o: cannot write ({exc.strerror or exc})") from None
    try:
        return tmp, write_plots(run, tmp, jobs=jobs, files=files)
    except BaseException:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _replace_dir(tmp: Path, final: Path) -> None:
    import shutil

    from .files import umask

    os.chmod(tmp, 0o777 & ~umask())   # mkdtemp made it private

    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
