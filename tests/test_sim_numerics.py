"""The simulation's closed-form numerics (cvtsize/sim/numerics.py) against scipy, the library
they replace on the check path, and against the interpolant's own promises.

* the valve: tf2ss + cont2discrete(method="bilinear") of random proper transfer functions,
  element for element; the discretized valve's DC gain is the continuous one, G_h(0);
* the cycle: PchipInterpolator's values and derivative, bit for bit, at random points, at
  the nodes and beyond the ends; between monotone data the interpolant does not overshoot.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.sim.numerics import monotone_cubic, state_space, tustin

PROFILE = settings(max_examples=60, deadline=None, derandomize=True)


@st.composite
def transfer_functions(draw):
    """(num, den, dt): a proper SISO G(s) as the valve form builds it (gain, real poles and
    zeros, resonances), and a step."""
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    n_den = draw(st.integers(1, 5))
    n_num = draw(st.integers(1, n_den))
    den = rng.uniform(0.1, 3.0, n_den) * 10.0 ** rng.integers(-3, 2, n_den)
    num = rng.uniform(-3.0, 3.0, n_num) * 10.0 ** rng.integers(0, 6)
    return num, den, float(rng.uniform(1e-4, 1e-2))


@PROFILE
@given(tf=transfer_functions())
def test_tustin_state_space_is_scipys(tf):
    from scipy import signal

    num, den, dt = tf
    ours = tustin(*state_space(num, den), dt)
    theirs = signal.cont2discrete(signal.tf2ss(num, den), dt, method="bilinear")[:4]
    for a, b in zip(ours, theirs):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-300)


@PROFILE
@given(tf=transfer_functions())
def test_the_discrete_valve_keeps_the_static_gain(tf):
    """At z = 1 (s = 0 under the bilinear map) the discrete system's gain Cd (I − Ad)⁻¹ Bd + Dd
    is num(0)/den(0), the last coefficients' ratio."""
    num, den, dt = tf
    if len(den) == 1:
        return            # a pure gain: sim/build.py gives it one inert state of its own
    Ad, Bd, Cd, Dd = tustin(*state_space(num, den), dt)
    dc = (Cd @ np.linalg.solve(np.eye(len(Ad)) - Ad, Bd) + Dd).item()
    assert dc == pytest.approx(num[-1] / den[-1], rel=1e-9)


@st.composite
def samples(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    n = draw(st.integers(2, 40))
    x = np.cumsum(rng.uniform(0.01, 2.0, n)) - rng.uniform(0, 5)
    y = rng.normal(size=n) * 10.0 ** rng.integers(-2, 4)
    if draw(st.booleans()):
        y[rng.integers(0, n, n // 2)] = y[0]                  # flat stretches
    if draw(st.booleans()):
        y = np.sort(y)                                        # monotone data
    return x, y, rng


@PROFILE
@given(data=samples())
def test_monotone_cubic_is_scipys_pchip(data):
    from scipy.interpolate import PchipInterpolator

    x, y, rng = data
    t = np.concatenate([rng.uniform(x[0] - 1.0, x[-1] + 1.0, 300), x])
    f = PchipInterpolator(x, y)
    v, d = monotone_cubic(x, y, t)
    assert np.array_equal(v, f(t))
    assert np.array_equal(d, f.derivative()(t))


@PROFILE
@given(data=samples())
def test_monotone_cubic_does_not_overshoot(data):
    x, y, rng = data
    t = rng.uniform(x[0], x[-1], 500)
    v, _ = monotone_cubic(x, y, t)
    i = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    lo, hi = np.minimum(y[i], y[i + 1]), np.maximum(y[i], y[i + 1])
    scale = np.max(np.abs(y)) + 1.0
    assert np.all(v >= lo - 1e-12 * scale) and np.all(v <= hi + 1e-12 * scale)
    np.testing.assert_allclose(monotone_cubic(x, y, x)[0], y, rtol=1e-12, atol=1e-12 * scale)
