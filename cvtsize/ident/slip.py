"""Chapter 3's slip-mode criterion (eq. 3.32, fig. 3.21).

    e_θ = Σ_{i = 28 … 32} |θ_ref − ∠G_BLA,i(1, 1)|      [deg]

i numbers the excited lines from 1 (the thesis's in-vehicle experiment: 32 lines up to about
3 Hz, so 28 … 32 are its last five, 2.7 … 3.1 Hz); ∠G is the phase of the BLA from the
primary clamping force to the speed ratio. Micro-slip models (Ide, Shafai, CMM: ṙ linear
in the shift force) put that phase at 90°; eq. 3.32 writes θ_ref = 90°, while the measured
micro-slip phases of fig. 3.15 sit near 100° — both are parameters here, 90° the default
(eq. 3.32's). Above about 20° (fig. 3.21) the variator enters macro-slip. Each term is the
angle between the two directions, wrapped to 0 … 180°.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BINS = (28, 32)          # eq. 3.32
THETA_REF = 90.0         # [deg] eq. 3.32 (fig. 3.15: ~100° measured)
THRESHOLD = 20.0         # [deg] fig. 3.21


@dataclass(frozen=True)
class SlipVerdict:
    bins: tuple                 # (first, last) excited-line numbers, from 1
    frequencies: np.ndarray     # [Hz] of those lines
    phases: np.ndarray          # [deg] ∠G there
    theta_ref: float            # [deg]
    threshold: float            # [deg]
    e_theta: float              # [deg]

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


def criterion(freq, G, bins=BINS, theta_ref=THETA_REF, threshold=THRESHOLD) -> SlipVerdict:
    """e_θ over the excited lines ``bins`` (first, last; numbered from 1) of the response G
    (one element, at the excited lines ``freq`` [Hz])."""
    first, last = bins
    if not 1 <= first <= last <= len(G):
        raise ValueError(f"lines {first} … {last}: the data has {len(G)} excited lines")
    sel = slice(first - 1, last)
    ph = np.degrees(np.angle(np.asarray(G)[sel]))
    return SlipVerdict((first, last), np.asarray(freq)[sel], ph, theta_ref, threshold,
                       float(np.sum(angle_error(theta_ref, ph))))
