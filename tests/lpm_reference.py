"""A line-by-line reference of the Fast LPM, for the tests and the benchmark: the same method
as cvtsize/ident/lpm.py written the plain way (a loop over the lines, numpy.linalg.lstsq per
local regression, no shared code), so that the vectorized one can be judged against it.

σ²_total (and with it σ²_NL) only where the data separate the distortions from the noise:
over M ≥ 2 realizations from their spread; with one, from the detection lines that carry the
excited lines' distortions (the odd ones when every excited line is odd), averaged over the
``window`` nearest of them; else None.
"""
from __future__ import annotations

import numpy as np


def _nearest(cands, centre, q):
    """q consecutive sorted candidates around centre (shifted inwards at the ends)."""
    cands = list(cands)
    q = min(q, len(cands))
    pos = int(np.searchsorted(cands, centre))
    start = min(max(pos - q // 2, 0), len(cands) - q)
    return cands[start:start + q]


def fast_lpm(records, N, k, det=(), R=2, window=8):
    """records: [(realization, experiment, u (nu, N P), y (ny, N P), P)] → (G, var_total or
    None, var_noise), each (L, ny, nu)."""
    k, det = np.asarray(k), np.asarray(det, int)
    per_m, lv, nv = {}, [], []
    for m, e, u, y, P in records:
        U, Y, V, Yd, Vd = _step_a(u, y, N, P, k, det, R)
        per_m.setdefault(m, []).append((e, U, Y, V))
        lv.append(np.abs(Yd) ** 2)
        nv.append(Vd)
    Gs, VN, DS = [], [], []
    for m in sorted(per_m):
        segs = [s for s in sorted(per_m[m], key=lambda s: s[0])]
        G, vn, d = _step_b(segs, k, R)
        Gs.append(G), VN.append(vn), DS.append(d)
    M = len(Gs)
    G = sum(Gs) / M
    vn = sum(VN) / M / M
    if M > 1:
        return G, sum(np.abs(g - G) ** 2 for g in Gs) / (M * (M - 1)), vn
    odd = all(kk % 2 == 1 for kk in k)
    use = [j for j, dd in enumerate(det) if dd % 2 == 1 or not odd]
    if not use:
        return G, None, vn
    excess = np.mean(lv, axis=0) - np.mean(nv, axis=0)          # (ny, D)
    vt = vn.copy()
    for j, kk in enumerate(k):
        near = _nearest([det[i] for i in use], kk, window)
        cols = [i for i in use if det[i] in near]
        nl = np.maximum(excess[:, cols].mean(axis=1), 0.0)      # (ny,)
        vt[j] += nl[:, None] * DS[0][j][None, :]
    return G, vt, vn


def _step_a(u, y, N, P, k, det, R):
    XU = np.fft.rfft(u[:, :N * P], axis=1) / P
    XY = np.fft.rfft(y[:, :N * P], axis=1) / P
    nb = XU.shape[1]
    cands = [b for b in range(1, nb - 1) if b % P != 0]
    q = 2 * (R + 2)
    nu, ny = u.shape[0], y.shape[0]
    lines = list(k) + list(det)
    U = np.zeros((nu, len(lines)), complex)
    Y = np.zeros((ny, len(lines)), complex)
    V = np.zeros((ny, len(lines)))
    for j, kk in enumerate(lines):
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
    L = len(k)
    return U[:, :L], Y[:, :L], V[:, :L], Y[:, L:], V[:, L:]


def _step_b(segs, k, R):
    """(G, its noise variance, the noise factor per line (L, nu)) of one realization."""
    E = len(segs)
    nu, ny, L = segs[0][1].shape[0], segs[0][2].shape[0], k.size
    q = int(np.ceil(((R + 1) * nu + 4) / E))
    q += q % 2 == 0
    spacing = np.median(np.diff(k))
    G = np.zeros((L, ny, nu), complex)
    vn = np.zeros((L, ny, nu))
    ds = np.zeros((L, nu))
    for j in range(L):
        noise = np.mean([V[:, j] for *_, V in segs], axis=0)
        if E == nu:     # square: Y U⁻¹ at the line itself
            Um = np.array([U[:, j] for _, U, _, _ in segs]).T      # (nu, E)
            Ym = np.array([Y[:, j] for _, _, Y, _ in segs]).T      # (ny, E)
            G[j] = Ym @ np.linalg.inv(Um)
            d = np.real(np.diag(np.linalg.inv(Um @ Um.conj().T)))
        else:           # one experiment: the local polynomial's G_0
            win = _nearest(range(L), j, q)
            rows, ys = [], []
            for _, U, Y, _ in segs:
                for w in win:
                    r = (k[w] - k[j]) / spacing
                    rows.append(np.concatenate([r ** s * U[:, w] for s in range(R + 1)]))
                    ys.append(Y[:, w])
            K, Yw = np.array(rows), np.array(ys)
            theta, *_ = np.linalg.lstsq(K, Yw, rcond=None)
            G[j] = theta[:nu].T
            d = np.real(np.diag(np.linalg.inv(K.conj().T @ K)))[:nu]
        vn[j] = noise[:, None] * d[None, :]
        ds[j] = d
    return G, vn, ds
