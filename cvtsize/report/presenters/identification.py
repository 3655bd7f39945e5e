"""Presenter of `cvtsize identify`'s result: what ran, the BLA's summary per element, the
levels at the non-excited lines, the slip criterion, the BLA line by line (thinned for the
terminal: JSON and the FRF files have every line), and a figure per element like fig. 3.13
(|G_BLA| with σ_noise, σ_NL, σ_total; the phase)."""
from __future__ import annotations

import numpy as np

from ...ident.identify import IdentResult
from . import register
from ...units import to_unit
from ..plots import Plot
from ..tables import Table, fmt


def _hz(x):
    return to_unit(x, "Hz")


def _deg(x):
    return to_unit(x, "deg")

ROWS = 24      # lines shown per element in the text/markdown table


def _setup(res) -> Table:
    f = _hz(res.frequency)
    return Table("Identification: what ran", ["item", "value"], [
        ["data", res.data], ["excitation", res.excitation], ["method", res.method],
        ["inputs → outputs", f"{', '.join(res.inputs)} → {', '.join(res.outputs)}"],
        ["multisine", res.kind],
        ["sampling rate", f"{_hz(res.sampling_rate):.6g} Hz"],
        ["period", f"{res.samples_per_period} samples (f0 = {_hz(res.f0):.6g} Hz)"],
        ["periods used / discarded", f"{res.periods} / {res.discarded} per segment"],
        ["realizations × experiments", f"{res.realizations} × {res.experiments}"],
        ["excited lines", f"{res.lines} ({f[0]:.6g} … {f[-1]:.6g} Hz)"],
        ["local polynomial", f"degree 2 over {res.window} lines (transient: degree 2)"],
    ])


def _summary(res) -> Table:
    rows = []
    for p in res.pairs:
        nl = p.median_nl_rel - p.median_noise_rel
        rows.append([f"{p.output} / {p.input}", fmt(float(np.max(p.magnitude)), 1),
                     fmt(p.median_noise_rel, 1), fmt(p.median_nl_rel, 1), fmt(p.median_total_rel, 1),
                     (f"nonlinear distortions {fmt(nl, 1)} dB above the noise" if nl > 3 else
                      "at the noise level: no detectable nonlinear distortion")])
    return Table("BLA: its uncertainty relative to |G| (medians over the lines)",
                 ["element", "max |G| [dB]", "σ_noise − |G| [dB]", "σ_NL − |G| [dB]",
                  "σ_total − |G| [dB]", "reading"], rows,
                 note="σ_total: the BLA's standard deviation (noise and stochastic nonlinear "
                      "distortions); σ_NL² = σ_total² − σ_noise² (0 where negative).")


def _detection(res) -> Table | None:
    if not res.detection:
        return None
    rows = [[d.output, d.kind, str(d.count), fmt(d.level, 1), fmt(d.noise, 1), fmt(d.excess, 1),
             "nonlinear" if d.excess > 3 else "at the noise floor"] for d in res.detection]
    return Table("Non-excited lines: nonlinearity detection", [
        "output", "lines", "count", "level [dB]", "noise [dB]", "excess [dB]", "reading"], rows,
        note="Even lines show even nonlinearities, odd detection lines odd ones (odd and "
             "odd-random multisines); a level at the noise floor shows none.")


def _slip(res) -> Table | None:
    s = res.slip
    if s is None:
        return None
    ref, ph = _deg(s.theta_ref), _deg(s.phases)
    rows = [[str(i), f"{f:.4g}", fmt(p, 1), fmt(abs((p - ref + 180) % 360 - 180), 1)]
            for i, f, p in zip(range(s.first_line, s.last_line + 1), _hz(s.frequencies), ph)]
    rows.append(["e_θ", "", "", fmt(_deg(s.e_theta), 1)])
    return Table(f"Slip-mode criterion (eq. 3.32) on {s.output} / {s.input}: {s.verdict}",
                 ["line", "f [Hz]", "∠G [deg]", "|θ_ref − ∠G| [deg]"], rows,
                 note=f"θ_ref = {ref:g}° (eq. 3.32; fig. 3.15 measured ~100° in micro-slip); "
                      f"macro-slip when e_θ > {_deg(s.threshold):g}° (fig. 3.21).")


def _lines(res, p) -> Table:
    n = len(res.frequency)
    idx = np.unique(np.linspace(0, n - 1, min(n, ROWS)).round().astype(int))
    f, ph = _hz(res.frequency), _deg(p.phase)
    rows = [[f"{f[i]:.5g}", fmt(p.magnitude[i], 2), fmt(ph[i], 1),
             fmt(p.sigma_noise[i], 1), fmt(p.sigma_nl[i], 1), fmt(p.sigma_total[i], 1)]
            for i in idx]
    return Table(f"BLA {p.output} / {p.input}", ["f [Hz]", "|G| [dB]", "∠G [deg]",
                                                 "σ_noise [dB]", "σ_NL [dB]", "σ_total [dB]"],
                 rows, note=(f"{len(idx)} of {n} lines; JSON and the FRF files (-o) carry every "
                             "line." if len(idx) < n else None))


def tables(res) -> list[Table]:
    out = [_setup(res), _summary(res), _detection(res), _slip(res)]
    out += [_lines(res, p) for p in res.pairs]
    return [t for t in out if t is not None]


def _figure(res, p):
    def draw(fig):
        ax, bx = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
        f = _hz(res.frequency)
        ax.semilogx(f, p.magnitude, color="k", lw=1.2, label="|G_BLA|")
        for y, lab, c, ls in ((p.sigma_noise, "σ_noise", "C3", "-"),
                              (p.sigma_total, "σ_total", "C0", "-"), (p.sigma_nl, "σ_NL", "m", "--")):
            ax.semilogx(f, np.where(np.isfinite(y), y, np.nan), color=c, lw=0.9, ls=ls, label=lab)
        ax.set_ylabel(f"{p.output} / {p.input}\nmagnitude [dB]")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
        bx.semilogx(f, _deg(p.phase), color="k", lw=1.2, label="∠G_BLA")
        s = res.slip
        if s is not None and s.output == p.output and s.input == p.input:
            ref = _deg(s.theta_ref)
            bx.axhline(ref, color="C2", ls="--", lw=1, label=f"θ_ref {ref:g}°")
            bx.plot(_hz(s.frequencies), _deg(s.phases), "o", color="C2", ms=4,
                    label=f"eq. 3.32 lines: e_θ {_deg(s.e_theta):.1f}° ({s.verdict})")
        bx.set_ylabel("phase [deg]")
        bx.set_xlabel("frequency [Hz]")
        bx.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
        for a in (ax, bx):
            a.grid(True, which="both", alpha=0.3)
        fig.suptitle(f"BLA {p.output} / {p.input} (Fast LPM, {res.periods} periods × "
                     f"{res.realizations} realization(s))")

    stem = "bla" if len(res.pairs) == 1 else f"bla-{p.output}-{p.input}"
    return Plot(f"BLA {p.output} / {p.input} with its noise and nonlinear-distortion levels",
                stem, draw, size=(9, 6))


def plots(res) -> list[Plot]:
    return [_figure(res, p) for p in res.pairs]


register(IdentResult, tables=tables, plots=plots)
