"""Benchmark: the markdown report's figures and data files (issue 22), against the old path in
the same run.

    python tests/benchmarks/figures.py [--repeat N] [--spec specs/cs-pto.yaml]
    python tests/benchmarks/figures.py --against REF [--rounds R] [--repeat N] [--spec …]

Runs the pipeline once on the spec (CVTSIZE_NO_CACHE=1), then prints, interleaved N times
(medians; wall and this process's CPU, its figure workers' included):

1. per figure: drawing it (the presenter's ``draw``), then writing it (a) the old way,
   matplotlib's own PNG (``savefig(format="png")``: RGBA, zlib level 6) and (b) the report's
   ``plots.save_png`` (raw RGBA from the same savefig, RGB at level 3), their ratio, and
   whether the two decode to the same pixels;
2. the data file: the simulation CSV formatted per number (the old ``csv_text``) against the
   presenter's ``csv_text``, their ratio, and whether the bytes are equal;
3. the whole ``write_plots`` of the run: the old path (every figure through matplotlib's PNG,
   one after another, the CSV per number), ``write_plots(jobs=1)`` (this process alone) and
   ``write_plots()`` (forked workers, one per core when it pays), with the ratios to the old
   path and to a ``python -c "import numpy"`` process timed beside them, and whether the three
   folders hold the same pixels / bytes.

With ``--against REF`` it prints instead each figure of the spec's report drawn by this tree
and by the commit REF (checked out into a temporary git worktree): R rounds, each one process
per tree in turns (REF, this, REF, this, …), a process running the pipeline once and then
drawing every figure N times as write_plots does (``plt.figure`` in plots.RC, the
presenter's ``draw``, ``plots.save_png``), and the whole ``write_plots(jobs=1)`` once; per
figure its CPU time (draw + save_png, this process's), REF's over this tree's, and whether
the two trees' PNGs are the same bytes; the medians over the rounds of each round's median,
and the least of them (the least disturbed by the machine's other load).

On a machine other jobs share, wall times move with their load; the ratios of interleaved
runs, and the CPU times, move less.  Not collected by pytest; no time is asserted.
"""
from __future__ import annotations

import argparse
import io
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

#: one tree's figures, timed in a process of its own (argv: tree, spec, repeat)
WORKER = r'''
import hashlib, io, json, os, statistics, sys, tempfile, time
tree, spec, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
sys.path.insert(0, tree)
os.environ["CVTSIZE_NO_CACHE"] = "1"
import matplotlib
matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt
from cvtsize.pipeline import run
from cvtsize.report import plots
from cvtsize.spec import load_spec

result = run(load_spec(spec))
out = {}
for stage in result.stages:
    for p in plots.stage_plots(stage):
        times = []
        for _ in range(repeat):
            with plt.rc_context(plots.RC):
                t0 = time.process_time()
                fig = plt.figure(figsize=p.size, layout="constrained")
                p.draw(fig)
                buf = io.BytesIO()
                plots.save_png(fig, buf)
                times.append(time.process_time() - t0)
                plt.close(fig)
        out[p.stem] = [statistics.median(times), hashlib.sha256(buf.getvalue()).hexdigest()]
t0 = time.process_time()
plots.write_plots(result, tempfile.mkdtemp(prefix="cvtsize-figs-"), jobs=1)
out["write_plots(jobs=1)"] = [time.process_time() - t0, ""]
print(json.dumps(out))
'''


def _cpu() -> float:
    """CPU seconds of this process and of its reaped children (the figure workers)."""
    me, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _timed(fn, *a):
    """(wall [s], CPU [s], result) of one call."""
    t0, c0 = time.perf_counter(), _cpu()
    out = fn(*a)
    return time.perf_counter() - t0, _cpu() - c0, out


def _old_csv(res) -> str:
    """The simulation CSV as it was formatted before issue 22: an f-string per number."""
    import numpy as np

    from cvtsize.report.presenters.simulation import CSV
    from cvtsize.units import to_unit

    col = {c: i for i, c in enumerate(res.channels)}
    head = ",".join(h for _, h, _ in CSV)
    data = np.column_stack([to_unit(res.series[:, col[c]], u) if u not in ("-", "s")
                            else res.series[:, col[c]] for c, _, u in CSV])
    lines = [",".join(f"{x:.10g}" for x in row) for row in data]
    return head + "\n" + "\n".join(lines) + "\n"


