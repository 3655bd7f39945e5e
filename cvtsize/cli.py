"""The command line: parse → build → run → exit code.

Exit codes: 0 every error-severity check passed; 1 a design check failed (or a
warning under --strict); 2 bad spec or usage; 3 internal error.
"""
from __future__ import annotations

import os
import sys
import tempfile
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

EXIT_PASS, EXIT_FAIL, EXIT_SPEC, EXIT_INTERNAL = 0, 1, 2, 3

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  context_settings={"help_option_names": ["-h", "--help"],
                                    "max_content_width": 100},
                  help="Design sizing of pulley-type CVT systems from a YAML spec.",
                  pretty_exceptions_enable=False)


def _click_style(label: str) -> str:
    """typer's '<float>', '<list[str]>', '<float,float>', '<a|b>' as click writes them:
    FLOAT, TEXT, FLOAT FLOAT, [a|b]."""
    label = label.removesuffix("...")
    t = label.strip("<>").replace("list[", "").rstrip("]") if label.startswith("<") else label
    if "|" in t:
        return f"[{t}]"
    names = {"int": "INTEGER", "str": "TEXT", "float": "FLOAT", "path": "PATH", "bool": ""}
    return " ".join(names.get(x.strip().lower(), x.strip().upper()) for x in t.split(","))


def _plain_help():
    """Help as click, ruff and pytest write it: 'SPEC...' (not '{specs}...') in the usage,
    no Python types ('<bool>', '<list[Path]>') next to an argument, click's type names next
    to an option without a metavar."""
    from typer import core

    usage, shown = core.TyperArgument._usage_display_name, core.TyperArgument.display_type_rich
    core.TyperArgument._usage_display_name = (
        lambda self: self.metavar if self.metavar else usage(self).strip("{}").upper()
        .replace("}", "").replace("{", ""))
    core.TyperArgument.display_type_rich = lambda self, ctx: ""
    opt = core.TyperOption.display_type_rich
    core.TyperOption.display_type_rich = (
        lambda self, ctx: self.metavar if self.metavar else _click_style(opt(self, ctx)))


_plain_help()


class Color(str, Enum):
    auto = "auto"
    always = "always"
    never = "never"


def _format_enum():
    from .report.formats import formats

    return Enum("Format", {n: n for n in formats()}, type=str)


Format = _format_enum()   # one member per module of cvtsize/report/formats/


def _version(value: bool):
    if value:
        from . import __version__

        typer.echo(f"cvtsize {__version__}")
        raise typer.Exit(0)


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                      help="Print the version and exit.")):
    """cvtsize: spec → kinematics, geometry, clamping, hydraulics → report and exit code."""
    import warnings

    # numeric trouble never reaches stderr as a raw warning (its `file.py:line:` would read
    # like a spec error): a run records it as the check numerics.runtime; outside a run
    # (rendering an undefined value) it is the '–' the output shows
    warnings.filterwarnings("ignore", category=RuntimeWarning)


def _outcome(spec: Path, strict: bool, ignore=()):
    """Load and run one spec; never raises (bad spec → code 2, a crash → code 3)."""
    from .pipeline import run
    from .results import Outcome
    from .spec import SpecError, SpecErrors, load_spec

    try:
        loaded = load_spec(spec)
    except SpecErrors as exc:
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    try:
        result = run(loaded, ignore)
    except SpecErrors as exc:   # a stage found the spec unrunnable (a derived size …)
        return Outcome(str(spec), None, list(exc.errors), EXIT_SPEC)
    except Exception as exc:  # noqa: BLE001 - reported per spec, the others still run
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        msg = f"internal error: {type(exc).__name__}: {exc} (set CVTSIZE_DEBUG=1 for the traceback)"
        return Outcome(str(spec), None, [SpecError(str(spec), 0, "<document>", msg)], EXIT_INTERNAL)
    return Outcome(str(spec), result, [], EXIT_PASS if result.passed(strict) else EXIT_FAIL)


def _load_and_run(spec: Path):
    """(RunResult, None) or (None, exit code) with errors printed."""
    o = _outcome(spec, False)
    for e in o.errors:
        typer.echo(str(e), err=True)
    return o.run, (None if o.run is not None else o.code)


