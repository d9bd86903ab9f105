"""The lift-off map: where the wheels leave the road, against frequency and against speed.

Two boundaries, both against the road frequency and the vehicle speed:

* the **steady grazing onset** ``y0*(omega)`` per wheel (:class:`~halfcar.analysis.OnsetResult`):
  above it the steady motion lifts a wheel (shaded red);
* the **first lift-off from rest** ``y0_rest(omega)`` (:class:`~halfcar.analysis.RestOnset`):
  above it a run from rest lifts a wheel within the paper's window.  The
  transient from rest overshoots the steady state, so ``y0_rest <= y0*``; the
  band between them (shaded orange) lifts a wheel only while the motion settles.

A pinned baseline's boundaries are drawn as ghosts (light grey, the same
dashes) after every other trace, so that the current-point markers keep
their indices (:data:`LIFTOFF_MARKER_TRACES`), with its (ω, y0) as a grey cross.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..analysis import OnsetResult, RestOnset
from .grid import axis_key, axis_title, grid
from .theme import AIR, COLORS, LIFT, NORMAL, Theme, figure, legend_below, log_ticks
from .traces import ghost, line

__all__ = ["LIFTOFF_MARKER_TRACES", "liftoff_map_figure"]

#: Indices of the current-point markers in the lift-off map's traces (for partial updates).
LIFTOFF_MARKER_TRACES = (6, 13)
#: The first lift-off from rest.
REST_COLOR = "#222222"


def liftoff_map_figure(
    onset: OnsetResult,
    rest: RestOnset,
    y0: float,
    omega_now: float,
    speeds: NDArray[np.float64],
    speed_now: float,
    wavelength: float,
    theme: Theme = NORMAL,
    y_range: tuple[float, float] = (1e-3, 1.0),
    baseline: tuple[OnsetResult, RestOnset] | None = None,
    baseline_point: tuple[float, float, float] | None = None,
) -> go.Figure:
    """Lift-off map: ``y0*(omega)`` per wheel and ``y0_rest(omega)``, against omega and speed.

    Parameters
    ----------
    onset : OnsetResult
        the steady grazing onset per wheel.
    rest : RestOnset
        the first lift-off from rest, on the same frequencies.
    y0, omega_now : float
        the current road amplitude [m] and frequency [rad/s], marked.
    speeds : ndarray, shape (n,)
        eq. 13 speed [km/h] of each ``onset.omega`` on ``wavelength``.
    speed_now : float
        speed of ``omega_now`` on ``wavelength`` [km/h].
    wavelength : float
        road wavelength [m].
    y_range : (float, float)
        displayed amplitude range [m] (log axis); curves are clipped to it.
    baseline : (OnsetResult, RestOnset), optional
        the pinned baseline's two boundaries, on the same frequencies: ghosts.
    baseline_point : (float, float, float), optional
        the baseline's (omega [rad/s], speed on ``wavelength`` [km/h], y0 [m]): a grey cross.
    """
    if rest.omega.shape != onset.omega.shape or not np.allclose(rest.omega, onset.omega, rtol=1e-12):
        raise ValueError("`rest` and `onset` must be on the same frequencies")
    g = grid(2, 1, vspace=0.16) if theme.narrow else grid(1, 2, hspace=0.1)
    cells = ((1, 1), (2, 1)) if theme.narrow else ((1, 1), (1, 2))
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    top = y_range[1]
    floor = np.minimum(onset.y0_onset, top)
    rest_floor = np.minimum(np.minimum(rest.y0_rest, onset.y0_onset), top)
    subtitles = (
        "onset amplitude vs road frequency",
        f"onset amplitude vs speed on a {wavelength:g} m wavelength",
    )
    for col, x, x_now, xlabel in (
        (1, onset.omega, omega_now, "road frequency ω [rad/s]"),
        (2, speeds, speed_now, "vehicle speed v [km/h]"),
    ):
        first = col == 1
        xref, yref = g.xy[cells[col - 1]]
        data.append(line(x, rest_floor, xref, yref, line={"width": 0}, showlegend=False, hoverinfo="skip"))
        data.append(
            line(
                x,
                floor,
                xref,
                yref,
                line={"width": 0},
                fill="tonexty",
                fillcolor=AIR,
                name="lifts a wheel from rest only (the transient)",
                legendgroup="transient",
                showlegend=first,
                hoverinfo="skip",
            )
        )
        data.append(
            line(
                x,
                np.full_like(floor, top),
                xref,
                yref,
                line={"width": 0},
                fill="tonexty",
                fillcolor=LIFT,
                name="lifts a wheel in the steady state",
                legendgroup="region",
                showlegend=first,
                hoverinfo="skip",
            )
        )
        for wheel in (0, 1):
            side = "left" if wheel == 0 else "right"
            data.append(
                line(
                    x,
                    np.minimum(onset.boundary(wheel + 1), top),
                    xref,
                    yref,
                    legendgroup=f"w{wheel}",
                    showlegend=first,
                    name=f"y0* steady onset, {'left' if wheel == 0 else 'right'} wheel first",
                    line={
                        "color": COLORS[wheel],
                        "width": theme.line,
                        "dash": "solid",
                    },
                    hovertemplate=f"y0* = %{{y:.4g}} m: the steady orbit grazes the road, the {side} wheel "
                    "first<extra></extra>",
                )
            )
        data.append(
            line(
                x,
                np.minimum(rest.y0_rest, top),
                xref,
                yref,
                legendgroup="rest",
                showlegend=first,
                name="y0_rest first lift-off from rest",
                line={"color": REST_COLOR, "width": theme.line, "dash": "dot"},
                hovertemplate="y0_rest = %{y:.4g} m: a run from rest lifts a wheel within the paper's "
                "window<extra></extra>",
            )
        )
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "x": [float(x_now)],
                "y": [float(y0)],
                "xaxis": xref,
                "yaxis": yref,
                "name": "current (ω, y0)",
                "legendgroup": "now",
                "showlegend": first,
                "marker": {"color": "black", "size": theme.marker + 5, "symbol": "x"},
                "hovertemplate": f"{xlabel.split(' [')[0]} = %{{x:.3g}}<br>y0 = %{{y:.3g}} m<extra></extra>",
            }
        )
        lay[axis_key(xref)]["title"] = axis_title(xlabel)
        lay[axis_key(yref)].update(
            title=axis_title("road amplitude y0 [m]"),
            type="log",
            range=[math.log10(y_range[0]), math.log10(y_range[1])],
            **log_ticks(*y_range),
        )
        x_dom, y_dom = g.domains[cells[col - 1]]
        annotations.append(
            {
                "text": f"<b>{subtitles[col - 1]}</b>",
                "x": x_dom[0],
                "y": y_dom[1],
                "xref": "paper",
                "yref": "paper",
                "xanchor": "left",
                "yanchor": "bottom",
                "showarrow": False,
            }
        )
    if baseline is not None:
        b_onset, b_rest = baseline
        if not np.allclose(b_onset.omega, onset.omega, rtol=1e-12):
            raise ValueError("the baseline's boundaries must be on the same frequencies")
        for col, x in ((1, onset.omega), (2, speeds)):
            xref, yref = g.xy[cells[col - 1]]
            for wheel in (0, 1):
                side = "left" if wheel == 0 else "right"
                data.append(ghost(line(x, np.minimum(b_onset.boundary(wheel + 1), top), xref, yref,
                                       line={"dash": "solid"},
                                       hovertemplate=f"y0* = %{{y:.4g}} m ({side} wheel)<extra></extra>"),
                                  theme, first=col == 1 and wheel == 0))
            data.append(ghost(line(x, np.minimum(b_rest.y0_rest, top), xref, yref, line={"dash": "dot"},
                                   hovertemplate="y0_rest = %{y:.4g} m<extra></extra>"), theme))
            if baseline_point is not None:
                bx = baseline_point[col - 1]
                data.append(ghost({"type": "scatter", "mode": "markers", "x": [float(bx)],
                                   "y": [float(baseline_point[2])], "xaxis": xref, "yaxis": yref,
                                   "marker": {"size": theme.marker + 5, "symbol": "x"},
                                   "hovertemplate": "(%{x:.3g}, y0 = %{y:.3g} m)<extra></extra>"}, theme))
    lay.update(
        annotations=annotations,
        hovermode="closest",
    )
    legend, bottom = legend_below(data, theme)
    lay["legend"] = legend
    title = "Lift-off map — where a wheel leaves the road"
    sub = ("above y0* (blue: the left wheel lifts first, red: the right) in the steady state; "
           "above y0_rest (dotted) already in the run from rest; black cross: the current (ω, y0)")
    if baseline is not None:
        sub += "; grey: the pinned baseline's boundaries and its (ω, y0)"
    return figure(data, lay, title, theme, 900 if theme.narrow else 560, top=2 * theme.font, subtitle=sub,
                  uirevision="liftoff", bottom=bottom)
