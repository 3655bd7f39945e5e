"""The test suite's and CI's own time (issue 22, item 6: the default `pytest` ≤ 60 s, `.ci/run`
≤ 120 s on this 2-core machine), against `python -c "import numpy"` in the same run.

    python tests/benchmarks/suite.py [--against REF] [--ci]

Runs `python -m pytest -q -p no:cacheprovider` in this tree (wall time, and the CPU time of
the whole process tree: user + system from ``RUSAGE_CHILDREN``), and with ``--against REF``
the same suite of the commit REF — checked out into a temporary git worktree, run with this
interpreter — just before it, so that both see the same machine (a shared machine's speed
drifts over an hour).  Each tree's kernels are compiled first, untimed (``_warm``).  ``--ci`` also runs `.ci/run` on a fresh clone of HEAD (a new virtual
environment, the install, the suite with cold kernel caches).  Prints each figure and its
ratio to `import numpy` (the median of 5 before and 5 after).  Not collected by pytest.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from timing import ROOT, process as timed, worktree


def numpy_baseline(n: int = 5) -> float:
    return statistics.median(timed([sys.executable, "-c", "import numpy"], ROOT)[0]
                             for _ in range(n))


def _warm(cwd) -> None:
    """Untimed: the tree's simulation kernels compiled into its numba cache (a fresh worktree
    has none; `.ci/run` pays them, and ``--ci`` measures that), the reference model's and the
    example model's."""
    timed([sys.executable, "-m", "cvtsize", "check", "specs/cs-pto.yaml", "-q"], cwd)
    timed([sys.executable, "-m", "pytest", "-q", "-n", "0", "-p", "no:cacheprovider",
           "tests/test_architecture.py"], cwd)


def _suite(cwd) -> tuple[float, float, int]:
    _warm(cwd)
    return timed([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", metavar="REF", help="also time the suite of this commit first")
    ap.add_argument("--ci", action="store_true", help="also time .ci/run on a fresh clone")
    a = ap.parse_args()
    base = [numpy_baseline()]
    rows = []
    with tempfile.TemporaryDirectory(prefix="cvtsize-suite-") as tmp:
        if a.against:
            with worktree(a.against) as old:
                rows.append((f"python -m pytest at {a.against}", *_suite(old)))
        rows.append(("python -m pytest (this tree)", *_suite(ROOT)))
        if a.ci:
            clone = Path(tmp) / "clone"
            subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
            rows.append((".ci/run on a fresh clone of HEAD", *timed([".ci/run"], clone)))
    base.append(numpy_baseline())
    numpy = statistics.median(base)
    print(f"python -c 'import numpy'  {numpy:.3f} s (median of two medians of 5)")
    for name, wall, cpu, code in rows:
        print(f"{name:40s} {wall:7.1f} s wall ({wall / numpy:6.0f}×)  {cpu:7.1f} s CPU"
              f"  exit {code}")
    print("goals: pytest ≤ 60 s, .ci/run ≤ 120 s")


if __name__ == "__main__":
    main()
