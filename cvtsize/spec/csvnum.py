"""Numbers from comma-separated text in one pass of numpy's C reader, for the readers of
measured data (spec/frf.py's valve FRFs, ident/data.py's time series), which fall back to
reading row by row, for the first bad row's line, when this gives nothing.

Functions
---------
loadtxt(source, skip=0)  → 2-D float array, or None when numpy's reader refuses the text
"""
from __future__ import annotations

import numpy as np


def loadtxt(source, skip: int = 0):
    """``source`` (a file object or a list of lines) after ``skip`` lines as a 2-D float
    array, strictly: no empty fields, no '_' in a number, one column count, no comments;
    None if numpy's reader refuses it."""
    try:
        with np.errstate(all="ignore"):
            return np.loadtxt(source, delimiter=",", comments=None, ndmin=2, dtype=float,
                              skiprows=skip)
    except (ValueError, UnicodeDecodeError):
        return None
