"""Benchmark: a whole `cvtsize sweep` of many static designs, start-up included.

    python tests/benchmarks/sweep.py [--designs N] [--workers W] [--output parquet|csv]
                                     [--repeat R] [--study a|b|both]

Prints, in one run, the wall time of ``cvtsize sweep STUDY -o rows.<output> -f json
--max-rows 20`` as a new process (N designs, default 1e5, on W local workers, default every
core; the median of R runs) against ``python -c "import numpy"`` measured in the same run
(median of 5), with the CPU seconds the sweep took (its worker processes included: what
the other loads of a shared machine change less), for two Latin-hypercube studies of
specs/cs-pto.yaml (stages: static):

(a) load.power and both pistons' outer radius (one linked value): every force moves;
(b) actuation.max_pressure and hydraulics.pump.max_pressure: no force moves.

Each sweep's rows file and summary are read back (the designs, passed + failed + invalid +
errors = N).  Issue 21: "a sweep of 1e5 designs, start-up included, finishes in seconds".
No timing here is asserted anywhere (tests never time).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "cs-pto.yaml"

STUDIES = {
    "a": ("load power and piston radius (every force moves)",
          "  load.power: {uniform: [20 kW, 45 kW]}\n  r:\n    paths: "
          "[actuation.primary.piston_geometry.outer_radius, "
          "actuation.secondary.piston_geometry.outer_radius]\n    uniform: [55 mm, 70 mm]\n"),
    "b": ("max pressure and pump pressure (no force moves)",
          "  actuation.max_pressure: {uniform: [40 bar, 80 bar]}\n"
          "  hydraulics.pump.max_pressure: {uniform: [50 bar, 80 bar]}\n"),
}


def _cpu() -> float:
    """CPU seconds (user + system) of this process's finished children, their workers too."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _wall(cmd, repeat):
    """Median wall and CPU seconds of ``repeat`` runs of ``cmd`` as a new process; its stdout."""
    times, cpus = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), _cpu()
        done = subprocess.run(cmd, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        cpus.append(_cpu() - c)
        if done.returncode not in (0, 1):
            raise SystemExit(f"{' '.join(map(str, cmd))}: exit {done.returncode}\n{done.stderr}")
    return statistics.median(times), statistics.median(cpus), done.stdout


def _load():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=100_000)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--output", choices=("parquet", "csv"), default="parquet")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--study", choices=("a", "b", "both"), default="both")
    args = ap.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="cvtsize-sweep-bench-"))
    numpy, _, _ = _wall([sys.executable, "-c", "import numpy"], 5)
    print(f"load average {_load():.2f}; `python -c \"import numpy\"` {numpy:.3f} s (median of 5)")
    for key in ("a", "b") if args.study == "both" else (args.study,):
        what, vary = STUDIES[key]
        study = folder / f"{key}.yaml"
        study.write_text(f"spec: {SPEC}\nmethod: lhs\nsamples: {args.designs}\nseed: 1\n"
                         f"stages: static\nvary:\n{vary}")
        out = folder / f"{key}.{args.output}"
        cmd = [sys.executable, "-m", "cvtsize", "sweep", str(study), "-o", str(out),
               "-f", "json", "--max-rows", "20"]
        if args.workers:
            cmd += ["--workers", str(args.workers)]
        wall, cpu, stdout = _wall(cmd, args.repeat)
        c = json.loads(stdout)["counts"]
        total = c["passed"] + c["failed"] + c["invalid"] + c["errors"]
        assert total == c["designs"] == args.designs, c
        print(f"({key}) {what}: {args.designs} designs in {wall:.2f} s wall "
              f"({args.designs / wall:,.0f} designs/s, ×{wall / numpy:.0f} `import numpy`; "
              f"{cpu:.2f} CPU s, its workers included), "
              f"{out.stat().st_size / 1e6:.1f} MB of rows; passed {c['passed']}, failed "
              f"{c['failed']}, invalid {c['invalid']}, errors {c['errors']}; "
              f"load {_load():.2f}")


if __name__ == "__main__":
    main()