def _old_png(fig, path) -> None:
    fig.savefig(path, format="png", metadata={"Software": None})


def _old_write(run, folder) -> None:
    """write_plots as it was: each figure through matplotlib's PNG, then the data files with
    the CSV formatted per number."""
    import matplotlib.pyplot as plt

    from cvtsize.report import plots, presenters
    from cvtsize.stages.simulation import SimulationResult

    folder = Path(folder)
    with plt.rc_context(plots.RC):
        for stage in run.stages:
            for p in plots.stage_plots(stage):
                fig = plt.figure(figsize=p.size, layout="constrained")
                p.draw(fig)
                _old_png(fig, folder / f"{p.stem}.png")
                plt.close(fig)
    for stage in run.stages:
        if isinstance(stage.result, SimulationResult) and stage.result.series is not None:
            (folder / "simulation.csv").write_text(_old_csv(stage.result), encoding="utf-8",
                                                   newline="\n")
        else:
            for name, text in presenters.files(stage.result):
                (folder / name).write_text(text, encoding="utf-8", newline="\n")


def _pixels(path_or_bytes):
    import numpy as np
    from PIL import Image

    src = io.BytesIO(path_or_bytes) if isinstance(path_or_bytes, bytes) else path_or_bytes
    return np.asarray(Image.open(src).convert("RGBA"))


def _same_folders(a: Path, b: Path) -> bool:
    import numpy as np

    names = sorted(p.name for p in a.iterdir())
    if names != sorted(p.name for p in b.iterdir()):
        return False
    return all(np.array_equal(_pixels(a / n), _pixels(b / n)) if n.endswith(".png")
               else (a / n).read_bytes() == (b / n).read_bytes() for n in names)


def _figures(run, n: int) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from cvtsize.report import plots

    print(f"{'figure':22s} {'draw':>7s} {'old PNG':>8s} {'save_png':>8s} {'ratio':>6s}  pixels")
    tot_old = tot_new = tot_draw = 0.0
    for stage in run.stages:
        for p in plots.stage_plots(stage):
            draw, old, new, same = [], [], [], True
            for _ in range(n):
                for way in (_old_png, plots.save_png):
                    with plt.rc_context(plots.RC):
                        fig = plt.figure(figsize=p.size, layout="constrained")
                        d = _timed(p.draw, fig)[1]
                        buf = io.BytesIO()
                        s = _timed(way, fig, buf)[1]
                        plt.close(fig)
                    (old if way is _old_png else new).append(s)
                    draw.append(d)
                    if way is _old_png:
                        ref = buf.getvalue()
                    else:
                        same &= bool((_pixels(ref) == _pixels(buf.getvalue())).all())
            d, o, w = (statistics.median(x) for x in (draw, old, new))
            tot_draw, tot_old, tot_new = tot_draw + d, tot_old + o, tot_new + w
            print(f"{p.stem:22s} {d:7.3f} {o:8.3f} {w:8.3f} {o / w:6.2f}  "
                  f"{'same' if same else 'DIFFER'}")
    print(f"{'all figures (CPU s)':22s} {tot_draw:7.3f} {tot_old:8.3f} {tot_new:8.3f} "
          f"{tot_old / tot_new:6.2f}   (draw + write: {tot_draw + tot_old:.2f} → "
          f"{tot_draw + tot_new:.2f} s)")


def _csv(run, n: int) -> None:
    from cvtsize.report.presenters.simulation import csv_text

    res = next((s.result for s in run.stages if s.name == "simulation"), None)
    if res is None or res.series is None:
        print("no simulation time series: no CSV")
        return
    old, new, same = [], [], True
    for _ in range(n):
        a = _timed(_old_csv, res)
        b = _timed(csv_text, res)
        old.append(a[1])
        new.append(b[1])
        same &= a[2] == b[2]
    o, w = statistics.median(old), statistics.median(new)
    print(f"simulation.csv ({res.series.shape[0]} rows × 21): per number {o:.3f} s, per row "
          f"{w:.3f} s CPU, {o / w:.2f}×; bytes {'equal' if same else 'DIFFER'}")


