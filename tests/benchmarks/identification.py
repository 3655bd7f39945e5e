"""Benchmark: the Fast LPM on a 2 × 2 MIMO experiment (issue 13).

    python tests/benchmarks/identification.py [--samples N] [--repeat R]

A single experiment, two inputs with independent random-phase full multisines, 2 periods of
N = 65 536 samples per channel (the issue's case), two outputs from four first-order
systems plus noise. Prints, in one run:
1. cvtsize.ident.lpm.fast_lpm on it in a warm process: median of R runs (goal ≤ 1 s);
2. the same estimate line by line (tests/lpm_reference.py: a loop with numpy.linalg.lstsq
   per local regression) on the first 2 000 of its lines, scaled to all, and the ratio —
   the speed-up of the vectorized form — with the largest difference between the two.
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
sys.path.insert(0, str(ROOT / "tests"))


def _experiment(N):
    import scipy.signal as sg

    from cvtsize.ident import multisine as ms

    fs = 1000.0
    x = ms.design(ms.Design(fs, fs / N, (fs / N, 0.4 * fs), inputs=("a", "b"), orthogonal=False,
                            periods=2, offset=0.0, amplitude=1.0, limits=(-1.0, 1.0), seed=1))
    u = x.signals.T
    gains, poles = [[1.0, 0.5], [-0.3, 2.0]], [[0.9, 0.7], [0.95, 0.8]]
    rng = np.random.default_rng(0)
    y = np.stack([sum(sg.lfilter([gains[o][i] * (1 - poles[o][i])], [1, -poles[o][i]], u[i])
                      for i in range(2)) + 1e-3 * rng.standard_normal(u.shape[1])
                  for o in range(2)])
    return x, u, y


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=65536)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args(argv)
    import lpm_reference

    from cvtsize.ident import lpm

    x, u, y = _experiment(a.samples)
    N, k = x.design.samples_per_period, x.lines
    recs = [(0, 0, u, y, 2)]
    lpm.fast_lpm(recs, N, k, x.detection, x.design.f0)          # warm
    times = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        bla = lpm.fast_lpm(recs, N, k, x.detection, x.design.f0)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    print(f"Fast LPM, 2 × 2 MIMO, 2 periods × {N} samples, {k.size} excited lines: median "
          f"{med:.3f} s of {a.repeat} (goal ≤ 1 s: {'met' if med <= 1 else 'NOT met'})")
    sub = k[:2000]
    t0 = time.perf_counter()
    G, vt, vn = lpm_reference.fast_lpm(recs, N, sub)
    t_ref = (time.perf_counter() - t0) * k.size / sub.size
    mine = lpm.fast_lpm(recs, N, sub, np.array([], int), x.design.f0)
    diff = float(np.max(np.abs(mine.G - G) / np.abs(G)))
    print(f"line-by-line reference: {t_ref:.1f} s for all lines (from {sub.size}), "
          f"{t_ref / med:.0f}× slower; largest relative difference {diff:.1e}")
    return med, bla


if __name__ == "__main__":
    main()
