"""The report's figure and data-file writers (issue 22: faster, the same output).  Each is
checked against the way it was done before, computed here: matplotlib's own PNG writer for
the pixels, a formatted string per number for the CSV, a Python loop per bucket for the
drawn envelope; and the figures drawn by forked workers against the same figures drawn in
this process alone."""
from __future__ import annotations

import io
from types import SimpleNamespace

import numpy as np
import pytest


def _mpl():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _figure(plt, transparent=False):
    fig = plt.figure(figsize=(3.0, 2.0), dpi=150, layout="constrained")
    ax = fig.add_subplot()
    ax.plot([0, 1, 2], [0, 1, 4], label="a line [m]")
    ax.fill_between([0, 1, 2], 0, 1, alpha=0.3)
    ax.set_xlabel("x [s]")
    ax.legend()
    if transparent:
        fig.patch.set_alpha(0.0)
        ax.patch.set_alpha(0.0)
    return fig


def _pixels(data: bytes):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


@pytest.mark.parametrize("transparent", [False, True])
def test_save_png_has_matplotlibs_pixels_without_metadata(transparent):
    from PIL import Image

    from cvtsize.report.plots import DPI, save_png

    plt = _mpl()
    with plt.rc_context({"savefig.dpi": DPI}):
        theirs, ours, again = io.BytesIO(), io.BytesIO(), io.BytesIO()
        fig = _figure(plt, transparent)
        fig.savefig(theirs, format="png", metadata={"Software": None})
        plt.close(fig)
        for out in (ours, again):
            fig = _figure(plt, transparent)
            save_png(fig, out)
            plt.close(fig)
    assert np.array_equal(_pixels(theirs.getvalue()), _pixels(ours.getvalue()))
    assert ours.getvalue() == again.getvalue()                  # deterministic bytes
    img = Image.open(io.BytesIO(ours.getvalue()))
    assert img.mode == ("RGBA" if transparent else "RGB")       # alpha kept where it says something
    assert set(img.info) == {"dpi"}                             # no software tag, no time stamp
    assert img.info["dpi"] == pytest.approx((DPI, DPI), abs=0.05)
    assert b"tEXt" not in ours.getvalue() and b"tIME" not in ours.getvalue()


def _tick_figure(plt):
    """Axes as the report draws them, in constrained layout: two frequency panels over 5
    decades with their minor grid sharing the y axis of their row (the second's tick labels
    hidden; it also shares the x axis); a log ratio axis with fixed plain major ticks and
    unlabelled minor ones, beside a log axis of half a decade whose minor ticks carry labels
    (sharing that ratio axis; ticks inside and on top)."""
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    fig = plt.figure(figsize=(9.0, 5.0), dpi=150, layout="constrained")
    (a, b), (c, d) = fig.subplots(2, 2, sharey="row")
    f = np.logspace(-2, 3, 200)
    for ax in (a, b):
        ax.semilogx(f, -20 * np.log10(1 + 1 / f), label="|S| [dB]")
        ax.grid(True, which="both", alpha=0.3)
    b.sharex(a)
    b.set_xlim(1.5e-2, 15.0)          # no tick label past the panels' edges: the columns'
    # gap holds the marks of b's y ticks (the spines pad the layout for the ticks drawn)
    c.semilogy([1000, 2500], [2.0, 0.4])
    c.yaxis.set_major_locator(FixedLocator([0.4, 0.5, 0.7, 1.0, 1.5, 2.0]))
    c.yaxis.set_major_formatter(ScalarFormatter())
    c.yaxis.set_minor_formatter(NullFormatter())
    c.set_ylabel("ratio [-]")
    d.semilogx([2.2, 4.8], [0.5, 1.0])
    d.set_xlim(2.2, 4.8)
    d.tick_params(which="both", direction="in", top=True)
    for ax in (c, d):
        ax.grid(True, alpha=0.3)
    return fig


