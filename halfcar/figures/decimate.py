"""Decimation of dense traces for the browser: min/max per bucket, so that peaks survive.

Exports keep the full resolution; only what is drawn goes through here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_POINTS", "MAX_POINTS_3D", "decimate_indices"]

#: Most points of one displayed trace.
MAX_POINTS = 1000
#: Most points of one 3-D helix (WebGL lines are the costliest to draw).
MAX_POINTS_3D = 700


def decimate_indices(y: NDArray[np.float64], max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples of ``y`` keeping each bucket's min and max.

    The first and last samples are always kept.  ``y`` may be 1-D or 2-D (n, k):
    then the extremes of every column are kept (the result may exceed
    ``max_points`` by up to a factor k).
    """
    y = np.asarray(y, dtype=float)
    n = y.shape[0]
    if n <= max_points:
        return np.arange(n)
    cols = y.reshape(n, -1)
    buckets = max(1, (max_points - 2) // (2 * cols.shape[1]))
    size = math.ceil(n / buckets)
    buckets = math.ceil(n / size)
    pad = buckets * size - n
    base = np.arange(buckets) * size
    keep = [np.array([0, n - 1])]
    for j in range(cols.shape[1]):
        col = np.concatenate([cols[:, j], np.full(pad, cols[-1, j])]).reshape(buckets, size)
        keep.append(base + np.argmin(col, axis=1))
        keep.append(base + np.argmax(col, axis=1))
    idx = np.unique(np.concatenate(keep))
    return idx[idx < n]
