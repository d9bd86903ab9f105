"""Result columns as CSV text: one writer for the CLI and the dashboard's downloads."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping

import numpy as np
from numpy.typing import ArrayLike

from . import __version__
from .params import FIELD_LIMITS, Road, VehicleParams
from .roads import RoadProfile

__all__ = ["parameter_header", "to_csv"]


def to_csv(columns: Mapping[str, ArrayLike], header: Iterable[str] = ()) -> str:
    """Comma-separated text: a header row of the column names, then one row per sample.

    Floats are written with ``repr`` -- the shortest text that reads back to
    the same double, so nothing is rounded away; integer columns as integers,
    text columns (e.g. a sweep direction) as they are.  ``header`` lines
    (e.g. :func:`parameter_header`) come first, each behind ``# `` --
    ``numpy.loadtxt``, ``pandas.read_csv(comment="#")`` and spreadsheets that
    skip comments read the table as before.
    """
    names = list(columns)
    arrays = [np.asarray(columns[name]) for name in names]
    if len({a.shape for a in arrays}) > 1:
        raise ValueError("all columns must have the same length")
    cells = [_cells(a) for a in arrays]
    lines = [f"# {line}" if line else "#" for line in header]
    lines.append(",".join(names))
    lines.extend(",".join(row) for row in zip(*cells, strict=True))
    return "\n".join(lines) + "\n"


def _cells(a: np.ndarray) -> list[str]:
    if np.issubdtype(a.dtype, np.integer) or a.dtype == bool:
        return [str(int(v)) for v in a]
    if a.dtype.kind in "UO":
        return [str(v) for v in a]
    return [repr(float(v)) for v in a]


def parameter_header(vehicle: VehicleParams | None, road: Road | RoadProfile | str | None = None,
                     **extra: str) -> list[str]:
    """Lines that say what a table was computed for: package version, every vehicle
    parameter with its unit, the road, and any ``extra`` ``name: text`` pairs.

    ``vehicle`` None: a table of no car (a road profile, eq. 13's speeds).
    ``road``: a harmonic :class:`~halfcar.params.Road`, a
    :class:`~halfcar.roads.RoadProfile` (its description and sample count),
    or a free text such as ``"harmonic, y0 = 0.1 m, omega 1-100 rad/s"``.
    """
    lines = [f"halfcar {__version__}"]
    for field in dataclasses.fields(vehicle) if vehicle is not None else ():
        unit = FIELD_LIMITS[field.name][4]
        lines.append(f"{field.name} = {getattr(vehicle, field.name)!r} [{unit}]")
    if vehicle is not None:
        lines.append(f"b1/b = {vehicle.p!r} [-]")
    if isinstance(road, Road):
        lines.append(f"road: harmonic, y01 = {road.y01!r} m, y02 = {road.y02!r} m, "
                     f"omega = {road.omega!r} rad/s, phase (right behind left) = {road.phase!r} rad")
    elif isinstance(road, RoadProfile):
        lines.append(f"road: {road.description}, {road.distance.size} samples over {road.length:.6g} m")
    elif road:
        lines.append(f"road: {road}")
    lines.extend(f"{name.replace('_', ' ')}: {text}" for name, text in extra.items())
    return lines
