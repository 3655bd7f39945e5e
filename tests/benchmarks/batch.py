"""Benchmark: the static stages over a batch of designs (cvtsize.study.batch).

    python tests/benchmarks/batch.py [--designs N] [--chunk C] [--repeat R]

Prints, in one run:
1. the machine's load and a baseline measured now: ``python -c "import numpy"`` as a whole
   process (median of 5), and the per-design pipeline — load_spec + the static stages of one
   design, as ``cvtsize check`` runs them — in designs/s (median of 5 designs);
2. N designs (default 1e5) of specs/cs-pto.yaml through ``evaluate``, warm, twice:
   (a) the issue's example paths, which move every force: load.power, actuation.max_pressure,
       variator.traction_coefficient, clamping.c_s (uniform over their study ranges);
   (b) the actuation's paths, which move no force: actuation.max_pressure,
       hydraulics.pump.max_pressure, hydraulics.component_max_pressure,
       hydraulics.max_axial_speed;
   (c) N/10 designs of the variator's geometry, which moves every radius (its belt-length
       solve on every grid): variator.radius_min, variator.centre_distance;
   designs/s per core per stage and in total — per CPU second of this process, so that the
   other loads of a shared machine count less (the wall rate is printed too) —, the ratio to
   the per-design pipeline (also per CPU second), and the peak memory of the batch
   (tracemalloc: numpy's arrays);
3. the same 1e5 designs of (a) as a whole cold process (start-up, spec, evaluate), against
   ``import numpy`` in the same run (wall).

The target of issue 21 is ≥ 1e5 designs/s per core for the static stages.  No timing here is
asserted anywhere (tests never time).
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
SPEC = ROOT / "specs" / "cs-pto.yaml"

FORCES = {"load.power": (15e3, 45e3), "actuation.max_pressure": (40e5, 80e5),
          "variator.traction_coefficient": (0.08, 0.10), "clamping.c_s": (0.2, 0.4)}
GEOMETRY = {"variator.radius_min": (0.025, 0.03), "variator.centre_distance": (0.138, 0.15)}
ACTUATION = {"actuation.max_pressure": (40e5, 80e5), "hydraulics.pump.max_pressure": (50e5, 80e5),
             "hydraulics.component_max_pressure": (40e5, 70e5),
             "hydraulics.max_axial_speed": (8e-3, 16e-3)}


def _overrides(ranges, n, seed=1):
    rng = np.random.default_rng(seed)
    return {p: rng.uniform(lo, hi, n) for p, (lo, hi) in ranges.items()}


def _cold(cmd, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _per_design():
    """designs/s of load_spec + the static stages of the per-spec pipeline, one design."""
    from cvtsize import pipeline
    from cvtsize.spec import load_spec
    from cvtsize.stages import clamping, geometry, hydraulics, kinematics, plausibility

    times = []
    for _ in range(5):
        t = time.process_time()
        loaded = load_spec(SPEC)
        outs = []
        for mod in (plausibility, kinematics, geometry, clamping, hydraulics):
            outs.append(mod.run(loaded, pipeline.needs_of(mod, [o.result for o in outs])))
        times.append(time.process_time() - t)
    return 1 / statistics.median(times)


def _batch(name, ranges, n, chunk, repeat):
    from cvtsize.spec import load_spec
    from cvtsize.study.batch import evaluate

    loaded = load_spec(SPEC)
    ov = _overrides(ranges, n)
    evaluate(loaded, _overrides(ranges, 1000), chunk=chunk)          # warm
    best = None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        res = evaluate(loaded, ov, chunk=chunk)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        if best is None or cpu < best[1]:
            best = (wall, cpu, res)
    wall, cpu, res = best
    tracemalloc.start()
    evaluate(loaded, _overrides(ranges, min(n, 2 * chunk)), chunk=chunk)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"\n({name}) {n} designs varying {', '.join(ranges)}: {wall:.2f} s wall, {cpu:.2f} s "
          f"CPU; {res.valid.sum()} valid, {res.passed.sum()} pass; chunk {chunk}, peak "
          f"{peak / 2**20:.0f} MB of arrays")
    print("  per core (CPU seconds of this process; numpy runs these on one thread):")
    for stage, s in res.seconds.items():
        print(f"  {stage:<13} {s:7.3f} s   {n / s if s else float('inf'):12,.0f} designs/s")
    print(f"  {'total':<13} {cpu:7.3f} s   {n / cpu:12,.0f} designs/s  (wall: {n / wall:,.0f}/s)")
    return n / cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=100_000)
    ap.add_argument("--chunk", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args(argv)
    from cvtsize.study.batch import CHUNK

    chunk = a.chunk or CHUNK
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    t_np = _cold([sys.executable, "-c", "import numpy"])
    per = _per_design()
    print(f"baseline: python -c 'import numpy' {t_np:.3f} s wall; the per-design pipeline (load "
          f"+ static stages) {per:.1f} designs/s per CPU second")
    for name, ranges, n in (("a", FORCES, a.designs), ("b", ACTUATION, a.designs),
                            ("c", GEOMETRY, a.designs // 10)):
        rate = _batch(name, ranges, n, chunk, a.repeat)
        print(f"  {rate / per:,.0f}× the per-design pipeline")
    code = ("import sys, numpy as np; sys.path.insert(0, %r); from cvtsize.spec import load_spec; "
            "from cvtsize.study.batch import evaluate; from tests.benchmarks.batch import "
            "FORCES, _overrides; evaluate(load_spec(%r), _overrides(FORCES, %d))"
            % (str(ROOT), str(SPEC), a.designs))
    t_cold = _cold([sys.executable, "-c", code], repeat=3)
    print(f"\ncold process, {a.designs} designs of (a): {t_cold:.2f} s = "
          f"{t_cold / t_np:.0f}× python -c 'import numpy' ({t_np:.3f} s)")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
