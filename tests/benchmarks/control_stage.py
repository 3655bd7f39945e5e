"""Benchmark: the whole control stage on the reference spec, and |S| against python-control.

    python tests/benchmarks/control_stage.py [--repeat N]

Prints, in one run:
1. the whole control stage (operating grid, linearization, gain search of both loops,
   evaluation) on specs/cs-pto.yaml: median wall time of N runs (goal ≤ 100 ms), and the
   same with the CFT κ model (numeric κ derivatives; goal ≤ 200 ms);
2. the same |S_v| evaluation — 60 models (the thesis's 30 points × up/down: the designed
   linearizations, cycled to 60) × 1000 frequencies, and the stage's own models × its
   whole grid — S_v = 1/(1 + C_v G_v T_h) with the chosen gains, done (a) with cvtsize's numpy
   broadcasting and (b) with python-control's TransferFunction → feedback →
   frequency_response path, model by model; their ratio (goal ≥ 50×) and the largest
   difference in |S_v| [dB] in the bound's band (python-control has no exact delay in a
   TransferFunction: the valve's delay is a 6th-order Padé there, so the two agree where
   ωT is small — in the band — and differ above).

python-control is an optional extra: ``pip install '.[bench]'``.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))


def _cft_stage(repeat):
    """The same stage with the CFT κ model (numeric κ derivatives): goal ≤ 200 ms."""
    import tempfile

    from cvtsize import pipeline
    from cvtsize.spec import load_spec
    from cvtsize.stages import control

    text = (ROOT / "specs" / "cs-pto.yaml").read_text().replace("kappa_model: fit ", "kappa_model: cft ")
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "cft.yaml"
        f.write_text(text)
        loaded = load_spec(f)
        results = []
        for mod in pipeline.stages("pto"):
            if mod is control:
                break
            results.append(mod.run(loaded, pipeline.needs_of(mod, results)).result)
        needs = pipeline.needs_of(control, results)
        control.run(loaded, needs)
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            control.run(loaded, needs)
            times.append(time.perf_counter() - t0)
    ms = statistics.median(times) * 1e3
    print(f"control stage with the CFT κ model: median {ms:7.1f} ms over {repeat} runs  "
          f"goal ≤ 200 ms: {'met' if ms <= 200 else 'NOT met'}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()

    from cvtsize import pipeline
    from cvtsize.spec import load_spec
    from cvtsize.stages import control

    loaded = load_spec(ROOT / "specs" / "cs-pto.yaml")
    results = []
    for mod in pipeline.stages("pto"):   # the stages before control, through their contracts
        if mod is control:
            break
        results.append(mod.run(loaded, pipeline.needs_of(mod, results)).result)
    prev = pipeline.needs_of(control, results)
    control.run(loaded, prev)   # warm-up
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        out = control.run(loaded, prev)
        times.append(time.perf_counter() - t0)
    stage_ms = statistics.median(times) * 1e3
    res = out.result
    pts = [p for p in res.points if p.valid]
    w = res.freq
    print(f"control stage (specs/cs-pto.yaml): median {stage_ms:7.1f} ms over {args.repeat} runs "
          f"({len(res.points)} models, {len(pts)} designed, {len(w)} frequencies, "
          f"{res.inner.structure}/{res.outer.structure} gain search)  goal ≤ 100 ms: "
          f"{'met' if stage_ms <= 100 else 'NOT met'}")

    _cft_stage(args.repeat)

    spec = loaded.spec.control
    v = spec.valve[0]
    Kh, Kv = res.inner.gain, res.outer.gain
    ti_h = None if np.isnan(res.inner.integral_time) else res.inner.integral_time
    ti_v = None if np.isnan(res.outer.integral_time) else res.outer.integral_time
    from cvtsize.physics import control as ctl

    def models(n=None):
        idx = list(range(len(pts))) if n is None else [i % len(pts) for i in range(n)]
        return tuple(np.array([getattr(pts[i], k) for i in idx]) for k in ("m1", "m2", "m3", "m4"))

    def ours(w, M1, M2, M3, M4):   # the stage's path: T_h once, every model × frequency at once
        s = 1j * w
        H = ctl.rational(w, v.gain, v.zeros, v.poles) * ctl.delay(w, v.delay)
        Lh = H * (Kh * (1 + (0 if ti_h is None else 1 / (s * ti_h))))
        X = Lh / (1 + Lh) * (Kv * (1 + (0 if ti_v is None else 1 / (s * ti_v))))
        return ctl.speed_loop_magnitudes(M1, M2, M3, np.abs(M4), X, w)[0]

    try:
        import control as pc
    except ImportError:
        print("python-control not installed (pip install '.[bench]'): comparison skipped")
        return 0

    def theirs(w, M1, M2, M3, M4):
        num, den = pc.pade(v.delay, 6)
        G_h = pc.tf([v.gain], [1 / v.poles[0], 1]) * pc.tf(num, den)
        C_h = pc.tf([Kh * ti_h, Kh], [ti_h, 0]) if ti_h else pc.tf([Kh], [1])
        T_h = pc.feedback(G_h * C_h, 1)
        C_v = pc.tf([Kv * ti_v, Kv], [ti_v, 0]) if ti_v else pc.tf([Kv], [1])
        out = []
        for m1, m4 in zip(M1, np.abs(M4)):
            S = pc.feedback(pc.tf([1], [1]), pc.tf([m4], [1, -m1]) * T_h * C_v)
            out.append(np.abs(pc.frequency_response(S, w).magnitude).ravel())
        return np.array(out)

    def best_of(fn, n, *a):
        ts = []
        for _ in range(n):
            t0 = time.perf_counter()
            val = fn(*a)
            ts.append(time.perf_counter() - t0)
        return min(ts), val

    band_hi = spec.bounds.speed_sensitivity.below
    for label, wg, mods, goal in (
            ("60 models × 1000 frequencies", np.geomspace(w[0], 10 * spec.bounds.inner_sensitivity.below,
                                                         1000), models(60), True),
            (f"{len(pts)} models × {len(w)} frequencies (the stage's grid)", w, models(), False)):
        t_ours, a = best_of(ours, max(args.repeat, 5), wg, *mods)
        t_pc, b = best_of(theirs, 3, wg, *mods)
        band = wg <= band_hi
        diff = np.max(np.abs(20 * np.log10(a[:, band]) - 20 * np.log10(b[:, band])))
        print(f"|S_v| of {label}: numpy {t_ours * 1e3:7.2f} ms, python-control "
              f"{t_pc * 1e3:7.1f} ms  ratio {t_pc / t_ours:5.0f}×"
              + (f"  goal ≥ 50×: {'met' if t_pc / t_ours >= 50 else 'NOT met'}" if goal else
                 " (for information)")
              + f"; largest difference below {band_hi / (2 * np.pi):.3g} Hz: {diff:.1e} dB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
