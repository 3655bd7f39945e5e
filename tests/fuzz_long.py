"""The fuzz suite's long profile (issue 15): many mutants of the bundled specs, on every core.

    python tests/fuzz_long.py [--cases 5000] [--jobs 2] [--seed 0]
    python -m pytest -m fuzz_long          # the same, as a test (CVTSIZE_FUZZ_LONG_CASES)

Each case is (base spec, mutation class, seed) drawn from a seeded random stream, every
class equally often; each runs the property of tests/fuzz.py: `cvtsize check` exits 0, 1
or 2 (never 3), prints no traceback and no warning, renders in every format, and a failed
`report -o` (every fourth case) leaves nothing behind. Prints the counts per class and exit
code, the slowest cases and those over their time budget (2 s; 6 s for the base with a 20 s
drive cycle: a report, not a failure), and every failure with the (base, class, seed) that
reproduces it (``fuzz.mutate(base, class, seed)``); exits 1 when any case failed.
"""
from __future__ import annotations

import argparse
import collections
import multiprocessing as mp
import random
import sys
import tempfile
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _one(case):
    import fuzz
    from conftest import CliRunner

    base, cls, seed, i = case
    with tempfile.TemporaryDirectory() as d:
        try:
            code, dt = fuzz.check_case(CliRunner(), Path(d), base, cls, seed, report=i % 4 == 0,
                                       timed=True)
            return (base, cls, seed, code, dt, None)
        except AssertionError as exc:
            return (base, cls, seed, None, 0.0, str(exc)[:600])
        except Exception:  # noqa: BLE001 - the harness itself: report, never stop
            return (base, cls, seed, None, 0.0, traceback.format_exc()[-600:])


def cases(n: int, seed: int):
    import fuzz

    rng = random.Random(seed)
    classes, bases = sorted(fuzz.CLASSES), sorted(fuzz.BASES)
    return [(rng.choice(bases), classes[i % len(classes)], rng.randrange(2 ** 31), i)
            for i in range(n)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=5000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    todo = cases(a.cases, a.seed)
    t0 = time.perf_counter()
    with mp.get_context("fork").Pool(a.jobs) as pool:
        results = pool.map(_one, todo, chunksize=8)
    wall = time.perf_counter() - t0
    by = collections.Counter((cls, code) for _, cls, _, code, _, err in results if err is None)
    fails = [r for r in results if r[5] is not None]
    print(f"{len(results)} cases in {wall:.0f} s on {a.jobs} processes; {len(fails)} failed")
    for cls in sorted({r[1] for r in results}):
        counts = ", ".join(f"exit {c}: {by[(cls, c)]}" for c in (0, 1, 2) if by[(cls, c)])
        print(f"  {cls:20s} {counts}")
    slow = sorted(results, key=lambda r: -r[4])[:5]
    print("slowest: " + "; ".join(f"{b}/{c}/{s} {t:.2f} s" for b, c, s, _, t, _ in slow))
    import fuzz

    over = [r for r in results if r[5] is None and r[4] > fuzz.limit_of(r[0])]
    print(f"over the time budget ({fuzz.LIMIT:g} s, 3 × with the drive cycle; the better of "
          f"two runs): {len(over)}" + "".join(f"\n  {b} / {c} / seed {s}: {t:.2f} s"
                                               for b, c, s, _, t, _ in over[:30]))
    for b, c, s, _, _, err in fails[:30]:
        print(f"FAIL {b} / {c} / seed {s}: {err}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