def _guard(fn):
    """Map unexpected exceptions to exit 3 with one line (CVTSIZE_DEBUG=1 shows the trace); a
    path the command line cannot use to exit 2; a closed stdout to a quiet exit."""
    from .cli_io import UsageError, stdout_closed

    try:
        return fn()
    except (typer.Exit, SystemExit):
        raise
    except UsageError as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(EXIT_SPEC)
    except BrokenPipeError:
        stdout_closed(EXIT_PASS)
    except Exception as exc:  # noqa: BLE001 - the CLI boundary
        if os.environ.get("CVTSIZE_DEBUG"):
            raise
        typer.echo(f"cvtsize: internal error: {type(exc).__name__}: {exc} "
                   "(set CVTSIZE_DEBUG=1 for the traceback)", err=True)
        raise typer.Exit(EXIT_INTERNAL)


def _code(run, strict):
    return EXIT_PASS if run.passed(strict) else EXIT_FAIL


def _render_check(outcomes, fmt, opts, out=None) -> None:
    """Write the outcomes of `check` in format ``fmt`` to ``out`` (stdout); spec errors to
    stderr unless the format carries them."""
    from .report import formats

    mod = formats.get(fmt.value)
    if mod.SPEC_ERRORS_ON_STDERR:
        for o in outcomes:
            for e in o.errors:
                typer.echo(str(e), err=True)
    mod.write(outcomes, opts, out or sys.stdout)


def _write_output(output, render, code):
    """Render to ``output`` (atomically) or to stdout; a closed stdout exits quietly."""
    import io

    from .cli_io import stdout_closed, write_atomic

    if output is None:
        try:
            render(sys.stdout)
            sys.stdout.flush()
        except BrokenPipeError:
            stdout_closed(code)
        return
    buf = io.StringIO()
    render(buf)
    write_atomic(output, buf.getvalue())
    typer.echo(f"wrote {output}", err=True)


def _specs(paths, only_specs):
    from .cli_io import expand_specs

    specs, notes = expand_specs(paths, only_specs)
    for n in notes:
        typer.echo(n, err=True)
    return specs


