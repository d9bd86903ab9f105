"""Result columns as CSV text: one writer for the CLI and the dashboard's downloads."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["to_csv"]


def to_csv(columns: Mapping[str, ArrayLike]) -> str:
    """Comma-separated text: a header row of the column names, then one row per sample.

    Floats are written with ``repr`` -- the shortest text that reads back to
    the same double, so nothing is rounded away; integer columns as integers,
    text columns (e.g. a sweep direction) as they are.
    """
    names = list(columns)
    arrays = [np.asarray(columns[name]) for name in names]
    if len({a.shape for a in arrays}) > 1:
        raise ValueError("all columns must have the same length")
    cells = [_cells(a) for a in arrays]
    lines = [",".join(names)]
    lines.extend(",".join(row) for row in zip(*cells, strict=True))
    return "\n".join(lines) + "\n"


def _cells(a: np.ndarray) -> list[str]:
    if np.issubdtype(a.dtype, np.integer) or a.dtype == bool:
        return [str(int(v)) for v in a]
    if a.dtype.kind in "UO":
        return [str(v) for v in a]
    return [repr(float(v)) for v in a]
