"""Random-phase multisine excitation (eq. 2.23, 3.30; Pintelon & Schoukens 2012, ch. 2, 3).

    u_i^[m,e](t) = offset_i + c_i Σ_k A sin(2π f0 k t + φ_k^[m] + 2π i e/n_e)

One period has N = fs/f0 samples; the lines k are f0·k inside the band. Kinds:
``full`` every line; ``odd`` the odd lines (the even ones detect even nonlinearities);
``odd-random`` the odd lines with one of every ``group`` consecutive odd lines left out at
random (detection lines for odd nonlinearities). The phases are independent uniform on
[−π, π) per line, realization m and input (eq. 2.23). With several inputs and
``orthogonal``, each realization is n_e = n_u experiments whose input i carries the extra
phase 2π i e/n_u (a DFT matrix: the inputs' spectra are invertible line by line,
Dobrowiecki et al. 2006); without it, one experiment with independent phases per input
(the thesis's RPOM of eq. 3.30, which the local polynomial method separates).
c_i scales input i so that its largest excursion from the offset over all its experiments
is the amplitude: offset ± amplitude is the range the signal uses. Crest-factor reduction
(optional) clips and restores the amplitude spectrum (van der Ouderaa et al. 1988).

Classes / functions
-------------------
Design           the parameters (SI: Hz, s; amplitudes in the input's own unit)
Excitation       design + lines + phases + the time signals, .csv_text(), .description()
design(d)        → Excitation
"""
from __future__ import annotations

import math
from dataclasses import field

import numpy as np

from ..records import dataclass

KINDS = ("full", "odd", "odd-random")
FORMAT = "cvtsize-excitation"
VERSION = 1


@dataclass(frozen=True)
class Design:
    sampling_rate: float            # [Hz]
    f0: float                       # frequency resolution [Hz] (1/period)
    band: tuple                     # (f_lo, f_hi) [Hz], lines f0 k inside it
    kind: str = "full"
    group: int = 4                  # odd-random: one of every `group` odd lines left out
    inputs: tuple = ("u",)
    orthogonal: bool = True
    periods: int = 2
    realizations: int = 1
    offset: float = 0.5
    amplitude: float = 0.1          # largest |u − offset|
    limits: tuple = (0.0, 1.0)      # the actuator's range (PWM duty 0 … 1: the thesis's)
    seed: int = 0
    crest_iterations: int = 0

    @property
    def samples_per_period(self) -> int:
        return int(round(self.sampling_rate / self.f0))

    @property
    def experiments(self) -> int:
        return len(self.inputs) if self.orthogonal and len(self.inputs) > 1 else 1


def problems(d: Design) -> list[tuple[str, str]]:
    """(option, message) for every way the design cannot be made; [] when it can."""
    out = []
    n = d.sampling_rate / d.f0
    if abs(n - round(n)) > 1e-9 * n:
        out.append(("f0", f"the period must be a whole number of samples: fs/f0 = {n:.6g}"))
    lo, hi = d.band
    if not 0 < lo <= hi:
        out.append(("band", f"needs 0 < f_lo ≤ f_hi (got {lo:g} … {hi:g} Hz)"))
    elif hi >= d.sampling_rate / 2:
        out.append(("band", f"f_hi {hi:g} Hz is not below the Nyquist frequency "
                            f"{d.sampling_rate / 2:g} Hz"))
    if d.kind not in KINDS:
        out.append(("kind", f"unknown {d.kind!r} (known: {', '.join(KINDS)})"))
    if d.periods < 1 or d.realizations < 1:
        out.append(("periods", "periods and realizations must be ≥ 1"))
    if len(set(d.inputs)) != len(d.inputs) or not d.inputs:
        out.append(("inputs", "needs one or more distinct names"))
    a, b = d.limits
    if not (a <= d.offset - d.amplitude and d.offset + d.amplitude <= b) or d.amplitude <= 0:
        out.append(("amplitude", f"offset ± amplitude = {d.offset - d.amplitude:g} … "
                                 f"{d.offset + d.amplitude:g} must lie inside the actuator's "
                                 f"range {a:g} … {b:g} (and the amplitude be > 0)"))
    if not out and not len(lines(d)[0]):
        out.append(("band", "no excited line inside the band"))
    if d.kind == "odd-random" and d.group < 2:
        out.append(("group", "odd-random needs groups of ≥ 2 odd lines"))
    return out


def lines(d: Design, rng=None):
    """(excited, detection) line numbers k (f = f0 k) inside the band."""
    k = np.arange(max(1, math.ceil(d.band[0] / d.f0 - 1e-9)),
                  math.floor(d.band[1] / d.f0 + 1e-9) + 1)
    if d.kind == "full":
        return k, np.array([], dtype=int)
    odd = k[k % 2 == 1]
    even = k[k % 2 == 0]
    if d.kind == "odd":
        return odd, even
    rng = rng or np.random.default_rng(d.seed)
    out = np.zeros(odd.size, dtype=bool)
    for g in range(0, odd.size, d.group):
        block = np.arange(g, min(g + d.group, odd.size))
        if block.size == d.group:
            out[rng.choice(block)] = True
    return odd[~out], np.sort(np.concatenate([even, odd[out]]))


