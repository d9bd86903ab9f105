"""The frame the frequency-response figures share: four panels, their marks, axes and ranges.

:func:`frame` lays out everything of the four panels ``x/y0, phi/y0, x1/y0, x2/y0``
but the data -- panel heads, the current-omega lines, vertical marks (S, the
steady onset), the static compressions on the wheel panels, the rollover band
on the roll panel, axis titles with units and ranges.  The figures that fill
it: :mod:`.steady` (the dashboard's steady-state response) and :mod:`.window`
(the paper's window measurement, Figs. 9-12).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..params import VehicleParams
from .grid import Grid, axis_key, axis_title
from .theme import COLORS, LIFT, Theme
from .traces import hline, vline

__all__ = ["CELLS", "CELLS_NARROW", "COORDS", "DEG", "FREQ_OMEGA_SHAPES", "frame", "largest"]

#: Indices of the current-omega lines in the frequency-response shapes (for partial updates).
FREQ_OMEGA_SHAPES = (0, 1, 2, 3)
#: Coordinates of the sweeps: (name, ratio label, unit of the ratio to y0).
COORDS = (
    ("body bounce x", "x/y0", "-"),
    ("roll φ", "φ/y0", "rad/m"),
    ("left wheel x1", "x1/y0", "-"),
    ("right wheel x2", "x2/y0", "-"),
)
_TITLES = (
    "body bounce x/y0 (Figs. 9, 11)",
    "roll φ/y0 (Figs. 12\u201313)",
    "left wheel x1/y0 (Fig. 10)",
    "right wheel x2/y0",
)
_UNITS = ("x/y0 [-]", "φ/y0 [rad/m]", "x1/y0 [-]", "x2/y0 [-]")
#: The same in the dashboard's steady-state view, roll in degrees.
_UNITS_DEG = ("x/y0 [-]", "φ/y0 [°/m]", "x1/y0 [-]", "x2/y0 [-]")
#: The panels' cells in a 2 x 2 grid, and in one column on a phone.
CELLS = ((1, 1), (1, 2), (2, 1), (2, 2))
CELLS_NARROW = ((1, 1), (2, 1), (3, 1), (4, 1))
DEG = 180.0 / math.pi


def frame(
    g: Grid,
    vehicle: VehicleParams,
    y0: float,
    omega_now: float | None,
    theme: Theme,
    rollover_deg: tuple[float, float],
    tops: Sequence[float],
    marks: Sequence[tuple[float, str, str, str]],
    roll_deg: bool = False,
    cells: Sequence[tuple[int, int]] = CELLS,
) -> None:
    """Everything of the four panels but the data, into ``g.layout``.

    The current-omega lines come first in the shapes (:data:`FREQ_OMEGA_SHAPES`),
    then per panel the vertical ``marks`` ``(omega [rad/s], label, dash, side of
    the label)``, the static compressions ``x_Ti/y0`` (wheel panels), the
    rollover band as ``phi/y0`` (roll panel); panel heads, axis titles with
    units, and ranges from ``tops`` (the largest plotted value per panel).
    With ``roll_deg`` the roll panel is in degrees per metre of road.
    """
    lay = g.layout
    omega_lines: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    bottom_row = max(c[0] for c in cells)
    for i, cell in enumerate(cells):
        xref, yref = g.xy[cell]
        top = float(tops[i])
        x_dom, y_dom = g.domains[cell]
        head = {
            "text": f"<b>{_TITLES[i]}</b>",
            "x": x_dom[0],
            "y": y_dom[1],
            "xref": "paper",
            "yref": "paper",
            "xanchor": "left",
            "yanchor": "bottom",
            "showarrow": False,
        }
        annotations.append(head)
        for w, label, dash, side in marks:
            shapes.append(vline(w, xref, yref, color="#444", width=1.2, dash=dash))
            annotations.append(
                {
                    "text": f"<b>{label}</b>",
                    "x": w,
                    "xref": xref,
                    "y": 1.0,
                    "yref": f"{yref} domain",
                    "showarrow": False,
                    "xanchor": "right" if side == "left" else "left",
                    "yanchor": "top",
                    "xshift": -2 if side == "left" else 2,
                }
            )
        now = vline(
            omega_now if omega_now is not None else 0.0,
            xref,
            yref,
            color=COLORS[2],
            width=max(1.0, theme.line * 0.9),
        )
        now["visible"] = omega_now is not None
        omega_lines.append(now)
        if i >= 2:
            x_T = vehicle.static_compressions[i - 2] / y0
            shapes.append(hline(x_T, xref, yref, color="#555", width=1.2, dash="dashdot"))
            annotations.append(
                {
                    "text": f"x_T{i - 1}/y0",
                    "x": 1.0,
                    "xref": f"{xref} domain",
                    "y": x_T,
                    "yref": yref,
                    "showarrow": False,
                    "xanchor": "right",
                    "yanchor": "bottom",
                }
            )
            top = max(top, x_T)
        if i == 1:
            lo_b, hi_b = ((d if roll_deg else math.radians(d)) / y0 for d in rollover_deg)
            band = f"rollover band {rollover_deg[0]:g}°\u2013{rollover_deg[1]:g}°"
            if lo_b <= 1.5 * top:
                shapes.append(
                    {
                        "type": "rect",
                        "xref": f"{xref} domain",
                        "x0": 0,
                        "x1": 1,
                        "yref": yref,
                        "y0": lo_b,
                        "y1": hi_b,
                        "fillcolor": LIFT,
                        "line": {"width": 0},
                        "layer": "below",
                    }
                )
                annotations.append(
                    {
                        "text": band,
                        "x": 0.02,
                        "xref": f"{xref} domain",
                        "y": hi_b,
                        "yref": yref,
                        "showarrow": False,
                        "xanchor": "left",
                        "yanchor": "top",
                    }
                )
                top = max(top, hi_b)
            else:
                head["text"] = (
                    f"<b>{_TITLES[i]}</b>; {rollover_deg[0]:g}°\u2013{rollover_deg[1]:g}° band "
                    f"≥ {lo_b:.3g} {'°/m' if roll_deg else 'rad/m'}, off scale"
                )
        units = _UNITS_DEG if roll_deg else _UNITS
        lay[axis_key(yref)].update(title=axis_title(units[i]), range=[0, 1.08 * top if top > 0 else 1.0])
        if cell[0] == bottom_row:
            lay[axis_key(xref)]["title"] = axis_title("road frequency ω [rad/s]")
    lay.update(shapes=omega_lines + shapes, annotations=annotations)


def largest(*arrays) -> float:
    """The largest finite value of the arrays (0 if none)."""
    values = [np.asarray(a, dtype=float).ravel() for a in arrays]
    values = [v[np.isfinite(v)] for v in values if v.size]
    values = [v for v in values if v.size]
    return float(max(v.max() for v in values)) if values else 0.0