def _whole(run, n: int) -> None:
    from cvtsize.report.plots import write_plots

    ways = {"old path": _old_write, "jobs=1": lambda r, f: write_plots(r, f, jobs=1),
            "default": lambda r, f: write_plots(r, f)}
    numpy = [sys.executable, "-c", "import numpy"]
    got = {k: [] for k in (*ways, "numpy")}
    folders = {}
    for _ in range(n):
        for k, fn in ways.items():
            folders[k] = Path(tempfile.mkdtemp(prefix="cvtsize-figs-"))
            got[k].append(_timed(fn, run, folders[k])[:2])
        got["numpy"].append(_timed(subprocess.run, numpy)[:2])
    med = {k: tuple(statistics.median(x[i] for x in v) for i in (0, 1)) for k, v in got.items()}
    base, old = med["numpy"][0], med["old path"]
    print(f"\nwrite_plots, {n} interleaved runs (medians)")
    for k, (wall, cpu) in med.items():
        extra = (f"  {old[0] / wall:5.2f}× faster than the old path (wall), "
                 f"{old[1] / cpu:5.2f}× (CPU)" if k != "numpy" else "")
        print(f"  {k:9s} wall {wall:6.2f} s  CPU {cpu:6.2f} s  = {wall / base:6.1f}× "
              f"`python -c 'import numpy'`{extra}")
    for k in ("jobs=1", "default"):
        print(f"  {k}: the same pixels and bytes as the old path: "
              f"{_same_folders(folders['old path'], folders[k])}")


def _tree_round(tree: Path, spec: str, repeat: int) -> dict:
    import json

    out = subprocess.run([sys.executable, "-c", WORKER, str(tree), spec, str(repeat)],
                         check=True, capture_output=True, text=True, cwd=tree).stdout
    return json.loads(out.strip().splitlines()[-1])


def _against(ref: str, spec: str, rounds: int, repeat: int) -> None:
    """Each figure drawn by the commit ``ref`` and by this tree, in turns (module docstring)."""
    from timing import worktree

    got = {"ref": [], "this": []}
    with worktree(ref) as old:
        _tree_round(old, spec, 1)                  # untimed: its simulation kernels compiled
        for _ in range(rounds):
            got["ref"].append(_tree_round(old, spec, repeat))
            got["this"].append(_tree_round(ROOT, spec, repeat))
    print(f"{Path(spec).name}: each figure drawn by {ref} and by this tree, {rounds} rounds × "
          f"{repeat} (CPU s: median over the rounds / least)")
    print(f"{'figure':22s} {ref:>13s} {'this tree':>13s} {'ratio':>6s}  bytes")
    tot = {"ref": [0.0] * rounds, "this": [0.0] * rounds}
    for stem in got["this"][0]:
        med, low = {}, {}
        for k in got:
            v = [r[stem][0] for r in got[k] if stem in r]
            med[k], low[k] = (statistics.median(v), min(v)) if v else (float("nan"),) * 2
            if stem != "write_plots(jobs=1)":
                tot[k] = [t + r.get(stem, [0.0])[0] for t, r in zip(tot[k], got[k])]
        same = ("" if stem.startswith("write_plots") else "same" if stem in got["ref"][0] and
                got["ref"][0][stem][1] == got["this"][0][stem][1] else "DIFFER")
        print(f"{stem:22s} {med['ref']:6.3f}/{low['ref']:.3f} {med['this']:6.3f}/"
              f"{low['this']:.3f} {med['ref'] / med['this']:6.2f}  {same}")
    r, t = statistics.median(tot["ref"]), statistics.median(tot["this"])
    print(f"{'all figures':22s} {r:6.3f}/{min(tot['ref']):.3f} {t:6.3f}/{min(tot['this']):.3f} "
          f"{r / t:6.2f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--against", metavar="REF", default=None)
    ap.add_argument("--spec", default=str(ROOT / "specs" / "cs-pto.yaml"))
    a = ap.parse_args()
    if a.against:
        _against(a.against, str(Path(a.spec).resolve()), a.rounds, a.repeat)
        return
    os.environ["CVTSIZE_NO_CACHE"] = "1"
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    result = run(load_spec(a.spec))
    _figures(result, a.repeat)
    _csv(result, a.repeat)
    _whole(result, a.repeat)


if __name__ == "__main__":
    main()
