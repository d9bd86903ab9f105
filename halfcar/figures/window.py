"""The paper's window measurement: Figs. 7 and 9-12 as the paper draws them.

* :func:`frequency_response_figure` -- Figs. 9-12 in four panels: the peak over
  the second half of a run from rest, with the linear response;
* :func:`frequency_response_panel_figure` -- Figs. 10-12, one coordinate;
* :func:`linear_response_figure` -- Fig. 7, the linear response.

Used by :mod:`halfcar.reproduce`; the dashboard shows the steady state
(:mod:`.steady`) with this measurement as an overlay.  Ratios are to the left
road amplitude ``y01``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..analysis import LinearResponse, SweepResult
from ..params import VehicleParams
from .frequency import CELLS, COORDS, frame
from .grid import axis_key, axis_title, grid
from .theme import COLORS, LIFT, NORMAL, Theme, figure, message_figure
from .traces import band_note, hline, line, vline, zone_shape

__all__ = ["frequency_response_figure", "frequency_response_panel_figure", "linear_response_figure"]


def frequency_response_figure(
    sw: SweepResult,
    vehicle: VehicleParams,
    omega_now: float | None = None,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] = (7.0, 10.0),
) -> go.Figure:
    """Figs. 9-12: ``x/y0, phi/y0, x1/y0, x2/y0`` vs omega, linear (solid) and with separation (dashed).

    The paper's measurement: the peak over the second half of a run from rest.
    Marks the separation point S, the static compressions ``x_Ti/y0`` on the
    wheel plots (Fig. 10), the rollover band ``rollover_deg`` as ``phi/y0`` on
    the roll plot (Fig. 12) and the current frequency ``omega_now``.
    Ratios are to the left road amplitude ``y01``.
    """
    y0 = sw.y01
    if y0 <= 0:
        return message_figure("The road amplitude y0 is 0: no ratio to show.", "Frequency response", theme)
    g = grid(2, 2, hspace=0.1, vspace=0.15, shared_x=True)
    lay = g.layout
    data: list[dict] = []
    lin = sw.linear / y0
    sep = sw.separation / y0
    S = sw.separation_omega
    tops = []
    for i, cell in enumerate(CELLS):
        xref, yref = g.xy[cell]
        first = i == 0
        data.append(
            line(
                sw.omega,
                lin[:, i],
                xref,
                yref,
                name="linear (wheels on the road)",
                legendgroup="lin",
                showlegend=first,
                line={"color": COLORS[0], "width": theme.line},
            )
        )
        data.append(
            line(
                sw.omega,
                sep[:, i],
                xref,
                yref,
                name="with separation",
                legendgroup="sep",
                showlegend=first,
                line={"color": COLORS[1], "width": theme.line, "dash": "dash"},
            )
        )
        tops.append(float(np.nanmax(np.concatenate([lin[:, i], sep[:, i]]))))
    marks = [(S, "S", "dot", "left")] if S is not None else []
    frame(g, vehicle, y0, omega_now, theme, rollover_deg, tops, marks)
    lay.update(
        hovermode="x unified",
        legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.06, "yanchor": "bottom",
                "yref": "paper"},
    )
    s_text = f"S at ω = {S:.1f} rad/s" if S is not None else "no wheel leaves the road on 1\u2013100 rad/s"
    y02 = "" if sw.y02 == y0 else f", y02 = {sw.y02:g} m"
    title = f"Frequency response — y0 = {y0:g} m{y02}; {s_text}; green line: current ω"
    return figure(data, lay, title, theme, 660, top=2 * theme.font + 16)


def linear_response_figure(lin: LinearResponse, theme: Theme = NORMAL) -> go.Figure:
    """Fig. 7: the linear (in-contact) frequency response ``x/y0, φ/y0, x1/y0, x2/y0``.

    Parameters
    ----------
    lin : LinearResponse
        ratios are to its left road amplitude ``y01`` [m] (per metre of road: ``y01 = 1``).

    Bounce and wheels on the left axis [-], roll on the right axis [rad/m].
    """
    g = grid(1, 1, secondary=[(1, 1)])
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    y2 = g.xy[(1, 1, 2)]
    ratio = lin.amplitude / lin.y01
    data = []
    styles = ({"color": "black"}, {"color": COLORS[4], "dash": "dash"},
              {"color": COLORS[0]}, {"color": COLORS[1], "dash": "dot"})
    for i, (name, label, unit) in enumerate(COORDS):
        axis_note = "right axis" if i == 1 else "left axis"
        data.append(line(lin.omega, ratio[:, i], xref, y2 if i == 1 else yref,
                          name=f"{name}: {label} [{unit}] ({axis_note})",
                          line={"width": theme.line, **styles[i]}))
    lay[axis_key(xref)].update(title=axis_title("road frequency ω [rad/s]"))
    lay[axis_key(yref)].update(title=axis_title("x/y0, x1/y0, x2/y0 [-]"), rangemode="tozero")
    lay[axis_key(y2)].update(title=axis_title("roll φ/y0 [rad/m]"), rangemode="tozero", showgrid=False)
    lay.update(legend={"orientation": "h", "x": 0.0, "y": 1.02, "yanchor": "bottom"}, hovermode="x unified")
    title = "Fig. 7 — linear frequency response, wheels on the road"
    return figure(data, lay, title, theme, 480, top=3 * theme.font + 14, right=80)


def frequency_response_panel_figure(
    sw: SweepResult,
    vehicle: VehicleParams,
    coordinate: int,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] | None = None,
    danger_zones: NDArray[np.float64] | Sequence[Sequence[float]] = (),
    title: str | None = None,
) -> go.Figure:
    """Figs. 10-12: one coordinate of a sweep, linear (solid) and with separation (dashed).

    Parameters
    ----------
    sw : SweepResult
    vehicle : VehicleParams
        for the static compressions ``x_Ti`` [m] drawn on the wheel plots (Fig. 10).
    coordinate : int
        0 body ``x``, 1 roll ``φ``, 2 left wheel ``x1``, 3 right wheel ``x2``.
    rollover_deg : (float, float), optional
        a rollover band [deg], drawn as ``φ/y0`` on the roll plot (Fig. 12).
    danger_zones : array_like, shape (z, 2)
        ``[start, end]`` frequency bands [rad/s] to shade (e.g. ``ParameterStudy.danger_zones``).
    """
    if coordinate not in range(4):
        raise ValueError(f"`coordinate` must be 0, 1, 2 or 3, got {coordinate!r}")
    y0 = sw.y01
    if y0 <= 0:
        return message_figure("The road amplitude y0 is 0: no ratio to show.", "Frequency response", theme)
    name, label, unit = COORDS[coordinate]
    g = grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    lin = sw.linear[:, coordinate] / y0
    sep = sw.separation[:, coordinate] / y0
    data = [
        line(sw.omega, lin, xref, yref, name="linear (wheels on the road)",
              line={"color": COLORS[0], "width": theme.line}),
        line(sw.omega, sep, xref, yref, name="with separation",
              line={"color": COLORS[1], "width": theme.line, "dash": "dash"}),
    ]
    top = float(np.nanmax(np.concatenate([lin, sep])))
    shapes: list[dict] = []
    annotations: list[dict] = []
    notes: list[str] = []
    S = sw.separation_omega
    if S is not None:
        shapes.append(vline(S, xref, yref, color="#444", width=1.2, dash="dot"))
        annotations.append({"text": f"<b>S</b> = {S:.1f} rad/s", "x": S, "xref": xref, "y": 1.0,
                            "yref": f"{yref} domain", "showarrow": False, "xanchor": "left",
                            "yanchor": "top", "xshift": 3})
    if coordinate >= 2:
        x_T = vehicle.static_compressions[coordinate - 2] / y0
        shapes.append(hline(x_T, xref, yref, color="#555", width=1.2, dash="dashdot"))
        annotations.append({"text": f"static compression x_T{coordinate - 1}/y0 = {x_T:.3g}", "x": 1.0,
                            "xref": f"{xref} domain", "y": x_T, "yref": yref, "showarrow": False,
                            "xanchor": "right", "yanchor": "bottom"})
        top = max(top, x_T)
    if coordinate == 1 and rollover_deg is not None:
        lo_b, hi_b = (math.radians(d) / y0 for d in rollover_deg)
        note = band_note(lo_b, hi_b, top, "rad/m")
        if note is None:
            shapes.append({"type": "rect", "name": "rollover band", "xref": f"{xref} domain", "x0": 0,
                           "x1": 1, "yref": yref, "y0": lo_b, "y1": hi_b, "fillcolor": LIFT,
                           "line": {"width": 0}, "layer": "below"})
            annotations.append({"text": f"rollover {rollover_deg[0]:g}°–{rollover_deg[1]:g}°", "x": 0.02,
                                "xref": f"{xref} domain", "y": hi_b, "yref": yref, "showarrow": False,
                                "xanchor": "left", "yanchor": "top"})
            top = max(top, hi_b)
        else:
            notes.append(f"{rollover_deg[0]:g}°–{rollover_deg[1]:g}° {note}")
    zones = np.asarray(danger_zones, dtype=float).reshape(-1, 2)
    for k, (lo, hi) in enumerate(zones):
        shapes.append(zone_shape(lo, hi, xref, yref, COLORS[3], f"danger zone DZ{k + 1}"))
        annotations.append({"text": f"DZ{k + 1}", "x": 0.5 * (lo + hi), "xref": xref, "y": 0.92,
                            "yref": f"{yref} domain", "showarrow": False})
    lay[axis_key(xref)].update(title=axis_title("road frequency ω [rad/s]"))
    lay[axis_key(yref)].update(title=axis_title(f"{label} [{unit}]"),
                               range=[0, 1.08 * top if top > 0 else 1.0])
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.02, "yanchor": "bottom"})
    head = title or f"{name} — y0 = {y0:g} m"
    if notes:
        head += "<br><sup>" + "; ".join(notes) + "</sup>"
    return figure(data, lay, head, theme, 440, top=2 * theme.font + 10)
