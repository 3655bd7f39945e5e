"""Many specs (issue 22, item 5): the result cache and `check -j N`, as whole processes, against
`python -c "import numpy"` in the same run (interleaved, medians).

* a cached `cvtsize check specs/cs-pto.yaml -f json` (the reference spec with its WHTC
  simulation; the cache warmed once), and the pre-commit hook's form `-q` (the checks alone
  are loaded: no stage module is imported), against the same check without the cache;
* the three bundled specs with `--no-cache`, `-j 1` against `-j 2` (one per core here).

Run:  python tests/benchmarks/check_cache.py [N]
Prints the medians (wall and CPU, a process's workers included) and the ratios; on a machine
other jobs share, the CPU times say more than the wall times.  Not collected by pytest.  The cache lives in a temporary
folder (CVTSIZE_CACHE_DIR); the processes run from compiled bytecode, as an installed
package does (see cold_start.py).
"""
from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

from timing import process, without_bytecode_switch

ROOT = Path(__file__).resolve().parents[2]
SPECS = sorted(str(p) for p in (ROOT / "specs").glob("*.yaml"))
REFERENCE = str(ROOT / "specs" / "cs-pto.yaml")


def _env(cache: str) -> dict:
    env = without_bytecode_switch()
    env.pop("CVTSIZE_NO_CACHE", None)
    env["CVTSIZE_CACHE_DIR"] = cache
    return env


def timed(cmd, env) -> tuple[float, float]:
    """(wall, CPU) seconds of one process, its workers' CPU included."""
    return process(cmd, ROOT, env)[:2]


def _medians(cmds: dict, env, n: int) -> dict:
    """Each command n times, interleaved (the same machine state for all); name → (median
    wall, median CPU) [s]."""
    runs = {k: [] for k in cmds}
    for _ in range(n):
        for k, cmd in cmds.items():
            runs[k].append(timed(cmd, env))
    return {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
            for k, v in runs.items()}


def main(n: int = 5) -> None:
    tool = [sys.executable, "-m", "cvtsize", "check"]
    with tempfile.TemporaryDirectory(prefix="cvtsize-cache-") as cache:
        env = _env(cache)
        timed(tool + [REFERENCE, "-f", "json"], env)          # warm: the cache, bytecode, kernel
        cached = _medians({"numpy": [sys.executable, "-c", "import numpy"],
                           "json": tool + [REFERENCE, "-f", "json"],
                           "hook": tool + [REFERENCE, "-q"]}, env, n)
        cold = _medians({"numpy": [sys.executable, "-c", "import numpy"],
                         "uncached": tool + [REFERENCE, "-f", "json", "--no-cache"]}, env,
                        max(3, n // 2))
        jobs = _medians({"j1": tool + SPECS + ["-q", "--no-cache", "-j", "1"],
                         "j2": tool + SPECS + ["-q", "--no-cache", "-j", "2"]}, env,
                        max(3, n // 2))
    b = cached["numpy"][0]

    def line(label, wall_cpu, base=b):
        wall, cpu = wall_cpu
        print(f"{label:42s} median {wall * 1e3:7.0f} ms wall ({cpu * 1e3:6.0f} ms CPU)  "
              f"= {wall / base:5.2f}x import numpy")

    line("python -c 'import numpy'", cached["numpy"])
    line("check cs-pto -f json, cached", cached["json"])
    line("check cs-pto -q (the hook), cached", cached["hook"])
    line("check cs-pto -f json --no-cache", cold["uncached"], cold["numpy"][0])
    print(f"  the cache: {cold['uncached'][0] / cached['json'][0]:.1f}x faster (wall)")
    line(f"check {len(SPECS)} bundled specs --no-cache -j 1", jobs["j1"])
    line(f"check {len(SPECS)} bundled specs --no-cache -j 2", jobs["j2"])
    print(f"  -j 2: {jobs['j1'][0] / jobs['j2'][0]:.2f}x faster (wall), "
          f"{jobs['j2'][1] / jobs['j1'][1]:.2f}x the CPU of -j 1")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
