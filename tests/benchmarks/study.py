"""Benchmark: design studies (issue 21) — designs per second per stage, and a sweep's own cost.

    python tests/benchmarks/study.py [--designs N] [--workers W]

Prints, in one run, on N designs of specs/cs-pto.yaml (load.power and the pistons' outer
radius drawn by a Latin hypercube):
1. the per-design evaluator (cvtsize/study/evaluate.py) in this process, stage by stage:
   writing and validating each design's spec, then each static stage (plausibility,
   kinematics, geometry, clamping, hydraulics) and the control stage — milliseconds per
   design and designs per second — against the baseline of the same stages run once on the
   reference spec as `cvtsize check` runs them (the ratio: what the evaluator adds per design);
2. the vectorized engine (cvtsize/study/batch.py) on the same designs when it is installed:
   designs per second and its speed-up over the per-design evaluator;
3. a whole `cvtsize sweep` of the N designs, start-up included (a new process), on W local
   worker processes and on one, against `python -c "import numpy"` in the same run;
4. what starting the local workers costs: a forked process pool against a
   distributed.LocalCluster of two processes (start and close), the choice runner.py made.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
SPEC = ROOT / "specs" / "cs-pto.yaml"


def _designs(n):
    from scipy.stats import qmc

    u = qmc.LatinHypercube(2, seed=np.random.default_rng(1)).random(n)
    return {"load.power": 20e3 + u[:, 0] * 25e3,
            "actuation.primary.piston_geometry.outer_radius": 0.055 + u[:, 1] * 0.015,
            "actuation.secondary.piston_geometry.outer_radius": 0.055 + u[:, 1] * 0.015}


def _stage_times(base, overrides, n):
    """Seconds per design of the validation and of each stage (control included)."""
    from cvtsize import pipeline
    from cvtsize.study import paths
    from cvtsize.study.evaluate import design_spec

    fields = [paths.resolve(p, base.data) for p in overrides]
    times: dict = {"write + validate": 0.0}
    for i in range(n):
        t0 = time.perf_counter()
        loaded = design_spec(base, fields, [v[i] for v in overrides.values()])
        times["write + validate"] += time.perf_counter() - t0
        produced = []
        for mod in pipeline.stages("pto"):
            if mod.NAME == "simulation":
                continue
            t0 = time.perf_counter()
            out = mod.run(loaded, pipeline.needs_of(mod, [o.result for o in produced]))
            times[mod.NAME] = times.get(mod.NAME, 0.0) + time.perf_counter() - t0
            produced.append(out)
    return {k: v / n for k, v in times.items()}


def _baseline(base, repeat=5):
    """Seconds of each stage on the reference spec itself (median of ``repeat``)."""
    from cvtsize import pipeline

    runs: dict = {}
    for _ in range(repeat):
        produced = []
        for mod in pipeline.stages("pto"):
            if mod.NAME == "simulation":
                continue
            t0 = time.perf_counter()
            out = mod.run(base, pipeline.needs_of(mod, [o.result for o in produced]))
            runs.setdefault(mod.NAME, []).append(time.perf_counter() - t0)
            produced.append(out)
    return {k: float(np.median(v)) for k, v in runs.items()}


def _print_stages(per, base_t):
    print("1. per-design evaluator, this process (ms per design, designs/s; reference spec "
          "as `check` runs it)")
    static = 0.0
    for name, t in per.items():
        ref = base_t.get(name)
        ratio = f"  ×{t / ref:.2f} of the reference run" if ref else ""
        print(f"   {name:18s} {1e3 * t:8.2f} ms  {1 / t:9.1f} designs/s{ratio}")
        static += t if name != "control" else 0.0
    print(f"   {'static design':18s} {1e3 * static:8.2f} ms  {1 / static:9.1f} designs/s "
          "(write + validate + the static stages)")
    return static


def _batch(base, overrides, per_design):
    try:
        from cvtsize.study.batch import evaluate
    except ImportError:
        print("2. vectorized engine: cvtsize/study/batch.py is not installed")
        return
    n = len(next(iter(overrides.values())))
    evaluate(base, {k: v[:2] for k, v in overrides.items()}, stages="static")   # warm
    t0 = time.perf_counter()
    evaluate(base, overrides, stages="static")
    t = time.perf_counter() - t0
    print(f"2. vectorized engine: {n / t:,.0f} designs/s ({n} designs in {t:.3f} s), "
          f"×{(n / t) * per_design:,.0f} the per-design evaluator")


def _wall(cmd, repeat=3):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        out.append(time.perf_counter() - t0)
    return float(np.median(out))


def _sweeps(n, workers):
    folder = Path(tempfile.mkdtemp(prefix="cvtsize-bench-"))
    study = folder / "study.yaml"
    study.write_text(f"spec: {SPEC}\nmethod: lhs\nsamples: {n}\nseed: 1\nvary:\n"
                     "  load.power: {uniform: [20 kW, 45 kW]}\n  r:\n    paths: "
                     "[actuation.primary.piston_geometry.outer_radius, "
                     "actuation.secondary.piston_geometry.outer_radius]\n"
                     "    uniform: [55 mm, 70 mm]\n")
    numpy = _wall([sys.executable, "-c", "import numpy"])
    cli = [sys.executable, "-m", "cvtsize", "sweep", str(study), "-o", str(folder / "r.csv")]
    one = _wall(cli + ["--workers", "1"], 1)
    many = _wall(cli + ["--workers", str(workers)], 1)
    print(f"3. `cvtsize sweep` of {n} static designs, a new process each: {one:.2f} s on 1 "
          f"worker ({n / one:.1f} designs/s), {many:.2f} s on {workers} ({n / many:.1f} "
          f"designs/s, ×{one / many:.2f}); `import numpy` {numpy:.3f} s "
          f"(the sweeps: ×{one / numpy:.0f}, ×{many / numpy:.0f})")


def _startup():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    t0 = time.perf_counter()
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
        list(pool.map(abs, [1, 2]))
    pool_t = time.perf_counter() - t0
    t0 = time.perf_counter()
    from distributed import Client, LocalCluster

    imp = time.perf_counter() - t0
    t0 = time.perf_counter()
    cluster = LocalCluster(host="127.0.0.1", processes=True, n_workers=2, threads_per_worker=1,
                           dashboard_address=None)
    with Client(cluster) as c:
        c.submit(abs, 1).result()
        start = time.perf_counter() - t0
    t0 = time.perf_counter()
    cluster.close()
    close = time.perf_counter() - t0
    print(f"4. local workers: a forked pool of 2 starts and stops in {pool_t:.3f} s; a "
          f"LocalCluster of 2 processes {start:.2f} s to a first result and {close:.2f} s to "
          f"close, after {imp:.2f} s importing distributed (×{(start + close) / pool_t:.0f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=40)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    args = ap.parse_args()
    import logging
    import warnings

    warnings.filterwarnings("ignore")
    logging.getLogger("distributed").setLevel(logging.ERROR)
    from cvtsize.spec import load_spec

    base = load_spec(SPEC)
    overrides = _designs(args.designs)
    _stage_times(base, {k: v[:2] for k, v in overrides.items()}, 2)   # warm
    per = _stage_times(base, overrides, args.designs)
    static = _print_stages(per, _baseline(base))
    _batch(base, overrides, static)
    _sweeps(args.designs, args.workers)
    _startup()


if __name__ == "__main__":
    main()
