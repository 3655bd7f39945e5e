"""Benchmark: the drive-cycle simulation of the reference design (issue 12).

    python tests/benchmarks/simulation.py [--repeat N] [--variants M] [--compile] [--verdict]
                                          [--load]

Prints, in one run:
1. the WHTC (1800 s) through specs/cs-pto.yaml in a warm process (the kernel compiled, or
   loaded from numba's cache, by a first run that is not timed): median wall time of N runs
   and the real-time factor, simulated time / wall time (goal ≥ 1000×, i.e. ≤ 1.8 s);
2. a batch of M cycle variants — the WHTC denormalized with other engine map speeds
   (n_lo, n_pref, n_hi) and run at other constant loads, the seed of the sweeps to come —
   serially in this process and then on 2 worker processes (each builds its Setup once and
   loads the compiled kernel from the cache): variants per minute of both (goal ≥ 100 per
   minute on this 2-core machine) and their ratio (the parallel speed-up, ideally 2).
The time of building a Setup (the stages and the κ tables) is printed on its own; it is paid
once per process, not per cycle.

``--verdict`` measures the whole time-domain verdict of specs/cs-pto.yaml (issue 20 item 6,
issue 22 item 1): in a warm process, the drive cycle, the envelope set on the nominal plant
and on every uncertainty corner (199 runs) — the kernel's CPU time summed over the runs (goal
≤ 1.5 s) and the batch's wall time on 1 and on 2 threads (median of N); then, as whole cold
processes from bytecode with a warm kernel cache and ``--no-cache``, `cvtsize check
specs/cs-pto.yaml -f json` against ``python -c "import numpy"``, interleaved, median of N each
(goal ≤ 10×, 6× the stretch goal).

``--load`` times loading a model's kernel from numba's cache after ``import numba`` in new
processes, cvtsize's lean load (sim/kernel.py ``_lean_loads``) against numba's own
(``load_overload``, which refreshes numba's compiler registries first), interleaved.

``--compile`` measures the kernel's compilation instead, each in a fresh process with a numba
cache of its own (as a fresh installation has): the first model's kernel (the reference's
Ide: the steps every model shares compile with it), a second model's (CMM's time-domain form
on the same setup — only its own kernel compiles), and a warm start (import numba + load the
cached kernel + a 1 s cycle) against ``python -c "import numpy"`` in the same run.
"""
from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
SPEC = ROOT / "specs" / "cs-pto.yaml"
RPM = 2 * math.pi / 60

_STATE = {}


def _needs():
    """The reference spec loaded and what its simulation stage needs (the stages before it)."""
    from cvtsize import pipeline
    from cvtsize.spec import load_spec
    from cvtsize.stages import simulation as stage

    loaded = load_spec(SPEC)
    produced = []
    for mod in pipeline.stages(loaded.spec.layout):
        if mod is stage:
            break
        produced.append(mod.run(loaded, pipeline.needs_of(mod, produced)).result)
    return loaded, pipeline.needs_of(stage, produced)


def _setup():
    """The reference spec's stages up to the simulation, and its simulation Setup."""
    from cvtsize.stages import simulation as stage

    loaded, needs = _needs()
    return loaded, stage.prepare(loaded.spec, needs)