@app.command()
def check(
    specs: list[str] = typer.Argument(..., metavar="SPEC...",
                                      help="Spec YAML files, or folders (their specs)."),
    format: Optional[Format] = typer.Option(
        None, "--format", "-f", metavar="FORMAT",
        help="text (default), json, markdown, junit, github (default when GITHUB_ACTIONS is "
             "set)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FILE",
                                          help="Write the output to FILE instead of stdout."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Only the verdict and the failures."),
    verbose: bool = typer.Option(False, "--details", "-v", "--verbose",
                                 help="Every stage's tables and every check (text)."),
    strict: bool = typer.Option(False, "--strict", help="Fail on model-validity warnings too."),
    ignore: list[str] = typer.Option([], "--ignore", metavar="ID",
                                     help="Waive a check (id or pattern; repeatable)."),
    exit_zero: bool = typer.Option(False, "--exit-zero",
                                   help="Exit 0 even if a design check fails (report-only runs); "
                                        "bad specs still exit 2."),
    only_specs: bool = typer.Option(False, "--only-specs",
                                    help="Skip YAML files that do not declare themselves cvtsize "
                                         "specs (pre-commit)."),
    color: Color = typer.Option(Color.auto, "--color", metavar="WHEN",
                                help="auto (default), always or never."),
):
    """Run the pipeline on each SPEC and print the verdict.

    Exit codes: 0 every check passed (or was waived); 1 a design check failed (with --strict
    also a model-validity warning); 2 a bad spec, file or option; 3 an internal error. With
    several specs, the worst of them.
    """

    def go():
        from .cli_io import ensure_writable
        from .report.formats import Options

        fmt = format or (Format("github") if os.environ.get("GITHUB_ACTIONS") == "true"
                         else Format("text"))
        if output is not None:
            ensure_writable(output)
        paths = _specs(specs, only_specs)
        if not paths:
            raise typer.Exit(EXIT_PASS)
        opts = Options(strict, -1 if quiet else (1 if verbose else 0), color.value)
        outcomes = [_outcome(p, strict, tuple(ignore)) for p in paths]
        code = max(o.code for o in outcomes)
        if exit_zero and code == EXIT_FAIL:
            code = EXIT_PASS
        _write_output(output, lambda out: _render_check(outcomes, fmt, opts, out), code)
        raise typer.Exit(code)

    _guard(go)


@app.command()
def report(
    specs: list[str] = typer.Argument(..., metavar="SPEC...", help="Spec YAML files or folders."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="PATH",
                                          help="Markdown file to write (several specs: a folder, "
                                               "one <spec>.md each; default: stdout)."),
    template: Optional[Path] = typer.Option(None, "--template", metavar="FILE",
                                            help="A jinja2 template of your own (sandboxed)."),
    strict: bool = typer.Option(False, "--strict", help="Fail on model-validity warnings too."),
    ignore: list[str] = typer.Option([], "--ignore", metavar="ID",
                                     help="Waive a check (id or pattern; repeatable)."),
    plots: bool = typer.Option(True, "--plots/--no-plots",
                               help="With -o: draw the figures into <report>_files/ next to it."),
):
    """Write the markdown design report of each SPEC; the exit code is that of `check`
    (0 pass, 1 a check failed, 2 a bad spec, file or option, 3 an internal error)."""

    def go():
        from .cli_io import ensure_writable

        if template is not None and not template.is_file():
            typer.echo(f"{template}: --template: file not found", err=True)
            raise typer.Exit(EXIT_SPEC)
        paths = _specs(specs, False)
        several = len(paths) > 1
        if output is not None:
            ensure_writable(output, folder=several)
        codes = []
        for p in paths:
            target = (output / f"{p.stem}.md" if several else output) if output is not None else None
            codes.append(_report_one(p, target, template, strict, plots, tuple(ignore)))
        raise typer.Exit(max(codes, default=EXIT_PASS))

    _guard(go)


def _report_one(spec, output, template, strict, plots, ignore) -> int:
    """One spec's report to ``output`` (with its figures) or stdout; its exit code.  The text
    is rendered first (a template error costs no figure), then the figures are drawn into a
    temporary folder, then both are moved into place."""
    o = _outcome(spec, strict, ignore)
    for e in o.errors:
        typer.echo(str(e), err=True)
    if o.run is None:
        return o.code
    run = o.run
    assets = Path(output).parent / f"{Path(output).stem}_files" if output and plots else None
    note = "" if assets is not None else ("Figures are drawn only when the report is written "
                                          "to a file (`cvtsize report SPEC -o report.md`).")
    text = _render_report(run, assets, template, strict, note)
    if output is None:
        _write_output(None, lambda out: out.write(text), o.code)
        return o.code
    staged = _draw_plots(run, assets) if assets is not None else None
    try:
        if staged:
            _replace_dir(staged[0], assets)
            staged = None
        _write_output(output, lambda out: out.write(text), o.code)
    finally:
        if staged:
            import shutil

            shutil.rmtree(staged[0], ignore_errors=True)
    return o.code


def _render_report(run, assets, template, strict, note):
    """The report's markdown; the figures' and data files' links are their known names in
    ``assets`` (report.plots.write_plots writes exactly those)."""
    from .report import markdown

    links = ({s.name: [(p.title, f"{assets.name}/{p.stem}.png") for p in s.result.plots()]
              for s in run.stages} if assets is not None else {})
    links = {k: v for k, v in links.items() if v}
    data = ({s.name: [(n, f"{assets.name}/{n}") for n, _ in s.result.files()]
             for s in run.stages} if assets is not None else {})
    try:
        return markdown.render(run, template=str(template) if template else None,
                               strict=strict, plots=links, plots_note=note, data=data)
    except Exception as exc:  # a user's template error is a usage error
        if template is None:
            raise
        line = getattr(exc, "lineno", 0) or 0
        typer.echo(f"{template}:{line}: template: {type(exc).__name__}: {exc}", err=True)
        raise typer.Exit(EXIT_SPEC)


class DiffFormat(str, Enum):
    text = "text"
    markdown = "markdown"


def _git_show(ref: str, path: Path) -> bytes:
    """The bytes of ``path`` at git revision ``ref`` (exit 2 with the reason if unavailable)."""
    import subprocess

    path = Path(path).resolve()
    try:
        proc = subprocess.run(["git", "show", f"{ref}:./{path.name}"], cwd=path.parent,
                              capture_output=True, check=False)
    except FileNotFoundError:
        typer.echo(f"{path}: --base: git is not installed", err=True)
        raise typer.Exit(EXIT_SPEC)
    if proc.returncode != 0:
        msg = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        typer.echo(f"{path}: --base {ref}: {msg[-1] if msg else 'git show failed'}", err=True)
        raise typer.Exit(EXIT_SPEC)
    return proc.stdout


class FailOn(str, Enum):
    never = "never"
    new_failures = "new-failures"
    any_change = "any-change"


@app.command()
def diff(
    old: Path = typer.Argument(..., metavar="OLD", help="The spec before the change (or the only "
                                                     "spec, with --base), or a saved "
                                                     "`check -f json` document (.json)."),
    new: Optional[Path] = typer.Argument(None, metavar="[NEW]", help="The spec after the change."),
    base: Optional[str] = typer.Option(None, "--base", metavar="REF",
                                       help="Take OLD from this git revision of the same file."),
    format: DiffFormat = typer.Option(DiffFormat.text, "--format", "-f", metavar="FORMAT",
                                      help="text, or markdown for a pull-request comment."),
    compact: bool = typer.Option(False, "--compact", help="Closest to flipping first (checked "
                                                         "margin), per stage; markdown under "
                                                         "60 000 characters."),
    rel_tol: float = typer.Option(1e-6, "--rel-tol", metavar="X",
                                  help="A result moved when it changed by more than this "
                                       "fraction …"),
    abs_tol: float = typer.Option(1e-9, "--abs-tol", metavar="X",
                                  help="… and by more than this, in its display unit."),
    fail_on: FailOn = typer.Option(FailOn.never, "--fail-on", metavar="WHEN",
                                   help="Exit 1 on new-failures (a check that now fails) or on "
                                        "any-change; default never."),
    exit_code: bool = typer.Option(False, "--exit-code", help="The same as --fail-on any-change."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FILE",
                                          help="Write the diff to FILE instead of stdout."),
):
    """What a change did to the design: checks flipped, inputs changed, results moved. OLD
    (or NEW) may be a saved `cvtsize check -f json` document, or a subset of it such as a golden
    file: then only what it holds is compared."""

    def go():
        from .cli_io import ensure_writable
        from .diff import design_diff, new_failures, render_markdown, render_text

        if output is not None:
            ensure_writable(output)
        sa, sb = _diff_sides(_diff_pair(old, new, base))
        d = design_diff(sa, sb, rel_tol, abs_tol)
        when = FailOn.any_change if exit_code else fail_on
        code = EXIT_FAIL if ((when is FailOn.any_change and not d.empty) or
                             (when is FailOn.new_failures and new_failures(d))) else EXIT_PASS
        if d.empty:
            typer.echo(f"cvtsize diff: no changes ({sa.label} → {sb.label})", err=True)
            raise typer.Exit(code)
        if format is DiffFormat.markdown:
            _write_output(output, lambda out: out.write(render_markdown(d, compact)), code)
        else:
            from .report.terminal import make_console

            def text(out):
                from rich.console import Console

                console = make_console() if out is sys.stdout else Console(file=out, width=120)
                render_text(d, console, compact)

            _write_output(output, text, code)
        raise typer.Exit(code)

    _guard(go)


def _diff_sides(pair):
    """The two sides of `diff`: a spec is run; next to a saved document its results are keyed
    as in its JSON document."""
    from .diff import side_of_run
    from .diff_doc import side_of_document

    as_doc = any(isinstance(x, tuple) for x in pair)
    return [side_of_document(*x) if isinstance(x, tuple) else
            side_of_run(x.path, x.data, _run_loaded(x), as_doc) for x in pair]


def _run_loaded(loaded):
    from .pipeline import run

    return run(loaded)


def _diff_pair(old, new, base):
    """The two loaded specs (or saved JSON documents: (label, document)) of `diff`; exit 2 with
    the errors when one cannot be read."""
    from .diff_doc import DocumentError, read_document
    from .spec import SpecError, SpecErrors, load_spec

    if base is not None:
        if new is not None:
            typer.echo("usage: give either OLD NEW or --base REF SPEC", err=True)
            raise typer.Exit(EXIT_SPEC)
        pairs = [(f"{base}:{old}", _git_show(base, old)), (str(old), None)]
    else:
        if new is None:
            typer.echo("usage: cvtsize diff OLD NEW (or --base REF SPEC)", err=True)
            raise typer.Exit(EXIT_SPEC)
        pairs = [(str(old), None), (str(new), None)]
    loaded, bad = [], False
    for label, raw in pairs:
        try:
            if label.lower().endswith(".json"):
                raw = raw if raw is not None else _read_bytes(Path(label))
                loaded.append((label, read_document(raw)))
            else:
                loaded.append(load_spec(label if raw is not None else Path(label), raw))
        except DocumentError as exc:
            typer.echo(str(SpecError(label, exc.line, "<document>", str(exc))), err=True)
            bad = True
        except SpecErrors as exc:
            for e in exc.errors:
                typer.echo(str(e), err=True)
            bad = True
    if bad:
        raise typer.Exit(EXIT_SPEC)
    return loaded


def _read_bytes(path: Path) -> bytes:
    from .diff_doc import DocumentError

    if not path.is_file():
        raise DocumentError("file not found" if not path.exists() else "not a regular file")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise DocumentError(f"cannot be read ({exc.strerror})")


class SimFormat(str, Enum):
    text = "text"
    json = "json"
    markdown = "markdown"


def _with_cycle(loaded, cycle: str):
    """The loaded spec with its simulation's cycle replaced by ``cycle`` ('whtc' or a CSV path,
    relative to the current directory); a spec without a simulation section gets a default one."""
    import dataclasses

    from .spec import SpecError, SpecErrors
    from .spec.model import SimulationSpec

    spec = loaded.spec
    sim = spec.simulation or SimulationSpec()
    value = cycle if cycle == "whtc" else str(Path(cycle).resolve())
    if value != "whtc":
        from .spec.cycle import read_cycle

        if not Path(value).is_file():
            raise SpecErrors([SpecError(cycle, 0, "--cycle", "file not found")])
        read_cycle(value)   # bad rows: exit 2 at the CSV's file:line
    elif sim.whtc is None:
        raise SpecErrors([SpecError(loaded.path, loaded.line(("simulation",)), "simulation.whtc",
                                    "the WHTC's denormalization needs simulation.whtc "
                                    "(low_speed, preferred_speed, high_speed)")])
    new = spec.model_copy(update={"simulation": sim.model_copy(update={"cycle": value})})
    return dataclasses.replace(loaded, spec=new)


@app.command()
def simulate(
    spec: Path = typer.Argument(..., help="Spec YAML file (layout pto, with a control section)."),
    cycle: Optional[str] = typer.Option(None, "--cycle",
                                        help="'whtc' or a CSV (time_s, engine_speed_rpm[, "
                                             "load_power_kw]); default: the spec's."),
    format: SimFormat = typer.Option(SimFormat.text, "--format", "-f", help="text, json or markdown."),
    output: Optional[Path] = typer.Option(None, "--output", "-o",
                                          help="Folder for the time series (CSV) and the figure."),
):
    """Run the design through a drive cycle; exit 1 when a simulation check fails."""

    def go():
        from .pipeline import run
        from .spec import SpecErrors, load_spec

        try:
            loaded = load_spec(spec)
            if cycle is not None:
                loaded = _with_cycle(loaded, cycle)
            if getattr(loaded.spec, "simulation", None) is None:
                typer.echo(f"{spec}:1: simulation: the spec has no simulation section (or give "
                           "--cycle)", err=True)
                raise typer.Exit(EXIT_SPEC)
            result = run(loaded)
        except SpecErrors as exc:
            for e in exc.errors:
                typer.echo(str(e), err=True)
            raise typer.Exit(EXIT_SPEC)
        stage = result.stage("simulation")
        _render_simulation(result, stage, format)
        if output is not None:
            _write_simulation(result, stage, output)
        failed = [c for c in stage.checks if not c.passed and c.severity == "error"]
        raise typer.Exit(EXIT_FAIL if failed else EXIT_PASS)

    _guard(go)


def render_tables(tables, fmt: str, doc: dict, title: str) -> None:
    """A result's tables on stdout: JSON (``doc``), markdown sections, or terminal tables."""
    if fmt == "json":
        import json

        sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
        return
    if fmt == "markdown":
        from .report.markdown import md_table

        parts = [f"## {title}\n"] + [f"### {t.title}\n\n{md_table(t)}\n" +
                                      (f"\n{t.note}\n" if t.note else "") for t in tables]
        sys.stdout.write("\n".join(parts))
        return
    from .report import terminal

    console = terminal.make_console()
    for t in tables:
        console.print(terminal.rich_table(t))


def _render_simulation(result, stage, format):
    import dataclasses

    from .report import jsonout
    from .report.tables import checks_table

    doc = {"spec": {"path": result.spec_path, "name": result.spec_name,
                    "sha256": result.spec_sha256, "cvtsize_version": result.version},
           "passed": not [c for c in stage.checks if not c.passed and c.severity == "error"],
           "checks": [dataclasses.asdict(c) for c in stage.checks],
           "results": {"simulation": jsonout.serialize(stage.result)}}
    checks = checks_table(dataclasses.replace(result, stages=[stage]))
    render_tables(stage.result.tables() + [checks], format.value, doc, stage.title)


def _write_simulation(result, stage, folder: Path):
    """The time series (CSV) and the figure into ``folder`` (the report's own writer)."""
    import dataclasses

    from .report.plots import write_plots

    written = write_plots(dataclasses.replace(result, stages=[stage]), folder)
    names = [n for _, n in written.get(stage.name, [])] + [n for n, _ in stage.result.files()]
    for name in names:
        typer.echo(f"wrote {folder / name}", err=True)


@app.command()
def schema(
    output: Optional[Path] = typer.Option(None, "--output", "-o",
                                          help="File to write (default: stdout)."),
):
    """Print the spec's JSON Schema (draft-07, as yaml-language-server reads it)."""

    def go():
        import json

        from .spec.schema import json_schema

        text = json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"
        if output is not None:
            from .cli_io import ensure_writable

            ensure_writable(output)
        _write_output(output, lambda out: out.write(text), EXIT_PASS)

    _guard(go)


class Layout(str, Enum):
    pto = "pto"
    scvt = "scvt"


SCHEMA_FILE = "cvtsize.schema.json"


EXAMPLES = ("cs-pto", "cs-pto-thesis-gains", "scvt-truck")


@app.command()
def init(
    path: Path = typer.Argument(Path("cvtsize.yaml"), metavar="[PATH]",
                                help="Spec file to create (default cvtsize.yaml)."),
    layout: Layout = typer.Option(Layout.pto, "--layout", metavar="LAYOUT", help="pto or scvt."),
    example: Optional[str] = typer.Option(None, "--example", metavar="NAME",
                                          help="Write a bundled design instead of a starter: "
                                               + ", ".join(EXAMPLES) + "."),
):
    """Write a commented starter spec that passes `cvtsize check --strict`, or with --example
    one of the bundled designs (the thesis's reference CS-PTO, …); never overwrites."""

    def go():
        from importlib import resources

        if example is not None:
            if example not in EXAMPLES:
                typer.echo(f"cvtsize init: --example: unknown {example!r} (known: "
                           f"{', '.join(EXAMPLES)})", err=True)
                raise typer.Exit(EXIT_SPEC)
            text = resources.files("cvtsize").joinpath(f"examples/{example}.yaml").read_text("utf-8")
        else:
            starter = resources.files("cvtsize").joinpath(f"starters/{layout.value}.yaml")
            if not starter.is_file():
                typer.echo(f"{path}: --layout: layout '{layout.value}' has no starter spec in "
                           f"this version of cvtsize", err=True)
                raise typer.Exit(EXIT_SPEC)
            text = (starter.read_text("utf-8").replace("{schema}", SCHEMA_FILE)
                    .replace("{name}", str(path)))
        if path.exists():
            typer.echo(f"{path}: init: file exists; not overwritten", err=True)
            raise typer.Exit(EXIT_SPEC)
        _write_new(path, text)
        typer.echo(f"wrote {path}")
        schema_path = path.parent / SCHEMA_FILE
        if not schema_path.exists():
            import json

            from .spec.schema import json_schema

            _write_atomic(schema_path, json.dumps(json_schema(), indent=2, ensure_ascii=False)
                          + "\n")
            typer.echo(f"wrote {schema_path} (editor completion; `cvtsize schema` regenerates it)")

    _guard(go)


def _write_new(path: Path, text: str) -> None:
    """Create ``path`` exclusively: an existing file (even one created meanwhile) is kept."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with open(path, "x", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    except FileExistsError:
        typer.echo(f"{path}: init: file exists; not overwritten", err=True)
        raise typer.Exit(EXIT_SPEC) from None


def _draw_plots(run, assets: Path):
    """Draw into a temporary folder beside ``assets``; (folder, links).  Nothing final yet."""
    from .cli_io import UsageError
    from .report.plots import write_plots

    try:
        assets.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{assets.name}.", dir=assets.parent))
    except OSError as exc:
        raise UsageError(f"{assets}: -o: cannot write ({exc.strerror or exc})") from None
    try:
        return tmp, write_plots(run, tmp)
    except BaseException:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _replace_dir(tmp: Path, final: Path) -> None:
    import shutil

    os.chmod(tmp, 0o777 & ~_umask())   # mkdtemp made it private

    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)


def _write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same folder (cli_io.write_atomic)."""
    from .cli_io import write_atomic

    write_atomic(path, text)


def entry() -> None:
    """Console-script entry point."""
    app()


from . import cli_ident  # noqa: E402

cli_ident.register(app)   # `excite` and `identify`
