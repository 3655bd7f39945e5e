"""Benchmark: `cvtsize identify` on the issue's 2 × 2 MIMO case (issues 13, 22).

    python tests/benchmarks/identification.py [--samples N] [--repeat R] [--cold C]

The data: two inputs with independent random-phase full multisines (`cvtsize excite`'s
design, one experiment per realization), 2 realizations × 2 periods of N = 65 536 samples,
two outputs from four first-order systems plus noise, written as `excite` writes its CSV
(time_s with 9 significant digits, the signals with 12). Prints, in one run:

1. the whole process, cold: `python -m cvtsize identify DATA.csv --excitation EXC.json
   --input a --input b --output y1 --output y2 -f json > /dev/null`, interleaved with
   `python -c "import numpy"`, median of C each, and their ratio (goal: ≤ 2 s);
2. in a warm process, the steps: reading the CSV, the Fast LPM on its records (median of R;
   goal ≤ 0.5 s), the JSON document;
3. the Fast LPM line by line (tests/lpm_reference.py: a loop with numpy.linalg.lstsq per
   local regression) on the first 2 000 lines of the first realization, scaled to all,
   against the vectorized one on the same records, and the largest difference.

Timings vary by ±15 % on a shared 2-core machine; they are this script's to report, never
a test's.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import process, without_bytecode_switch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

FS = 1000.0
GAINS, POLES = [[1.0, 0.5], [-0.3, 2.0]], [[0.9, 0.7], [0.95, 0.8]]
# From bytecode, as an installed package runs (cold_start.py says why).
ENV = without_bytecode_switch()


def _experiment(N, realizations=2):
    """(Excitation, u (2, n), y (2, n)): the inputs and the four systems' outputs + noise."""
    import scipy.signal as sg

    from cvtsize.ident import multisine as ms

    x = ms.design(ms.Design(FS, FS / N, (FS / N, 0.4 * FS), inputs=("a", "b"), orthogonal=False,
                            periods=2, realizations=realizations, offset=0.0, amplitude=1.0,
                            limits=(-1.0, 1.0), seed=1))
    u = x.signals.T
    rng = np.random.default_rng(0)
    y = np.stack([sum(sg.lfilter([GAINS[o][i] * (1 - POLES[o][i])], [1, -POLES[o][i]], u[i])
                      for i in range(2)) + 1e-3 * rng.standard_normal(u.shape[1])
                  for o in range(2)])
    return x, u, y


def _files(x, u, y, folder: Path):
    """The data CSV and the description, as `excite` and a rig log would write them."""
    t = np.arange(u.shape[1]) / FS
    data = folder / "rig.csv"
    cols = np.column_stack([t, u.T, y.T])
    with open(data, "w") as f:
        f.write("time_s,a,b,y1,y2\n")
        np.savetxt(f, cols, fmt=["%.9g", "%.12g", "%.12g", "%.12g", "%.12g"], delimiter=",")
    desc = folder / "rig.json"
    desc.write_text(json.dumps(x.description()) + "\n")
    return data, desc


def _timed(cmd) -> float:
    return process(cmd, ROOT, ENV)[0]


def cold(data, desc, n: int):
    """(median of `import numpy`, median of the identify process) [s], interleaved."""
    base = [sys.executable, "-c", "import numpy"]
    tool = [sys.executable, "-m", "cvtsize", "identify", str(data), "--excitation", str(desc),
            "--input", "a", "--input", "b", "--output", "y1", "--output", "y2", "-f", "json"]
    r = subprocess.run(tool, capture_output=True, text=True, cwd=ROOT, env=ENV)
    if r.returncode != 0:
        raise SystemExit(f"identify failed ({r.returncode}): {r.stderr}")
    _timed(base)
    tb, tt = [], []
    for _ in range(n):
        tb.append(_timed(base))
        tt.append(_timed(tool))
    return statistics.median(tb), statistics.median(tt)


