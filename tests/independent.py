"""An independent judge of the control design, for the tests: python-control for the rational
parts, the exact delay multiplied in on a dense grid of its own, stability from the closed-loop
poles with a 12th-order Padé delay, margins from its own crossover search.  Nothing here calls
cvtsize.physics.control.

Verdicts follow the spec's requirements: every bound |N S| ≤ 10^(dB/20) on its band, closed-loop
stability, the gain stable at both K·g and K/g (the gain margin g at both ends of the stable
range) and the phase margin at every crossover.
"""
from __future__ import annotations

import math

import control as ct
import numpy as np

PADE_ORDER = 12


def _pi(K, Ti):
    return ct.tf([K * Ti, K], [Ti, 0]) if Ti is not None else ct.tf([K], [1])


def _delay(T):
    num, den = ct.pade(T, PADE_ORDER)
    return ct.tf(num, den)


def valve(gain, pole_hz):
    """G_h without its delay: gain/(1 + s/ω_p)."""
    return ct.tf([gain], [1 / (2 * math.pi * pole_hz), 1])


def _response(sys, w):
    return np.asarray(ct.frequency_response(sys, w).complex).ravel()


def _stable(L_rational):
    """Closed loop of a rational (Padé-delayed) open loop: every pole in the left half plane."""
    return bool(np.all(np.real(ct.poles(ct.feedback(L_rational, 1))) < -1e-9))


def _phase_margin(Lw):
    """Least angle [deg] between L(jω) and −1 at its crossovers |L| = 1 (∞ without one)."""
    mag = np.abs(Lw)
    idx = np.nonzero((mag[:-1] - 1) * (mag[1:] - 1) <= 0)[0]
    pms = []
    for i in idx:
        t = (1 - mag[i]) / (mag[i + 1] - mag[i]) if mag[i + 1] != mag[i] else 0.0
        Lc = Lw[i] + t * (Lw[i + 1] - Lw[i])
        pms.append(180 - abs(math.degrees(np.angle(Lc))))
    return min(pms) if pms else math.inf


def inner_verdict(K, Ti, gain=1e5, pole_hz=5.0, T=2e-3, bound_db=-30.0, band=10.0,
                  gm_db=6.0, pm_deg=30.0) -> bool:
    G, C = valve(gain, pole_hz), _pi(K, Ti)
    w = np.union1d(np.geomspace(1e-3, 1e6, 60001), [band])
    Lw = _response(G * C, w) * np.exp(-1j * w * T)
    worst = np.max(20 * np.log10(np.abs(1 / (1 + Lw[w <= band]))))
    g = 10 ** (gm_db / 20)
    stable = all(_stable(G * _pi(k, Ti) * _delay(T)) for k in (K, K * g, K / g))
    return bool(worst <= bound_db and stable and _phase_margin(Lw) >= pm_deg)


def outer_verdict(Kv, Tv, points, Kh, Th, gain=1e5, pole_hz=5.0, T=2e-3, sv=(-26.0, 0.1),
                  sd=(-16.0, 0.1), gm_db=6.0, pm_deg=30.0) -> bool:
    """``points``: (M1, M2, M3, M4) per design point; the plant sign(M4) G_v = |M4|/(s − M1)."""
    G = valve(gain, pole_hz)
    Lh_w = lambda w: _response(G * _pi(Kh, Th), w) * np.exp(-1j * w * T)   # noqa: E731
    Th_rational = ct.feedback(G * _pi(Kh, Th) * _delay(T), 1)
    w = np.union1d(np.geomspace(1e-5, 1e4, 40001), [sv[1], sd[1]])
    Lh = Lh_w(w)
    Thw = Lh / (1 + Lh)
    g = 10 ** (gm_db / 20)
    for M1, M2, M3, M4 in points:
        Gv = ct.tf([abs(M4)], [1, -M1])
        Gdw = (M3 * 1j * w + M2) / (1j * w - M1)
        Lw = _response(Gv * _pi(Kv, Tv), w) * Thw
        Sv = 1 / (1 + Lw)
        if np.max(20 * np.log10(np.abs(Sv[w <= sv[1]]))) > sv[0]:
            return False
        if np.max(20 * np.log10(np.abs(Gdw * Sv)[w <= sd[1]])) > sd[0]:
            return False
        if not all(_stable(Gv * _pi(k, Tv) * Th_rational) for k in (Kv, Kv * g, Kv / g)):
            return False
        if _phase_margin(Lw) < pm_deg:
            return False
    return True
