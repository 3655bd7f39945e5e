"""The best linear approximation (BLA) by the Fast Local Polynomial Method (Pintelon,
Barbé, Vandersteen & Schoukens 2011, "Improved (non-)parametric identification of dynamic
systems excited by periodic signals — the multivariate case", MSSP 25; the thesis's
section 3.3.4), vectorized over the lines. docs/identification.md states it in full.

For each segment (one experiment of one realization, P ≥ 2 periods of N samples), the DFT
of all P N samples, scaled by 1/P (the excited bins K = P k then equal the period-averaged
spectrum at line k):

A. transient and noise: at each excited (and detection) bin K the 2(R_T + 2) nearest bins
   that are not harmonics of the period carry only the transient (leakage) and the noise.
   A degree-R_T polynomial in (b − K) fitted to them gives the transient at K (removed from
   inputs and outputs) and, from its residual, the noise variance there (times 1 + c00: the
   removal's own error). The fits share their design matrix wherever the bins around K lie
   alike (everywhere but near DC and Nyquist): one projection per pattern.
B. the BLA of one realization: where the input matrix is square (SISO, orthogonal MIMO:
   E = n_u experiments) G = Y U⁻¹ line by line (no smoothing, no bias), its noise variance
   σ²_V [(U Uᴴ)⁻¹]_jj; with one MIMO experiment, over the 2n + 1 excited lines nearest to
   line k, Y(k + r) = Σ_s G_s r^s U(k + r) (degree R_G), G = G_0 and the noise variance
   σ²_V [(KᴴK)⁻¹]_jj.
C. the stochastic nonlinear distortions, only where the data separate them from the noise:
   * M ≥ 2 realizations: G = the mean of the G_m, σ²_total = 1/(M(M−1)) Σ |G_m − G|² (the
     thesis's BLA variance), σ²_noise = the mean of theirs / M, σ²_NL = σ²_total − σ²_noise
     (≥ 0);
   * one realization with detection lines that carry the distortions of the excited lines
     (the odd ones of an odd multisine, any of a full one): |Y|² − σ²_V there, averaged over
     the nearest detection lines, is the distortions' variance on Y at the excited line;
     σ²_NL = it · the same factor as the noise, σ²_total = σ²_noise + σ²_NL;
   * otherwise (one realization, no such lines) σ²_NL and σ²_total are None: the residual
     of a local polynomial would mix the distortions with its own model error.

Functions
---------
spectrum(x, N, P)        → (channels, bins) complex, scaled 1/P
transient(X, P, bins, R) → (transient (ch, L), noise variance (ch, L), c00 (L,))
local_bla(U, vn, k, R)   → (G, noise factor) at every line, one realization, one experiment
direct_bla(U, Y)         → (G, noise factor): Y U⁻¹ line by line
fast_lpm(records, Lines(N, k, det, f0)) → BLA
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..records import dataclass

DETECTION_WINDOW = 8     # detection lines averaged for the distortion level at an excited line


@dataclass(kw_only=True)
class BLA:
    lines: np.ndarray          # excited line numbers k (f = f0 k)
    f0: float                  # [Hz]
    G: np.ndarray              # (L, ny, nu) complex
    var_total: Optional[np.ndarray]   # (L, ny, nu) [|G|²]; None where it cannot be separated
    var_noise: np.ndarray      # (L, ny, nu)
    detection: np.ndarray      # non-excited harmonic lines analysed
    det_level: np.ndarray      # (ny, D) mean |Y|² there (transient removed)
    det_noise: np.ndarray      # (ny, D) the noise variance there
    realizations: int
    periods: int
    experiments: int
    order_transient: int
    order_plant: int
    window: Optional[int]      # excited lines per local regression (None: Y U⁻¹ per line)
    nl_source: Optional[str] = None    # how σ_NL was separated (None: it was not)

    @property
    def freq(self):
        return self.lines * self.f0

    @property
    def var_nl(self):
        if self.var_total is None:
            return None
        return np.maximum(self.var_total - self.var_noise, 0.0)


def spectrum(x, N: int, P: int):
    """DFT of P whole periods (x: (channels, N P)), scaled by 1/P, bins 0 … N P/2."""
    return np.fft.rfft(x[:, :N * P], axis=1) / P


def _window(cand, centre, q):
    """For each centre, a window of q consecutive candidates around it (sorted ``cand``;
    shifted inwards at the ends): indices (L, q)."""
    q = min(q, cand.size)
    pos = np.searchsorted(cand, centre)
    start = np.clip(pos - q // 2, 0, cand.size - q)
    return start[:, None] + np.arange(q)[None, :]


def _patterns(off):
    """[(rows, pattern)]: the rows of the integer array ``off`` (L, q) grouped by equal
    content (a row key by an integer projection, each group checked element by element)."""
    w = np.arange(1, off.shape[1] + 1, dtype=np.int64) * 1_000_003
    keys, which = np.unique(off.astype(np.int64) @ w, return_inverse=True)
    out = []
    for j in range(keys.size):
        sel = np.flatnonzero(which == j)
        same = np.all(off[sel] == off[sel[0]], axis=1)
        if not same.all():                                   # a key collision: split it
            out += [(sel[~same][r], p) for r, p in _patterns(off[sel[~same]])]
            sel = sel[same]
        out.append((sel, off[sel[0]]))
    return out


def transient(X, P: int, bins, R: int = 2):
    """Step A at the harmonic bins ``bins`` (= P k): the transient there, the noise variance
    and c00 (the variance factor of the transient's estimate)."""
    nb = X.shape[1]
    cand = np.arange(1, nb - 1)
    cand = cand[cand % P != 0]
    q = 2 * (R + 2)
    idx = cand[_window(cand, bins, q)]                       # (L, q) bins
    off = idx - bins[:, None]                                # (L, q) integer offsets
    Xw = X[:, idx]                                           # (ch, L, q)
    T = np.empty(Xw.shape[:2], complex)
    var = np.empty(Xw.shape[:2])
    c00 = np.empty(off.shape[0])
    for sel, pattern in _patterns(off):                      # a few: interior, DC, Nyquist
        dp = pattern / P                                     # offsets in periods' lines
        A = dp[:, None] ** np.arange(R + 1)[None, :]         # (q, R+1) real
        inv = np.linalg.inv(A.T @ A)
        pinv = inv @ A.T                                     # (R+1, q)
        proj = np.eye(dp.size) - A @ pinv                    # residual projector
        x = Xw[:, sel]
        T[:, sel] = x @ pinv[0]
        var[:, sel] = np.sum(np.abs(x @ proj.T) ** 2, axis=2) / (dp.size - R - 1)
        c00[sel] = inv[0, 0]
    return T, var, c00


def window_size(nu: int, E: int, R: int, dof: int = 4) -> int:
    """Excited lines per local regression: an odd count leaving ``dof`` degrees of freedom."""
    q = math.ceil(((R + 1) * nu + dof) / E)
    return q + (q % 2 == 0)


def _regressor(U, k, R, q):
    """Step B's regressors at every line: (L, E q, (R+1) nu) and the window (L, q)."""
    E, nu, L = U.shape
    pos = np.arange(L)
    idx = _window(pos, pos, q)
    spacing = np.median(np.diff(k)) if L > 1 else 1.0
    r = (k[idx] - k[:, None]) / spacing                      # (L, q)
    powers = r[:, :, None] ** np.arange(R + 1)[None, None, :]   # (L, q, R+1)
    Uw = np.transpose(U[:, :, idx], (2, 0, 3, 1))            # (L, E, q, nu)
    K = powers[:, None, :, :, None] * Uw[:, :, :, None, :]   # (L, E, q, R+1, nu)
    return K.reshape(L, E * q, (R + 1) * nu), idx


def local_bla(U, Y, k, R: int = 2, q: int | None = None):
    """Step B for one realization of one MIMO experiment: U (E, nu, L), Y (E, ny, L) → G_0
    (L, ny, nu) and the noise factor [(KᴴK)⁻¹]_jj (L, nu)."""
    E, nu, L = U.shape
    ny = Y.shape[1]
    q = q or window_size(nu, E, R)
    if L < q:
        raise ValueError(f"{L} excited lines: the local polynomial needs at least {q}")
    K, idx = _regressor(U, k, R, q)
    Kh = np.conj(np.swapaxes(K, 1, 2))                       # (L, m, E q)
    inv = np.linalg.inv(Kh @ K)
    Yw = np.transpose(Y[:, :, idx], (2, 0, 3, 1)).reshape(L, E * q, ny)   # (L, E q, ny)
    theta = inv[:, :nu, :] @ (Kh @ Yw)                       # (L, nu, ny): G_0 only
    return np.swapaxes(theta, 1, 2), np.real(np.einsum("lii->li", inv))[:, :nu]


def direct_bla(U, Y):
    """One realization whose experiments make U square (E = n_u: SISO, orthogonal MIMO):
    G = Y U⁻¹ line by line, no smoothing; the noise factor [(U Uᴴ)⁻¹]_jj (L, nu)."""
    Ul = np.moveaxis(U, 2, 0)                       # (L, E, nu): rows experiments
    Yl = np.moveaxis(Y, 2, 0)                       # (L, E, ny)
    if Ul.shape[1] == 1:                            # SISO: a division
        Ui = 1 / Ul
    else:
        Ui = np.linalg.inv(np.transpose(Ul, (0, 2, 1)))  # (L, E, nu)ᵀ → (nu, E)⁻¹ = (L, E, nu)
    G = np.einsum("ley,lec->lyc", Yl, Ui)          # Y (ny × E) · U⁻¹ (E × nu)
    return G, np.sum(np.abs(Ui) ** 2, axis=1)       # (L, nu): [(U Uᴴ)⁻¹]_jj


@dataclass(frozen=True)
class Lines:
    """The frequency lines of a periodic record: N samples per period, the excited lines k
    and the detection lines det (multiples of the line spacing), f0 [Hz] that spacing."""

    N: int
    k: np.ndarray
    det: np.ndarray
    f0: float


def _segment_spectra(u, y, P, lines: Lines, R):
    """One segment: transient-free U, Y at the excited lines, Y at the detection lines, the
    noise variances (Y's, inflated by the transient removal)."""
    k, det = lines.k, lines.det
    bins = P * np.concatenate([k, det]).astype(int)
    nu = u.shape[0]
    X = spectrum(np.vstack([u, y]), lines.N, P)
    T, var, c00 = transient(X, P, bins, R)
    C = X[:, bins] - T
    vY = var[nu:] * (1 + c00)[None, :]
    L = k.size
    return C[:nu, :L], C[nu:, :L], vY[:, :L], C[nu:, L:], vY[:, L:]


def distortion_lines(k, det):
    """The detection lines that carry the distortions falling on the excited lines ``k``: the
    odd ones when every excited line is odd (even-degree products land on even lines only),
    else all of them."""
    det = np.asarray(det, int)
    if k.size and np.all(k % 2 == 1):
        return det[det % 2 == 1]
    return det


def _nl_from_detection(k, det, excess):
    """σ²_NL on Y at every excited line (ny, L): the mean excess |Y|² − σ²_V over the
    DETECTION_WINDOW detection lines nearest to it, ≥ 0."""
    order = np.argsort(det)
    det, excess = det[order], excess[:, order]
    idx = _window(det, k, DETECTION_WINDOW)
    return np.maximum(excess[:, idx].mean(axis=2), 0.0)


def _realization(segs, k, R_G, q):
    """(G, noise variance, noise factor (L, nu), window) of one realization's segments."""
    U = np.stack([s[1] for s in segs])
    Y = np.stack([s[2] for s in segs])
    noise = np.stack([s[3] for s in segs]).mean(axis=0).T       # (L, ny)
    if U.shape[0] == U.shape[1]:                # SISO, orthogonal MIMO: no smoothing
        G, diag = direct_bla(U, Y)
        window = None
    else:                                       # one MIMO experiment: G_0 of step B
        G, diag = local_bla(U, Y, k, R_G, q)
        window = q or window_size(U.shape[1], U.shape[0], R_G)
    return G, noise[:, :, None] * diag[:, None, :], diag, window


def fast_lpm(records, lines: Lines, R_T: int = 2, R_G: int = 2, q: int | None = None) -> BLA:
    """The BLA from ``records``: [(realization, experiment, u (nu, N P), y (ny, N P), P)] at
    ``lines``; R_T, R_G the transient's and the plant's local polynomial degrees, q the
    window's half width in lines (default from R_G)."""
    k, det, f0 = np.asarray(lines.k, int), np.asarray(lines.det, int), lines.f0
    lines = Lines(lines.N, k, det, f0)
    by_m: dict = {}
    det_lv, det_nv = [], []
    for m, e, u, y, P in records:
        U, Y, vY, Yd, vYd = _segment_spectra(u, y, P, lines, R_T)
        by_m.setdefault(m, []).append((e, U, Y, vY))
        det_lv.append(np.abs(Yd) ** 2)
        det_nv.append(vYd)
    out = [_realization(sorted(by_m[m], key=lambda s: s[0]), k, R_G, q) for m in sorted(by_m)]
    Gs = np.array([o[0] for o in out])
    M = len(out)
    G = Gs.mean(axis=0)
    vn = np.mean([o[1] for o in out], axis=0) / M
    lv, nv = np.mean(det_lv, axis=0), np.mean(det_nv, axis=0)
    vt, source = None, None
    if M >= 2:
        vt = np.sum(np.abs(Gs - G) ** 2, axis=0) / (M * (M - 1))
        source = f"the spread over {M} realizations"
    else:
        nl_det = distortion_lines(k, det)
        if nl_det.size:
            sel = np.isin(det, nl_det)
            nl_y = _nl_from_detection(k, det[sel], lv[:, sel] - nv[:, sel])   # (ny, L)
            vt = vn + nl_y.T[:, :, None] * out[0][2][:, None, :]
            source = (f"the {int(nl_det.size)} {'odd ' if np.all(k % 2 == 1) else ''}"
                      "detection lines")
    E = len(by_m[next(iter(by_m))])
    return BLA(lines=k, f0=f0, G=G, var_total=vt, var_noise=vn, detection=det, det_level=lv,
               det_noise=nv, realizations=M, periods=records[0][4], experiments=E,
               order_transient=R_T, order_plant=R_G, window=out[0][3], nl_source=source)
