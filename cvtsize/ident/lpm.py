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
   removal's own error).
B. the BLA: over the 2n + 1 excited lines nearest to line k, for every experiment of the
   realization, Y(k + r) = Σ_s G_s r^s U(k + r) (degree R_G). Its residual is noise + the
   stochastic nonlinear distortions (rough over frequency with a random-phase excitation),
   hence σ²_total. Where the input matrix is square (SISO, orthogonal MIMO: E = n_u) the
   BLA is Y U⁻¹ line by line (no smoothing bias) with σ² = residual variance
   · [(U Uᴴ)⁻¹]_jj; with one MIMO experiment it is G_0 with σ² = residual variance
   · [(KᴴK)⁻¹]_jj. The noise variance of step A through the same factor gives σ²_noise;
   σ²_NL = max(σ²_total − σ²_noise, 0).
C. realizations: with M ≥ 2 and a square input matrix per realization (SISO, orthogonal
   MIMO: E = n_u experiments) G_m = Y_m U_m⁻¹ line by line, without smoothing (the robust
   method); G = their mean, σ²_total from their spread, 1/(M(M−1)) Σ |G_m − G|² (the
   thesis's BLA variance), σ²_noise the mean of theirs / M. Otherwise step B per
   realization, then the same mean and spread.

Functions
---------
spectrum(x, N, P)        → (channels, bins) complex, scaled 1/P
transient(X, P, bins, R) → (transient (ch, L), noise variance (ch, L), c00 (L,))
local_bla(U, Y, vn, k, R) → (G, var_total, var_noise) at every line, one realization
fast_lpm(records, ...)   → BLA
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class BLA:
    lines: np.ndarray          # excited line numbers k (f = f0 k)
    f0: float                  # [Hz]
    G: np.ndarray              # (L, ny, nu) complex
    var_total: np.ndarray      # (L, ny, nu) [|G|²]
    var_noise: np.ndarray      # (L, ny, nu)
    detection: np.ndarray      # non-excited harmonic lines analysed
    det_level: np.ndarray      # (ny, D) mean |Y|² there (transient removed)
    det_noise: np.ndarray      # (ny, D) the noise variance there
    exc_noise_y: np.ndarray    # (ny, L) output noise variance at the excited lines
    realizations: int
    periods: int
    experiments: int
    order_transient: int
    order_plant: int
    window: int                # excited lines per local regression

    @property
    def freq(self):
        return self.lines * self.f0

    @property
    def var_nl(self):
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


def _lstsq_stack(A):
    """Pseudo-inverse and (AᴴA)⁻¹ of a stack of small full-rank matrices A (L, q, m)."""
    AhA = np.einsum("lqi,lqj->lij", A.conj(), A)
    inv = np.linalg.inv(AhA)
    return np.einsum("lij,lqj->liq", inv, A.conj()), inv


def transient(X, P: int, bins, R: int = 2):
    """Step A at the harmonic bins ``bins`` (= P k): the transient there, the noise variance
    and c00 (the variance factor of the transient's estimate)."""
    nb = X.shape[1]
    cand = np.arange(1, nb - 1)
    cand = cand[cand % P != 0]
    q = 2 * (R + 2)
    idx = _window(cand, bins, q)
    d = (cand[idx] - bins[:, None]) / P                      # offsets in periods' lines
    A = d[:, :, None] ** np.arange(R + 1)[None, None, :]
    pinv, inv = _lstsq_stack(A.astype(complex))
    Xw = X[:, cand[idx]]                                     # (ch, L, q)
    coef = np.einsum("liq,clq->cli", pinv, Xw)
    res = Xw - np.einsum("lqi,cli->clq", A, coef)
    var = np.sum(np.abs(res) ** 2, axis=2) / (q - R - 1)
    return coef[:, :, 0], var, np.real(inv[:, 0, 0])


def _regressor(U, k, R, q):
    """Step B's regressors at every line: (L, E q, (R+1) nu) and the window (L, q)."""
    E, nu, L = U.shape
    pos = np.arange(L)
    idx = _window(pos, pos, q)
    spacing = np.median(np.diff(k)) if L > 1 else 1.0
    r = (k[idx] - k[:, None]) / spacing                      # (L, q)
    powers = r[:, :, None] ** np.arange(R + 1)[None, None, :]   # (L, q, R+1)
    Uw = U[:, :, idx]                                        # (E, nu, L, q)
    K = np.einsum("lqs,eclq->leqsc", powers, Uw).reshape(L, E * q, (R + 1) * nu)
    return K, idx


def window_size(nu: int, E: int, R: int, dof: int = 4) -> int:
    """Excited lines per local regression: an odd count leaving ``dof`` degrees of freedom."""
    q = math.ceil(((R + 1) * nu + dof) / E)
    return q + (q % 2 == 0)


def local_bla(U, Y, vn, k, R: int = 2, q: int | None = None):
    """Step B for one realization: U (E, nu, L), Y (E, ny, L), vn (E, ny, L) noise variance
    of Y; → G_0 (L, ny, nu), its var_total and var_noise (L, ny, nu), and the residual
    variance of Y (L, ny): noise + stochastic nonlinear distortions at each line."""
    E, nu, L = U.shape
    ny = Y.shape[1]
    q = q or window_size(nu, E, R)
    if L < q:
        raise ValueError(f"{L} excited lines: the local polynomial needs at least {q}")
    K, idx = _regressor(U, k, R, q)
    pinv, inv = _lstsq_stack(K)
    Yw = np.transpose(Y[:, :, idx], (2, 0, 3, 1)).reshape(L, E * q, ny)   # (L, E q, ny)
    theta = np.einsum("lmq,lqy->lmy", pinv, Yw)
    res = Yw - np.einsum("lqm,lmy->lqy", K, theta)
    s2 = np.sum(np.abs(res) ** 2, axis=1) / (E * q - K.shape[2])        # (L, ny)
    diag = np.real(np.einsum("lii->li", inv))[:, :nu]                    # (L, nu)
    G = np.transpose(theta[:, :nu, :], (0, 2, 1))
    noise = vn.mean(axis=0).T                                            # (L, ny)
    return G, s2[:, :, None] * diag[:, None, :], noise[:, :, None] * diag[:, None, :], s2


def direct_bla(U, Y, vn):
    """One realization whose experiments make U square (E = n_u: SISO, orthogonal MIMO):
    G = Y U⁻¹ line by line, no smoothing; its noise variance σ²_Y [(U Uᴴ)⁻¹]_jj."""
    Ul = np.moveaxis(U, 2, 0)                       # (L, E, nu): rows experiments
    Yl = np.moveaxis(Y, 2, 0)                       # (L, E, ny)
    Ui = np.linalg.inv(np.transpose(Ul, (0, 2, 1)))  # (L, E, nu)ᵀ → (nu, E)⁻¹ = (L, E, nu)
    G = np.einsum("ley,lec->lyc", Yl, Ui)          # Y (ny × E) · U⁻¹ (E × nu)
    diag = np.sum(np.abs(Ui) ** 2, axis=1)          # (L, nu): [(U Uᴴ)⁻¹]_jj
    noise = vn.mean(axis=0).T
    return G, noise[:, :, None] * diag[:, None, :], diag


def _segment_spectra(u, y, N, P, k, det, R):
    """One segment: transient-free U, Y at the excited lines, Y at the detection lines, the
    noise variances (Y's, inflated by the transient removal)."""
    bins = P * np.concatenate([k, det]).astype(int)
    XU, XY = spectrum(u, N, P), spectrum(y, N, P)
    TU, _, _ = transient(XU, P, bins, R)
    TY, vY, c00 = transient(XY, P, bins, R)
    Uc, Yc = XU[:, bins] - TU, XY[:, bins] - TY
    vY = vY * (1 + c00)[None, :]
    L = k.size
    return Uc[:, :L], Yc[:, :L], vY[:, :L], Yc[:, L:], vY[:, L:]


def fast_lpm(records, N: int, k, det, f0: float, R_T: int = 2, R_G: int = 2,
             q: int | None = None) -> BLA:
    """The BLA from ``records``: [(realization, experiment, u (nu, N P), y (ny, N P), P)]."""
    k, det = np.asarray(k, int), np.asarray(det, int)
    by_m: dict = {}
    det_lv, det_nv, exc_nv = [], [], []
    for m, e, u, y, P in records:
        U, Y, vY, Yd, vYd = _segment_spectra(u, y, N, P, k, det, R_T)
        by_m.setdefault(m, []).append((e, U, Y, vY))
        det_lv.append(np.abs(Yd) ** 2)
        det_nv.append(vYd)
        exc_nv.append(vY)
    Gs, VT, VN = [], [], []
    for m in sorted(by_m):
        segs = sorted(by_m[m], key=lambda s: s[0])
        U = np.stack([s[1] for s in segs])
        Y = np.stack([s[2] for s in segs])
        vn = np.stack([s[3] for s in segs])
        if U.shape[0] == U.shape[1]:                # SISO, orthogonal MIMO: no smoothing
            G, vnn, diag = direct_bla(U, Y, vn)
            vt = None                                # with M ≥ 2: from the spread
            if len(by_m) == 1:                       # one realization: the local residual
                s2 = local_bla(U, Y, vn, k, R_G, q)[3]
                vt = s2[:, :, None] * diag[:, None, :]
        else:                                        # one MIMO experiment: G_0 of step B
            G, vt, vnn, _ = local_bla(U, Y, vn, k, R_G, q)
        Gs.append(G), VT.append(vt), VN.append(vnn)
    M = len(Gs)
    G = np.mean(Gs, axis=0)
    if M >= 2:
        vt = np.sum(np.abs(np.array(Gs) - G) ** 2, axis=0) / (M * (M - 1))
    else:
        vt = VT[0]
    vn = np.mean(VN, axis=0) / M
    nu, E = records[0][2].shape[0], len(by_m[next(iter(by_m))])
    return BLA(k, f0, G, vt, vn, det, np.mean(det_lv, axis=0), np.mean(det_nv, axis=0),
               np.mean(exc_nv, axis=0), M, records[0][4], E, R_T, R_G,
               q or window_size(nu, E, R_G))