def test_ticks_drawn_once_are_the_pixels_of_a_tick_each():
    """ticks_drawn_once (save_png): the ticks that show no label drawn as one artist a kind
    but the first, and the same pixels and layout as matplotlib's Tick per tick (its own
    writer, without it); labelled ticks are left to matplotlib."""
    from cvtsize.report.plots import DPI, save_png

    plt = _mpl()
    with plt.rc_context({"savefig.dpi": DPI, "font.size": 9}):
        theirs, ours = io.BytesIO(), io.BytesIO()
        fig = _tick_figure(plt)
        fig.savefig(theirs, format="png")
        plt.close(fig)
        fig = _tick_figure(plt)
        save_png(fig, ours)
    a, b, c, d = fig.axes
    try:
        one = [a.xaxis.get_minor_locator(), b.xaxis.get_minor_locator(),
               c.yaxis.get_minor_locator(), b.yaxis.get_major_locator(),
               d.yaxis.get_major_locator(), d.yaxis.get_minor_locator()]
        assert all(len(loc()) == 1 for loc in one)            # the first tick alone left
        assert len(a.yaxis.get_major_locator()()) > 1         # its labelled sibling keeps its own
        assert len(c.yaxis.get_major_locator()()) == 6
        # b: x minor gridlines and marks, y major gridlines and marks; d: y major gridlines
        # and marks, y minor marks (no minor grid)
        assert len([ln for ln in b.get_lines() if ln.get_label() == "_ticks"]) == 4
        assert len([ln for ln in d.get_lines() if ln.get_label() == "_ticks"]) == 3
        assert [t.get_text() for t in d.xaxis.get_minorticklabels() if t.get_text()]
        assert len(d.xaxis.get_minor_locator()()) > 1
    finally:
        plt.close(fig)
    assert np.array_equal(_pixels(theirs.getvalue()), _pixels(ours.getvalue()))


def test_the_csv_has_the_bytes_of_a_format_per_number():
    from cvtsize.report.presenters.simulation import CSV, csv_text
    from cvtsize.units import to_unit

    rng = np.random.default_rng(7)
    channels = [c for c, _, _ in CSV][::-1]                      # not in the CSV's order
    series = rng.normal(size=(400, len(channels))) * 10.0 ** rng.integers(-12, 12, (400, 1))
    series[::37, 3] = np.nan
    series[1, :4] = [np.inf, -np.inf, -0.0, 5e-324]
    series[2, :3] = [1e20, 123456789012.0, 0.1]
    res = SimpleNamespace(channels=channels, series=series)
    col = {c: i for i, c in enumerate(channels)}
    data = np.column_stack([to_unit(series[:, col[c]], u) if u not in ("-", "s")
                            else series[:, col[c]] for c, _, u in CSV])
    rows = [",".join(f"{x:.10g}" for x in row) for row in data]
    expected = ",".join(h for _, h, _ in CSV) + "\n" + "\n".join(rows) + "\n"
    assert csv_text(res) == expected
    empty = SimpleNamespace(channels=channels, series=series[:0])
    assert csv_text(empty) == ",".join(h for _, h, _ in CSV) + "\n\n"


def _buckets_loop(t, y, buckets):
    """Per bucket: its least and largest defined samples (both, when they are one), its first
    NaN, in time order; an all-NaN bucket: its first sample."""
    edges = np.linspace(0, len(t), buckets + 1).astype(int)
    tt, yy = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        bad = np.isnan(seg)
        picks = [] if bad.all() else [int(np.nanargmin(seg)), int(np.nanargmax(seg))]
        if bad.any():
            picks.append(int(np.argmax(bad)))
        for k in sorted(picks):
            tt.append(t[a + k])
            yy.append(seg[k])
    return np.array(tt), np.array(yy)


