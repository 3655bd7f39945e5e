"""The batch engine's fast numerics against their slow, plain originals.

* bisection replayed from a Newton guess (physics.geometry.bisect with ``guess``) gives the
  plain 80-halving bisection's radii bit for bit — over random variator geometries, for one
  design (1-D) and for a batch of designs × a ratio grid;
* FitKappa.kappa_primary_clamped (Newton, 4 steps) against the fixed point κ ← f(r, Ψ_p κ)
  run to its own limit (300 iterations for A.18's constants, 1500 for others): A.18's constants over r 0.3 … 3.3, Ψ_p 0 … 1 to
  1e-15, and constants drawn from their usual ranges wherever the fixed point converges;
* the rules of the spec evaluated element-wise over a batch say the same as each design alone.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.physics import geometry as geo


def _plain_radii(a, L, r):
    hi = np.minimum(L / (np.pi * (1 + r)), a / np.maximum(np.abs(r - 1), 1e-300) * (1 - 1e-12))
    return geo.bisect(lambda x: geo.belt_length(a, r * x, x) > L, np.zeros_like(hi), hi)


def _plain_partner(a, L, R):
    lo = np.maximum(R - a, 0.0) * (1 + 1e-12)
    hi = np.minimum(R + a * (1 - 1e-12), L / np.pi - R)
    return geo.bisect(lambda x: geo.belt_length(a, R, x) > L, lo, hi)


def _same(x, y):
    x, y = np.asarray(x), np.asarray(y)
    return x.shape == y.shape and np.array_equal(np.isnan(x), np.isnan(y)) and \
        np.array_equal(x[~np.isnan(x)], y[~np.isnan(y)])


@pytest.mark.parametrize("seed", range(3))
def test_the_replayed_bisection_is_the_plain_one_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    with np.errstate(all="ignore"):
        for _ in range(60):
            a = rng.uniform(0.05, 0.5)
            rmax = rng.uniform(0.02, a / 2 * 0.99)
            rmin = rng.uniform(0.005, rmax * 0.95)
            L = float(geo.belt_length(a, rmax, rmin)) * rng.uniform(0.98, 1.02)
            r = np.geomspace(0.2, 5.0, 120)
            assert _same(geo.radii_at_ratio(a, L, r)[1], _plain_radii(a, L, r))
            R = np.linspace(rmin * 0.8, rmax * 1.1, 60)
            assert _same(geo.partner_radius(a, L, R), _plain_partner(a, L, R))
        A = rng.uniform(0.12, 0.2, (300, 1))
        Rmin = rng.uniform(0.015, 0.035, (300, 1))
        L = geo.belt_length(A, 0.06, Rmin)
        r = np.geomspace(0.3, 3.0, 43)
        assert _same(geo.radii_at_ratio(A, L, r)[1], _plain_radii(A, L, r))
        R = np.linspace(0.02, 0.06, 5)
        assert _same(geo.partner_radius(A, L, R), _plain_partner(A, L, R))
        assert _same(geo.partner_radius(A, L, Rmin), _plain_partner(A, L, Rmin))


def _fixed_point(m, r, psi, iters=3000, then=0):
    """A.18's iterate after ``iters`` steps; with ``then`` > 0 also the one ``then`` steps
    further, from the same iteration (the same arithmetic as a second call, without
    repeating the first ``iters`` steps)."""
    x = (r - 1) / (r + 1)
    base = m.c_k * np.sign(x) * np.abs(x) ** m.c_i + m.c_h
    k = np.ones(np.broadcast(r, psi).shape)
    for i in range(iters + then):
        if i == iters:
            first = k
        k = base + m.c_l * np.abs(psi * k) ** m.c_j
    return (first, k) if then else k


def test_the_fit_s_newton_equilibrium_is_the_fixed_point_s_limit():
    from cvtsize.models.kappa import KappaInputs
    from cvtsize.models.kappa.fit import FitKappa

    r = np.geomspace(0.3, 3.3, 60)[:, None]
    psi = np.linspace(0.0, 1.0, 75)[None, :]
    m = FitKappa()
    k, psi_s = m.kappa_primary_clamped(KappaInputs(r, None, None, 0.09, 0.19), psi)
    exact = _fixed_point(m, r, psi, 300)       # A.18's contracts by ≤ 0.25 a step
    assert np.max(np.abs(k / exact - 1)) < 1e-15
    assert np.allclose(psi_s, psi * k, rtol=0, atol=0)
    rng = np.random.default_rng(1)
    r, psi = r[::2], psi[:, ::2]
    for _ in range(25):         # constants from their usual ranges with κ > 0 (the spec rule)
        m = FitKappa(rng.uniform(-2, 2), rng.uniform(0.2, 5), rng.uniform(0, 2),
                     rng.uniform(0.2, 1.0), rng.uniform(0.2, 5))
        if not np.all(m.kappa(SimpleNamespace(r=np.array([0.3, 0.3, 3.3, 3.3])),
                              np.array([0, 1, 0, 1.0])) > 0):
            continue
        with np.errstate(all="ignore"):
            k = m.kappa_primary_clamped(KappaInputs(r, None, None, 0.09, 0.19), psi)[0]
            exact, further = _fixed_point(m, r, psi, 1500, then=1)
            ok = np.isfinite(exact) & (np.abs(further - exact) < 1e-13 * exact)
        assert np.all(np.isfinite(k[ok]))
        assert np.max(np.abs(k[ok] / exact[ok] - 1)) < 1e-12


def test_the_rules_over_a_batch_are_the_rules_of_each_design():
    """consistency() with arrays (the batch) flags exactly the designs it refuses alone."""
    from conftest import SPEC
    from cvtsize.spec import load_spec
    from cvtsize.spec.consistency import consistency
    from cvtsize.study import batch_paths as P

    loaded = load_spec(SPEC)
    rng = np.random.default_rng(3)
    n = 40
    values = {("variator", "radius_min"): rng.uniform(0.02, 0.075, n),
              ("variator", "centre_distance"): rng.uniform(0.1, 0.16, n),
              ("engine", "speeds", "cruise"): rng.uniform(400, 2700, n) * np.pi / 30,
              ("actuation", "secondary", "piston_geometry", "inner_radius"):
                  rng.uniform(0.0, 0.07, n)}
    batch = consistency(P.apply(loaded.spec, {p: v[:, None] for p, v in values.items()}))
    flagged = np.zeros(n, bool)
    for _, mask in batch:
        flagged |= mask
    for i in range(n):
        alone = consistency(P.apply(loaded.spec, {p: float(v[i]) for p, v in values.items()}))
        assert flagged[i] == bool(alone), (i, alone)
        assert all(isinstance(m, str) for _, m in alone)


ROUTES = {"window": {}, "replay": {"_WINDOW_MAX": 0}, "arrays": {"_REPLAY_UP_TO": -1}}


@pytest.mark.parametrize("route", ROUTES)
@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 0.5), st.floats(0.1, 0.99), st.floats(0.05, 0.95), st.floats(0.97, 1.03),
       st.integers(1, 40))
def test_each_route_of_the_guessed_bisection_ends_where_the_plain_one_does(
        route, a, f_max, f_min, stretch, n):
    """Every route of ``bisect`` with a guess — the predicate asked once over each band
    (_windowed, the rest replayed), the halvings replayed on Python floats (_replayed), every
    halving as arrays (more than _REPLAY_UP_TO points) — against the plain 80-halving
    bisection, bit for bit: random geometries, lengths a little off the radii limits' (some
    ratios outside what the belt allows: NaN both ways)."""
    rmax = a / 2 * f_max
    rmin = rmax * f_min
    L = float(geo.belt_length(a, rmax, rmin)) * stretch
    r = np.geomspace(0.2, 5.0, n)
    R = np.linspace(rmin * 0.8, rmax * 1.1, n)
    saved = {k: getattr(geo, k) for k in ROUTES[route]}
    try:
        for k, v in ROUTES[route].items():
            setattr(geo, k, v)
        with np.errstate(all="ignore"):
            assert _same(geo.radii_at_ratio(a, L, r)[1], _plain_radii(a, L, r))
            assert _same(geo.partner_radius(a, L, R), _plain_partner(a, L, R))
            assert _same(geo.radii_at_ratio(a, L, float(r[0]))[1], _plain_radii(a, L, r[0]))
    finally:
        for k, v in saved.items():
            setattr(geo, k, v)


def test_a_band_whose_answers_fall_and_rise_is_replayed_beside_the_windowed_ones(monkeypatch):
    """Rounding makes belt_length(a, R, y) > L fall back to False just past its first True at
    some radii (the reference spec's partner of radius_max is one): those points go to the
    replay, the others are settled by their band — one call, both routes, the plain bisection's
    radii."""
    a, L = 0.14, float(geo.belt_length(0.14, 0.0676, 0.0277))
    R = np.linspace(0.0277, 0.0676, 200)
    routes = []
    real = geo._windowed

    def spy(*args):
        out = real(*args)
        routes.append(out[1].size)
        return out

    monkeypatch.setattr(geo, "_windowed", spy)
    assert _same(geo.partner_radius(a, L, R), _plain_partner(a, L, R))
    assert 0 < routes[0] < R.size, routes
