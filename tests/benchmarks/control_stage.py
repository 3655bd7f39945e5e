"""Benchmark: the whole control stage on the reference spec, and |S| against python-control.

    python tests/benchmarks/control_stage.py [--repeat N]

Prints, in one run:
1. the whole control stage (operating grid, linearization, gain search of both loops,
   evaluation) on specs/cs-pto.yaml: median wall time of N runs (issue 22: target ≤ 50 ms,
   goal 25 ms), interleaved with a fixed numpy baseline of the same kind of work (48 × 1114
   complex responses of a lag with a delay: their magnitude, phase and real-axis crossings,
   PI T_i by T_i — what a machine does for the stage, without cvtsize), and the ratio of the
   two medians: the machine's load moves both, the ratio stays;
2. the same with the CFT κ model (numeric κ derivatives; goal ≤ 200 ms);
3. the same |S_v| evaluation — 60 models (the thesis's 30 points × up/down: the designed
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
TARGET_MS, GOAL_MS = 50.0, 25.0


def _baseline(w=np.geomspace(1e-4, 1e3, 1114), M=np.linspace(-3.0, 3.0, 48)):
    """A fixed numpy workload of the stage's kind (no cvtsize code): 9 PI integral times ×
    48 models × 1114 frequencies of |M|/(s − M) e^{−0.002 s}/(1 + s/31.4) (1 + 1/(T_i s)):
    magnitude, phase and the sign changes of the imaginary part."""
    s = 1j * w[None, :]
    G = np.abs(M)[:, None] / (s - M[:, None]) * np.exp(-0.002 * s) / (1 + s / 31.4)
    n = 0
    for ti in np.geomspace(1e-2, 1e2, 9):
        L = G * (1 + 1 / (s * ti))
        mag, ph = np.abs(L), np.angle(L)
        up = L.imag >= 0
        n += int(np.count_nonzero(up[:, 1:] != up[:, :-1])) + int(np.argmax(mag * ph))
    return n


def _timed(fn, *a):
    """(wall [s], this thread's CPU [s]) of one call: on a shared machine the wall time moves
    with the other processes' load, the CPU time much less."""
    t0, c0 = time.perf_counter(), time.thread_time()
    fn(*a)
    return time.perf_counter() - t0, time.thread_time() - c0


def _before_control(loaded):
    """The stages before control, through their contracts: its Needs."""
    from cvtsize import pipeline
    from cvtsize.stages import control

    results = []
    for mod in pipeline.stages("pto"):
        if mod is control:
            break
        results.append(mod.run(loaded, pipeline.needs_of(mod, results)).result)
    return pipeline.needs_of(control, results)


def stage_timing(loaded, repeat):
    """(median stage [s], median baseline [s], the last output, median stage CPU [s], median
    baseline CPU [s]), interleaved after a warm-up."""
    from cvtsize.stages import control

    needs = _before_control(loaded)
    out = [control.run(loaded, needs)]   # warm-up
    _baseline()
    ts, tb = [], []
    for _ in range(repeat):
        tb.append(_timed(_baseline))
        ts.append(_timed(lambda: out.__setitem__(0, control.run(loaded, needs))))
    med = [statistics.median(x) for x in zip(*ts)] + [statistics.median(x) for x in zip(*tb)]
    return med[0], med[2], out[0], med[1], med[3]


def _cft_stage(repeat):
    """The same stage with the CFT κ model (numeric κ derivatives): goal ≤ 200 ms."""
    import tempfile

    from cvtsize.spec import load_spec

    text = (ROOT / "specs" / "cs-pto.yaml").read_text().replace("kappa_model: fit ", "kappa_model: cft ")
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "cft.yaml"
        f.write_text(text)
        t, tb, _, _, _ = stage_timing(load_spec(f), repeat)
    ms = t * 1e3
    print(f"control stage with the CFT κ model: median {ms:7.1f} ms over {repeat} runs "
          f"({t / tb:.2f}× the baseline)  goal ≤ 200 ms: {'met' if ms <= 200 else 'NOT met'}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()

    from cvtsize.spec import load_spec

    loaded = load_spec(ROOT / "specs" / "cs-pto.yaml")
    t, tb, out, cpu, cpu_b = stage_timing(loaded, args.repeat)
    stage_ms, base_ms = t * 1e3, tb * 1e3
    res = out.result
    pts = [p for p in res.points if p.valid]
    w = res.freq
    verdict = ("goal met" if stage_ms <= GOAL_MS else "target met" if stage_ms <= TARGET_MS
               else "NOT met")
    print(f"numpy baseline (48 × 1114 responses, 9 T_i): median {base_ms:7.1f} ms over "
          f"{args.repeat} runs, interleaved with the stage (CPU {cpu_b * 1e3:.1f} ms)")
    print(f"control stage (specs/cs-pto.yaml): median {stage_ms:7.1f} ms over {args.repeat} runs "
          f"= {t / tb:.2f}× the baseline (CPU {cpu * 1e3:.1f} ms = {cpu / cpu_b:.2f}×; "
          f"{len(res.points)} models, {len(pts)} designed, {len(w)} frequencies, "
          f"{res.inner.structure}/{res.outer.structure} gain search)  "
          f"target ≤ {TARGET_MS:g} ms, goal {GOAL_MS:g} ms: {verdict}")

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
