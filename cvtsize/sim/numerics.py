"""The two numerical tools the simulation's inputs need, in closed form with numpy (no scipy
on the check path; tests/test_simulation.py compares both with scipy).

Functions
---------
state_space(num, den)      (A, B, C, D) of num(s)/den(s): the controllable canonical form
                           scipy.signal.tf2ss gives (SISO, proper)
tustin(A, B, C, D, dt)     the bilinear (Tustin) discretization at step dt [s], as
                           scipy.signal.cont2discrete(method="bilinear") computes it
monotone_cubic(x, y, t)    (f(t), f'(t)) of the monotone piecewise cubic Hermite interpolant
                           of scipy's PchipInterpolator, evaluated as scipy evaluates it
"""
from __future__ import annotations

import numpy as np

#: scipy.signal.normalize drops leading numerator coefficients of at most this magnitude
_NEGLIGIBLE = 1e-14


def state_space(num, den):
    """The controllable canonical form of num/den (descending powers of s), normalized by the
    denominator's leading coefficient; a strictly proper remainder and D = its direct term."""
    den = np.trim_zeros(np.asarray(den, float), "f")
    num = np.asarray(num, float)
    num, den = num / den[0], den / den[0]
    lead = 0
    while lead < len(num) - 1 and abs(num[lead]) <= _NEGLIGIBLE:
        lead += 1
    num = num[lead:]
    n = len(den)
    if len(num) > n:
        raise ValueError("improper transfer function: the numerator is longer than the "
                         "denominator")
    num = np.concatenate([np.zeros(n - len(num)), num])
    D = np.array([[num[0]]])
    if n == 1:
        return np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), D
    A = np.vstack([-den[1:][None, :], np.eye(n - 2, n - 1)])
    B = np.eye(n - 1, 1)
    C = (num[1:] - num[0] * den[1:])[None, :]
    return A, B, C, D


def tustin(A, B, C, D, dt):
    """(Ad, Bd, Cd, Dd): x' = Ad x + Bd u, y = Cd x + Dd u, the trapezoid rule at step dt
    (the generalized bilinear transform with α = 1/2: (I − α h A)⁻¹ …)."""
    alpha = 0.5
    n = A.shape[0]
    ima = np.eye(n) - alpha * dt * A
    Ad = np.linalg.solve(ima, np.eye(n) + (1.0 - alpha) * dt * A)
    Bd = np.linalg.solve(ima, dt * B)
    Cd = np.linalg.solve(ima.transpose(), C.transpose()).transpose()
    Dd = D + alpha * np.dot(C, Bd)
    return Ad, Bd, Cd, Dd


def _end_slope(h0, h1, m0, m1):
    """The one-sided three-point slope at an end, kept shape-preserving (Moler, *Numerical
    Computing with MATLAB*, 3.6, pchiptx)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


def _slopes(h, m):
    """The node slopes: 0 where the data turn or stay flat, else the weighted harmonic mean
    of the neighbouring secants (Fritsch & Butland 1984), which keeps the cubic monotone
    between monotone data (Fritsch & Carlson 1980)."""
    d = np.zeros(len(m) + 1)
    if len(m) == 1:
        d[:] = m[0]
        return d
    sm = np.sign(m)
    flat = (sm[1:] != sm[:-1]) | (m[1:] == 0) | (m[:-1] == 0)
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        whmean = (w1 / m[:-1] + w2 / m[1:]) / (w1 + w2)
    d[1:-1][~flat] = 1.0 / whmean[~flat]
    d[0] = _end_slope(h[0], h[1], m[0], m[1])
    d[-1] = _end_slope(h[-1], h[-2], m[-1], m[-2])
    return d


def monotone_cubic(x, y, t):
    """(f(t), f'(t)) of the monotone cubic through (x, y) (x strictly increasing, ≥ 2 points;
    extrapolated by the end pieces).  No overshoot: f stays within each interval's data."""
    x, y, t = (np.asarray(a, float) for a in (x, y, t))
    h = np.diff(x)
    m = np.diff(y) / h
    d = _slopes(h, m)
    a = (d[:-1] + d[1:] - 2 * m) / h
    c0, c1, c2, c3 = a / h, (m - d[:-1]) / h - a, d[:-1], y[:-1]
    i = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    s = t - x[i]
    s2 = s * s
    value = ((c3[i] + c2[i] * s) + c1[i] * s2) + c0[i] * (s2 * s)
    slope = (c2[i] + (c1[i] * 2.0) * s) + (c0[i] * 3.0) * s2
    return value, slope
