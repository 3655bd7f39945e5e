"""The identification commands of the command line (registered on cli.app):

    cvtsize excite -o EXCITATION.csv [design options]     random-phase multisine + description
    cvtsize identify DATA.csv --input … --output … [...]   the BLA, its σ, FRF files, slip

Parse → build → run → exit code, as cli.py: 0 done (identify: micro-slip or no criterion),
1 the slip criterion says macro-slip, 2 bad input (file:line), 3 internal error.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer

from .cli import EXIT_FAIL, EXIT_PASS, EXIT_SPEC, SimFormat, _guard, _write_atomic, render_tables


def register(app) -> None:
    """Add `excite` and `identify` to the command-line app."""
    app.command()(excite)
    app.command()(identify)


def _usage(cmd: str, option: str, message: str):
    typer.echo(f"cvtsize {cmd}: {option}: {message}", err=True)
    raise typer.Exit(EXIT_SPEC)


def excite(
    output: Path = typer.Option(..., "--output", "-o", help="Excitation CSV to write (time_s + one "
                                                          "column per input)."),
    fs: float = typer.Option(1000.0, "--fs", help="Sampling rate [Hz]."),
    f0: float = typer.Option(1.0, "--f0", help="Frequency resolution [Hz] = 1/period."),
    band: tuple[float, float] = typer.Option((1.0, 100.0), "--band", help="Excited band [Hz]."),
    kind: str = typer.Option("full", "--kind", help="full, odd or odd-random."),
    group: int = typer.Option(4, "--group", help="odd-random: one detection line per group of "
                                                 "this many odd lines."),
    inputs: List[str] = typer.Option(["u"], "--input", help="Input name (repeat for MIMO)."),
    orthogonal: bool = typer.Option(True, "--orthogonal/--no-orthogonal",
                                    help="MIMO: n_u orthogonal experiments per realization "
                                         "(else one with independent phases)."),
    periods: int = typer.Option(2, "--periods", help="Periods per experiment."),
    realizations: int = typer.Option(1, "--realizations", help="Random-phase realizations."),
    offset: float = typer.Option(0.5, "--offset", help="Operating point of the input."),
    amplitude: float = typer.Option(0.1, "--amplitude", help="Largest excursion from the offset."),
    limits: tuple[float, float] = typer.Option((0.0, 1.0), "--range",
                                               help="The actuator's range (PWM duty 0 … 1)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the random phases."),
    crest: int = typer.Option(0, "--crest-iterations", help="Crest-factor reduction passes."),
    description: Optional[Path] = typer.Option(None, "--description",
                                               help="Description file (default: <output>.json)."),
):
    """Design a random-phase multisine (eq. 2.23 / 3.30) and write it with its description."""

    def go():
        from .ident import multisine as ms

        d = ms.Design(fs, f0, tuple(band), kind, group, tuple(inputs), orthogonal, periods,
                      realizations, offset, amplitude, tuple(limits), seed, crest)
        bad = ms.problems(d)
        if bad:
            _usage("excite", f"--{bad[0][0]}", bad[0][1])
        x = ms.design(d)
        desc = description or output.with_suffix(".json")
        _write_atomic(output, x.csv_text())
        _write_atomic(desc, json.dumps(x.description(), indent=1) + "\n")
        _excite_summary(x, output, desc)
        raise typer.Exit(EXIT_PASS)

    _guard(go)


def _excite_summary(x, output, desc):
    d = x.design
    n = x.signals.shape[0]
    typer.echo(f"wrote {output}: {n} samples ({n / d.sampling_rate:g} s) of {len(d.inputs)} "
               f"input(s): {d.realizations} realization(s) × {d.experiments} experiment(s) × "
               f"{d.periods} periods of {d.samples_per_period} samples", err=True)
    typer.echo(f"wrote {desc}: {x.lines.size} excited lines {x.lines[0] * d.f0:g} … "
               f"{x.lines[-1] * d.f0:g} Hz ({d.kind}), {x.detection.size} detection lines; "
               f"crest factor {', '.join(f'{c:.2f}' for c in x.crest_factor)}", err=True)


def identify(
    data: Path = typer.Argument(..., help="Measured data CSV (time_s + the named columns)."),
    inputs: List[str] = typer.Option(..., "--input", help="Input column (repeat for MIMO)."),
    outputs: List[str] = typer.Option(..., "--output", help="Output column (repeat)."),
    excitation: Optional[Path] = typer.Option(None, "--excitation",
                                              help="The description `cvtsize excite` wrote."),
    periods: Optional[int] = typer.Option(None, "--periods", help="Use at most P periods."),
    discard: int = typer.Option(0, "--discard", help="Periods to drop at each segment's start."),
    period: Optional[float] = typer.Option(None, "--period", help="Without a description: "
                                                                  "the period [s]."),
    f0: Optional[float] = typer.Option(None, "--f0", help="Without a description: 1/period [Hz]."),
    slip: bool = typer.Option(False, "--slip", help="Chapter 3's slip-mode criterion (eq. 3.32) "
                                                    "on the first output / first input."),
    slip_lines: tuple[int, int] = typer.Option((28, 32), "--slip-lines",
                                               help="Excited lines (from 1) it sums over."),
    slip_reference: float = typer.Option(90.0, "--slip-reference", help="|θ_ref| [deg]."),
    slip_sign: str = typer.Option("auto", "--slip-sign", help="θ_ref's sign: auto (the nearer "
                                                             "of ±θ_ref to the data), positive "
                                                             "or negative."),
    slip_threshold: float = typer.Option(20.0, "--slip-threshold", help="Macro-slip above [deg]."),
    format: SimFormat = typer.Option(SimFormat.text, "--format", "-f", help="text, json or markdown."),
    out: Optional[Path] = typer.Option(None, "-o", help="FRF CSV to write (one per element for "
                                                        "MIMO), with its figure."),
):
    """The BLA of measured data by the Fast LPM: noise and nonlinear levels, FRF files, slip."""

    def go():
        from .ident import identify as ident
        from .ident.data import OptionError
        from .ident.slip import SIGNS
        from .spec import SpecErrors

        if slip_sign not in SIGNS:
            _usage("identify", "--slip-sign", f"{slip_sign!r}: one of {', '.join(SIGNS)}")
        req = ident.Request(data, tuple(inputs), tuple(outputs), excitation, periods, discard,
                            period, f0, slip, tuple(slip_lines), slip_reference, slip_threshold,
                            slip_sign)
        for p, opt in ((data, "DATA"), (excitation, "--excitation")):
            if p is not None and not Path(p).is_file():
                typer.echo(f"{p}: {opt}: file not found", err=True)
                raise typer.Exit(EXIT_SPEC)
        try:
            res = ident.identify(req)
        except SpecErrors as exc:
            for e in exc.errors:
                typer.echo(str(e), err=True)
            raise typer.Exit(EXIT_SPEC)
        except OptionError as exc:
            _usage("identify", exc.option, str(exc))
        except ValueError as exc:
            _usage("identify", "options", str(exc))
        _render(res, format)
        if out is not None:
            _write_frf(res, out)
        raise typer.Exit(EXIT_FAIL if res.slip is not None and res.slip.verdict == "macro-slip"
                         else EXIT_PASS)

    _guard(go)


def _render(res, format):
    """Text and markdown through the tables; JSON through the presenter's document, each
    per-line quantity one array on one line."""
    from .report import presenters
    from .report.presenters import identification as presenter

    if format.value == "json":
        doc = {"data": res.data, "results": {"identification": presenter.json_document(res)}}
        sys.stdout.write(presenter.json_text(doc))
        return
    render_tables(presenters.tables(res), format.value, {}, "Identification")


def _write_frf(res, out: Path):
    """One FRF CSV per element (SISO: ``out`` itself) and its figure, through temporary names."""
    from .ident.identify import frf_csv
    from .report.plots import write_plots
    from .results import RunResult, StageOutput

    single = len(res.pairs) == 1
    for p in res.pairs:
        path = out if single else out.with_name(f"{out.stem}_{p.output}_{p.input}{out.suffix}")
        _write_atomic(path, frf_csv(res, p.output, p.input))
        typer.echo(f"wrote {path}", err=True)
    stage = StageOutput("identification", "Identification", res, [])
    run = RunResult(str(res.data), "", "", [stage])
    written = write_plots(run, out.parent, prefix=f"{out.stem}-")
    for _, name in written.get("identification", []):
        typer.echo(f"wrote {out.parent / name}", err=True)
    sys.stdout.flush()