def steps(data, desc, repeat: int):
    """Warm-process times [s] of reading, the LPM (median of ``repeat``) and the JSON."""
    from cvtsize.ident import data as dio
    from cvtsize.ident import identify as ident
    from cvtsize.ident import lpm

    req = ident.Request(data, ("a", "b"), ("y1", "y2"), desc)
    t0 = time.perf_counter()
    dio.read_data(data, ["a", "b", "y1", "y2"])
    t_read = time.perf_counter() - t0
    d, dsc, N, segs = ident._setup(req)
    recs = ident._records(req, d, segs, N)
    k, det = np.array(dsc["lines"]), np.array(dsc["detection_lines"], int)
    f0 = FS / N
    lpm.fast_lpm(recs, lpm.Lines(N, k, det, f0))
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        lpm.fast_lpm(recs, lpm.Lines(N, k, det, f0))
        times.append(time.perf_counter() - t0)
    res = ident.identify(req)
    from cvtsize.report.presenters import identification as presenter

    t0 = time.perf_counter()
    if hasattr(presenter, "json_document"):
        from cvtsize.report.jsonout import dumps

        dumps({"data": res.data, "results": {"identification": presenter.json_document(res)}})
    else:                                          # before issue 22: indented, number by number
        from cvtsize.report import jsonout

        json.dumps({"data": res.data, "results": {"identification": jsonout.serialize(res)}},
                   indent=2, ensure_ascii=False)
    t_json = time.perf_counter() - t0
    return t_read, statistics.median(times), t_json, recs, N, k, f0


def reference(recs, N, k, f0):
    """(line-by-line seconds scaled to all lines, the vectorized one's, largest rel. diff)
    on the first realization's first 2 000 lines."""
    import lpm_reference

    from cvtsize.ident import lpm

    one = [r for r in recs if r[0] == 0]
    sub = k[:2000]
    t0 = time.perf_counter()
    G, _, _ = lpm_reference.fast_lpm(one, N, sub)
    t_ref = (time.perf_counter() - t0) * k.size / sub.size
    mine = lpm.fast_lpm(one, lpm.Lines(N, sub, np.array([], int), f0))
    return t_ref, float(np.max(np.abs(mine.G - G) / np.abs(G)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=65536)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cold", type=int, default=5)
    ap.add_argument("--no-reference", action="store_true", help="skip the line-by-line run")
    a = ap.parse_args(argv)
    x, u, y = _experiment(a.samples)
    with tempfile.TemporaryDirectory(prefix="cvtsize-bench-") as tmp:
        data, desc = _files(x, u, y, Path(tmp))
        size = data.stat().st_size / 1e6
        t_np, t_tool = cold(data, desc, a.cold)
        t_read, t_lpm, t_json, recs, N, k, f0 = steps(data, desc, a.repeat)
    print(f"data: 2 × 2 MIMO, 2 realizations × 2 periods × {N} samples ({u.shape[1]} rows, "
          f"{size:.1f} MB), {k.size} excited lines")
    print(f"python -c 'import numpy'      median {t_np:6.3f} s (n={a.cold})")
    print(f"cvtsize identify … -f json    median {t_tool:6.3f} s (n={a.cold}), "
          f"{t_tool / t_np:.1f}× import numpy (goal ≤ 2 s: {'met' if t_tool <= 2 else 'NOT met'})")
    print(f"warm: read CSV {t_read:.3f} s; Fast LPM median {t_lpm:.3f} s of {a.repeat} "
          f"(goal ≤ 0.5 s: {'met' if t_lpm <= 0.5 else 'NOT met'}); JSON {t_json:.3f} s")
    if a.no_reference:
        return t_np, t_tool, t_lpm
    t_ref, diff = reference(recs, N, k, f0)
    one = t_lpm / 2          # the reference does one of the two realizations
    print(f"line-by-line reference (one realization): {t_ref:.1f} s for all lines, "
          f"~{t_ref / one:.0f}× the vectorized; largest relative difference {diff:.1e}")
    return t_np, t_tool, t_lpm


if __name__ == "__main__":
    main()
