"""`cvtsize identify`: measured data → the BLA with its noise level, its nonlinear-distortion
level where the data separate it (≥ 2 realizations or detection lines), the FRF files the
control stage reads, and optionally chapter 3's slip verdict. What of the record is not
used (--discard, --periods, a tail shorter than a period, samples outside the segments) is
always reported.

Functions
---------
identify(req)        → IdentResult (raises SpecErrors for bad files, OptionError/ValueError
                       for bad use)
frf_csv(res, o, i)   → the text of one FRF file (control.valve[].frf_file's format + σ)
"""
from __future__ import annotations

from dataclasses import field
from pathlib import Path
from typing import Optional

import numpy as np

from ..records import dataclass
from ..results import NOJSON, quantity
from ..spec.errors import SpecError, SpecErrors
from ..units import TWO_PI, to_unit
from . import data as dio
from . import description as descmod
from . import lpm
from . import slip as slipmod
from .data import Discarded, OptionError

NL_UNSEPARATED = ("one realization without detection lines: the stochastic nonlinear "
                  "distortions cannot be told from the noise and the local polynomial's model "
                  "error, so σ_NL and σ_total are unknown (σ_noise is a lower bound); measure "
                  "≥ 2 realizations, or use an odd-random multisine (--kind odd-random)")


@dataclass(frozen=True)
class Request:
    data: Path
    inputs: tuple
    outputs: tuple
    excitation: Optional[Path] = None
    periods: Optional[int] = None            # use at most this many periods per segment
    discard: int = 0                         # periods dropped at the start of each segment
    period: Optional[float] = None           # [s] without a description
    f0: Optional[float] = None               # [Hz] without a description
    slip: bool = False
    slip_bins: tuple = slipmod.BINS
    slip_reference: float = slipmod.THETA_REF   # [deg] |θ_ref|
    slip_threshold: float = slipmod.THRESHOLD   # [deg]
    slip_sign: str = "auto"                     # slip.SIGNS


@dataclass
class PairResult:
    """One element G(output, input) of the BLA at the excited lines."""
    output: str
    input: str
    magnitude: np.ndarray = quantity("dB", "|G_BLA|")
    phase: np.ndarray = quantity("deg", "∠G_BLA, unwrapped from the lowest line")
    sigma_noise: np.ndarray = quantity("dB", "σ of G from the noise")
    sigma_nl: Optional[np.ndarray] = quantity("dB", "σ of G from the stochastic nonlinear "
                                                    "distortions (None: not separable)")
    sigma_total: Optional[np.ndarray] = quantity("dB", "σ of G in all (None: not separable)")
    median_noise_rel: float = quantity("dB", "median σ_noise − |G| over the lines")
    median_nl_rel: Optional[float] = quantity("dB", "median σ_NL − |G| over the lines")
    median_total_rel: Optional[float] = quantity("dB", "median σ_total − |G| over the lines")
    G: np.ndarray = field(default=None, metadata=NOJSON)
    var_noise: np.ndarray = field(default=None, metadata=NOJSON)
    var_nl: np.ndarray = field(default=None, metadata=NOJSON)
    var_total: np.ndarray = field(default=None, metadata=NOJSON)


@dataclass
class DetectionResult:
    """Output levels at the non-excited harmonic lines inside the band (odd multisines)."""
    output: str
    kind: str                                  # "even" or "odd"
    count: int
    level: float = quantity("dB", "mean |Y|² at those lines (transient removed)")
    noise: float = quantity("dB", "mean noise variance there")
    excess: float = quantity("dB", "level − noise: > ~3 dB flags a nonlinearity")


@dataclass
class SlipResult:
    output: str
    input: str
    first_line: int
    last_line: int
    verdict: str
    frequencies: np.ndarray = quantity("Hz")
    phases: np.ndarray = quantity("deg")
    theta_ref: float = quantity("deg", "θ_ref of eq. 3.32, signed as used")
    threshold: float = quantity("deg", "macro-slip above (fig. 3.21)")
    e_theta: float = quantity("deg", "eq. 3.32")
    reference_sign: str = ""                   # how θ_ref's sign was chosen


@dataclass
class IdentResult:
    data: str
    excitation: str
    method: str
    inputs: list
    outputs: list
    kind: str
    samples_per_period: int
    periods: int
    discarded: Discarded
    realizations: int
    experiments: int
    lines: int
    window: Optional[int]                              # None: Y U⁻¹ line by line
    nl_source: Optional[str]                           # how σ_NL was separated
    nl_note: Optional[str]                             # why it was not (None: it was)
    sampling_rate: float = quantity("Hz")
    f0: float = quantity("Hz", "frequency resolution: 1/period")
    frequency: np.ndarray = quantity("Hz", "the excited lines")
    pairs: list = field(default_factory=list)          # PairResult
    detection: list = field(default_factory=list)      # DetectionResult
    slip: Optional[SlipResult] = None

    def pair(self, output, input_):
        return next(p for p in self.pairs if p.output == output and p.input == input_)


