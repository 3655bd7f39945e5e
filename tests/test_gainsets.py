"""Every model's gain sets at once (physics.control): the vectorized forms against the plain
definitions model by model, on random unions of intervals (hypothesis)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.physics import control as ctl
from cvtsize.physics.control import gainsets as gs

# endpoints from a small set, so that touching and equal ends occur; ∞ as an upper end
ENDS = st.sampled_from([0.0, 0.1, 0.5, 1.0, 1.0, 2.0, 3.5, 10.0, 1e3])
IVS = st.lists(st.tuples(ENDS, st.one_of(ENDS, st.just(np.inf)), st.integers(-1, 3)),
               max_size=14)


def _arrays(rows):
    ivs = np.array([[a, b] for a, b, _ in rows], float).reshape(-1, 2)
    mods = np.array([m for *_, m in rows], int)
    return ivs, mods


@settings(max_examples=120, deadline=None)
@given(IVS)
def test_merge_by_model_is_merge_of_each_model(rows):
    ivs, mods = _arrays(rows)
    mods = np.abs(mods)                      # no shared rows here
    out, m = gs.merge_by_model(ivs, mods)
    for k in range(4):
        assert np.array_equal(out[m == k], gs.merge(ivs[mods == k]))


@settings(max_examples=120, deadline=None)
@given(IVS)
def test_complement_by_model_is_complement_of_each_model(rows):
    ivs, mods = _arrays(rows)
    out, m = gs.complement_by_model(ivs, mods, 4)
    for k in range(4):
        want = gs.complement(ivs[(mods == k) | (mods == -1)])
        assert np.array_equal(out[m == k], want), (k, out[m == k], want)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 5), st.floats(0.0, 0.3), st.floats(0.2, 3.0), st.integers(0, 1))
def test_stable_sets_of_every_model_at_once_equal_one_model_at_a_time(n, T, a, P):
    """K e^{−sT}/(s ± a)-like models (delays, an unstable pole): merged_by_model of the
    segments equals merging each model's stable segments on its own."""
    w = ctl.frequency_grid(1e-3, 1e3, max(T, 1e-3), 60)
    L0 = np.array([ctl.delay(w, T * (1 + k / 4)) / (1j * w + (a if not P else -a) * (1 + k))
                   for k in range(n)])
    Ps = np.full(n, P)
    seg = ctl.gain_segments(L0, w, Ps)
    lo, hi, mods, ok = seg
    got = ctl.merged_by_model(seg, n)
    for k in range(n):
        want = gs.merge(np.column_stack([lo[ok & (mods == k)], hi[ok & (mods == k)]]))
        assert np.array_equal(got[k], want)
    # and the margins' crossover is the one of the least phase margin, model by model
    gm, pm, wc = ctl.margins(2.0 * L0, w)
    for k in range(n):
        g1, p1, w1 = ctl.margins(2.0 * L0[k:k + 1], w)
        assert np.array_equal(np.array([wc[k]]), w1, equal_nan=True)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.integers(2, 40), st.floats(-0.9, 1.5), st.booleans(),
       st.integers(0, 2 ** 31 - 1))
def test_bound_forbidden_is_the_direct_test_of_every_gain(n, nw, lg_c, zero, seed):
    """The gains bound_forbidden forbids are those with |1 + K L0(jω)| < c at some ω, judged
    gain by gain from |1 + K L0| itself, for c of either side of 1 (the from-zero path and the
    general one) and with an exact zero of L0 (the |L0| > 0 path not taken)."""
    rng = np.random.default_rng(seed)
    L0 = rng.normal(size=(n, nw)) + 1j * rng.normal(size=(n, nw))
    c = np.exp(lg_c + rng.normal(scale=0.5, size=(n, nw)) * (lg_c < 0))   # some c < 1, some > 1
    if zero:   # |1 + K·0| = 1: forbidden for no gain where c ≤ 1 (where c > 1 for every gain,
        L0[0, nw // 2] = 0                  # which bound_forbidden does not report: left out)
        c[0, nw // 2] = min(c[0, nw // 2], 0.9)
    ivs, mods = ctl.bound_forbidden(L0, c)
    K = np.geomspace(1e-3, 1e3, 400)
    S = np.abs(1 + K[:, None, None] * L0[None])            # (gains, models, freq)
    direct = np.any(S < c[None], axis=2)                    # forbidden, gain by gain
    for k in range(n):
        f = ctl.merge(ivs[mods == k])
        inside = np.any((K[:, None] > f[:, 0]) & (K[:, None] < f[:, 1]), axis=1)
        ends = f[np.isfinite(f)] if len(f) else np.zeros(0)
        clear = np.all(np.abs(np.log(K[:, None] / np.maximum(ends, 1e-300))) > 1e-6, axis=1) \
            if len(ends) else np.ones(len(K), bool)
        assert np.array_equal(inside[clear], direct[clear, k]), k
