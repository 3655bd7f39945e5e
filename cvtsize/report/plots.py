"""Figures for the markdown report (matplotlib, imported only here, only when plotting).

Functions
---------
stage_plots(stage)            → [Plot]  the figures of one StageOutput (its result's presenter)
write_plots(run, folder)      → {stage name: [(title, file name)]}  PNGs written into ``folder``,
                                with the data files the results ship (``presenters.files(result)``)

A ``Plot`` is a title, a file stem and a ``draw(fig)`` callable that fills a
matplotlib Figure from the result object only.  PNGs are written without a
timestamp or software tag, so the same spec gives the same files.  They are encoded here
(``save_png``): RGB when every pixel is opaque, zlib level ``PNG_COMPRESSION`` — the same
pixels as matplotlib's own PNG (RGBA, level 6) in half the encoding time and ~2 % fewer bytes.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable




DPI = 150      # the report's figures: ≥ 1200 px wide at 8 in and more
PNG_COMPRESSION = 3   # zlib level: 6 (PIL's default) takes twice the time for 7 % fewer bytes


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


def save_png(fig, path) -> None:
    """The figure as PNG at ``DPI``: matplotlib renders it (``savefig``, raw RGBA), PIL
    encodes it without a timestamp or software tag (pHYs = DPI)."""
    import io

    from PIL import Image

    raw = io.BytesIO()
    fig.savefig(raw, format="rgba", dpi=DPI)
    w, h = fig.canvas.get_width_height()
    img = Image.frombuffer("RGBA", (w, h), raw.getbuffer(), "raw", "RGBA", 0, 1)
    if img.getextrema()[3] == (255, 255):       # opaque: the alpha channel says nothing
        img = img.convert("RGB")
    img.save(path, format="png", compress_level=PNG_COMPRESSION, dpi=(DPI, DPI))


def write_plots(run, folder, prefix: str = "") -> dict[str, list[tuple[str, str]]]:
    """Draw every stage's plots into ``folder`` as PNG; return titles and file names."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from pathlib import Path

    from . import presenters

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out: dict[str, list[tuple[str, str]]] = {}
    with plt.rc_context({"figure.dpi": DPI, "savefig.dpi": DPI, "font.size": 9,
                         "axes.grid": True, "grid.alpha": 0.3}):
        for stage in run.stages:
            for p in stage_plots(stage):
                fig = plt.figure(figsize=p.size, layout="constrained")
                try:
                    p.draw(fig)
                    name = f"{prefix}{p.stem}.png"
                    tmp = folder / f".{name}.tmp"      # no half-written figure on a crash
                    save_png(fig, tmp)
                    os.replace(tmp, folder / name)
                finally:
                    plt.close(fig)
                out.setdefault(stage.name, []).append((p.title, name))
    for stage in run.stages:   # the data files a result ships (e.g. a time series CSV)
        for name, text in presenters.files(stage.result):
            tmp = folder / f".{prefix}{name}.tmp"
            tmp.write_text(text, encoding="utf-8", newline="\n")
            os.replace(tmp, folder / f"{prefix}{name}")
            out.setdefault(stage.name, [])
    return out
