"""Thinning dense traces for the browser without changing their shape.

A trace on screen keeps at least :data:`MIN_PER_PERIOD` points per forcing
period (48: a sine drawn from 48 chords differs from the curve by 0.2 % of
its amplitude), and at least :data:`MAX_POINTS` in all; beyond that it is
thinned by MinMaxLTTB (``tsdownsample``: the extremes of each bucket, then
largest-triangle-three-buckets), which keeps peaks and the visual shape.
Phase portraits are drawn at full resolution; helices are thinned by a
plain stride that keeps the same floor.  Exports keep every sample; they
never go through here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from tsdownsample import MinMaxLTTBDownsampler

__all__ = ["MAX_POINTS", "MAX_POINTS_3D", "MIN_PER_PERIOD", "decimate_indices", "shape_indices",
           "stride_indices"]

#: Points of one displayed trace below which nothing is thinned.
MAX_POINTS = 1000
#: The same for a 3-D helix (WebGL lines are the costliest to draw).
MAX_POINTS_3D = 700
#: Least points per forcing period of a thinned trace.
MIN_PER_PERIOD = 48

_LTTB = MinMaxLTTBDownsampler()


def _target(n: int, duration: float, period: float | None, max_points: int) -> int:
    floor = math.ceil(MIN_PER_PERIOD * duration / period) + 1 if period and period > 0 else 0
    return min(n, max(max_points, floor))


def shape_indices(t: NDArray[np.float64], y: NDArray[np.float64], period: float | None = None,
                  max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of the samples of ``y(t)`` to draw: all of them, or a shape-true MinMaxLTTB selection.

    Parameters
    ----------
    t : ndarray, shape (n,)
        increasing sample times [s].
    y : ndarray, shape (n,)
    period : float, optional
        the forcing period [s]: at least :data:`MIN_PER_PERIOD` points per period are kept.
    max_points : int
        at least this many points are kept.

    Returns
    -------
    ndarray of int, increasing, with the first and last sample: every sample when more than
    half of them are to be kept (then the trace can be sent with a uniform time axis,
    ``x0``/``dx``, half the payload of explicit times).
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    n = t.size
    n_out = _target(n, float(t[-1] - t[0]) if n else 0.0, period, max_points)
    if n <= max(n_out, 4) or 2 * n_out >= n:  # all samples on a uniform axis cost less than half of them
        return np.arange(n)
    n_out += n_out % 2  # MinMaxLTTB wants an even count
    idx = np.asarray(_LTTB.downsample(t, y, n_out=min(n_out, n - n % 2)), dtype=np.intp)
    return np.unique(np.concatenate([[0, n - 1], idx]))


def stride_indices(n: int, duration: float, period: float | None = None,
                   max_points: int = MAX_POINTS_3D) -> NDArray[np.intp]:
    """Every k-th of ``n`` samples (and the last), k as large as keeps the floor per period."""
    k = max(1, n // max(_target(n, duration, period, max_points), 1))
    idx = np.arange(0, n, k)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def decimate_indices(y: NDArray[np.float64], max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples of ``y`` keeping each bucket's min and max.

    For traces without a time axis or period (kept for the paper figures).  The
    first and last samples are always kept.  ``y`` may be 1-D or 2-D (n, k):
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