@dataclass
class Excitation:
    design: Design
    lines: np.ndarray               # excited k
    detection: np.ndarray           # non-excited k in the band (even / odd detection lines)
    phases: np.ndarray              # (realizations, inputs, lines) [rad], before the e shift
    scale: np.ndarray               # (inputs,) c_i
    signals: np.ndarray             # (samples, inputs): every segment, one after the other
    segments: list = field(default_factory=list)   # dicts: realization, experiment, start
    crest_factor: np.ndarray = None                # (inputs,) peak/RMS of the AC part

    def csv_text(self) -> str:
        d = self.design
        t = np.arange(self.signals.shape[0]) / d.sampling_rate
        head = "time_s," + ",".join(d.inputs)
        rows = [f"{ti:.9g}," + ",".join(f"{x:.12g}" for x in row)
                for ti, row in zip(t, self.signals)]
        return head + "\n" + "\n".join(rows) + "\n"

    def description(self) -> dict:
        d = self.design
        return {
            "format": FORMAT, "version": VERSION,
            "sampling_rate_hz": d.sampling_rate, "f0_hz": d.f0,
            "samples_per_period": d.samples_per_period, "periods": d.periods,
            "realizations": d.realizations, "experiments": d.experiments,
            "kind": d.kind, "group": d.group if d.kind == "odd-random" else None,
            "band_hz": list(d.band), "seed": d.seed, "orthogonal": d.orthogonal,
            "inputs": [{"name": n, "offset": d.offset, "amplitude": d.amplitude,
                        "scale": float(self.scale[i]), "crest_factor": float(self.crest_factor[i])}
                       for i, n in enumerate(d.inputs)],
            "limits": list(d.limits),
            "lines": [int(k) for k in self.lines],
            "detection_lines": [int(k) for k in self.detection],
            "phases_rad": np.round(self.phases, 12).tolist(),
            "segments": self.segments,
        }


def _period(N, k, phases):
    """One period of Σ sin(2π k n/N + φ) (unit amplitude per line), by the inverse FFT."""
    X = np.zeros(N // 2 + 1, dtype=complex)
    X[k] = np.exp(1j * (phases - np.pi / 2)) * N / 2     # sin = cos(· − π/2)
    return np.fft.irfft(X, n=N)


def _crest(x):
    return float(np.max(np.abs(x)) / math.sqrt(np.mean(x ** 2)))


def _crest_reduce(x, N, k, iterations):
    """Clip at 90 % of the peak and restore the flat amplitude spectrum, ``iterations``
    times; keep the lowest crest factor met. The lines and their amplitudes stay, the
    phases change (no longer uniform random: the report says so)."""
    best = x
    for _ in range(iterations):
        level = 0.9 * np.max(np.abs(x))
        X = np.fft.rfft(np.clip(x, -level, level))
        x = _period(N, k, np.angle(X[k]) + np.pi / 2)
        if _crest(x) < _crest(best):
            best = x
    return best


def _phases(d, k, rng):
    return rng.uniform(-np.pi, np.pi, size=(d.realizations, len(d.inputs), k.size))


def design(d: Design) -> Excitation:
    """The excitation of a valid design (see problems())."""
    rng = np.random.default_rng(d.seed)
    k, det = lines(d, rng)
    N, E, nu = d.samples_per_period, d.experiments, len(d.inputs)
    ph = _phases(d, k, rng)
    periods = np.zeros((d.realizations, E, nu, N))
    for m in range(d.realizations):
        for i in range(nu):
            if d.crest_iterations:
                base = _crest_reduce(_period(N, k, ph[m, i]), N, k, d.crest_iterations)
                ph[m, i] = np.angle(np.fft.rfft(base)[k]) + np.pi / 2
            for e in range(E):
                periods[m, e, i] = _period(N, k, ph[m, i] + 2 * np.pi * i * e / nu)
    peak = np.max(np.abs(periods), axis=(0, 1, 3))
    scale = d.amplitude / peak
    rms = np.sqrt(np.mean(periods ** 2, axis=(0, 1, 3)))
    sig, segs = [], []
    for m in range(d.realizations):
        for e in range(E):
            segs.append({"realization": m, "experiment": e,
                         "start_sample": sum(s.shape[0] for s in sig), "periods": d.periods})
            one = d.offset + scale[None, :] * periods[m, e].T
            sig.append(np.tile(one, (d.periods, 1)))
    return Excitation(d, k, det, ph, scale, np.concatenate(sig), segs, peak / rms)
