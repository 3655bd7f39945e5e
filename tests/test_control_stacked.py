"""The gain search's stacked attempts (physics.control.design): a round of T_i evaluated in one
stacked (T_i · models, freq) pass gives, number for number, what each T_i's attempt gives on
its own — on random loop problems (hypothesis): delayed lags with stable or unstable poles,
P and PI, bounds of either side of 1, a bound on a masked band, several models."""
from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.physics import control as ctl
from cvtsize.physics.control import design, gainsets


def _same(a, b, path="r"):
    """Recursive equality: arrays by dtype, shape and bytes (NaN positions and signed zeros
    included), floats by repr, everything else by ==."""
    assert type(a) is type(b), path
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        assert a.tobytes() == b.tobytes(), path
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{path}[{i}]")
    elif dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            _same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, float):
        assert repr(a) == repr(b), path
    else:
        assert a == b, path


def _problem(n, T, a, unstable, structure, tight, masked, seed):
    """n models K_m e^{−sT_m}/(s ∓ a_m) (open-loop unstable where ``unstable``), a |S| bound
    (tight: max −40 dB, else −20 dB) and a |G_d S|-like bound of varying c on its band (a mask,
    not a prefix, when ``masked``)."""
    rng = np.random.default_rng(seed)
    w = ctl.frequency_grid(1e-3, 1e3, max(T, 1e-3), 40)
    p = a * (1 + rng.random(n))
    sign = np.where(rng.random(n) < unstable, -1.0, 1.0)     # −: a pole at s = +p
    G = (np.exp(rng.normal(size=n))[:, None]
         * np.array([ctl.delay(w, T * (1 + k / 5)) for k in range(n)])
         / (1j * w[None, :] + (sign * p)[:, None]))
    P = (sign < 0).astype(int)
    band = w <= 0.3
    if masked:
        band = band & (np.arange(len(w)) % 3 != 1)
    num = np.abs(rng.normal(size=(n, len(w)))) + 0.1
    max_db = -40.0 if tight else -20.0
    bounds = [ctl.Bound("|S|", 1 / 10 ** (max_db / 20), w <= 0.1, max_db, 1.0),
              ctl.Bound("|N S|", num / 10 ** (-6 / 20), band, -6.0, num)]

    def L0_of(ti, out=None):
        return np.multiply(G, ctl.controller(w, ti)[None, :], out=out)

    def origin_of(ti):
        return None if ti is None else np.where(sign < 0, -1.0, 1.0)

    return ctl.LoopProblem(structure, list(np.geomspace(0.05, 20, 7)), L0_of, w, P, origin_of,
                           bounds, 2.0, np.radians(30), 1e4, [f"m{k}" for k in range(n)])


PROBLEMS = dict(n=st.integers(1, 4), T=st.floats(0.0, 0.2), a=st.floats(0.1, 3.0),
                unstable=st.floats(0.0, 1.0), structure=st.sampled_from(["P", "PI"]),
                tight=st.booleans(), masked=st.booleans(), seed=st.integers(0, 2 ** 31 - 1))


@settings(max_examples=40, deadline=None)
@given(**PROBLEMS)
def test_a_stacked_round_equals_each_attempt_alone(**kw):
    pb = _problem(**kw)
    tis = pb.tis if pb.structure == "PI" else [None]
    prep = design._prepare(pb)
    stacked = design._attempts(pb, prep, {}, tis)
    alone = [design._attempts(pb, prep, {}, [ti])[0] for ti in tis]
    _same(stacked, alone)
    # and a round's attempt on its own is the route before stacking: admissible on its loop
    for ti, got in zip(tis, alone):
        L0 = pb.L0_of(ti)
        mag, re = np.abs(L0), L0.real
        cols, q, q_neg = prep
        bsets = [ctl.bound_forbidden(L0[:, c], None, mag=mag[:, c], q=qb, re=re[:, c],
                                     q_negative=ng) for c, qb, ng in zip(cols, q, q_neg)]
        total, seg, mf, forbidden = ctl.admissible(pb, L0, pb.origin_of(ti), bsets, (mag, re))
        _same(got[2:6], (total, seg, mf, forbidden))


@settings(max_examples=25, deadline=None)
@given(**PROBLEMS)
def test_design_gain_is_the_same_however_many_attempts_a_pass_stacks(**kw):
    pb = _problem(**kw)
    results, saved = [], design.STACK_BYTES
    try:
        for size in (1, 1 << 40):        # one T_i a pass; a whole round a pass
            design.STACK_BYTES = size
            results.append(ctl.design_gain(pb))
    finally:
        design.STACK_BYTES = saved
    _same(results[0], results[1])


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.integers(2, 40), st.floats(-0.9, 1.5), st.integers(0, 2 ** 31 - 1))
def test_the_fast_path_of_bound_forbidden_equals_the_general_one(n, nw, lg_c, seed):
    """A stacked round takes bound_forbidden's |L0| > 0 path only where every T_i's block
    would; where one block does not, the others go the general path: both give the same
    arrays (numbers, order, dtypes)."""
    rng = np.random.default_rng(seed)
    L0 = rng.normal(size=(n, nw)) + 1j * rng.normal(size=(n, nw))
    c = np.exp(lg_c + rng.normal(scale=0.5, size=(n, nw)) * (lg_c < 0))
    fast = ctl.bound_forbidden(L0, c)
    saved = gainsets._positive
    gainsets._positive = lambda *a: None
    try:
        general = ctl.bound_forbidden(L0, c)
    finally:
        gainsets._positive = saved
    _same(fast, general)
