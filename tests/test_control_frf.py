"""A measured valve FRF certifies stability only from what its data show (issue 19, item 8).

The FRF of an identified −1e5 N valve (the parametric model −1e5/(1 + s/(2π·5)) e^{−0.002 s},
written as CSV here, lowest line at +174°) was certified stable: the Nyquist count assumed a
positive static gain.  The count now takes the static sign from the FRF's own lowest line
(its phase unwrapped from there) and refuses what the data cannot show.  Independent route:
the closed loop of the parametric model has a real pole σ > 0, a root of the exact-delay
characteristic function found by bracketing (no Padé).
"""
from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from conftest import brentq
from cvtsize.cli import app

POLE, DELAY = 2 * math.pi * 5, 2e-3
LOW_174 = 0.49          # Hz: atan(f/5 Hz) + 360° f·2 ms = 6.1°, the lowest line at +174°


def _csv(path, gain, f_lo, f_hi=2e4, n=20000):
    """The parametric valve gain/(1 + s/ω_p) e^{−sT} as FRF rows (Hz, dB, degrees unwrapped)."""
    f = np.geomspace(f_lo, f_hi, n)
    s = 2j * math.pi * f
    h = gain / (1 + s / POLE) * np.exp(-s * DELAY)
    ph = np.degrees(np.unwrap(np.angle(h)))
    rows = ["frequency_hz,magnitude_db,phase_deg"]
    rows += [f"{a:.12g},{b:.12g},{c:.12g}" for a, b, c in zip(f, 20 * np.log10(np.abs(h)), ph)]
    path.write_text("\n".join(rows) + "\n")
    return ph[0]


def _frf_spec(variant, tmp_path, gain, f_lo, *extra):
    lowest = _csv(tmp_path / "valve.csv", gain, f_lo)
    spec = variant("      gain: 1e5 N\n", "      frf_file: valve.csv\n      # gain 1e5 N\n",
                   "      poles: [5 Hz]\n", "      # poles [5 Hz]\n",
                   "      delay: 2 ms\n", "      # delay 2 ms\n", *extra)
    return spec, lowest


def _checks(runner, spec):
    r = runner.invoke(app, ["check", str(spec), "-f", "json"])
    doc = json.loads(r.stdout)
    return r.exit_code, {c["id"]: c for c in doc["checks"]}, doc


def _rhp_pole(K, ti):
    """The real closed-loop pole σ > 0 of 1 + K C(s) G(s), G = −1e5 e^{−sT}/(1 + s/ω_p),
    C = 1 (P) or 1 + 1/(T_i s) (PI): a root of the characteristic function (times the
    denominators), bracketed between 0 (where it is negative) and where it is positive."""
    def f(x):
        lag = (1 + x / POLE) * (1.0 if ti is None else ti * x)
        return lag - 1e5 * K * (1.0 if ti is None else ti * x + 1) * math.exp(-x * DELAY)

    assert f(0.0) < 0
    hi = 1.0
    while f(hi) < 0:
        hi *= 2
    return brentq(f, 0.0, hi, xtol=1e-12)


def test_the_negative_valve_is_not_designed_on(runner, variant, tmp_path):
    """Design mode: no gain is stable on a valve whose static gain is negative; the check
    fails (exit 1) and says why (the FRF's negative static gain)."""
    spec, lowest = _frf_spec(variant, tmp_path, -1e5, LOW_174)
    assert lowest == pytest.approx(174, abs=0.5)
    code, checks, _ = _checks(runner, spec)
    assert code == 1
    stable = checks["control.inner.stable"]
    assert not stable["passed"] and "static gain is negative" in stable["message"]
    assert "+174°" in stable["message"]
    assert not checks["control.inner.design"]["passed"]


@pytest.mark.parametrize("structure", ["PI", "P"])
def test_the_negative_valve_with_the_reference_gains_is_unstable(runner, variant, tmp_path,
                                                                  reference_run, structure):
    """Check mode with the reference design's C_h: control.inner.stable fails, with the
    closed-loop RHP poles of the count, and the parametric loop has a real pole σ > 0."""
    inner = reference_run.stage("control").result.inner
    K, ti = float(inner.gain), (float(inner.integral_time) if structure == "PI" else None)
    gains = (f"  gains:\n    inner: {K!r} 1/N\n    outer: 700 N/(rad/s)\n"
             + (f"    inner_integral_time: {ti!r} s\n" if ti else "")
             + "    outer_integral_time: 0.3 s\n")
    extra = ["  margins:\n", gains + "  margins:\n"]
    if structure == "P":
        extra += ["    structure: PI              # no P gain", "    structure: P               #"]
    spec, _ = _frf_spec(variant, tmp_path, -1e5, LOW_174, *extra)
    code, checks, doc = _checks(runner, spec)
    stable = checks["control.inner.stable"]
    assert code == 1 and not stable["passed"], stable
    n = int(re.search(r"(\d+) closed-loop pole\(s\) in the right half plane", stable["message"])[1])
    assert n >= 1
    assert _rhp_pole(K, ti) > 0
    assert doc["results"]["control"]["inner"]["mode"] == "check"


def test_an_frf_that_does_not_show_its_static_sign_is_refused(runner, variant, tmp_path):
    """The positive valve measured from 20 Hz only (lowest line near −90°: four times past
    its corner): the data do not say how the Nyquist curve closes towards ω = 0, so nothing
    is certified — the checks fail and say so, and what would pass."""
    spec, lowest = _frf_spec(variant, tmp_path, 1e5, 20.0)
    assert -120 < lowest < -60
    code, checks, _ = _checks(runner, spec)
    assert code == 1
    stable, design = checks["control.inner.stable"], checks["control.inner.design"]
    assert not stable["passed"] and "cannot prove the pressure loop stable" in stable["message"]
    assert "measure down to where the phase levels off" in stable["message"]
    assert not design["passed"] and "no gain can be certified stable" in design["message"]


def test_every_valve_point_is_judged_on_its_own_data(runner, variant, tmp_path, reference_run):
    """Two valve points (two elements of an identification): the parametric one and the
    negative FRF, at the reference gains — only the FRF's point is unstable, and named."""
    inner = reference_run.stage("control").result.inner
    _csv(tmp_path / "neg.csv", -1e5, LOW_174)
    gains = (f"  gains:\n    inner: {float(inner.gain)!r} 1/N\n    outer: 700 N/(rad/s)\n"
             f"    inner_integral_time: {float(inner.integral_time)!r} s\n"
             "    outer_integral_time: 0.3 s\n")
    spec = variant("      delay: 2 ms\n", "      delay: 2 ms\n    - name: measured\n"
                   "      frf_file: neg.csv\n", "  margins:\n", gains + "  margins:\n")
    code, checks, doc = _checks(runner, spec)
    stable = checks["control.inner.stable"]
    assert code == 1 and not stable["passed"] and stable["value"] == 1
    assert "at measured" in stable["message"] and "at nominal" not in stable["message"]
    by_name = {v["name"]: v for v in doc["results"]["control"]["valves"]}
    assert by_name["nominal"]["stable"] and not by_name["measured"]["stable"]
