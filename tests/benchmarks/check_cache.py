"""Many specs (issue 22, item 5): the result cache and `check -j N`, as whole processes, against
`python -c "import numpy"` in the same run (interleaved, medians).

* a cached `cvtsize check specs/cs-pto.yaml -f json` (the reference spec with its WHTC
  simulation; the cache warmed once), and the pre-commit hook's form `-q` (the checks alone
  are loaded: no stage module is imported), against the same check without the cache;
* the three bundled specs with `--no-cache`, `-j 1` against `-j 2` (one per core here).

Run:  python tests/benchmarks/check_cache.py [N]
Prints the medians and the ratios.  Not collected by pytest.  The cache lives in a temporary
folder (CVTSIZE_CACHE_DIR); the processes run from compiled bytecode, as an installed
package does (see cold_start.py).
"""
from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPECS = sorted(str(p) for p in (ROOT / "specs").glob("*.yaml"))
REFERENCE = str(ROOT / "specs" / "cs-pto.yaml")


def _env(cache: str) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONDONTWRITEBYTECODE", "CVTSIZE_NO_CACHE")}
    env["CVTSIZE_CACHE_DIR"] = cache
    return env


def timed(cmd, env) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   cwd=ROOT, env=env)
    return time.perf_counter() - t0


def _medians(cmds: dict, env, n: int) -> dict:
    """Each command n times, interleaved (the same machine state for all); name → median [s]."""
    runs = {k: [] for k in cmds}
    for _ in range(n):
        for k, cmd in cmds.items():
            runs[k].append(timed(cmd, env))
    return {k: statistics.median(v) for k, v in runs.items()}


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
    b = cached["numpy"]
    print(f"python -c 'import numpy'                 median {b * 1e3:7.0f} ms  (n={n})")
    print(f"check cs-pto -f json, cached             median {cached['json'] * 1e3:7.0f} ms  "
          f"= {cached['json'] / b:.2f}x import numpy")
    print(f"check cs-pto -q (the hook), cached        median {cached['hook'] * 1e3:7.0f} ms  "
          f"= {cached['hook'] / b:.2f}x import numpy")
    print(f"check cs-pto -f json --no-cache          median {cold['uncached'] * 1e3:7.0f} ms  "
          f"= {cold['uncached'] / cold['numpy']:.2f}x import numpy "
          f"({cold['uncached'] / cached['json']:.1f}x the cached check)")
    print(f"check {len(SPECS)} bundled specs --no-cache -j 1   median {jobs['j1'] * 1e3:7.0f} ms")
    print(f"check {len(SPECS)} bundled specs --no-cache -j 2   median {jobs['j2'] * 1e3:7.0f} ms  "
          f"({jobs['j1'] / jobs['j2']:.2f}x faster)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
