"""Sample grids: the sorted union of sets of sample points.

``union(*points)`` is ``np.union1d`` (``np.unique`` of the concatenation: sorted, each value
once, NaNs as one) without ``np.unique``, whose test for masked arrays imports numpy.ma on
its first call — ~25 ms of a cold ``cvtsize check`` (issue 22), for grids that are plain
float arrays.  No arithmetic: the same values, in the same order.
"""
from __future__ import annotations

import numpy as np


def union(*points) -> np.ndarray:
    """The sorted distinct values of the real arrays (or lists) ``points``, flattened, as
    ``np.union1d`` returns them (NaNs collapsed into one, last)."""
    x = np.sort(np.concatenate([np.ravel(p) for p in points]))
    keep = np.empty(x.shape, dtype=bool)
    keep[:1] = True
    keep[1:] = x[1:] != x[:-1]
    if x.size and np.isnan(x[-1]):   # NaNs sort last and differ from each other: keep one
        nan = np.isnan(x)
        keep[nan] = False
        keep[int(np.argmax(nan))] = True
    return x[keep]
