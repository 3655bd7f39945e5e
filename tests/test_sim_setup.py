"""The simulation's Setup and inputs, built the cheap way, against the direct route (issue 22):

* the engine speed's slope per step, laid out segment by segment for a run's sorted steps,
  against one search per point (bisect.bisect_right of the standard library) and the segment
  slope (y[k+1] − y[k]) / (x[k+1] − x[k]) written out here, bit for bit;
* the κ tables, with the ratio as a column and Ψ as a row, against every κ model evaluated
  on the full (ratio × Ψ) grid point by point, bit for bit, for the fit (eq. A.18), CFT
  (eq. 4.10–4.13) and a measured table;
* the hole filling of a κ table: a row without holes is untouched, a hole is the straight
  line between its valid neighbours, a row without any equilibrium is 1.
"""
from __future__ import annotations

import bisect

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.sim import build


def _slopes_by_search(x, y, t):
    """f' of the straight lines through (x, y) at each t, one search per point: the slope of
    the segment the point starts (the last one at x[-1]), 0 outside [x[0], x[-1]]."""
    out = []
    for ti in t:
        if ti < x[0] or ti > x[-1]:
            out.append(0.0)
            continue
        k = min(bisect.bisect_right(list(x), ti) - 1, len(x) - 2)
        out.append((y[k + 1] - y[k]) / (x[k + 1] - x[k]))
    return np.array(out)


@settings(max_examples=60, deadline=None)
@given(gaps=st.lists(st.floats(0.05, 3.0), min_size=1, max_size=12),
       ys=st.lists(st.floats(-1e3, 1e3), min_size=13, max_size=13),
       start=st.floats(-2.0, 1.0), dt=st.sampled_from([0.25, 0.1, 1 / 3, 0.5, 1.0]),
       n=st.integers(1, 90), at_samples=st.booleans())
def test_slopes_of_sorted_steps_are_the_slopes_of_one_search_per_step(gaps, ys, start, dt, n,
                                                                     at_samples):
    x = np.concatenate(([0.0], np.cumsum(gaps)))
    y = np.array(ys[:x.size])
    t = x[0] + start + dt * np.arange(n)
    if at_samples:     # every sample exactly, the last twice, and one point beyond
        t = np.concatenate((x, [x[-1], x[-1] + 1.0]))
    f, df = build.piecewise_linear(x, y, t)
    assert np.array_equal(df, _slopes_by_search(x, y, t))
    assert np.array_equal(f, np.interp(t, x, y))


def test_the_drive_cycle_s_slopes_are_those_of_one_search_per_step():
    """A WHTC-sized run (1 Hz samples, steps of 2/3 ms) against numpy's per-point search."""
    x = np.arange(1801.0)
    y = np.random.default_rng(2).uniform(600.0, 2000.0, x.size)
    t = (2e-3 / 3) * np.arange(2_700_001)
    i = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
    slope = (y[1:] - y[:-1]) / (x[1:] - x[:-1])
    assert np.array_equal(build.piecewise_linear(x, y, t)[1], slope[i])


def _geometry():
    """A solved geometry of the reference design (the stages up to geometry)."""
    from conftest import SPEC

    from cvtsize import pipeline
    from cvtsize.spec import load_spec
    from cvtsize.stages import geometry

    loaded = load_spec(SPEC)
    produced = []
    for mod in pipeline.stages(loaded.spec.layout):
        produced.append(mod.run(loaded, pipeline.needs_of(mod, produced)).result)
        if mod is geometry:
            return loaded.spec, produced[-1].solved
    raise AssertionError("no geometry stage")


def _models():
    from cvtsize.models.kappa.cft import CftKappa
    from cvtsize.models.kappa.fit import FitKappa
    from cvtsize.models.kappa.table import TableKappa

    table = TableKappa((0.4, 1.0, 2.5), (0.1, 0.5, 1.0),
                       ((0.9, 1.0, 1.1), (1.0, 1.1, 1.25), (1.2, 1.3, 1.5)))
    return [FitKappa(), CftKappa(), table]


@pytest.mark.parametrize("which", [0, 1, 2], ids=["fit", "cft", "table"])
def test_kappa_tables_are_the_models_on_the_full_grid(which):
    from cvtsize.models.kappa import KappaInputs

    spec, geo = _geometry()
    model, beta, mu = _models()[which], spec.variator.half_sheave_angle, 0.09
    r = np.linspace(geo.ud, geo.od, 41)
    k, k_ok, kp, k_in, step = build.kappa_tables(geo, model, r, mu, beta)
    psi = np.linspace(0.0, build.PSI_MAX, build.N_PSI)
    inp = geo.kappa_inputs(r, mu)
    R, P = np.meshgrid(np.arange(r.size), np.maximum(psi, 1e-6), indexing="ij")
    full = KappaInputs(inp.r[R], inp.phi_p[R], inp.phi_s[R], mu, beta)
    with np.errstate(all="ignore"):
        k_full = model.kappa(full, P)
        kp_full = model.kappa_primary_clamped(full, P)[0]
        in_full = np.asarray(model.in_range(full, P), float)
    assert np.array_equal(k_ok, np.isfinite(k_full).astype(float))
    assert np.array_equal(k[np.isfinite(k_full)], k_full[np.isfinite(k_full)])
    assert np.array_equal(kp[np.isfinite(kp_full)], kp_full[np.isfinite(kp_full)])
    assert np.array_equal(k_in, in_full)
    assert step == pytest.approx(build.PSI_MAX / (build.N_PSI - 1), rel=1e-12)
    if which == 1:     # CFT has no equilibrium beyond the slip limit: holes, then filled
        assert not np.isfinite(k_full).all() and np.isfinite(k).all()


def test_holes_of_a_kappa_table_are_straight_lines_between_their_neighbours():
    nan = np.nan
    k = np.array([[1.0, 1.1, 1.3, 1.7],
                  [1.0, nan, nan, 1.6],
                  [nan, 2.0, nan, nan],
                  [nan, nan, nan, nan]])
    out = build._filled(k)
    assert np.array_equal(out[0], k[0])
    assert np.allclose(out[1], [1.0, 1.2, 1.4, 1.6], rtol=0, atol=1e-15)
    assert np.array_equal(out[2], [2.0, 2.0, 2.0, 2.0])    # constant beyond the valid Ψ
    assert np.array_equal(out[3], [1.0] * 4)
    assert np.isnan(k[1, 1])                                 # the input is not changed
