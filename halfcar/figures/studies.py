"""The design-study figures (Figs. 13-15 and the amplitude study) of :mod:`halfcar.studies`.

Like the other builders they draw result objects; the danger zones and the
peaks come from the :class:`~halfcar.studies.ParameterStudy`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..solver import TimeResponse
from ..studies import ROLL_INDEX, ParameterStudy
from .decimate import MAX_POINTS, decimate_indices
from .frequency import COORDS
from .grid import axis_key, axis_title, grid
from .theme import COLORS, LIFT, NORMAL, Theme, figure, log_ticks, message_figure
from .traces import band_note, hline, line, shade_trace, vline, zone_shape

__all__ = ["STUDY_PARAMETERS", "amplitude_study_figure", "peak_roll_figure", "roll_study_figure",
           "roll_time_series_figure"]

#: Axis label and unit of each study parameter (``ParameterStudy.parameter``).
STUDY_PARAMETERS = {
    "p": ("mass-centre ratio p = b1/b", "-"),
    "kR": ("anti-roll stiffness kR", "N m/rad"),
    "y0": ("road amplitude y0", "m"),
}


def _value_label(parameter: str, value: float) -> str:
    """``p = 0.4``, ``kR = 1000 N m/rad``, ``y0 = 0.1 m``."""
    unit = STUDY_PARAMETERS.get(parameter, ("", "-"))[1]
    return f"{parameter} = {value:.6g}" + ("" if unit == "-" else f" {unit}")


def roll_study_figure(
    study: ParameterStudy,
    danger_zones: Sequence[NDArray[np.float64]] | None = None,
    threshold: float | None = None,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] | None = (7.0, 10.0),
    title: str | None = None,
) -> go.Figure:
    """Fig. 13 and the design studies: roll amplitude ``φ`` vs ω for each parameter value, in degrees.

    Parameters
    ----------
    study : ParameterStudy
        one sweep per value; linear solid (thin), with separation dashed, one colour per value.
    danger_zones : sequence of ndarray, shape (z_i, 2), optional
        per value, ``[start, end]`` bands [rad/s] where roll exceeds ``threshold``
        (``study.danger_zones(threshold)``); shaded in the value's colour.
    threshold : float, optional
        the roll threshold of the danger zones [rad], drawn as a horizontal line.
    rollover_deg : (float, float), optional
        rollover band [deg] (drawn in rad), noted in the title when off scale.
    """
    g = grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    omega = study.omega
    sep = np.degrees(study.curves(ROLL_INDEX, True))
    lin = np.degrees(study.curves(ROLL_INDEX, False))
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    notes: list[str] = []
    for i, value in enumerate(study.values):
        color = COLORS[i % len(COLORS)]
        label = _value_label(study.parameter, float(value))
        data.append(line(omega, sep[i], xref, yref, name=f"{label}, with separation", legendgroup=f"v{i}",
                          line={"color": color, "width": theme.line, "dash": "dash"},
                          hovertemplate="ω = %{x:.2f} rad/s<br>φ = %{y:.3g}°<extra>%{fullData.name}</extra>"))
        data.append(line(omega, lin[i], xref, yref, name=f"{label}, linear", legendgroup=f"v{i}",
                          line={"color": color, "width": theme.line * 0.7},
                          hovertemplate="ω = %{x:.2f} rad/s<br>φ = %{y:.3g}°<extra>%{fullData.name}</extra>"))
        if danger_zones is not None:
            for k, (lo, hi) in enumerate(np.asarray(danger_zones[i], dtype=float).reshape(-1, 2)):
                shapes.append(zone_shape(lo, hi, xref, yref, color, f"danger zone {label} DZ{k + 1}"))
    top = float(np.nanmax(np.concatenate([sep.ravel(), lin.ravel()])))
    if threshold is not None:
        thr = math.degrees(threshold)
        shown = thr <= 1.5 * top
        if shown:
            shapes.append(hline(thr, xref, yref, color=COLORS[1], width=1.2, dash="dashdot"))
            annotations.append({"text": f"threshold {thr:.3g}° = {threshold:.3g} rad",
                                "x": 1.0, "xref": f"{xref} domain", "y": thr, "yref": yref,
                                "showarrow": False, "xanchor": "right", "yanchor": "bottom"})
            top = max(top, thr)
        else:
            notes.append(f"threshold {math.degrees(threshold):.3g}° off scale")
    if rollover_deg is not None:
        lo_b, hi_b = rollover_deg
        note = band_note(lo_b, hi_b, top, "°")
        if note is None:
            shapes.append({"type": "rect", "name": "rollover band", "xref": f"{xref} domain", "x0": 0,
                           "x1": 1, "yref": yref, "y0": lo_b, "y1": hi_b, "fillcolor": LIFT,
                           "line": {"width": 0}, "layer": "below"})
            top = max(top, hi_b)
        else:
            notes.append(f"{rollover_deg[0]:g}°–{rollover_deg[1]:g}° {note}")
    if danger_zones is not None and not any(len(np.asarray(z).reshape(-1, 2)) for z in danger_zones):
        notes.append("no danger zone")
    lay[axis_key(xref)].update(title=axis_title("road frequency ω [rad/s]"))
    lay[axis_key(yref)].update(title=axis_title("roll amplitude φ [°]"),
                               range=[0, 1.08 * top if top > 0 else 1.0])
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "h", "x": 0.0, "xanchor": "left", "y": -0.16, "yanchor": "top"})
    param = STUDY_PARAMETERS.get(study.parameter, (study.parameter, ""))[0]
    head = title or f"Roll vs ω for several values of the {param}"
    sub = "linear (wheels on the road): solid; with separation: dashed"
    if notes:
        sub += "; " + "; ".join(notes)
    rows = (2 * len(study.values) + 1) // 2
    return figure(data, lay, head, theme, 480 + 22 * rows, top=8, right=30, subtitle=sub,
                  uirevision="study", bottom=int(60 + 1.6 * theme.font * (rows + 1)))


def peak_roll_figure(study: ParameterStudy, theme: Theme = NORMAL, title: str | None = None) -> go.Figure:
    """Fig. 15: the peak roll over the frequency grid against the parameter, with and without separation.

    Parameters
    ----------
    study : ParameterStudy
        ``study.peaks(ROLL_INDEX, separation)`` [rad] per value of ``study.parameter``.
    """
    g = grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    label, unit = STUDY_PARAMETERS.get(study.parameter, (study.parameter, "-"))
    x = np.asarray(study.values, dtype=float)
    sep = study.peaks(ROLL_INDEX, True)
    lin = study.peaks(ROLL_INDEX, False)
    hover = (f"{study.parameter} = %{{x:.4g}}<br>peak φ = %{{y:.3g}}° = %{{customdata:.4g}} rad"
             "<extra>%{fullData.name}</extra>")
    data = [
        {"type": "scatter", "mode": "lines+markers", "x": x, "y": np.degrees(sep), "customdata": sep,
         "xaxis": xref, "yaxis": yref,
         "name": "with separation", "line": {"color": COLORS[1], "width": theme.line, "dash": "dash"},
         "marker": {"size": theme.marker}, "hovertemplate": hover},
        {"type": "scatter", "mode": "lines+markers", "x": x, "y": np.degrees(lin), "customdata": lin,
         "xaxis": xref, "yaxis": yref,
         "name": "without separation (wheels on the road)",
         "line": {"color": COLORS[0], "width": theme.line},
         "marker": {"size": theme.marker, "symbol": "square"},
         "hovertemplate": hover},
    ]
    lay[axis_key(xref)].update(title=axis_title(f"{label} [{unit}]"))
    if study.parameter == "kR" and x.size > 1 and x.min() > 0 and x.max() / x.min() > 20:
        lay[axis_key(xref)].update(type="log", **log_ticks(float(x.min()), float(x.max())))
    lay[axis_key(yref)].update(title=axis_title("peak roll φ over 1–100 rad/s [°]"), rangemode="tozero")
    lay.update(hovermode="closest",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.02, "yanchor": "bottom"})
    head = title or f"Peak roll against the {label}"
    diff = study.relative_difference(ROLL_INDEX)
    sub = (f"the linear and the separation peaks differ by at most {100 * float(np.max(np.abs(diff))):.3g} % "
           "of the peak with separation (curves on top of each other where they agree)")
    return figure(data, lay, head, theme, 420, top=2 * theme.font, subtitle=sub, uirevision="study-summary")


def roll_time_series_figure(
    responses: Sequence[TimeResponse], theme: Theme = NORMAL, max_points: int = MAX_POINTS
) -> go.Figure:
    """Fig. 14: roll ``φ(t)`` [rad] in one plane per response (e.g. per mass-centre ratio p).

    Each plane is labelled with its ``p = b1/b``; the intervals in which a wheel
    is in the air are shaded (from the located events).
    """
    n = len(responses)
    if n == 0:
        return message_figure("No time responses to show.", "Roll time series", theme)
    g = grid(n, 1, vspace=0.06 if n > 2 else 0.1, shared_x=True)
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    # One scale for all planes, so that the roll's growth away from p = 0.5 shows as in the paper.
    span = max(float(np.abs(resp.q[:, 1]).max()) for resp in responses) or 1e-3
    for r, resp in enumerate(responses):
        xref, yref = g.xy[(r + 1, 1)]
        phi = resp.q[:, 1]
        intervals = sorted(resp.airborne_intervals(1) + resp.airborne_intervals(2))
        if intervals:
            shade = shade_trace(intervals, -1.1 * span, 1.1 * span, "a wheel in the air",
                                 xref, yref, "legend")
            shade.update(legendgroup="air", showlegend=r == 0)
            data.append(shade)
        idx = decimate_indices(phi, max_points)
        data.append(line(resp.t[idx], phi[idx], xref, yref, name=f"p = {resp.vehicle.p:.3g}",
                          showlegend=False, line={"color": COLORS[r % len(COLORS)], "width": theme.line}))
        lay[axis_key(yref)].update(title=axis_title("φ [rad]"), range=[-1.1 * span, 1.1 * span])
        x_dom, y_dom = g.domains[(r + 1, 1)]
        annotations.append({"text": f"<b>plane {r + 1}: p = b1/b = {resp.vehicle.p:.3g}</b>", "x": x_dom[0],
                            "y": y_dom[1], "xref": "paper", "yref": "paper", "xanchor": "left",
                            "yanchor": "bottom", "showarrow": False})
        if r == n - 1:
            lay[axis_key(xref)]["title"] = axis_title("time t [s]")
    lay.update(annotations=annotations, hovermode="x",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.04, "yanchor": "bottom"})
    road = responses[0].road
    title = (f"Fig. 14 — roll angle for several mass-centre ratios, "
             f"y0 = {road.y01:g} m, ω = {road.omega:g} rad/s")
    return figure(data, lay, title, theme, 170 * n + 120, top=2 * theme.font)


def amplitude_study_figure(
    study: ParameterStudy, theme: Theme = NORMAL, title: str | None = None
) -> go.Figure:
    """Separation response for several road amplitudes: body ``x/y0`` [-] and roll ``φ/y0`` [°/m] vs ω.

    One colour per ``y0`` (with separation, dashed) and its separation point S
    (dotted line); the linear ratio (solid black) is that of the first amplitude.
    """
    g = grid(1, 2, hspace=0.1)
    lay = g.layout
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    for col, coordinate in ((1, 0), (2, 1)):
        xref, yref = g.xy[(1, col)]
        name, label, unit = COORDS[coordinate]
        k = 180.0 / math.pi if coordinate == 1 else 1.0
        unit = "°/m" if coordinate == 1 else unit
        first = study.sweeps[0]
        data.append(line(first.omega, k * first.linear[:, coordinate] / first.y01, xref, yref,
                          name="linear (wheels on the road)", legendgroup="lin", showlegend=col == 1,
                          line={"color": "black", "width": theme.line * 0.8}))
        for i, sw in enumerate(study.sweeps):
            color = COLORS[(i + 1) % len(COLORS)]
            data.append(line(sw.omega, k * sw.separation[:, coordinate] / sw.y01, xref, yref,
                              name=f"y0 = {sw.y01:g} m, with separation", legendgroup=f"v{i}",
                              showlegend=col == 1,
                              line={"color": color, "width": theme.line, "dash": "dash"}))
            if sw.separation_omega is not None:
                shapes.append(vline(sw.separation_omega, xref, yref, color=color, width=1.2, dash="dot"))
        lay[axis_key(xref)]["title"] = axis_title("road frequency ω [rad/s]")
        lay[axis_key(yref)].update(title=axis_title(f"{label} [{unit}]"), rangemode="tozero")
        x_dom, y_dom = g.domains[(1, col)]
        annotations.append({"text": f"<b>{name}</b>", "x": x_dom[0], "y": y_dom[1], "xref": "paper",
                            "yref": "paper", "xanchor": "left", "yanchor": "bottom", "showarrow": False})
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "h", "x": 0.0, "y": -0.18, "yanchor": "top"})
    s_text = ", ".join(f"{s:.1f}" if s is not None else "none" for s in study.separation_points())
    head = title or "Road amplitude study"
    sub = (f"linear: solid; with separation: dashed; dotted lines: separation points S = {s_text} rad/s")
    return figure(data, lay, head, theme, 500, top=2 * theme.font, subtitle=sub, uirevision="study-summary",
                  bottom=int(60 + 1.6 * theme.font * (len(study.sweeps) // 2 + 2)))