def _db(var):
    with np.errstate(divide="ignore"):
        return 10 * np.log10(var)


def _rel(v, g2):
    return None if v is None else float(np.median(_db(v / g2)))


def _pairs(bla, inputs, outputs):
    out = []
    vnl_all, vt_all = bla.var_nl, bla.var_total
    for o, yo in enumerate(outputs):
        for i, ui in enumerate(inputs):
            G = bla.G[:, o, i]
            vn = bla.var_noise[:, o, i]
            vnl = None if vnl_all is None else vnl_all[:, o, i]
            vt = None if vt_all is None else vt_all[:, o, i]
            g2 = np.abs(G) ** 2
            db = lambda v: None if v is None else _db(v)   # noqa: E731
            out.append(PairResult(yo, ui, _db(g2), np.unwrap(np.angle(G)),
                                  _db(vn), db(vnl), db(vt), _rel(vn, g2), _rel(vnl, g2),
                                  _rel(vt, g2), G, vn, vnl, vt))
    return out


def _detection(bla, outputs):
    out = []
    for kind, sel in (("even", bla.detection % 2 == 0), ("odd", bla.detection % 2 == 1)):
        if not sel.any():
            continue
        for o, name in enumerate(outputs):
            lv, nv = float(np.mean(bla.det_level[o, sel])), float(np.mean(bla.det_noise[o, sel]))
            out.append(DetectionResult(name, kind, int(sel.sum()), float(_db(lv)), float(_db(nv)),
                                       float(_db(lv) - _db(nv))))
    return out


def _lines(req, data, desc, N, segs):
    """(excited, detection, f0 [Hz], kind) from the description or the measured input."""
    fs = 1 / data.step
    if desc is not None:
        return (np.array(desc["lines"], int), np.array(desc.get("detection_lines", []), int),
                fs / N, desc.get("kind", "full"))
    s = segs[0]
    u = np.stack([data.columns[c][s.start:s.start + s.periods * N] for c in req.inputs])
    k = dio.lines_from_input(lpm.spectrum(u, N, s.periods), s.periods)
    det = np.setdiff1d(np.arange(k.min(), k.max() + 1), k) if k.size else k
    odd = k.size and np.all(k % 2 == 1)
    return k, det, fs / N, "odd (found in the input)" if odd else "found in the input"


def _records(req, data, segs, N):
    out = []
    for s in segs:
        sl = slice(s.start, s.start + s.periods * N)
        u = np.stack([data.columns[c][sl] for c in req.inputs])
        y = np.stack([data.columns[c][sl] for c in req.outputs])
        out.append((s.realization, s.experiment, u, y, s.periods))
    return out


def _columns(req):
    """Each column once: an input is not its own output, nor given twice."""
    for opt, names in (("--input", req.inputs), ("--output", req.outputs)):
        for j, c in enumerate(names):
            if c in names[:j]:
                raise OptionError(opt, f"{c!r} given twice: name each column once")
    both = [c for c in req.outputs if c in req.inputs]
    if both:
        raise OptionError("--output", f"{both[0]!r} is also an --input: a column cannot be the "
                                      "response to itself (G would be 1 by construction)")


def _setup(req):
    _columns(req)
    data = dio.read_data(req.data, list(req.inputs) + list(req.outputs))
    desc = descmod.read_description(req.excitation) if req.excitation else None
    if desc is not None:
        dio.check_rate(data, desc["sampling_rate_hz"], str(req.excitation))
        N = int(desc["samples_per_period"])
        names = [x["name"] for x in desc["inputs"]]
        if len(names) != len(req.inputs):    # the data's names may differ; the order maps them
            raise OptionError("--input", f"{len(req.inputs)} column(s) for the {len(names)} "
                                         f"inputs of {req.excitation} ({', '.join(names)})")
    else:
        if req.period is None and req.f0 is None:
            raise OptionError("--period", "without --excitation, give --period SECONDS or "
                                          "--f0 HZ")
        N = dio.period_samples(1 / data.step, req.period, req.f0)
    segs = dio.segments(data, desc, N, req.discard, req.periods, str(req.excitation or ""))
    _varies(data, req)
    option = None if desc is not None else ("--period" if req.period is not None else "--f0")
    dio.check_period(data, segs, N, req.inputs, option)
    return data, desc, N, segs


