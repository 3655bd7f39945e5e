"""Cold-start benchmark (issue 22, item 1): `cvtsize check specs/cs-pto.yaml --format json
--no-cache` as a whole process against `python -c "import numpy"`, interleaved, median of N
runs each, from bytecode — the reference spec without its ``simulation`` section (a check
without one must not pay for the simulation: numba and the kernel stay off its start-up
path), and the same check in the default text format (the terminal renderer's path).

Run:  python tests/benchmarks/cold_start.py [N]
Also times what the dependencies cost by themselves (FLOOR: numpy and PyYAML), the floor under
any check's start-up.
Prints the medians, wall and CPU time (user + system of each child process, from
``resource.getrusage(RUSAGE_CHILDREN)``), and the ratios to ``import numpy``; the goal is a
ratio ≤ 3.  On a machine other jobs share, wall time swings with the load; the CPU ratio
says more.  Not collected by pytest (no test_ prefix, and testpaths is tests/ without
benchmarks being a test module).
"""
from __future__ import annotations

import os
import statistics
import sys
from pathlib import Path

from timing import process, static_spec, without_bytecode_switch

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "cs-pto.yaml"
GOAL = 3.0

# An installed cvtsize runs from compiled bytecode (pip compiles it on install).  From the
# source tree with PYTHONDONTWRITEBYTECODE set (this machine's default) every run would
# compile every module anew, which is the development setup's cost, not the tool's: the
# processes timed here may write and reuse __pycache__ (the warm-up run writes it).  The
# result cache is off (--no-cache, and CVTSIZE_NO_CACHE is not inherited either way).
ENV = without_bytecode_switch()


def timed(cmd) -> tuple[float, float]:
    """(wall, CPU) seconds of one process."""
    return process(cmd, ROOT, ENV)[:2]


#: what the check's dependencies cost by themselves, whatever cvtsize does with them: numpy and
#: PyYAML reading a line — the floor under a cvtsize check's start-up (its command line is its
#: own: cli/params.py; a good spec's sections validate without pydantic: cvtsize/section/)
FLOOR = """
import numpy, yaml
yaml.safe_load("x: 2.0")
"""


def main(n: int = 11) -> float:
    spec = str(static_spec())
    cmds = {"python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
            "its dependencies alone": [sys.executable, "-c", FLOOR],
            "check --format json": [sys.executable, "-m", "cvtsize", "check", spec, "--format",
                                    "json", "--no-cache"],
            "check (text)": [sys.executable, "-m", "cvtsize", "check", spec, "--no-cache"]}
    for cmd in cmds.values():                      # warm the OS file cache and the bytecode
        timed(cmd)
    runs = {k: [] for k in cmds}
    for _ in range(n):                             # interleaved: same machine state for all
        for k, cmd in cmds.items():
            runs[k].append(timed(cmd))
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
           for k, v in runs.items()}
    bw, bc = med["python -c 'import numpy'"]
    load = os.getloadavg()[0]
    for k, (w, c) in med.items():
        print(f"{k:28s} median {w * 1e3:7.1f} ms wall {w / bw:5.2f}x   {c * 1e3:7.1f} ms CPU "
              f"{c / bc:5.2f}x   (n={n})")
    ratio = med["check --format json"][0] / bw
    cpu = med["check --format json"][1] / bc
    print(f"ratio (json) wall {ratio:.2f}, CPU {cpu:.2f}  (goal ≤ {GOAL:.2f}: wall "
          f"{'met' if ratio <= GOAL else 'NOT met'}, CPU {'met' if cpu <= GOAL else 'NOT met'}; "
          f"load average {load:.1f})")
    return ratio


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 11)
