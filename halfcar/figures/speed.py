"""Resonance speeds (Fig. 8, eqs. 13-14): the body response and the speed lines on twin axes."""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..analysis import LinearResponse, Resonances, SpeedBands
from .grid import axis_key, axis_title, grid
from .theme import COLORS, LIFT, NORMAL, Theme, figure
from .traces import hline, line, vline

__all__ = ["resonance_speed_figure"]


def resonance_speed_figure(
    lin: LinearResponse,
    res: Resonances,
    speed_lines: NDArray[np.float64],
    bands: SpeedBands,
    theme: Theme = NORMAL,
    speed_max: float = 300.0,
) -> go.Figure:
    """Fig. 8: body response ``|x/y0|`` and the eq. 13 speed lines on twin axes.

    Parameters
    ----------
    lin : LinearResponse
        per metre of equal road (``y01 = y02 = 1``), so ``|X_x| / y01`` is ``x/y0``.
    res : Resonances
        body peaks and their speeds on each wavelength, labelled on the lines.
    speed_lines : ndarray, shape (n, w)
        eq. 13 speed [km/h] at each ``lin.omega`` on each ``res.wavelengths``.
    bands : SpeedBands
        frequency bands above the threshold, shaded.
    speed_max : float
        top of the speed axis [km/h]; the figure names the resonance speeds above it (the
        legend gives every line's speeds at both resonances, the table too).
    """
    g = grid(1, 1, secondary=[(1, 1)], right=1.0)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    y2 = g.xy[(1, 1, 2)]
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    for lo, hi in bands.omega:
        shapes.append(
            {
                "type": "rect",
                "xref": xref,
                "x0": float(lo),
                "x1": float(hi),
                "yref": f"{yref} domain",
                "y0": 0,
                "y1": 1,
                "fillcolor": LIFT,
                "line": {"width": 0},
                "layer": "below",
            }
        )
    data.append(
        line(
            lin.omega,
            lin.amplitude[:, 0] / lin.y01,
            xref,
            yref,
            name="body x/y0 (left axis)",
            line={"color": "black", "width": theme.line * 1.4},
        )
    )
    shapes.append(hline(bands.threshold, xref, yref, color=COLORS[1], width=1.2, dash="dash"))
    annotations.append(
        {
            "text": f"threshold x/y0 = {bands.threshold:g}",
            "x": 1.0,
            "xref": f"{xref} domain",
            "y": bands.threshold,
            "yref": yref,
            "showarrow": False,
            "xanchor": "right",
            "yanchor": "bottom",
            "font": {"size": theme.font, "color": COLORS[1]},
        }
    )
    # Each speed line is labelled once: in the legend with its speed at both resonances (also the
    # ones above the axis), and with its wavelength where it leaves the plot; markers at the resonances.
    x_end = float(lin.omega[-1])
    for j, T in enumerate(res.wavelengths):
        color = COLORS[(j + 1) % len(COLORS)]
        speeds = " | ".join(f"{v:.0f}" for v in res.speeds[:, j])  # km/h, in the legend title
        data.append(
            line(
                lin.omega,
                speed_lines[:, j],
                xref,
                y2,
                name=f"T = {T:g} m: {speeds}",
                legendgroup=f"T{j}",
                line={"color": color, "width": theme.line * 0.8},
            )
        )
        v_end = float(speed_lines[-1, j])
        top = v_end > speed_max
        annotations.append(
            {
                "text": f"{T:g} m",
                "x": x_end * speed_max / v_end if top else x_end,
                "y": speed_max if top else v_end,
                "xref": xref,
                "yref": y2,
                "showarrow": False,
                "xanchor": "left" if top else "right",
                "yanchor": "top" if top else "bottom",
                "xshift": 3 if top else -2,
                "bgcolor": "rgba(255,255,255,0.8)",
                "font": {"size": theme.font - 1, "color": color},
            }
        )
    for k, wp in enumerate(res.body_peaks):
        on = [j for j, v in enumerate(res.speeds[k]) if v <= speed_max]
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "x": [float(wp)] * len(on),
                "y": [float(res.speeds[k, j]) for j in on],
                "xaxis": xref,
                "yaxis": y2,
                "showlegend": False,
                "marker": {"color": [COLORS[(j + 1) % len(COLORS)] for j in on], "size": theme.marker},
                "name": f"resonance ω0{k + 1}",
                "text": [f"T = {res.wavelengths[j]:g} m" for j in on],
                "hovertemplate": "%{text}<br>ω = %{x:.2f} rad/s<br>v = %{y:.1f} km/h",
            }
        )
    above = [
        f"T = {res.wavelengths[j]:g} m at ω0{k + 1}: {v:.0f}"
        for k in range(len(res.body_peaks))
        for j, v in enumerate(res.speeds[k])
        if v > speed_max
    ]
    for k, (wp, ratio) in enumerate(zip(res.body_peaks, res.body_peak_ratio, strict=True)):
        shapes.append(vline(float(wp), xref, yref, color="#666", width=1, dash="dot"))
        right = float(wp) > 0.6 * x_end
        annotations.append(
            {
                "text": f"ω0{k + 1} = {wp:.2f} rad/s, x/y0 = {ratio:.2f}",
                "x": float(wp),
                "xref": xref,
                "y": 1.0,
                "yref": "paper",
                "showarrow": False,
                "xanchor": "right" if right else "left",
                "yanchor": "bottom",
                "xshift": -4 if right else 4,
            }
        )
    lay[axis_key(xref)].update(title=axis_title("road frequency ω [rad/s]"), range=[0, float(lin.omega[-1])])
    lay[axis_key(yref)].update(title=axis_title("body response x/y0 [-]"), rangemode="tozero")
    lay[axis_key(y2)].update(
        title=axis_title("vehicle speed v [km/h] (eq. 13)"),
        range=[0, speed_max],
        showgrid=False,
        tickmode="linear",
        tick0=0,
        dtick=50,
        automargin=True,
    )
    scale_h, bottom = int(560 * theme.scale), int(160 * theme.scale)
    lay.update(
        shapes=shapes,
        annotations=annotations,
        hovermode="closest",
        legend={
            "orientation": "h",
            "x": 0.0,
            "xanchor": "left",
            # below the x-axis title: its height in paper units of the plot area
            "y": -(3.6 * theme.font + 12) / (scale_h - (125 if above else 100) - 2 * theme.font - bottom),
            "yanchor": "top",
            "title": {"text": "speed lines (right axis): wavelength T, v [km/h] at ω01 | ω02", "side": "top"},
        },
    )
    sub = "markers: the speed meeting each resonance; shaded: x/y0 above the threshold"
    if above:
        sub += f"<br>speed axis ends at {speed_max:g} km/h; above it: " + ", ".join(above) + " km/h"
    fig = figure(data, lay, "Resonance speeds (Fig. 8)", theme, 560, top=125 if above else 100, right=20)
    fig.layout.title.subtitle.text = sub
    fig.layout.margin.b = bottom
    return fig
