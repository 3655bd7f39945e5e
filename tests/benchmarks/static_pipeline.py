"""Benchmark: the static pipeline (every stage but the simulation) stage by stage, this tree
against an older commit's, in the same run.

    python tests/benchmarks/static_pipeline.py [--base REV] [--rounds N] [--repeat M]

The older tree is checked out into a temporary ``git worktree`` (default: the commit before
the static pipeline was sped up, ``BASE``).  Each round runs one process per tree, in turns
(base, this, base, this, …): a process loads the reference spec without its simulation
section (tests/conftest.py's SPEC), warms up, then runs every stage of the pipeline ``M``
times through its contract (pipeline.stages / needs_of / run) and reports each stage's
CPU time (this thread's: on a shared machine the wall time moves with the other processes'
load, the CPU time much less) and the whole ``pipeline.run``'s wall time, beside a fixed
numpy workload (no cvtsize code) timed in the same process.  Printed, for every stage and
both trees, with their ratio and each tree's ratio to the numpy workload: the median over the
rounds of each round's median, and the least of them (on a shared machine the other
processes' load comes and goes between rounds; the least is the least disturbed).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from timing import static_spec, worktree

ROOT = Path(__file__).resolve().parents[2]
BASE = "0080c1a"   # the tree before the static pipeline's speed-up (issue 22)

WORKER = r'''
import json, statistics, sys, time
root = sys.argv[1]; repeat = int(sys.argv[2]); spec = sys.argv[3]
sys.path.insert(0, root)
import numpy as np
from cvtsize import pipeline
from cvtsize.spec import load_spec

def numpy_work(x=np.linspace(0.01, 1.0, 200)):
    """a fixed small-array numpy workload (the pipeline's kind: many short arrays)"""
    for _ in range(400):
        y = np.arcsin(x / 2); x = x + 0 * np.cos(y) * y
    return x

def stages(loaded):
    out, results = {}, []
    for mod in pipeline.stages(loaded.spec.layout):
        applies = getattr(mod, "applies", None)
        if applies is not None and not applies(loaded.spec):
            continue
        t0 = time.thread_time()
        res = mod.run(loaded, pipeline.needs_of(mod, results)).result
        out[mod.NAME] = time.thread_time() - t0
        results.append(res)
    return out

loaded = load_spec(spec)
pipeline.run(loaded); numpy_work()
rows = []
for _ in range(repeat):
    t0 = time.thread_time(); load_spec(spec); ld = time.thread_time() - t0
    t0 = time.thread_time(); numpy_work(); nw = time.thread_time() - t0
    t0 = time.perf_counter(); pipeline.run(loaded); wall = time.perf_counter() - t0
    row = stages(loaded); row.update(load_spec=ld, numpy=nw, run_wall=wall)
    rows.append(row)
print(json.dumps({k: statistics.median(r[k] for r in rows) for k in rows[0]}))
'''


def _round(tree: Path, repeat: int, spec: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", WORKER, str(tree), str(repeat), str(spec)],
                         check=True, capture_output=True, text=True, cwd=tree).stdout
    return json.loads(out.strip().splitlines()[-1])


def _table(how, med, args):
    b, n = med["base"], med["this"]
    keys = [k for k in b if k not in ("numpy", "run_wall", "load_spec")]
    print(f"static pipeline, specs/cs-pto.yaml without simulation: {args.rounds} rounds × "
          f"{args.repeat} runs per tree, the {how} over the rounds of each round's median; "
          f"base = {args.base}")
    print(f"{'':16s}{'base [ms]':>11s}{'this [ms]':>11s}{'base/this':>11s}")
    for k in keys + ["load_spec"]:
        print(f"{k:16s}{b[k] * 1e3:11.2f}{n[k] * 1e3:11.2f}{b[k] / n[k]:10.2f}×")
    sb, sn = sum(b[k] for k in keys), sum(n[k] for k in keys)
    print(f"{'all stages':16s}{sb * 1e3:11.2f}{sn * 1e3:11.2f}{sb / sn:10.2f}×")
    print(f"{'pipeline.run':16s}{b['run_wall'] * 1e3:11.2f}{n['run_wall'] * 1e3:11.2f}"
          f"{b['run_wall'] / n['run_wall']:10.2f}×  (wall)")
    print(f"{'numpy workload':16s}{b['numpy'] * 1e3:11.2f}{n['numpy'] * 1e3:11.2f}"
          f"   (the stages: {sb / b['numpy']:.2f}× / {sn / n['numpy']:.2f}× of it)")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", default=BASE)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    spec = static_spec()
    with worktree(args.base) as old:
        runs = {"base": [], "this": []}
        for _ in range(args.rounds):
            runs["base"].append(_round(old, args.repeat, spec))
            runs["this"].append(_round(ROOT, args.repeat, spec))
    for how, agg in (("median", statistics.median), ("least", min)):
        _table(how, {t: {k: agg(r[k] for r in rs) for k in rs[0]} for t, rs in runs.items()}, args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
