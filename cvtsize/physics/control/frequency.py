"""Frequency responses and grids: exact delays, rational models, the log grid refined for a
delay, the speed loop's magnitudes (eq. 2.20–2.22, 2.28, 2.36/2.37).

Angular frequencies ω [rad/s]; every array of responses has shape (models, frequencies).

Functions
---------
frequency_grid(w_lo, w_hi, delay)     log grid, refined so that a delay e^{−jωT} turns less than
                                      CONTROL_DELAY_STEP rad per step (the Nyquist count needs a
                                      continuous curve)
grid_size(w_lo, w_hi, delay)          its size, without building it
grid_start(edges), past_band(edge)    the grid's span around the bounds' band edges
rational(w, gain, zeros, poles, resonances, integrators)
                                      K Π(1+s/z)/Π(1+s/p) Π ω_n²/(s²+2ζω_n s+ω_n²) / s^n at s = jω
delay(w, T)                           e^{−jωT}, exact (no Padé approximation)
speed_loop_magnitudes(M1..M4, X, w)   |S_v|, |S_d| of the first-order speed plants, real arithmetic
controller(w, ti)                     1 (P) or 1 + 1/(T_i jω) (PI)
worst_in_band(mag_db, band)           the largest |S| in a band, per model
"""
from __future__ import annotations

import numpy as np

from ...defaults import CONTROL_DELAY_STEP, CONTROL_GRID_BELOW_BAND, CONTROL_GRID_PAST_BAND
from ..grids import union


# --- frequency responses -----------------------------------------------------------------
def _lattice(w_lo, w_hi, delay, per_decade, max_step):
    """The log lattice w_lo·10^(k/per_decade) up to w_hi, and where the delay's phase step
    ωT·(10^(1/per_decade) − 1) would exceed ``max_step`` (None: nowhere below w_hi)."""
    n = max(int(np.ceil(np.log10(w_hi / w_lo) * per_decade)), 1)
    w = w_lo * 10 ** (np.arange(n + 1) / per_decade)
    if delay > 0 and w_hi * delay * (10 ** (1 / per_decade) - 1) > max_step:
        return w, max_step / (delay * (10 ** (1 / per_decade) - 1))
    return w, None


def _linear_count(w_end, w_lin0, delay, max_step) -> int:
    return int(np.ceil((w_end - w_lin0) * delay / max_step)) + 1


def frequency_grid(w_lo: float, w_hi: float, delay: float = 0.0, per_decade: int = 200,
                   max_step: float = CONTROL_DELAY_STEP, anchors=()) -> np.ndarray:
    """ω [rad/s] from w_lo to w_hi: ``per_decade`` log-spaced points on a fixed lattice
    w_lo·10^(k/per_decade) (so the points do not move with w_hi), refined where the delay's
    phase ωT would turn more than ``max_step`` rad between neighbours, plus ``anchors``
    (e.g. the bounds' band edges) exactly."""
    w, w_lin0 = _lattice(w_lo, w_hi, delay, per_decade, max_step)
    if w_lin0 is not None:   # from w_lin0 on, log steps are too wide: linear steps
        lin = w_lin0 + np.arange(_linear_count(w[-1], w_lin0, delay, max_step)) * max_step / delay
        w = union(w[w < w_lin0], lin)
    anchors = [a for a in anchors if w_lo <= a <= w[-1]]
    return union(w, anchors) if anchors else w


def grid_size(w_lo: float, w_hi: float, delay: float = 0.0, per_decade: int = 200,
              max_step: float = CONTROL_DELAY_STEP) -> int:
    """How many points frequency_grid(w_lo, w_hi, delay, per_decade) has (without anchors),
    without building its linear part (a guard against grids no run can afford)."""
    w, w_lin0 = _lattice(w_lo, w_hi, delay, per_decade, max_step)
    if w_lin0 is None:
        return len(w)
    return int(np.count_nonzero(w < w_lin0)) + _linear_count(w[-1], w_lin0, delay, max_step)


def grid_start(edges) -> float:
    """The frequency grid's first ω [rad/s]: CONTROL_GRID_BELOW_BAND below the lowest of the
    bounds' band edges ``edges`` [rad/s] (the stage and the spec rule use this one span)."""
    return min(edges) / CONTROL_GRID_BELOW_BAND


def past_band(edge: float) -> float:
    """The least top [rad/s] of a grid that shows a band ending at ``edge`` [rad/s]:
    CONTROL_GRID_PAST_BAND above it."""
    return CONTROL_GRID_PAST_BAND * edge


def rational(w, gain=1.0, zeros=(), poles=(), resonances=(), integrators=0):
    """Frequency response of a stable rational model at s = jω (corner frequencies in rad/s)."""
    s = 1j * np.asarray(w, dtype=float)
    h = np.full(s.shape, complex(gain))
    for z in zeros:
        h = h * (1 + s / z)
    for p in poles:
        h = h / (1 + s / p)
    for wn, zeta in resonances:
        h = h * wn ** 2 / (s ** 2 + 2 * zeta * wn * s + wn ** 2)
    if integrators:
        h = h / s ** integrators
    return h


def delay(w, T: float):
    """The exact delay e^{−jωT}."""
    return np.exp(-1j * np.asarray(w) * T)


def speed_loop_magnitudes(M1, M2, M3, M4, X, w):
    """|S_v| and |S_d| (eq. 2.36/2.37) of G_v = M4/(s − M1), G_d = (M3 s + M2)/(s − M1)
    with the rest of the loop X(jω) = T_h C_v, for every model × frequency, in real
    arithmetic: S_v = (s − M1)/(s − M1 + M4 X), S_d = (M3 s + M2)/(s − M1 + M4 X).

    M*: (models,) arrays; X: (freq,) or (models, freq) complex; w: (freq,) [rad/s].
    """
    M1, M2, M3, M4 = (np.asarray(m, float)[:, None] for m in (M1, M2, M3, M4))
    Xr, Xi = np.real(X), np.imag(X)
    a = M4 * Xr
    a -= M1
    a *= a
    b = M4 * Xi
    b += w
    b *= b
    a += b                        # |s − M1 + M4 X|²
    w2 = w * w
    s_v = np.add(M1 * M1, w2, out=b)   # b is free again
    s_v /= a
    s_d = np.multiply(M3 * M3, w2)     # M2² + M3² ω², the product's array written over
    s_d += M2 * M2
    s_d /= a
    return np.sqrt(s_v, out=s_v), np.sqrt(s_d, out=s_d)


def controller(w, ti):
    """c(jω) of C = K c: 1 (P, ``ti`` None) or 1 + 1/(T_i jω) (PI)."""
    return np.ones_like(w, dtype=complex) if ti is None else 1 + 1 / (1j * w * ti)


def worst_in_band(mag_db, band):
    """Worst (largest) |S| in dB within the band and the frequency index, per model."""
    m = np.where(band[None, :], mag_db, -np.inf)
    i = np.argmax(m, axis=1)
    return m[np.arange(m.shape[0]), i], i

