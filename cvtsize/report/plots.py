"""Figures for the markdown report (matplotlib, imported only here, only when plotting).

Functions
---------
stage_plots(stage)            → [Plot]  the figures of one StageOutput (its result's presenter)
data_files(run)               → {stage name: [(file name, text)]}  the data files the results ship
write_plots(run, folder, prefix, jobs, files)
                              → {stage name: [(title, file name)]}  PNGs written into ``folder``,
                                and the data files beside them
save_png(fig, path)           the figure as the report's PNG
ticks_drawn_once(fig)         the ticks of its axes that show no label drawn as one artist a
                              kind (the same pixels as a Tick each; save_png calls it)

A ``Plot`` is a title, a file stem and a ``draw(fig)`` callable that fills a
matplotlib Figure from the result object only.  PNGs are written without a
timestamp or software tag, so the same spec gives the same files.  They are encoded here
(``save_png``): RGB when every pixel is opaque, zlib level ``PNG_COMPRESSION`` — the same
pixels as matplotlib's own PNG (RGBA, level 6) in half the encoding time and ~2 % fewer bytes.
Before it renders, the ticks that show no label — a log axis's minor ticks (56 on each |S_v|
frequency axis), the y ticks of the panels of a row that share the first one's — are drawn as
one artist for their gridlines and one for their marks (``ticks_drawn_once``): matplotlib
makes five artists of each Tick and updates them ~20 times a figure (its constrained layout
measures every axis twice), ~0.3 s of a sensitivity figure's 0.7 s, for the same pixels.
With more than one core, at least FORK_FIGURES figures, fork available and this process running
one thread, forked worker processes draw a share of the figures beside this one (each figure
is drawn by one process alone, so the bytes do not depend on which).
"""
from __future__ import annotations

import os
from typing import Callable

from ..records import dataclass

DPI = 150      # the report's figures: ≥ 1200 px wide at 8 in and more
PNG_COMPRESSION = 3   # zlib level: 6 (PIL's default) takes twice the time for 7 % fewer bytes
FORK_FIGURES = 4      # fewer figures than this: drawn here (a worker costs ~50 ms to start)
MAX_PROCESSES = 4     # processes drawing figures by default at most (ten figures: the gain
                      # stops there); an explicit ``jobs`` is taken as given


@dataclass
class Plot:
    title: str
    stem: str
    draw: Callable
    size: tuple = (8.5, 5.0)     # inches: at the report's 150 dpi ≥ 1200 px wide


def stage_plots(stage) -> list[Plot]:
    """The figures of one StageOutput (its result's presenter)."""
    from . import presenters

    return presenters.plots(stage.result)


def _unlabelled(axis, major: bool):
    """(locations in view, the prototype Tick) of ``axis``'s major or minor ticks when they
    are drawn and none of them shows a label (nor an offset); None otherwise."""
    import numpy as np
    from matplotlib.ticker import NullLocator

    if axis.axes.name != "rectilinear" or not (axis.get_visible() and axis.axes.get_visible()) \
            or isinstance(axis.get_major_locator() if major else axis.get_minor_locator(),
                          NullLocator):
        return None
    locs = np.asarray(axis.get_majorticklocs() if major else axis.get_minorticklocs(), float)
    tick = (axis.get_major_ticks if major else axis.get_minor_ticks)(1)[0]
    fmt = axis.get_major_formatter() if major else axis.get_minor_formatter()
    if (tick.label1.get_visible() or tick.label2.get_visible()) and any(fmt.format_ticks(locs)):
        return None
    if major and axis.offsetText.get_visible() and fmt.get_offset():
        return None
    tr = axis.get_transform()     # in view as matplotlib has it (Axis._update_ticks): on the
    a, b = sorted(tr.transform(np.asarray(axis.get_view_interval(), float)))   # axis's scale,
    at = tr.transform(locs) if len(locs) else locs                   # within 1e-10 of its span
    slack = (b - a) * 1e-10
    return locs[(at >= a - slack) & (at <= b + slack)], tick


