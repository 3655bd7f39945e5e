"""A line-by-line reference of the Fast LPM, for the tests and the benchmark: the same method
as cvtsize/ident/lpm.py written the plain way (a loop over the lines, numpy.linalg.lstsq per
local regression, no shared code), so that the vectorized one can be judged against it.
"""
from __future__ import annotations

import numpy as np


def _nearest(cands, centre, q):
    """q consecutive sorted candidates around centre (shifted inwards at the ends)."""
    cands = list(cands)
    pos = int(np.searchsorted(cands, centre))
    start = min(max(pos - q // 2, 0), len(cands) - q)
    return cands[start:start + q]


def fast_lpm(records, N, k, R=2):
    """records: [(realization, experiment, u (nu, N P), y (ny, N P), P)] → (G, var_total,
    var_noise), each (L, ny, nu)."""
    k = np.asarray(k)
    per_m = {}
    for m, e, u, y, P in records:
        U, Y, V = _step_a(u, y, N, P, k, R)
        per_m.setdefault(m, []).append((e, U, Y, V))
    Gs, VT, VN = [], [], []
    for m in sorted(per_m):
        segs = [s for s in sorted(per_m[m], key=lambda s: s[0])]
        G, vt, vn = _step_b(segs, k, R)
        Gs.append(G), VT.append(vt), VN.append(vn)
    M = len(Gs)
    G = sum(Gs) / M
    if M > 1:
        vt = sum(np.abs(g - G) ** 2 for g in Gs) / (M * (M - 1))
    else:
        vt = VT[0]
    return G, vt, sum(VN) / M / M


def _step_a(u, y, N, P, k, R):
    XU = np.fft.rfft(u[:, :N * P], axis=1) / P
    XY = np.fft.rfft(y[:, :N * P], axis=1) / P
    nb = XU.shape[1]
    cands = [b for b in range(1, nb - 1) if b % P != 0]
    q = 2 * (R + 2)
    nu, ny = u.shape[0], y.shape[0]
    U = np.zeros((nu, k.size), complex)
    Y = np.zeros((ny, k.size), complex)
    V = np.zeros((ny, k.size))
    for j, kk in enumerate(k):
        K = P * kk
        bins = _nearest(cands, K, q)
        d = (np.array(bins) - K) / P
        A = np.vander(d, R + 1, increasing=True).astype(complex)
        c00 = np.real(np.linalg.inv(A.conj().T @ A)[0, 0])
        for c in range(nu):
            coef = np.linalg.lstsq(A, XU[c, bins], rcond=None)[0]
            U[c, j] = XU[c, K] - coef[0]
        for c in range(ny):
            coef, *_ = np.linalg.lstsq(A, XY[c, bins], rcond=None)
            res = XY[c, bins] - A @ coef
            Y[c, j] = XY[c, K] - coef[0]
            V[c, j] = np.sum(np.abs(res) ** 2) / (q - R - 1) * (1 + c00)
    return U, Y, V


def _step_b(segs, k, R):
    E = len(segs)
    nu, ny, L = segs[0][1].shape[0], segs[0][2].shape[0], k.size
    q = int(np.ceil(((R + 1) * nu + 4) / E))
    q += q % 2 == 0
    spacing = np.median(np.diff(k))
    G = np.zeros((L, ny, nu), complex)
    vt = np.zeros((L, ny, nu))
    vn = np.zeros((L, ny, nu))
    for j in range(L):
        win = _nearest(range(L), j, q)
        rows, ys = [], []
        for _, U, Y, _ in segs:
            for w in win:
                r = (k[w] - k[j]) / spacing
                rows.append(np.concatenate([r ** s * U[:, w] for s in range(R + 1)]))
                ys.append(Y[:, w])
        K, Yw = np.array(rows), np.array(ys)
        theta, *_ = np.linalg.lstsq(K, Yw, rcond=None)
        res = Yw - K @ theta
        s2 = np.sum(np.abs(res) ** 2, axis=0) / (K.shape[0] - K.shape[1])
        inv = np.linalg.inv(K.conj().T @ K)
        noise = np.mean([V[:, j] for *_, V in segs], axis=0)
        if E == nu:     # square: Y U⁻¹ at the line itself, the local residual for σ
            Um = np.array([U[:, j] for _, U, _, _ in segs]).T      # (nu, E)
            Ym = np.array([Y[:, j] for _, _, Y, _ in segs]).T      # (ny, E)
            Ui = np.linalg.inv(Um)
            G[j] = Ym @ Ui
            d = np.real(np.diag(np.linalg.inv(Um @ Um.conj().T)))
        else:
            G[j] = theta[:nu].T
            d = np.real(np.diag(inv))[:nu]
        vt[j] = s2[:, None] * d[None, :]
        vn[j] = noise[:, None] * d[None, :]
    return G, vt, vn
