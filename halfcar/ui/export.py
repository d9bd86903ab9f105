"""CSV export of result columns (full resolution, the CLI's column names and format).

Every download starts with a header block (:func:`halfcar.tables.parameter_header`, each line
behind ``#``): the package version, every vehicle parameter with its unit, the road, and what
else the table was computed for (duration, start, frequency grid).  The columns under it are
the CLI's, unchanged; ``numpy.loadtxt``/``genfromtxt`` (``comments="#"``) and
``pandas.read_csv(comment="#")`` skip the header.
"""

from __future__ import annotations

from typing import Any

from dash import dcc
from numpy.typing import ArrayLike

from ..params import Road, VehicleParams
from ..tables import parameter_header
from ..tables import to_csv as columns_to_csv

__all__ = ["columns_to_csv", "csv_download"]


def csv_download(columns: dict[str, ArrayLike], filename: str, vehicle: VehicleParams, road: Road | str,
                 **extra: str) -> dict[str, Any]:
    """A ``dcc.Download`` answer: ``columns`` as CSV under the parameter header of ``vehicle`` and ``road``.

    ``extra`` are further ``name: text`` header lines (e.g. ``duration="5.0 s"``).
    """
    return dcc.send_string(columns_to_csv(columns, header=parameter_header(vehicle, road, **extra)), filename)
