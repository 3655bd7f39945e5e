"""``cvtsize size STUDY``: the design variables that minimize a result with every error
check passing; the optimum, the checks that bind it and the optimizer's tolerance through
the output layer, ``-o sized.yaml`` the sized spec (the base spec's comments and layout
kept).  The optimum is run again from the sized spec's text, as `cvtsize check` runs it.
Exit 0: an optimum that passes; 1: no design passes (or the sized spec fails); 2: a bad
study file, spec or option."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from .common import EXIT_FAIL, EXIT_PASS, emit, format_choice, guard, usage
from .params import Argument, Exit, Option, echo


def _check_options(output, study) -> None:
    if output is None:
        return
    if output.suffix not in (".yaml", ".yml"):
        usage("size", "-o", f"{output}: the sized spec is written as .yaml")
    if len(study.objectives) > 1:
        usage("size", "-o", "two objectives give a Pareto set, not one design: minimize one "
                            "result to write a sized spec")
    from ..spec import data_files
    from .files import ensure_writable

    ensure_writable(output)
    if data_files(study.base.spec, study.base.path) and \
            Path(output).resolve().parent != Path(study.base.path).resolve().parent:
        usage("size", "-o", f"{output}: the base spec names data files relative to its folder: "
                            "write the sized spec next to it")


def _no_design(study):
    from ..spec import SpecError, SpecErrors

    if not study.design:
        raise SpecErrors([SpecError(study.path, study.line("design"), "design",
                                    "cvtsize size needs a design: section (the variables, "
                                    "each with bounds: or catalogue:) and minimize:")])


def _verify(study, result, output):
    """Run the sized spec's text; record it in the summary; its exit code."""
    from ..spec import SpecErrors, load_spec
    from ..study import sized
    from ..study.evaluate import run_stages

    opt = result.summary.get("optimum")
    if opt is None:
        return EXIT_FAIL if not result.summary.get("pareto_set") else EXIT_PASS
    text = sized.sized_text(study, result.columns["x"])
    try:
        run = run_stages(load_spec(study.base.path, raw=text.encode("utf-8")), study.stages)
        passed, failed = run.passed(), [c.id for c in run.failed()]
    except SpecErrors as exc:
        passed, failed = False, [str(e) for e in exc.errors]
    result.summary["verified"] = {"passed": passed, "failed": failed, "stages": study.stages,
                                  "sized_spec": str(output) if output else None}
    if passed and output is not None:
        sized.write(study, result.columns["x"], output)
        echo(f"wrote {output}", err=True)
    return EXIT_PASS if passed else EXIT_FAIL


def size(
    study: Path = Argument(..., metavar="STUDY", help="Study file with design: and "
                                                       "minimize:."),
    output: Optional[Path] = Option(None, "--output", "-o", metavar="FILE",
                                    help="Write the sized spec (YAML) here."),
    format: str = Option("text", "--format", "-f", metavar="FORMAT",
                         callback=format_choice("tables"), help="text, json or markdown."),
    figures: Optional[Path] = Option(None, "--figures", metavar="DIR",
                                     help="Draw the figures (PNG) into DIR."),
):
    """Find the design that minimizes a result with every check passing."""

    def go():
        from ..study.size import size as run_size
        from .sweep import document, load_or_exit

        s = load_or_exit(study, "size", format, _no_design)
        _check_options(output, s)
        if figures is not None:
            from .files import ensure_writable

            ensure_writable(figures, "--figures", folder=True)
        try:
            result = run_size(s)
        except ValueError as exc:   # too many catalogue combinations
            usage("size", "design", str(exc))
        code = _verify(s, result, output)
        emit(document("size", f"cvtsize size: {study}", result, code, figures), format)
        raise Exit(code)

    guard(go)
