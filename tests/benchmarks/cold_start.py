"""Cold-start benchmark: `cvtsize check specs/cs-pto.yaml --format json` as a whole process
against `python -c "import numpy"`, side by side, median of N runs each, from bytecode — the reference spec
without its ``simulation`` section (a check without one must not pay for the simulation:
numba and the kernel stay off its start-up path).

Run:  python tests/benchmarks/cold_start.py [N]
Prints both medians and their ratio; the goal (issue 2) is a ratio ≤ 5.
Not collected by pytest (no test_ prefix, and testpaths is tests/ without benchmarks
being a test module).
"""
from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "cs-pto.yaml"


# An installed cvtsize runs from compiled bytecode (pip compiles it on install).  From the
# source tree with PYTHONDONTWRITEBYTECODE set (this machine's default) every run would
# compile every module anew, which is the development setup's cost, not the tool's: the
# processes timed here may write and reuse __pycache__ (the warm-up run writes it).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT,
                   env=ENV)
    return time.perf_counter() - t0


def _without_simulation() -> Path:
    import tempfile

    text = SPEC.read_text()
    out = Path(tempfile.mkdtemp(prefix="cvtsize-bench-")) / SPEC.name
    out.write_text(text[:text.index("\nsimulation:")] + "\n" if "\nsimulation:" in text else text)
    return out


def main(n: int = 5) -> float:
    base = [sys.executable, "-c", "import numpy"]
    tool = [sys.executable, "-m", "cvtsize", "check", str(_without_simulation()), "--format", "json",
            "--no-cache"]   # a cold check: the result cache would serve every run after the first
    timed(base), timed(tool)                      # warm the OS file cache once
    tb, tt = [], []
    for _ in range(n):                            # interleaved: same machine state for both
        tb.append(timed(base))
        tt.append(timed(tool))
    mb, mt = statistics.median(tb), statistics.median(tt)
    ratio = mt / mb
    print(f"python -c 'import numpy'        median {mb * 1e3:7.1f} ms  (n={n})")
    print(f"cvtsize check cs-pto --format json median {mt * 1e3:7.1f} ms  (n={n})")
    print(f"ratio {ratio:.2f}  (goal ≤ 5.00: {'met' if ratio <= 5 else 'NOT met'})")
    return ratio


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
