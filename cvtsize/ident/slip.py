"""Chapter 3's slip-mode criterion (eq. 3.32, fig. 3.21), with the reference's sign taken
from the data.

    e_θ = Σ_{i = 28 … 32} |θ_ref − ∠G_BLA,i(1, 1)|      [deg]

i numbers the excited lines from 1 (the thesis's in-vehicle experiment: 32 lines up to about
3 Hz, so 28 … 32 are its last five, 2.7 … 3.1 Hz); ∠G is the phase of the BLA from the
primary clamping force to the speed ratio. Micro-slip models (Ide, Shafai, CMM: ṙ linear
in the shift force) make the ratio an integral of the force: a phase of ±90°, the sign set
by the data's convention — with r = ω_s/ω_p eq. 2.14's ṙ grows with F_p and K/(s + a) reads
−90°; with r = ω_p/ω_s, or a force logged with the other sign, +90°. Eq. 3.32 writes 90°;
the measured micro-slip phases of fig. 3.15 sit near 100° (a ~10° extra lag).

The reference's magnitude is a parameter (90°, eq. 3.32's, by default); its sign by default
comes from the data: of +|θ_ref| and −|θ_ref| the one nearer to ∠G over the criterion's
lines (one sign for all of them), so a micro-slip point reads micro-slip in either
convention, and a phase that has moved away from ±90° (macro-slip) reads macro-slip in
both. A phase turned by 180° is the other convention, not macro-slip: the phase alone cannot
tell them apart. ``sign`` "positive" or "negative" fixes it instead. Above about 20°
(fig. 3.21) the variator is in macro-slip. Each term is the angle between two directions,
wrapped to 0 … 180°.
"""
from __future__ import annotations

import numpy as np

from ..records import dataclass

BINS = (28, 32)          # eq. 3.32
THETA_REF = 90.0         # [deg] |θ_ref|, eq. 3.32 (fig. 3.15: ~100° measured)
THRESHOLD = 20.0         # [deg] fig. 3.21
SIGNS = ("auto", "positive", "negative")


@dataclass(frozen=True)
class SlipVerdict:
    bins: tuple                 # (first, last) excited-line numbers, from 1
    frequencies: np.ndarray     # [Hz] of those lines
    phases: np.ndarray          # [deg] ∠G there
    theta_ref: float            # [deg] the signed reference used
    threshold: float            # [deg]
    e_theta: float              # [deg]
    sign: str                   # how the reference's sign was chosen

    @property
    def macro_slip(self) -> bool:
        return bool(self.e_theta > self.threshold)

    @property
    def verdict(self) -> str:
        return "macro-slip" if self.macro_slip else "micro-slip"


def angle_error(theta_ref, phase_deg):
    """|θ_ref − φ| as the angle between two directions: 0 … 180° [deg]."""
    d = (np.asarray(phase_deg, float) - theta_ref + 180.0) % 360.0 - 180.0
    return np.abs(d)


def reference(ph, theta_ref: float, sign: str = "auto") -> tuple[float, str]:
    """(the signed θ_ref [deg], how its sign was chosen) for the phases ``ph`` [deg]."""
    mag = abs(float(theta_ref))
    if sign == "positive":
        return mag, "positive (--slip-sign)"
    if sign == "negative":
        return -mag, "negative (--slip-sign)"
    if sign != "auto":
        raise ValueError(f"slip sign {sign!r}: one of {', '.join(SIGNS)}")
    pos, neg = float(np.sum(angle_error(mag, ph))), float(np.sum(angle_error(-mag, ph)))
    return (mag if pos <= neg else -mag), f"from the data: of ±{mag:g}° the nearer to ∠G"


def criterion(freq, G, bins=BINS, theta_ref=THETA_REF, threshold=THRESHOLD,
              sign="auto") -> SlipVerdict:
    """e_θ over the excited lines ``bins`` (first, last; numbered from 1) of the response G
    (one element, at the excited lines ``freq`` [Hz]); the reference's sign per ``sign``."""
    first, last = bins
    if not 1 <= first <= last <= len(G):
        raise ValueError(f"lines {first} … {last}: the data has {len(G)} excited lines")
    sel = slice(first - 1, last)
    ph = np.degrees(np.angle(np.asarray(G)[sel]))
    ref, how = reference(ph, theta_ref, sign)
    return SlipVerdict((first, last), np.asarray(freq)[sel], ph, ref, threshold,
                       float(np.sum(angle_error(ref, ph))), how)
