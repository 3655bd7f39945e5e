"""``cvtsize excite -o EXCITATION.csv [design options]``: a random-phase multisine and its
description (eq. 2.23 / 3.30).  Exit 0 done, 2 bad options, 3 internal error."""
from __future__ import annotations

import json
from pathlib import Path
from typing import List, Optional

from .common import EXIT_PASS, guard, usage
from .files import write_atomic
from .params import Exit, Option, echo


def excite(
    output: Path = Option(..., "--output", "-o", metavar="FILE", help="Excitation CSV to write (time_s + one "
                                                    "column per input)."),
    fs: float = Option(1000.0, "--fs", metavar="HZ", help="Sampling rate [Hz]."),
    f0: float = Option(1.0, "--f0", metavar="HZ", help="Frequency resolution [Hz] = 1/period."),
    band: tuple[float, float] = Option((1.0, 100.0), "--band", metavar="LO HI", help="Excited band [Hz]."),
    kind: str = Option("full", "--kind", metavar="KIND", help="full, odd or odd-random."),
    group: int = Option(4, "--group", metavar="N", help="odd-random: one detection line per group of "
                                           "this many odd lines."),
    inputs: List[str] = Option(["u"], "--input", metavar="NAME", help="Input name (repeat for MIMO)."),
    orthogonal: bool = Option(True, "--orthogonal/--no-orthogonal",
                              help="MIMO: n_u orthogonal experiments per realization "
                                   "(else one with independent phases)."),
    periods: int = Option(2, "--periods", metavar="N", help="Periods per experiment."),
    realizations: int = Option(1, "--realizations", metavar="N", help="Random-phase realizations."),
    offset: float = Option(0.5, "--offset", metavar="X", help="Operating point of the input."),
    amplitude: float = Option(0.1, "--amplitude", metavar="X", help="Largest excursion from the offset."),
    limits: tuple[float, float] = Option((0.0, 1.0), "--range", metavar="LO HI",
                                         help="The actuator's range (PWM duty 0 … 1)."),
    seed: int = Option(0, "--seed", metavar="N", help="Seed of the random phases."),
    crest: int = Option(0, "--crest-iterations", metavar="N", help="Crest-factor reduction passes."),
    description: Optional[Path] = Option(None, "--description", metavar="FILE",
                                         help="Description file (default: <output>.json)."),
):
    """Design a random-phase multisine (eq. 2.23 / 3.30) and write it with its description."""

    def go():
        from ..ident import multisine as ms

        d = ms.Design(fs, f0, tuple(band), kind, group, tuple(inputs), orthogonal, periods,
                      realizations, offset, amplitude, tuple(limits), seed, crest)
        bad = ms.problems(d)
        if bad:
            usage("excite", f"--{bad[0][0]}", bad[0][1])
        x = ms.design(d)
        desc = description or output.with_suffix(".json")
        write_atomic(output, x.csv_text())
        write_atomic(desc, json.dumps(x.description(), indent=1) + "\n")
        _excite_summary(x, output, desc)
        raise Exit(EXIT_PASS)

    guard(go)


def _excite_summary(x, output, desc):
    d = x.design
    n = x.signals.shape[0]
    echo(f"wrote {output}: {n} samples ({n / d.sampling_rate:g} s) of {len(d.inputs)} "
               f"input(s): {d.realizations} realization(s) × {d.experiments} experiment(s) × "
               f"{d.periods} periods of {d.samples_per_period} samples", err=True)
    echo(f"wrote {desc}: {x.lines.size} excited lines {x.lines[0] * d.f0:g} … "
               f"{x.lines[-1] * d.f0:g} Hz ({d.kind}), {x.detection.size} detection lines; "
               f"crest factor {', '.join(f'{c:.2f}' for c in x.crest_factor)}", err=True)
