"""The shift model's fallback decides the hydraulics stage and the time domain alike
(models/shift/validity.py; issue 20 item 2).

Independent route: the reference with its simulation section (fallback ``hold``: σ_Ide held at
σ(0.5) = 2e-8 below the fit's r = 0.5, σ(2.0) = 1.8e-6 above its 2.0) against the reference
without one whose σ table *states* those held values — constant segments below 0.5 and above
2.0, fitted over the whole range, so nothing stands in.  The hydraulics stage's shift pressures must be the same at every band point, and
the simulation's plant must shift at the rate of that stated table.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import REFERENCE, SPEC

SIGMA = """    breaks: [0.67, 0.88, 1.02, 1.39]
    c_m: [7.8e-7, 3.5e-7, 19e-7, 5.5e-7, 19e-7]
    c_n: [-3.7e-7, -0.83e-7, -14e-7, -0.76e-7, -20e-7]"""
HELD = """    breaks: [0.5, 0.67, 0.88, 1.02, 1.39, 2.0]
    c_m: [0, 7.8e-7, 3.5e-7, 19e-7, 5.5e-7, 19e-7, 0]
    c_n: [2e-8, -3.7e-7, -0.83e-7, -14e-7, -0.76e-7, -20e-7, 1.8e-6]"""


def _through(path, last="hydraulics"):
    """The stage outputs of a spec up to and including ``last``."""
    from cvtsize import pipeline
    from cvtsize.spec import load_spec

    loaded = load_spec(path)
    outs = []
    for mod in pipeline.stages(loaded.spec.layout):
        outs.append(mod.run(loaded, pipeline.needs_of(mod, [o.result for o in outs])))
        if mod.NAME == last:
            break
    return loaded, {o.name: o for o in outs}


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    text = SPEC.read_text()
    assert SIGMA in text and "ratio: [0.5, 2.0]" in text
    stated = tmp_path_factory.mktemp("held") / "held.yaml"
    stated.write_text(text.replace(SIGMA, HELD).replace("ratio: [0.5, 2.0]", "ratio: [0.4, 2.5]"))
    return _through(REFERENCE), _through(stated)


def test_the_hydraulics_judges_every_band_point_on_the_fallback(both):
    (_, fb), (_, stated) = both
    a, b = fb["hydraulics"].result, stated["hydraulics"].result
    assert a.shift_basis.excluded == 0 and a.shift_basis.fallback_points == 10
    assert b.shift_basis.excluded == 0 and b.shift_basis.fallback_points == 0
    shift_a = [s for s in a.needs if s.kind == "shift"]
    shift_b = [s for s in b.needs if s.kind == "shift"]
    assert len(shift_a) == len(shift_b) == 6
    for x, y in zip(shift_a, shift_b):
        assert (x.load_case, x.direction) == (y.load_case, y.direction)
        assert x.judged.all() and y.judged.all()
        np.testing.assert_allclose(x.need, y.need, rtol=1e-12)
    warn = next(c for c in fb["hydraulics"].checks if c.id == "hydraulics.shift_model")
    assert warn.severity == "warning" and not warn.passed
    assert "judged at 10 of 43 band points on the shift model's fallback" in warn.message
    assert "those at r = 0.5" in warn.message


def test_without_a_simulation_the_points_stay_unjudged(tmp_path):
    _, outs = _through(SPEC)
    basis = outs["hydraulics"].result.shift_basis
    assert basis.excluded == 10 and basis.fallback_points == 0


def test_the_simulations_plant_shifts_at_the_held_constants_rate(both):
    """The kernel's table below r = 0.5 is the stated σ: the Setups of both specs carry the
    same shift-model constants on the whole ratio grid, and only the fallback's flags them."""
    from cvtsize.pipeline import needs_of
    from cvtsize.stages import simulation as stage

    (la, fa), (lb, fb) = both
    spec_b = lb.spec.model_copy(update={"simulation": la.spec.simulation})
    setups = []
    for spec, outs in ((la.spec, fa), (spec_b, fb)):
        produced = [o.result for o in outs.values()]
        setups.append(stage.prepare(spec, needs_of(stage, produced)))
    a, b = setups
    np.testing.assert_allclose(a.plant.coeff, b.plant.coeff, rtol=1e-12)
    r = np.linspace(a.params.grid.r0, a.params.grid.r0 + a.params.grid.r_step *
                    (a.params.grid.n_r - 1), a.params.grid.n_r)
    assert np.array_equal(a.plant.bad > 0.5, (r < 0.5 - 1e-12) | (r > 2.0 + 1e-12))
    assert not (b.plant.bad > 0.5).any()