def _drawn_as(ax, proto, xs, ys, zorder):
    """One Line2D over all points with ``proto``'s style."""
    from matplotlib.lines import Line2D

    line = Line2D(xs, ys)
    line.update_from(proto)       # style, transform and clipping of the tick's own line
    line.set_data(xs, ys)
    line.set(label="_ticks", zorder=zorder, in_layout=False)
    ax.add_artist(line)           # not add_line: the data limits stay the plotted data's
    if proto.get_clip_path() is None and proto.get_clip_box() is None:
        line.set_clip_on(False)   # a tick mark: outside the axes, unclipped


def _draw_ticks(ax, axis, locs, tick) -> None:
    """The ticks at ``locs`` as ``tick`` draws them: gridlines (one line, NaN between them),
    then the marks of each side — an x axis's at its zorder (the axes' own artists of a zorder
    come before its x and y axes), a y axis's just above it (after them): matplotlib's
    order."""
    import numpy as np

    x, n = axis is ax.xaxis, len(locs)
    z = axis.get_zorder() if x else np.nextafter(axis.get_zorder(), np.inf)
    if n and tick.gridline.get_visible():
        run = np.column_stack([locs, locs, np.full(n, np.nan)]).ravel()
        ends = np.tile([0.0, 1.0, np.nan], n)
        _drawn_as(ax, tick.gridline, *((run, ends) if x else (ends, run)), z)
    for line, side in ((tick.tick1line, 0.0), (tick.tick2line, 1.0)):
        if n and line.get_visible():
            _drawn_as(ax, line, *((locs, np.full(n, side)) if x else (np.full(n, side), locs)),
                      z)


def ticks_drawn_once(fig) -> None:
    """Every visible axis of ``fig`` (rectilinear axes) whose major or minor ticks show no
    label (a log axis's 2 … 9 of each decade; the y axes of a row sharing one, past its
    first): those ticks but the first drawn as one line for their gridlines and one per side
    for their marks, with the first Tick's style, transform and clipping (matplotlib copies
    it to every further tick; a change made to one tick alone is not kept), in matplotlib's
    order, and the axis left with the first alone (a Ticker of its own, not its siblings';
    the spines pad the layout for a tick drawn) — the same pixels.  Call it when the view
    limits are final (all are read before any axis is changed)."""
    from matplotlib.axis import Ticker
    from matplotlib.ticker import FixedLocator, NullFormatter

    found = [(ax, axis, major, m) for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)
             for major in (True, False) if (m := _unlabelled(axis, major)) is not None]
    for ax, axis, _, (locs, tick) in found:
        _draw_ticks(ax, axis, locs[1:], tick)
    for _, axis, major, (locs, _) in found:
        kind = "major" if major else "minor"
        setattr(axis, kind, Ticker())
        getattr(axis, f"set_{kind}_locator")(FixedLocator(locs[:1]))
        getattr(axis, f"set_{kind}_formatter")(NullFormatter())


def save_png(fig, path) -> None:
    """The figure as PNG at ``DPI``: matplotlib renders it (``savefig``, raw RGBA), PIL
    encodes it without a timestamp or software tag (pHYs = DPI).  The ticks that show
    no label are drawn as one artist a kind (``ticks_drawn_once``: the same pixels)."""
    import io

    from PIL import Image

    raw = io.BytesIO()
    fig.set_dpi(DPI)          # the canvas's size below is the one rendered (write_plots' RC: DPI)
    ticks_drawn_once(fig)
    fig.savefig(raw, format="rgba", dpi=DPI)
    w, h = fig.canvas.get_width_height()
    img = Image.frombuffer("RGBA", (w, h), raw.getbuffer(), "raw", "RGBA", 0, 1)
    if img.getextrema()[3] == (255, 255):       # opaque: the alpha channel says nothing
        img = img.convert("RGB")
    img.save(path, format="png", compress_level=PNG_COMPRESSION, dpi=(DPI, DPI))


RC = {"figure.dpi": DPI, "savefig.dpi": DPI, "font.size": 9, "axes.grid": True,
      "grid.alpha": 0.3}
_PLAN: list = []     # the figures of the write_plots call in progress: [(Plot, path)]


