"""CSV export of result columns (full resolution, the CLI's column names)."""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray


def columns_to_csv(columns: Mapping[str, NDArray]) -> str:
    """Comma-separated text with a header row of the column names, 10 significant digits."""
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    buf = io.StringIO()
    np.savetxt(buf, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return buf.getvalue()