def _varies(data, req):
    """A constant input excites nothing; a constant output did not respond: no BLA."""
    for c in (*req.inputs, *req.outputs):
        x = data.columns[c]
        if np.ptp(x) == 0:
            what = ("an input that never varies excites nothing" if c in req.inputs else
                    "an output that never varies did not respond (a sensor not connected?)")
            raise SpecErrors([SpecError(data.file, int(data.lines[0]), c,
                                        f"constant at {x[0]:g}: {what}")])


def _defined(res: "IdentResult"):
    """Every element's BLA finite and nonzero on every line, or a data error (no FRF file a
    design would read as -inf dB)."""
    for p in res.pairs:
        bad = ~(np.isfinite(p.magnitude) & np.isfinite(p.phase))
        if bad.any():
            f = to_unit(res.frequency[bad], "Hz")
            raise SpecErrors([SpecError(res.data, 0, p.output, (
                f"the BLA {p.output} / {p.input} is zero or undefined at {int(bad.sum())} of "
                f"{bad.size} lines ({f.min():.4g} … {f.max():.4g} Hz): the output does not "
                "respond to the input there"))])


def _method(bla) -> str:
    how = ("the BLA Y U⁻¹ line by line" if bla.window is None else
           f"the BLA by local polynomials (degree {bla.order_plant}) over {bla.window} lines")
    return (f"Fast LPM (transient from the non-excited bins, degree {bla.order_transient}; "
            f"{how})" + (f", averaged over {bla.realizations} realizations"
                         if bla.realizations > 1 else ""))


def identify(req: Request) -> IdentResult:
    data, desc, N, segs = _setup(req)
    k, det, f0, kind = _lines(req, data, desc, N, segs)
    if not k.size:
        raise ValueError("no excited line found in the input's spectrum")
    try:
        bla = lpm.fast_lpm(_records(req, data, segs, N), lpm.Lines(N, k, det, f0))
    except np.linalg.LinAlgError:
        raise SpecErrors([SpecError(data.file, 0, ", ".join(req.inputs), (
            "the inputs' spectra are singular (inputs identical or dependent across the "
            "experiments): they cannot separate the BLA's columns"))]) from None
    res = IdentResult(
        str(req.data), str(req.excitation) if req.excitation else "none (lines from the input)",
        _method(bla), list(req.inputs), list(req.outputs), kind, N, bla.periods,
        dio.discarded(data, segs, N, desc is not None), bla.realizations, bla.experiments,
        int(k.size), bla.window, bla.nl_source, None if bla.nl_source else NL_UNSEPARATED,
        TWO_PI / data.step, TWO_PI * f0, TWO_PI * bla.freq,
        _pairs(bla, req.inputs, req.outputs), _detection(bla, req.outputs))
    _defined(res)
    if req.slip:
        res.slip = _slip(res, req)
    return res


def _slip(res, req) -> SlipResult:
    p = res.pairs[0]
    v = slipmod.criterion(res.frequency / TWO_PI, p.G, req.slip_bins, req.slip_reference,
                          req.slip_threshold, req.slip_sign)
    return SlipResult(p.output, p.input, v.bins[0], v.bins[1], v.verdict, TWO_PI * v.frequencies,
                      np.radians(v.phases), np.radians(v.theta_ref), np.radians(v.threshold),
                      np.radians(v.e_theta), v.sign)


def frf_csv(res: IdentResult, output: str, input_: str) -> str:
    """One element as the FRF CSV control.valve[].frf_file reads (frf_magnitude: dB), with
    the σ columns it ignores: absolute, in the unit of |G| (output unit per input unit) —
    σ_noise, σ_NL and σ_total, or σ_noise alone where the distortions are not separable."""
    p = res.pair(output, input_)
    head = (f"# cvtsize identify: BLA {output} / {input_} from {Path(res.data).name}; "
            f"{res.method}; {res.periods} periods, {res.realizations} realization(s)\n")
    f, ph = to_unit(res.frequency, "Hz"), to_unit(p.phase, "deg")
    if p.var_total is None:
        head += (f"# σ_NL, σ_total: not separable ({res.nl_note.split(':')[0]})\n"
                 "frequency_hz,magnitude_db,phase_deg,sigma_noise\n")
        rows = [f"{a:.10g},{m:.10g},{b:.10g},{np.sqrt(c):.6g}"
                for a, m, b, c in zip(f, p.magnitude, ph, p.var_noise)]
    else:
        head += "frequency_hz,magnitude_db,phase_deg,sigma_noise,sigma_nl,sigma_total\n"
        rows = [f"{a:.10g},{m:.10g},{b:.10g},{np.sqrt(c):.6g},{np.sqrt(d):.6g},{np.sqrt(e):.6g}"
                for a, m, b, c, d, e in zip(f, p.magnitude, ph, p.var_noise, p.var_nl,
                                            p.var_total)]
    return head + "\n".join(rows) + "\n"
