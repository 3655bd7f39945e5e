"""``cvtsize identify DATA.csv --input … --output … [...]``: the BLA of measured data by the
Fast LPM, its σ, FRF files, the slip criterion.  Exit 0 done (micro-slip or no criterion),
1 the slip criterion says macro-slip, 2 bad input (file:line), 3 internal error."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

from .common import EXIT_FAIL, EXIT_PASS, EXIT_SPEC, emit, format_choice, guard, usage
from .files import write_atomic
from .params import Argument, Exit, Option, echo


def identify(
    data: Path = Argument(..., metavar="DATA", help="Measured data CSV (time_s + the named columns)."),
    inputs: List[str] = Option(..., "--input", metavar="NAME", help="Input column (repeat for MIMO)."),
    outputs: List[str] = Option(..., "--output", metavar="NAME", help="Output column (repeat)."),
    excitation: Optional[Path] = Option(None, "--excitation", metavar="FILE",
                                        help="The description `cvtsize excite` wrote."),
    periods: Optional[int] = Option(None, "--periods", metavar="P", help="Use at most P periods."),
    discard: int = Option(0, "--discard", metavar="N", help="Periods to drop at each segment's start."),
    period: Optional[float] = Option(None, "--period", metavar="S", help="Without a description: "
                                                            "the period [s]."),
    f0: Optional[float] = Option(None, "--f0", metavar="HZ", help="Without a description: 1/period [Hz]."),
    slip: bool = Option(False, "--slip", help="Chapter 3's slip-mode criterion (eq. 3.32) "
                                              "on the first output / first input."),
    slip_lines: tuple[int, int] = Option((28, 32), "--slip-lines", metavar="FIRST LAST",
                                         help="Excited lines (from 1) it sums over."),
    slip_reference: float = Option(90.0, "--slip-reference", metavar="DEG",
                                   help="|θ_ref| [deg]."),
    slip_sign: str = Option("auto", "--slip-sign", metavar="SIGN",
                            help="θ_ref's sign: auto (the nearer of ±θ_ref to the data), "
                                 "positive or negative."),
    slip_threshold: float = Option(20.0, "--slip-threshold", metavar="DEG", help="Macro-slip above [deg]."),
    format: str = Option("text", "--format", "-f", metavar="FORMAT",
                         callback=format_choice("tables"), help="text, json or markdown."),
    out: Optional[Path] = Option(None, "-o", metavar="FILE", help="FRF CSV to write (one per element for "
                                                  "MIMO), with its figure."),
):
    """The BLA of measured data by the Fast LPM: noise and nonlinear levels, FRF files, slip."""

    def go():
        from ..ident import identify as ident
        from ..ident.data import OptionError
        from ..ident.slip import SIGNS
        from ..spec import SpecErrors

        if slip_sign not in SIGNS:
            usage("identify", "--slip-sign", f"{slip_sign!r}: one of {', '.join(SIGNS)}")
        req = ident.Request(data, tuple(inputs), tuple(outputs), excitation, periods, discard,
                            period, f0, slip, tuple(slip_lines), slip_reference, slip_threshold,
                            slip_sign)
        for p, opt in ((data, "DATA"), (excitation, "--excitation")):
            if p is not None and not Path(p).is_file():
                echo(f"{p}: {opt}: file not found", err=True)
                raise Exit(EXIT_SPEC)
        try:
            res = ident.identify(req)
        except SpecErrors as exc:
            emit(_document(data, None, EXIT_SPEC, exc.errors), format)
            raise Exit(EXIT_SPEC)
        except OptionError as exc:
            usage("identify", exc.option, str(exc))
        except ValueError as exc:
            usage("identify", "options", str(exc))
        if out is not None:
            _write_frf(res, out)
        code = EXIT_FAIL if res.slip is not None and res.slip.verdict == "macro-slip" else EXIT_PASS
        emit(_document(data, res, code), format)
        raise Exit(code)

    guard(go)


def _document(data, res, code, errors=()):
    """The identification ``res`` as a document (None: the data could not be used)."""
    from ..report import presenters
    from ..report.document import Document, Tables
    from ..report.presenters import identification as presenter

    if res is None:
        payload = {"data": str(data), "results": {}}
        return Document("identify", "tables", None, code, tuple(errors), payload=payload)
    payload = {"data": res.data, "results": {"identification": presenter.json_document(res)}}
    body = Tables("Identification", presenters.tables(res))
    return Document("identify", "tables", body, code, payload=payload)


def _write_frf(res, out: Path):
    """One FRF CSV per element (SISO: ``out`` itself) and its figure, through temporary names."""
    from ..ident.identify import frf_csv
    from ..report.plots import write_plots
    from ..results import RunResult, StageOutput

    single = len(res.pairs) == 1
    for p in res.pairs:
        path = out if single else out.with_name(f"{out.stem}_{p.output}_{p.input}{out.suffix}")
        write_atomic(path, frf_csv(res, p.output, p.input))
        echo(f"wrote {path}", err=True)
    stage = StageOutput("identification", "Identification", res, [])
    run = RunResult(str(res.data), "", "", [stage])
    written = write_plots(run, out.parent, prefix=f"{out.stem}-")
    for _, name in written.get("identification", []):
        echo(f"wrote {out.parent / name}", err=True)
    sys.stdout.flush()