def _variants(m):
    """M cycle variants: (n_lo, n_pref, n_hi) [rpm] and a constant load [kW], on a lattice."""
    out = []
    for i in range(m):
        out.append((900 + 25 * (i % 9), 1200 + 25 * ((i // 9) % 9), 2000 + 50 * (i % 8),
                    10.0 + 20.0 * ((i * 7) % 11) / 10))
    return out


def _cycle(loaded, v):
    from cvtsize.spec.cycle import Cycle, whtc, whtc_engine_speed

    t, norm = whtc()
    n = whtc_engine_speed(norm, loaded.spec.engine.speeds.idle, v[0] * RPM, v[1] * RPM,
                          v[2] * RPM)
    return Cycle("WHTC variant", t, n, np.full(len(t), v[3] * 1e3))


def _init():
    _STATE["loaded"], _STATE["setup"] = _setup()
    _one(_variants(1)[0])                      # the kernel from the cache, before timing


def _one(v):
    from cvtsize.sim import run as sim_run

    o = sim_run.run(_STATE["setup"], _cycle(_STATE["loaded"], v), output_interval=1.0)
    return o.metrics["max_dev"], o.duration


def _realtime(repeat):
    from cvtsize.sim import run as sim_run
    from cvtsize.stages import simulation as stage

    loaded, setup = _STATE["loaded"], _STATE["setup"]
    cyc = stage.load_cycle(loaded.spec.simulation, loaded.spec.engine, SPEC.parent)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        o = sim_run.run(setup, cyc, output_interval=loaded.spec.simulation.output_interval)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    factor = o.duration / med
    print(f"WHTC {o.duration:.0f} s, step {setup.step * 1e3:.4g} ms "
          f"({len(o.time)} steps): median {med:.3f} s of {repeat} → {factor:.0f}× real time "
          f"(goal ≥ 1000×: {'met' if factor >= 1000 else 'NOT met'})")
    return factor


def _batch(m):
    vs = _variants(m)
    t0 = time.perf_counter()
    serial = [_one(v) for v in vs]
    ts = time.perf_counter() - t0
    with mp.get_context("fork").Pool(2, initializer=_init) as pool:
        pool.map(_one, vs[:2], chunksize=1)    # both workers warm before timing
        t0 = time.perf_counter()
        parallel = pool.map(_one, vs, chunksize=1)
        tp = time.perf_counter() - t0
    assert serial == parallel, "a variant gave a different result in a worker"
    rs, rp = 60 * m / ts, 60 * m / tp
    print(f"batch of {m} WHTC variants: serial {ts:.1f} s ({rs:.0f}/min), 2 processes "
          f"{tp:.1f} s ({rp:.0f}/min; goal ≥ 100/min: {'met' if rp >= 100 else 'NOT met'}), "
          f"speed-up {ts / tp:.2f}×")
    worst = max(d for d, _ in serial)
    print(f"  (largest generator-speed deviation over the variants: {100 * worst:.3g} %)")
    return rp


_COMPILE = """
import sys, time
sys.path.insert(0, {root!r}); sys.path.insert(0, {bench!r})
import numpy as np
import simulation as b
loaded, setup = b._setup()
from cvtsize.spec.cycle import Cycle
cyc = Cycle("1 s", np.array([0.0, 1.0]), np.array([1300.0, 1310.0]) * b.RPM)
t, c = time.perf_counter(), time.process_time()
import numba
from cvtsize.sim import run as sim_run
sim_run.run(setup, cyc)
print("first", time.perf_counter() - t, time.process_time() - c)
if {second}:
    from cvtsize.models.shift import cmm
    setup.form, setup.model = cmm.Cmm.time_domain, "cmm"
    t, c = time.perf_counter(), time.process_time()
    sim_run.run(setup, cyc)
    print("second", time.perf_counter() - t, time.process_time() - c)
"""


def _process(code, env):
    import subprocess

    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if r.returncode:
        raise SystemExit(r.stderr)
    return {ln.split()[0]: tuple(map(float, ln.split()[1:])) for ln in r.stdout.splitlines()}


def _compile():
    import os
    import tempfile

    bench = str(Path(__file__).parent)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = _process(_COMPILE.format(root=str(ROOT), bench=bench, second=True), env)
        warm = min((_process(_COMPILE.format(root=str(ROOT), bench=bench, second=False), env)
                    for _ in range(3)), key=lambda d: d["first"][0])
    t0 = time.perf_counter()
    for _ in range(3):
        _process("import numpy", dict(os.environ))
    numpy = (time.perf_counter() - t0) / 3
    for name, (wall, cpu) in (("first model (ide, with the shared steps)", cold["first"]),
                              ("second model (cmm, the steps from the cache)", cold["second"]),
                              ("warm start: import numba + cached kernel + 1 s", warm["first"])):
        print(f"{name}: {wall:.1f} s wall, {cpu:.1f} s CPU")
    print(f"warm start / a whole `python -c 'import numpy'` process ({numpy:.2f} s): "
          f"{warm['first'][0] / numpy:.1f}×")


_LOAD = """
import sys, time
sys.path.insert(0, {root!r})
from cvtsize.sim import kernel
if {own}:
    kernel._lean_loads = lambda k: None
from cvtsize.models.shift import REGISTRY
from cvtsize.sim import run
m = REGISTRY.get("ide")
import numba
t, c = time.perf_counter(), time.process_time()
run.preload(m.time_domain, m.name, 1)
print("load", time.perf_counter() - t, time.process_time() - c)
"""


def _load(n):
    """A model's kernel loaded from numba's cache (warm) after ``import numba``, in new
    processes: cvtsize's lean load (sim/kernel._lean_loads) against numba's own, interleaved,
    medians of n each."""
    import os

    env = dict(os.environ)
    _process(_LOAD.format(root=str(ROOT), own=False), env)         # the kernel in the cache
    runs = {False: [], True: []}
    for _ in range(n):
        for own in (True, False):
            runs[own].append(_process(_LOAD.format(root=str(ROOT), own=own), env)["load"])
    (ow, oc), (lw, lc) = ([statistics.median(x) for x in zip(*runs[k])] for k in (True, False))
    print(f"kernel load from the cache after import numba (n = {n} each): numba's own "
          f"{ow:.3f} s wall, {oc:.3f} s CPU; lean {lw:.3f} s wall, {lc:.3f} s CPU: "
          f"{ow / lw:.1f}×")


def _verdict_runs(repeat):
    """The verdict's batch in this process: kernel CPU summed over runs, wall on 1 and 2
    threads (the stage's own plan, through sim.run.batch)."""
    from cvtsize.sim import run as sim_run
    from cvtsize.stages import simulation as stage

    loaded, needs = _needs()
    setup = stage.prepare(loaded.spec, needs)
    cyc = stage.load_cycle(loaded.spec.simulation, loaded.spec.engine, SPEC.parent)
    jobs = [p.job for p in stage.plan(loaded.spec, needs, setup, cyc)]
    sim_run.batch(jobs[:1], 1)                     # the kernel loaded before timing
    out = {}
    for threads in (1, 2):
        walls, cpus = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = sim_run.batch(jobs, threads)
            walls.append(time.perf_counter() - t0)
            cpus.append(sum(o.kernel_cpu for o in res))
        out[threads] = (statistics.median(walls), statistics.median(cpus))
    steps = sum(len(o.time) for o in res)
    cycle = res[0].kernel_cpu
    print(f"the verdict: {len(jobs)} runs, {steps / 1e6:.2f} M steps; kernel CPU "
          f"{out[1][1]:.2f} s (the WHTC {cycle:.2f} s; goal ≤ 1.5 s: "
          f"{'met' if out[1][1] <= 1.5 else 'NOT met'}); wall on 1 thread {out[1][0]:.2f} s, "
          f"on 2 threads {out[2][0]:.2f} s ({out[1][0] / out[2][0]:.2f}×)")
    return out


def _cold_check(n):
    """Cold `cvtsize check specs/cs-pto.yaml -f json --no-cache` processes (bytecode, warm
    kernel cache) against `python -c "import numpy"`, interleaved: medians and ratios."""
    from timing import process, without_bytecode_switch

    env = without_bytecode_switch()
    base = [sys.executable, "-c", "import numpy"]
    tool = [sys.executable, "-m", "cvtsize", "check", str(SPEC), "-f", "json", "--no-cache"]

    def timed(cmd):
        return process(cmd, ROOT, env)[:2]

    timed(base), timed(tool)                       # bytecode written, kernel loaded
    tb, tt = [], []
    for _ in range(n):
        tb.append(timed(base))
        tt.append(timed(tool))
    (bw, bc), (tw, tc) = ([statistics.median(x) for x in zip(*t)] for t in (tb, tt))
    print(f"cold check with its whole time-domain verdict: {tw:.2f} s wall, {tc:.2f} s CPU; "
          f"import numpy {bw:.3f} s wall, {bc:.3f} s CPU: {tw / bw:.1f}× wall, {tc / bc:.1f}× "
          f"CPU (goal ≤ 10×, stretch 6×: {'met' if tw / bw <= 10 else 'NOT met'})")
    return tw / bw


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--variants", type=int, default=20)
    ap.add_argument("--compile", action="store_true", help="time the kernel's compilation")
    ap.add_argument("--verdict", action="store_true",
                    help="time the whole verdict: kernel CPU, threads, a cold check")
    ap.add_argument("--load", action="store_true",
                    help="time loading a cached kernel: the lean load against numba's own")
    a = ap.parse_args(argv)
    if a.compile:
        _compile()
        return
    if a.load:
        _load(a.repeat)
        return
    if a.verdict:
        _verdict_runs(a.repeat)
        _cold_check(a.repeat)
        return
    t0 = time.perf_counter()
    _STATE["loaded"], _STATE["setup"] = _setup()
    print(f"setup (stages + κ tables): {time.perf_counter() - t0:.2f} s once per process")
    t0 = time.perf_counter()
    _one(_variants(1)[0])
    print(f"first run (kernel compiled or loaded from the cache + one WHTC): "
          f"{time.perf_counter() - t0:.2f} s")
    _realtime(a.repeat)
    _batch(a.variants)


if __name__ == "__main__":
    main()