def _draw_one(i: int) -> None:
    """Draw ``_PLAN[i]`` into its PNG (a temporary name first: no half-written figure)."""
    import matplotlib.pyplot as plt

    p, path = _PLAN[i]
    with plt.rc_context(RC):
        fig = plt.figure(figsize=p.size, layout="constrained")
        try:
            p.draw(fig)
            tmp = path.with_name(f".{path.name}.tmp")
            save_png(fig, tmp)
            os.replace(tmp, path)
        finally:
            plt.close(fig)


def _workers(n: int, jobs: int | None) -> int:
    """Processes besides this one that draw the ``n`` figures: ``jobs`` − 1, or (None) one per
    further core when there are enough figures to pay for it; none where this process cannot
    be forked safely (no fork, or threads running)."""
    import multiprocessing
    import threading

    if "fork" not in multiprocessing.get_all_start_methods() or threading.active_count() > 1:
        return 0
    if jobs is None:
        from ..machine import cores

        jobs = min(cores(), MAX_PROCESSES) if n >= FORK_FIGURES else 1
    return max(0, min(jobs, n // 2) - 1)


def _shares(plan, k: int) -> list[list[int]]:
    """The figures split over ``k`` processes, the largest first onto the least loaded (their
    area in in² stands in for their cost); the lightest share first: this process's, which
    writes the data files besides."""
    load, shares = [0.0] * k, [[] for _ in range(k)]
    for i in sorted(range(len(plan)), key=lambda i: -plan[i][0].size[0] * plan[i][0].size[1]):
        j = load.index(min(load))
        shares[j].append(i)
        load[j] += plan[i][0].size[0] * plan[i][0].size[1]
    return [shares[j] for j in sorted(range(k), key=lambda j: load[j])]


def _draw_all(plan, jobs: int | None, also: Callable) -> None:
    """Every figure of ``plan``, and ``also()`` (the data files) in this process; with
    workers (``_workers``) forked beside it, each figure drawn by one process alone (the
    same bytes either way), a worker's error raised here."""
    global _PLAN
    extra = _workers(len(plan), jobs)
    _PLAN = plan
    try:
        if not extra:
            for i in range(len(plan)):
                _draw_one(i)
            also()
            return
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        mine, *theirs = _shares(plan, extra + 1)
        with ProcessPoolExecutor(extra, mp_context=multiprocessing.get_context("fork")) as pool:
            futures = [pool.submit(_draw_one, i) for share in theirs for i in share]
            for i in mine:
                _draw_one(i)
            also()
            for f in futures:
                f.result()
    finally:
        _PLAN = []


def data_files(run) -> dict[str, list[tuple[str, str]]]:
    """{stage name: [(file name, text)]}: the data files the results ship (e.g. a time
    series CSV: presenters.files), each made once — a caller that also links them passes
    these to ``write_plots``."""
    from . import presenters

    return {s.name: presenters.files(s.result) for s in run.stages}


def _write_files(folder, prefix: str, files: dict) -> None:
    """The data files (``data_files``) into ``folder``."""
    for texts in files.values():
        for name, text in texts:
            tmp = folder / f".{prefix}{name}.tmp"
            tmp.write_text(text, encoding="utf-8", newline="\n")
            os.replace(tmp, folder / f"{prefix}{name}")


def write_plots(run, folder, prefix: str = "", jobs: int | None = None, files=None
                ) -> dict[str, list[tuple[str, str]]]:
    """Draw every stage's plots into ``folder`` as PNG and write the results' data files
    (``files``: ``data_files(run)`` when already made); return the figures' titles and file
    names.  ``jobs``: processes drawing the figures (None: one per core when it pays, see
    _workers)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from pathlib import Path

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    plan = [(stage.name, p) for stage in run.stages for p in stage_plots(stage)]
    out: dict[str, list[tuple[str, str]]] = {}
    for name, p in plan:
        out.setdefault(name, []).append((p.title, f"{prefix}{p.stem}.png"))
    _draw_all([(p, folder / f"{prefix}{p.stem}.png") for _, p in plan], jobs,
              lambda: _write_files(folder, prefix, data_files(run) if files is None else files))
    return out