@pytest.mark.parametrize("n", [3001, 7877, 35981])
def test_the_drawn_envelope_keeps_each_buckets_least_and_largest(n):
    """… and its gaps: a bucket with an undefined sample (NaN) keeps its defined peaks and one
    NaN (the line breaks there); an all-NaN bucket is one NaN."""
    from cvtsize.report.presenters.simulation import _envelope

    rng = np.random.default_rng(n)
    t = np.arange(n) * 0.05
    holes = np.where(rng.random(n) < 0.01, np.nan, rng.normal(size=n))
    gap = rng.normal(size=n)
    gap[n // 3: n // 3 + 200] = np.nan                            # whole buckets undefined
    for y in (rng.normal(size=n), np.round(rng.normal(size=n)), np.zeros(n), holes, gap):
        got, ref = _envelope(t, y, 1500), _buckets_loop(t, y, 1500)
        assert np.array_equal(got[0], ref[0])
        assert np.array_equal(got[1], ref[1], equal_nan=True)
        assert np.nanmax(got[1]) == np.nanmax(y) and np.nanmin(got[1]) == np.nanmin(y)
        assert np.isnan(got[1]).any() == np.isnan(y).any()        # the peaks and the gaps
    short = t[:3000]                                              # already ≤ 2 per bucket
    assert _envelope(short, short)[0] is short


def _synthetic(monkeypatch, fail=None):
    """Two stages of small figures (one large, five small); ``fail``: a stem whose drawing
    raises."""
    from cvtsize.report import plots

    def draw(stem, k):
        def f(fig):
            if stem == fail:
                raise ValueError(f"cannot draw {stem}")
            ax = fig.add_subplot()
            ax.plot(np.arange(10), np.arange(10) ** k, label=stem)
            ax.set_title(stem)
            ax.legend()
        return f

    figs = {"a": [plots.Plot("big", "a-big", draw("a-big", 1), size=(4.0, 3.0))],
            "b": [plots.Plot(f"small {k}", f"b-{k}", draw(f"b-{k}", k), size=(2.0, 1.5))
                  for k in range(5)]}
    monkeypatch.setattr(plots, "stage_plots", lambda stage: figs[stage.name])
    return SimpleNamespace(stages=[SimpleNamespace(name=n, result=object()) for n in figs])


def test_figures_drawn_by_workers_are_the_bytes_drawn_here(monkeypatch, tmp_path):
    from cvtsize.report.plots import write_plots

    run = _synthetic(monkeypatch)
    here = write_plots(run, tmp_path / "here", prefix="r-", jobs=1)
    forked = write_plots(run, tmp_path / "forked", prefix="r-", jobs=2)
    assert here == forked == {"a": [("big", "r-a-big.png")],
                              "b": [(f"small {k}", f"r-b-{k}.png") for k in range(5)]}
    names = sorted(p.name for p in (tmp_path / "here").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "forked").iterdir())
    assert len(names) == 6 and not any(n.endswith(".tmp") for n in names)
    for n in names:
        assert (tmp_path / "here" / n).read_bytes() == (tmp_path / "forked" / n).read_bytes()


def test_a_workers_error_is_raised_and_leaves_no_half_written_figure(monkeypatch, tmp_path):
    """The large figure is this process's share, the small ones the worker's: the error of a
    small one comes back here."""
    from cvtsize.report.plots import write_plots

    run = _synthetic(monkeypatch, fail="b-3")
    with pytest.raises(ValueError, match="cannot draw b-3"):
        write_plots(run, tmp_path, jobs=2)
    assert not list(tmp_path.glob(".*.tmp")) and not (tmp_path / "b-3.png").exists()


@pytest.mark.parametrize("env, args, jobs", [("1", [], 1), ("3", [], 3), (None, [], None),
                                             ("3", ["-j", "2"], 2), (None, ["--jobs", "1"], 1)])
def test_report_draws_its_figures_on_cvtsize_jobs_processes(runner, tmp_path, monkeypatch,
                                                            env, args, jobs):
    """`cvtsize report -o` hands write_plots the processes ``-j`` names, else
    ``CVTSIZE_JOBS`` (as `check -j`; the test suite sets 1: its workers already fill the
    cores), else lets it choose (one per core)."""
    from conftest import SPEC
    from cvtsize.cli import app
    from cvtsize.report import plots

    seen = []

    def spy(run, folder, prefix="", jobs=None, files=None):
        seen.append(jobs)
        return {}

    monkeypatch.setattr(plots, "write_plots", spy)
    if env is None:
        monkeypatch.delenv("CVTSIZE_JOBS", raising=False)
    else:
        monkeypatch.setenv("CVTSIZE_JOBS", env)
    r = runner.invoke(app, ["report", str(SPEC), "-o", str(tmp_path / "r.md"), *args])
    assert r.exit_code == 0, r.output
    assert seen == [jobs]


@pytest.mark.parametrize("cmd", ["check", "report"])
@pytest.mark.parametrize("bad", ["0", "x", "-2", "1.5", "٣"])
def test_a_bad_cvtsize_jobs_is_a_usage_error_that_names_it(runner, tmp_path, monkeypatch,
                                                            cmd, bad):
    """Not a whole number ≥ 1 (an Arabic-Indic digit is not one either): exit 2 before any
    work, the variable and its value named, nothing written — for `check` and `report` alike."""
    from conftest import SPEC
    from cvtsize.cli import app

    monkeypatch.setenv("CVTSIZE_JOBS", bad)
    out = tmp_path / "r.md"
    args = [cmd, str(SPEC)] + (["-o", str(out)] if cmd == "report" else [])
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith(f"cvtsize {cmd}: CVTSIZE_JOBS: {bad!r} is not a number of "
                               "processes"), r.stderr
    assert "Traceback" not in r.stderr and r.stdout == "" and not list(tmp_path.iterdir())
