"""Plotly figures of the half-car results (the only module that imports plotly).

Every builder takes result objects from :mod:`halfcar.solver` /
:mod:`halfcar.analysis` and returns a ``go.Figure``; none computes physics.
What they do compute is presentation: ratios to the road amplitude for
display, unit conversions (deg -> rad), and decimation of dense traces for
the browser (min/max per bucket, so peaks survive).  Exports keep the full
resolution; they never go through these figures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from .analysis import LinearResponse, OnsetResult, Resonances, SpeedBands, SweepResult
from .params import VehicleParams
from .solver import TimeResponse

__all__ = [
    "FREQ_OMEGA_SHAPES",
    "LIFTOFF_MARKER_TRACES",
    "NORMAL",
    "PRESENTATION",
    "Theme",
    "decimate_indices",
    "frequency_response_figure",
    "liftoff_map_figure",
    "message_figure",
    "phase_portrait_figure",
    "resonance_speed_figure",
    "time_response_figure",
]


@dataclass(frozen=True)
class Theme:
    """Sizes of text and lines; ``scale`` multiplies the figure heights."""

    font: int = 12
    line: float = 1.6
    marker: int = 7
    scale: float = 1.0


NORMAL = Theme()
#: For projectors: larger text and lines (the UI shows one view at a time).
PRESENTATION = Theme(font=19, line=3.2, marker=12, scale=1.25)

#: Indices of the current-omega lines in the frequency-response shapes (for partial updates).
FREQ_OMEGA_SHAPES = (0, 1, 2, 3)
#: Indices of the current-point markers in the lift-off map's traces (for partial updates).
LIFTOFF_MARKER_TRACES = (4, 9)

#: Most points of one displayed trace.
MAX_POINTS = 1000
#: Most points of one 3-D helix (WebGL lines are the costliest to draw).
MAX_POINTS_3D = 700

_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf")
_ROAD = "#7f7f7f"
_AIR = "rgba(255, 160, 0, 0.18)"
_LIFT = "rgba(214, 39, 40, 0.12)"

# A small template instead of plotly_white: the full template is ~10 kB per figure.
_TEMPLATE = go.layout.Template(
    layout=dict(
        paper_bgcolor="white",
        plot_bgcolor="white",
        colorway=list(_COLORS),
        xaxis=dict(
            gridcolor="#e6e6e6", zerolinecolor="#c8c8c8", linecolor="#888", showline=True, ticks="outside"
        ),
        yaxis=dict(
            gridcolor="#e6e6e6", zerolinecolor="#c8c8c8", linecolor="#888", showline=True, ticks="outside"
        ),
        hovermode="x unified",
    )
)


def _f32(a: NDArray) -> NDArray[np.float32]:
    """Half the payload of float64 at display precision."""
    return np.asarray(a, dtype=np.float32)


def decimate_indices(y: NDArray[np.float64], max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples of ``y`` keeping each bucket's min and max.

    The first and last samples are always kept.  ``y`` may be 1-D or 2-D (n, k):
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


@dataclass
class _Grid:
    """Axes of a subplot grid as plain layout dicts (one validation at the end: fast)."""

    layout: dict
    xy: dict  # (row, col) -> (xref, yref); (row, col, 2) -> secondary yref; scenes -> "scene2"
    domains: dict  # (row, col) -> (x domain, y domain)


def _grid(
    rows: int,
    cols: int,
    *,
    hspace: float = 0.1,
    vspace: float = 0.1,
    row_heights: Sequence[float] | None = None,
    secondary: Sequence[tuple[int, int]] = (),
    scenes: Sequence[tuple[int, int]] = (),
    shared_x: bool = False,
    right: float = 1.0,
) -> _Grid:
    heights = np.asarray(row_heights if row_heights is not None else [1.0] * rows, dtype=float)
    heights = heights / heights.sum() * (1.0 - vspace * (rows - 1))
    width = (right - hspace * (cols - 1)) / cols
    layout: dict = {}
    xy: dict = {}
    domains: dict = {}
    n_axis = 0
    n_scene = 0
    top = 1.0
    bottom_x: dict[int, str] = {}
    for r in range(1, rows + 1):
        y_dom = [max(0.0, top - heights[r - 1]), top]
        top = y_dom[0] - vspace
        for c in range(1, cols + 1):
            x_dom = [(c - 1) * (width + hspace), (c - 1) * (width + hspace) + width]
            domains[(r, c)] = (x_dom, y_dom)
            if (r, c) in scenes:
                n_scene += 1
                name = "scene" if n_scene == 1 else f"scene{n_scene}"
                layout[name] = {"domain": {"x": x_dom, "y": y_dom}}
                xy[(r, c)] = name
                continue
            n_axis += 1
            sfx = "" if n_axis == 1 else str(n_axis)
            layout[f"xaxis{sfx}"] = {"anchor": f"y{sfx}", "domain": x_dom}
            layout[f"yaxis{sfx}"] = {"anchor": f"x{sfx}", "domain": y_dom}
            xy[(r, c)] = (f"x{sfx}", f"y{sfx}")
            bottom_x[c] = f"x{sfx}"
    for r, c in secondary:
        n_axis += 1
        xref, yref = xy[(r, c)]
        layout[f"yaxis{n_axis}"] = {"anchor": xref, "overlaying": yref, "side": "right"}
        xy[(r, c, 2)] = f"y{n_axis}"
    if shared_x:
        for key, ref in xy.items():
            if len(key) == 2 and isinstance(ref, tuple) and ref[0] != bottom_x[key[1]]:
                ax = layout["xaxis" + ref[0][1:]]
                ax["matches"] = bottom_x[c]
                ax["showticklabels"] = False
    return _Grid(layout, xy, domains)


def _ax(name: str) -> str:
    """Layout key of an axis ref: "x2" -> "xaxis2"."""
    return f"{name[0]}axis{name[1:]}"


def _vline(x: float, xref: str, yref: str, **line) -> dict:
    return {
        "type": "line",
        "x0": x,
        "x1": x,
        "xref": xref,
        "y0": 0,
        "y1": 1,
        "yref": f"{yref} domain",
        "line": line,
        "layer": "above",
    }


def _hline(y: float, xref: str, yref: str, **line) -> dict:
    return {
        "type": "line",
        "x0": 0,
        "x1": 1,
        "xref": f"{xref} domain",
        "y0": y,
        "y1": y,
        "yref": yref,
        "line": line,
        "layer": "above",
    }


def _title(text: str) -> dict:
    return {"text": text}


def _figure(
    data: list[dict], layout: dict, title: str, theme: Theme, height: int, top: int = 60, right: int = 30
) -> go.Figure:
    """Validate the whole spec once and return the figure."""
    base = {
        "template": _TEMPLATE,
        "title": {"text": title, "x": 0.01, "xanchor": "left", "font": {"size": theme.font + 3}},
        "font": {"size": theme.font},
        "height": int(height * theme.scale),
        "margin": {"l": 75, "r": right, "t": top + 2 * theme.font, "b": 55},
    }
    for ann in layout.get("annotations", ()):
        ann.setdefault("font", {"size": theme.font})
    for key, ax in layout.items():
        # every axis here is numeric: saying so spares plotly.js guessing the type from the data on each draw
        if key[:5] in ("xaxis", "yaxis") and isinstance(ax, dict):
            ax.setdefault("type", "linear")
    base.update(layout)
    return go.Figure({"data": data, "layout": base})


def message_figure(message: str, title: str = "", theme: Theme = NORMAL, height: int = 300) -> go.Figure:
    """A figure that says why there is nothing to plot (never a blank figure)."""
    layout = {
        "annotations": [
            {
                "text": message,
                "x": 0.5,
                "y": 0.5,
                "xref": "paper",
                "yref": "paper",
                "showarrow": False,
                "font": {"size": theme.font + 2, "color": "#b00020"},
            }
        ],
        "xaxis": {"visible": False},
        "yaxis": {"visible": False},
    }
    return _figure([], layout, title or "Nothing to show", theme, height)


def _shade_trace(
    intervals: Sequence[tuple[float, float]],
    lo: float,
    hi: float,
    name: str,
    xref: str,
    yref: str,
    legend: str,
) -> dict:
    """One filled trace covering every interval (cheaper than one shape per interval)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    for a, b in intervals:
        xs += [a, a, b, b, a, None]
        ys += [lo, hi, hi, lo, lo, None]
    return {
        "type": "scatter",
        "x": xs,
        "y": ys,
        "fill": "toself",
        "fillcolor": _AIR,
        "mode": "lines",
        "line": {"width": 0},
        "name": name,
        "hoverinfo": "skip",
        "legend": legend,
        "xaxis": xref,
        "yaxis": yref,
    }


def _line(x, y, xref: str, yref: str, **kw) -> dict:
    return {
        "type": "scatter",
        "mode": "lines",
        "x": _f32(x),
        "y": _f32(y),
        "xaxis": xref,
        "yaxis": yref,
        **kw,
    }


def time_response_figure(
    resp: TimeResponse, theme: Theme = NORMAL, max_points: int = MAX_POINTS
) -> go.Figure:
    """Fig. 4: three stacked planes -- left wheel, right wheel, body and roll.

    Planes 1 and 2: wheel hop ``x_i`` [m], road ``xr_i`` [m] and indicator
    ``I_i`` [-] (eqs. 11-12); airborne intervals shaded from the located
    events.  Plane 3: body bounce ``x`` [m] (left axis) and roll ``phi`` [rad]
    (right axis).
    """
    g = _grid(3, 1, vspace=0.11, secondary=[(3, 1)], shared_x=True, right=1.0)
    lay = g.layout
    data: list[dict] = []
    t = resp.t
    ind = resp.indicators
    lw = theme.line
    names = (("x1", "xr1", "I1", "left"), ("x2", "xr2", "I2", "right"))
    for w in (0, 1):
        qn, rn, iname, side = names[w]
        legend = f"legend{w + 1}" if w else "legend"
        xref, yref = g.xy[(w + 1, 1)]
        q = resp.q[:, 2 + w]
        xr = resp.xr[:, w]
        i_sig = ind[:, w]
        lo = float(min(q.min(), xr.min(), i_sig.min()))
        hi = float(max(q.max(), xr.max(), i_sig.max()))
        pad = 0.05 * (hi - lo or 1.0)
        intervals = resp.airborne_intervals(w + 1)
        if intervals:
            data.append(
                _shade_trace(intervals, lo - pad, hi + pad, f"{side} wheel airborne", xref, yref, legend)
            )
        idx = decimate_indices(xr, max_points)
        data.append(
            _line(
                t[idx],
                xr[idx],
                xref,
                yref,
                name=f"road {rn} [m]",
                legend=legend,
                line={"color": _ROAD, "width": lw * 0.8, "dash": "dot"},
            )
        )
        idx = decimate_indices(q, max_points)
        data.append(
            _line(
                t[idx],
                q[idx],
                xref,
                yref,
                name=f"wheel {qn} [m]",
                legend=legend,
                line={"color": _COLORS[w], "width": lw},
            )
        )
        edges = np.flatnonzero(np.diff(i_sig)) + 1
        idx = np.unique(np.concatenate([[0, len(t) - 1], edges - 1, edges]))
        data.append(
            _line(
                t[idx],
                i_sig[idx],
                xref,
                yref,
                name=f"indicator {iname} [-]",
                legend=legend,
                line={"color": _COLORS[3], "width": lw * 0.8, "shape": "hv"},
            )
        )
        lay[_ax(yref)]["title"] = _title(f"{side} wheel [m], {iname} [-]")
        lay[_ax(yref)]["range"] = [lo - pad, hi + pad]
    xref, yref = g.xy[(3, 1)]
    y2 = g.xy[(3, 1, 2)]
    for i, axis, name, color in ((0, yref, "body x [m] (left axis)", _COLORS[2]),
                                 (1, y2, "roll φ [rad] (right axis)", _COLORS[4])):
        idx = decimate_indices(resp.q[:, i], max_points)
        data.append(_line(t[idx], resp.q[idx, i], xref, axis, name=name, legend="legend3",
                          line={"color": color, "width": lw}))
    lay[_ax(yref)]["title"] = _title("body x [m]")
    # An overlaying axis syncs its ticks to the left axis by default, which
    # puts unreadable values like -0.000879 on the roll axis.
    lay[_ax(y2)].update(title=_title("roll φ [rad]"), showgrid=False, tickmode="auto", nticks=5,
                        exponentformat="e", automargin=True)
    lay[_ax(xref)]["title"] = _title("time t [s]")
    for key, r in (("legend", 1), ("legend2", 2), ("legend3", 3)):
        lay[key] = {
            "orientation": "h",
            "x": 0.0,
            "xanchor": "left",
            "y": g.domains[(r, 1)][1][1] + 0.005,
            "yanchor": "bottom",
            "bgcolor": "rgba(255,255,255,0)",
            "font": {"size": theme.font},
        }
    lay["hovermode"] = "x"
    road = resp.road
    title = (
        f"Time response — y01 = {road.y01:g} m, y02 = {road.y02:g} m, ω = {road.omega:g} rad/s "
        f"(planes as in Fig. 4; shaded: wheel in the air)"
    )
    return _figure(data, lay, title, theme, 660, top=70, right=75)


_PAIRS = {
    "wheels": ((2, "x1", "m", "left wheel"), (3, "x2", "m", "right wheel")),
    "body": ((0, "x", "m", "body bounce"), (1, "φ", "rad", "roll")),
}


def phase_portrait_figure(
    resp: TimeResponse,
    pair: str = "wheels",
    theme: Theme = NORMAL,
    max_points: int = MAX_POINTS,
    max_points_3d: int = MAX_POINTS_3D,
) -> go.Figure:
    """Figs. 5-6: (a, b) 2-D phase portraits over the steady window, (c, d) 3-D helices from the start.

    The steady window is the second half of the simulation, as for the sweep.

    Parameters
    ----------
    resp : TimeResponse
    pair : {"wheels", "body"}
        ``x1, x2`` (Fig. 5) or ``x, phi`` (Fig. 6).
    """
    if pair not in _PAIRS:
        raise ValueError(f"`pair` must be one of {sorted(_PAIRS)}, got {pair!r}")
    coords = _PAIRS[pair]
    g = _grid(2, 2, hspace=0.12, vspace=0.12, row_heights=[0.42, 0.58], scenes=[(2, 1), (2, 2)])
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    t = resp.t
    t_half = 0.5 * float(t[-1])
    steady = t >= t_half
    stride = max(1, math.ceil(len(t) / max_points_3d))
    for j, (i, name, unit, label) in enumerate(coords):
        q, v = resp.q[:, i], resp.q_dot[:, i]
        qs, vs = q[steady], v[steady]
        idx = decimate_indices(np.column_stack([qs, vs]), max_points)
        xref, yref = g.xy[(1, j + 1)]
        data.append(
            _line(
                qs[idx],
                vs[idx],
                xref,
                yref,
                showlegend=False,
                name=name,
                line={"color": _COLORS[j], "width": theme.line},
                hovertemplate=f"{name} = %{{x:.4g}} {unit}<br>d{name}/dt = %{{y:.4g}} {unit}/s"
                "<extra></extra>",
            )
        )
        lay[_ax(xref)]["title"] = _title(f"{name} [{unit}]")
        lay[_ax(yref)]["title"] = _title(f"d{name}/dt [{unit}/s]")
        scene = g.xy[(2, j + 1)]
        data.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "x": _f32(t[::stride]),
                "y": _f32(q[::stride]),
                "z": _f32(v[::stride]),
                "scene": scene,
                "showlegend": False,
                "name": name,
                "line": {"color": _COLORS[j], "width": max(2.0, theme.line * 1.3)},
                "hovertemplate": f"t = %{{x:.3f}} s<br>{name} = %{{y:.4g}} {unit}<br>"
                f"d{name}/dt = %{{z:.4g}} {unit}/s<extra></extra>",
            }
        )
        lay[scene].update(
            xaxis={"title": {"text": "t [s]"}},
            yaxis={"title": {"text": f"{name} [{unit}]"}},
            zaxis={"title": {"text": f"d{name}/dt [{unit}/s]"}},
            aspectmode="manual",
            aspectratio={"x": 1.6, "y": 1.0, "z": 1.0},
            camera={"eye": {"x": 0.9, "y": -2.9, "z": 1.3}},  # far enough to keep the axes in view
        )
        for row, text in (
            (1, f"({'ab'[j]}) {label}: d{name}/dt vs {name}, t ≥ {t_half:g} s"),
            (2, f"({'cd'[j]}) {label}: helix (t, {name}, d{name}/dt) from rest"),
        ):
            x_dom, y_dom = g.domains[(row, j + 1)]
            annotations.append(
                {
                    "text": text,
                    "x": 0.5 * (x_dom[0] + x_dom[1]),
                    "y": y_dom[1],
                    "xref": "paper",
                    "yref": "paper",
                    "xanchor": "center",
                    "yanchor": "bottom",
                    "showarrow": False,
                    "font": {"size": theme.font + 1},
                }
            )
    lay.update(hovermode="closest", uirevision="phase", annotations=annotations)
    road = resp.road
    title = (
        f"Phase portraits ({'Fig. 5, wheels' if pair == 'wheels' else 'Fig. 6, body and roll'}) — "
        f"y0 = {road.y01:g} m, ω = {road.omega:g} rad/s"
    )
    return _figure(data, lay, title, theme, 780, top=70)


def frequency_response_figure(
    sw: SweepResult,
    vehicle: VehicleParams,
    omega_now: float | None = None,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] = (7.0, 10.0),
) -> go.Figure:
    """Figs. 9-12: ``x/y0, phi/y0, x1/y0, x2/y0`` vs omega, linear (solid) and with separation (dashed).

    Marks the separation point S, the static compressions ``x_Ti/y0`` on the
    wheel plots (Fig. 10), the rollover band ``rollover_deg`` as ``phi/y0`` on
    the roll plot (Fig. 12) and the current frequency ``omega_now``.
    Ratios are to the left road amplitude ``y01``.
    """
    y0 = sw.y01
    if y0 <= 0:
        return message_figure("The road amplitude y0 is 0: no ratio to show.", "Frequency response", theme)
    g = _grid(2, 2, hspace=0.1, vspace=0.15, shared_x=True)
    lay = g.layout
    data: list[dict] = []
    omega_lines: list[dict] = []  # first in the shapes: FREQ_OMEGA_SHAPES
    shapes: list[dict] = []
    annotations: list[dict] = []
    titles = (
        "body bounce x/y0 (Figs. 9, 11)",
        "roll φ/y0 (Figs. 12\u201313)",
        "left wheel x1/y0 (Fig. 10)",
        "right wheel x2/y0",
    )
    units = ("x/y0 [-]", "φ/y0 [rad/m]", "x1/y0 [-]", "x2/y0 [-]")
    cells = ((1, 1), (1, 2), (2, 1), (2, 2))
    lin = sw.linear / y0
    sep = sw.separation / y0
    S = sw.separation_omega
    for i, cell in enumerate(cells):
        xref, yref = g.xy[cell]
        first = i == 0
        data.append(
            _line(
                sw.omega,
                lin[:, i],
                xref,
                yref,
                name="linear (wheels on the road)",
                legendgroup="lin",
                showlegend=first,
                line={"color": _COLORS[0], "width": theme.line},
            )
        )
        data.append(
            _line(
                sw.omega,
                sep[:, i],
                xref,
                yref,
                name="with separation",
                legendgroup="sep",
                showlegend=first,
                line={"color": _COLORS[1], "width": theme.line, "dash": "dash"},
            )
        )
        top = float(np.nanmax(np.concatenate([lin[:, i], sep[:, i]])))
        x_dom, y_dom = g.domains[cell]
        head = {
            "text": f"<b>{titles[i]}</b>",
            "x": x_dom[0],
            "y": y_dom[1],
            "xref": "paper",
            "yref": "paper",
            "xanchor": "left",
            "yanchor": "bottom",
            "showarrow": False,
        }
        annotations.append(head)
        if S is not None:
            shapes.append(_vline(S, xref, yref, color="#444", width=1.2, dash="dot"))
            annotations.append(
                {
                    "text": "<b>S</b>",
                    "x": S,
                    "xref": xref,
                    "y": 1.0,
                    "yref": f"{yref} domain",
                    "showarrow": False,
                    "xanchor": "right",
                    "yanchor": "top",
                    "xshift": -2,
                }
            )
        now = _vline(
            omega_now if omega_now is not None else 0.0,
            xref,
            yref,
            color=_COLORS[2],
            width=max(1.0, theme.line * 0.9),
        )
        now["visible"] = omega_now is not None
        omega_lines.append(now)
        if i >= 2:
            x_T = vehicle.static_compressions[i - 2] / y0
            shapes.append(_hline(x_T, xref, yref, color="#555", width=1.2, dash="dashdot"))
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
            lo_b, hi_b = (math.radians(d) / y0 for d in rollover_deg)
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
                        "fillcolor": _LIFT,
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
                    f"<b>{titles[i]}</b>; {rollover_deg[0]:g}°\u2013{rollover_deg[1]:g}° band "
                    f"≥ {lo_b:.3g}, off scale"
                )
        lay[_ax(yref)].update(title=_title(units[i]), range=[0, 1.08 * top if top > 0 else 1.0])
        if cell[0] == 2:
            lay[_ax(xref)]["title"] = _title("road frequency ω [rad/s]")
    lay.update(
        shapes=omega_lines + shapes,
        annotations=annotations,
        hovermode="x unified",
        legend={
            "orientation": "h",
            "x": 1.0,
            "xanchor": "right",
            "y": 1.0,
            "yanchor": "bottom",
            "yref": "container" if False else "paper",
        },
    )
    lay["legend"]["y"] = 1.06
    s_text = f"S at ω = {S:.1f} rad/s" if S is not None else "no wheel leaves the road on 1\u2013100 rad/s"
    y02 = "" if sw.y02 == y0 else f", y02 = {sw.y02:g} m"
    title = f"Frequency response — y0 = {y0:g} m{y02}; {s_text}; green line: current ω"
    return _figure(data, lay, title, theme, 660, top=95)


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
    g = _grid(1, 1, secondary=[(1, 1)], right=1.0)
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
                "fillcolor": _LIFT,
                "line": {"width": 0},
                "layer": "below",
            }
        )
    data.append(
        _line(
            lin.omega,
            lin.amplitude[:, 0] / lin.y01,
            xref,
            yref,
            name="body x/y0 (left axis)",
            line={"color": "black", "width": theme.line * 1.4},
        )
    )
    shapes.append(_hline(bands.threshold, xref, yref, color=_COLORS[1], width=1.2, dash="dash"))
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
            "font": {"size": theme.font, "color": _COLORS[1]},
        }
    )
    # Each speed line is labelled once: in the legend with its speed at both resonances (also the
    # ones above the axis), and with its wavelength where it leaves the plot; markers at the resonances.
    x_end = float(lin.omega[-1])
    for j, T in enumerate(res.wavelengths):
        color = _COLORS[(j + 1) % len(_COLORS)]
        speeds = " | ".join(f"{v:.0f}" for v in res.speeds[:, j])  # km/h, in the legend title
        data.append(
            _line(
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
                "marker": {"color": [_COLORS[(j + 1) % len(_COLORS)] for j in on], "size": theme.marker},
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
        shapes.append(_vline(float(wp), xref, yref, color="#666", width=1, dash="dot"))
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
    lay[_ax(xref)].update(title=_title("road frequency ω [rad/s]"), range=[0, float(lin.omega[-1])])
    lay[_ax(yref)].update(title=_title("body response x/y0 [-]"), rangemode="tozero")
    lay[_ax(y2)].update(
        title=_title("vehicle speed v [km/h] (eq. 13)"),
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
    fig = _figure(data, lay, "Resonance speeds (Fig. 8)", theme, 560, top=125 if above else 100, right=20)
    fig.layout.title.subtitle.text = sub
    fig.layout.margin.b = bottom
    return fig


def liftoff_map_figure(
    onset: OnsetResult,
    y0: float,
    omega_now: float,
    speeds: NDArray[np.float64],
    speed_now: float,
    wavelength: float,
    theme: Theme = NORMAL,
    y_range: tuple[float, float] = (1e-3, 1.0),
) -> go.Figure:
    """Lift-off map: onset amplitude ``y0*(omega)`` per wheel, and against speed on one wavelength.

    Parameters
    ----------
    onset : OnsetResult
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
    """
    g = _grid(1, 2, hspace=0.1)
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    top = y_range[1]
    floor = np.minimum(onset.y0_onset, top)
    subtitles = (
        "onset amplitude vs road frequency",
        f"onset amplitude vs speed on a {wavelength:g} m wavelength",
    )
    for col, x, x_now, xlabel in (
        (1, onset.omega, omega_now, "road frequency ω [rad/s]"),
        (2, speeds, speed_now, "vehicle speed v [km/h]"),
    ):
        first = col == 1
        xref, yref = g.xy[(1, col)]
        data.append(_line(x, floor, xref, yref, line={"width": 0}, showlegend=False, hoverinfo="skip"))
        data.append(
            _line(
                x,
                np.full_like(floor, top),
                xref,
                yref,
                line={"width": 0},
                fill="tonexty",
                fillcolor=_LIFT,
                name="a wheel leaves the road",
                legendgroup="region",
                showlegend=first,
                hoverinfo="skip",
            )
        )
        for wheel in (0, 1):
            data.append(
                _line(
                    x,
                    np.minimum(onset.per_wheel[:, wheel], top),
                    xref,
                    yref,
                    legendgroup=f"w{wheel}",
                    showlegend=first,
                    name=f"y0* {'left' if wheel == 0 else 'right'} wheel",
                    line={
                        "color": _COLORS[wheel],
                        "width": theme.line,
                        "dash": "solid" if wheel == 0 else "dash",
                    },
                    hovertemplate="y0* = %{y:.4g} m<extra></extra>",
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
        lay[_ax(xref)]["title"] = _title(xlabel)
        lay[_ax(yref)].update(
            title=_title("road amplitude y0 [m]"),
            type="log",
            range=[math.log10(y_range[0]), math.log10(y_range[1])],
        )
        x_dom, y_dom = g.domains[(1, col)]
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
    lay.update(
        annotations=annotations,
        hovermode="closest",
        legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.08, "yanchor": "bottom"},
    )
    title = (
        "Lift-off map — linear steady state: above y0* a wheel leaves the road (from rest a little earlier)"
    )
    return _figure(data, lay, title, theme, 460, top=95)


# --- design studies ---------------------------------------------------------------------------
# Figs. 7, 10-15 of the paper and the design studies of :mod:`halfcar.studies`.  Like the
# builders above they draw result objects; the danger zones and peaks come from the results.

from .studies import ROLL_INDEX, ParameterStudy  # noqa: E402  (section kept apart)

__all__ += [
    "amplitude_study_figure",
    "frequency_response_panel_figure",
    "linear_response_figure",
    "peak_roll_figure",
    "roll_study_figure",
    "roll_time_series_figure",
]

#: Axis label and unit of each study parameter (``ParameterStudy.parameter``).
STUDY_PARAMETERS = {
    "p": ("mass-centre ratio p = b1/b", "-"),
    "kR": ("anti-roll stiffness kR", "N m/rad"),
    "y0": ("road amplitude y0", "m"),
}
#: Coordinates of the sweeps: (name, ratio label, unit of the ratio to y0).
_COORDS = (
    ("body bounce x", "x/y0", "-"),
    ("roll φ", "φ/y0", "rad/m"),
    ("left wheel x1", "x1/y0", "-"),
    ("right wheel x2", "x2/y0", "-"),
)
_ZONE_ALPHA = 0.16


def _value_label(parameter: str, value: float) -> str:
    """``p = 0.4``, ``kR = 1000 N m/rad``, ``y0 = 0.1 m``."""
    unit = STUDY_PARAMETERS.get(parameter, ("", "-"))[1]
    return f"{parameter} = {value:.6g}" + ("" if unit == "-" else f" {unit}")


def _rgba(color: str, alpha: float) -> str:
    r, g, b = (int(color[i : i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r}, {g}, {b}, {alpha})"


def _zone_shape(lo: float, hi: float, xref: str, yref: str, color: str, name: str) -> dict:
    return {
        "type": "rect",
        "name": name,
        "xref": xref,
        "x0": float(lo),
        "x1": float(hi),
        "yref": f"{yref} domain",
        "y0": 0,
        "y1": 1,
        "fillcolor": _rgba(color, _ZONE_ALPHA),
        "line": {"width": 1, "color": color, "dash": "dot"},
        "layer": "below",
    }


def _band_note(lo: float, hi: float, top: float, unit: str) -> str | None:
    """None if a band ``[lo, hi]`` is within 1.5x the plotted top, else a note saying where it is."""
    return None if lo <= 1.5 * top else f"rollover band ≥ {lo:.3g} {unit}, off scale"


def linear_response_figure(lin: LinearResponse, theme: Theme = NORMAL) -> go.Figure:
    """Fig. 7: the linear (in-contact) frequency response ``x/y0, φ/y0, x1/y0, x2/y0``.

    Parameters
    ----------
    lin : LinearResponse
        ratios are to its left road amplitude ``y01`` [m] (per metre of road: ``y01 = 1``).

    Bounce and wheels on the left axis [-], roll on the right axis [rad/m].
    """
    g = _grid(1, 1, secondary=[(1, 1)])
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    y2 = g.xy[(1, 1, 2)]
    ratio = lin.amplitude / lin.y01
    data = []
    styles = ({"color": "black"}, {"color": _COLORS[4], "dash": "dash"},
              {"color": _COLORS[0]}, {"color": _COLORS[1], "dash": "dot"})
    for i, (name, label, unit) in enumerate(_COORDS):
        axis_note = "right axis" if i == 1 else "left axis"
        data.append(_line(lin.omega, ratio[:, i], xref, y2 if i == 1 else yref,
                          name=f"{name}: {label} [{unit}] ({axis_note})",
                          line={"width": theme.line, **styles[i]}))
    lay[_ax(xref)].update(title=_title("road frequency ω [rad/s]"))
    lay[_ax(yref)].update(title=_title("x/y0, x1/y0, x2/y0 [-]"), rangemode="tozero")
    lay[_ax(y2)].update(title=_title("roll φ/y0 [rad/m]"), rangemode="tozero", showgrid=False)
    lay.update(legend={"orientation": "h", "x": 0.0, "y": 1.02, "yanchor": "bottom"}, hovermode="x unified")
    title = "Fig. 7 — linear frequency response, wheels on the road"
    return _figure(data, lay, title, theme, 480, top=90, right=80)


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
    name, label, unit = _COORDS[coordinate]
    g = _grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    lin = sw.linear[:, coordinate] / y0
    sep = sw.separation[:, coordinate] / y0
    data = [
        _line(sw.omega, lin, xref, yref, name="linear (wheels on the road)",
              line={"color": _COLORS[0], "width": theme.line}),
        _line(sw.omega, sep, xref, yref, name="with separation",
              line={"color": _COLORS[1], "width": theme.line, "dash": "dash"}),
    ]
    top = float(np.nanmax(np.concatenate([lin, sep])))
    shapes: list[dict] = []
    annotations: list[dict] = []
    notes: list[str] = []
    S = sw.separation_omega
    if S is not None:
        shapes.append(_vline(S, xref, yref, color="#444", width=1.2, dash="dot"))
        annotations.append({"text": f"<b>S</b> = {S:.1f} rad/s", "x": S, "xref": xref, "y": 1.0,
                            "yref": f"{yref} domain", "showarrow": False, "xanchor": "left",
                            "yanchor": "top", "xshift": 3})
    if coordinate >= 2:
        x_T = vehicle.static_compressions[coordinate - 2] / y0
        shapes.append(_hline(x_T, xref, yref, color="#555", width=1.2, dash="dashdot"))
        annotations.append({"text": f"static compression x_T{coordinate - 1}/y0 = {x_T:.3g}", "x": 1.0,
                            "xref": f"{xref} domain", "y": x_T, "yref": yref, "showarrow": False,
                            "xanchor": "right", "yanchor": "bottom"})
        top = max(top, x_T)
    if coordinate == 1 and rollover_deg is not None:
        lo_b, hi_b = (math.radians(d) / y0 for d in rollover_deg)
        note = _band_note(lo_b, hi_b, top, "rad/m")
        if note is None:
            shapes.append({"type": "rect", "name": "rollover band", "xref": f"{xref} domain", "x0": 0,
                           "x1": 1, "yref": yref, "y0": lo_b, "y1": hi_b, "fillcolor": _LIFT,
                           "line": {"width": 0}, "layer": "below"})
            annotations.append({"text": f"rollover {rollover_deg[0]:g}°–{rollover_deg[1]:g}°", "x": 0.02,
                                "xref": f"{xref} domain", "y": hi_b, "yref": yref, "showarrow": False,
                                "xanchor": "left", "yanchor": "top"})
            top = max(top, hi_b)
        else:
            notes.append(f"{rollover_deg[0]:g}°–{rollover_deg[1]:g}° {note}")
    zones = np.asarray(danger_zones, dtype=float).reshape(-1, 2)
    for k, (lo, hi) in enumerate(zones):
        shapes.append(_zone_shape(lo, hi, xref, yref, _COLORS[3], f"danger zone DZ{k + 1}"))
        annotations.append({"text": f"DZ{k + 1}", "x": 0.5 * (lo + hi), "xref": xref, "y": 0.92,
                            "yref": f"{yref} domain", "showarrow": False})
    lay[_ax(xref)].update(title=_title("road frequency ω [rad/s]"))
    lay[_ax(yref)].update(title=_title(f"{label} [{unit}]"), range=[0, 1.08 * top if top > 0 else 1.0])
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.02, "yanchor": "bottom"})
    head = title or f"{name} — y0 = {y0:g} m"
    if notes:
        head += "<br><sup>" + "; ".join(notes) + "</sup>"
    return _figure(data, lay, head, theme, 440, top=80)


def roll_study_figure(
    study: ParameterStudy,
    danger_zones: Sequence[NDArray[np.float64]] | None = None,
    threshold: float | None = None,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] | None = (7.0, 10.0),
    title: str | None = None,
) -> go.Figure:
    """Fig. 13 and the design studies: roll amplitude ``φ`` [rad] vs ω for each parameter value.

    Parameters
    ----------
    study : ParameterStudy
        one sweep per value; with separation solid, linear dotted, one colour per value.
    danger_zones : sequence of ndarray, shape (z_i, 2), optional
        per value, ``[start, end]`` bands [rad/s] where roll exceeds ``threshold``
        (``study.danger_zones(threshold)``); shaded in the value's colour.
    threshold : float, optional
        the roll threshold of the danger zones [rad], drawn as a horizontal line.
    rollover_deg : (float, float), optional
        rollover band [deg] (drawn in rad), noted in the title when off scale.
    """
    g = _grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    omega = study.omega
    sep = study.curves(ROLL_INDEX, True)
    lin = study.curves(ROLL_INDEX, False)
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    notes: list[str] = []
    for i, value in enumerate(study.values):
        color = _COLORS[i % len(_COLORS)]
        label = _value_label(study.parameter, float(value))
        data.append(_line(omega, sep[i], xref, yref, name=f"{label}, with separation", legendgroup=f"v{i}",
                          line={"color": color, "width": theme.line}))
        data.append(_line(omega, lin[i], xref, yref, name=f"{label}, linear", legendgroup=f"v{i}",
                          line={"color": color, "width": theme.line * 0.7, "dash": "dot"}))
        if danger_zones is not None:
            for k, (lo, hi) in enumerate(np.asarray(danger_zones[i], dtype=float).reshape(-1, 2)):
                shapes.append(_zone_shape(lo, hi, xref, yref, color, f"danger zone {label} DZ{k + 1}"))
    top = float(np.nanmax(np.concatenate([sep.ravel(), lin.ravel()])))
    if threshold is not None:
        shown = threshold <= 1.5 * top
        if shown:
            shapes.append(_hline(threshold, xref, yref, color=_COLORS[1], width=1.2, dash="dash"))
            annotations.append({"text": f"threshold {math.degrees(threshold):.3g}° = {threshold:.3g} rad",
                                "x": 1.0, "xref": f"{xref} domain", "y": threshold, "yref": yref,
                                "showarrow": False, "xanchor": "right", "yanchor": "bottom"})
            top = max(top, threshold)
        else:
            notes.append(f"threshold {math.degrees(threshold):.3g}° off scale")
    if rollover_deg is not None:
        lo_b, hi_b = (math.radians(d) for d in rollover_deg)
        note = _band_note(lo_b, hi_b, top, "rad")
        if note is None:
            shapes.append({"type": "rect", "name": "rollover band", "xref": f"{xref} domain", "x0": 0,
                           "x1": 1, "yref": yref, "y0": lo_b, "y1": hi_b, "fillcolor": _LIFT,
                           "line": {"width": 0}, "layer": "below"})
            top = max(top, hi_b)
        else:
            notes.append(f"{rollover_deg[0]:g}°–{rollover_deg[1]:g}° {note}")
    if danger_zones is not None and not any(len(np.asarray(z).reshape(-1, 2)) for z in danger_zones):
        notes.append("no danger zone")
    lay[_ax(xref)].update(title=_title("road frequency ω [rad/s]"))
    lay[_ax(yref)].update(title=_title("roll amplitude φ [rad]"), range=[0, 1.08 * top if top > 0 else 1.0])
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "v", "x": 1.02, "xanchor": "left", "y": 1.0})
    param = STUDY_PARAMETERS.get(study.parameter, (study.parameter, ""))[0]
    head = title or f"Roll vs ω for several values of the {param}"
    if notes:
        head += "<br><sup>" + "; ".join(notes) + "</sup>"
    return _figure(data, lay, head, theme, 480, top=80, right=30)


def peak_roll_figure(study: ParameterStudy, theme: Theme = NORMAL, title: str | None = None) -> go.Figure:
    """Fig. 15: the peak roll over the frequency grid against the parameter, with and without separation.

    Parameters
    ----------
    study : ParameterStudy
        ``study.peaks(ROLL_INDEX, separation)`` [rad] per value of ``study.parameter``.
    """
    g = _grid(1, 1)
    lay = g.layout
    xref, yref = g.xy[(1, 1)]
    label, unit = STUDY_PARAMETERS.get(study.parameter, (study.parameter, "-"))
    x = np.asarray(study.values, dtype=float)
    sep = study.peaks(ROLL_INDEX, True)
    lin = study.peaks(ROLL_INDEX, False)
    hover = f"{study.parameter} = %{{x:.4g}}<br>peak φ = %{{y:.4g}} rad<extra>%{{fullData.name}}</extra>"
    data = [
        {"type": "scatter", "mode": "lines+markers", "x": x, "y": sep, "xaxis": xref, "yaxis": yref,
         "name": "with separation", "line": {"color": _COLORS[1], "width": theme.line, "dash": "dash"},
         "marker": {"size": theme.marker}, "hovertemplate": hover},
        {"type": "scatter", "mode": "lines+markers", "x": x, "y": lin, "xaxis": xref, "yaxis": yref,
         "name": "without separation (wheels on the road)",
         "line": {"color": _COLORS[0], "width": theme.line},
         "marker": {"size": theme.marker, "symbol": "square"},
         "hovertemplate": hover},
    ]
    lay[_ax(xref)].update(title=_title(f"{label} [{unit}]"))
    if study.parameter == "kR" and x.size > 1 and x.min() > 0 and x.max() / x.min() > 20:
        lay[_ax(xref)]["type"] = "log"
    lay[_ax(yref)].update(title=_title("peak roll φ over 1–100 rad/s [rad]"), rangemode="tozero")
    lay.update(hovermode="closest",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.02, "yanchor": "bottom"})
    head = title or f"Peak roll against the {label}"
    diff = study.relative_difference(ROLL_INDEX)
    head += (f"<br><sup>the linear model misses at most {100 * float(np.max(np.abs(diff))):.3g} % "
             "of the peak with separation (curves on top of each other where they agree)</sup>")
    return _figure(data, lay, head, theme, 420, top=80)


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
    g = _grid(n, 1, vspace=0.06 if n > 2 else 0.1, shared_x=True)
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
            shade = _shade_trace(intervals, -1.1 * span, 1.1 * span, "a wheel in the air",
                                 xref, yref, "legend")
            shade.update(legendgroup="air", showlegend=r == 0)
            data.append(shade)
        idx = decimate_indices(phi, max_points)
        data.append(_line(resp.t[idx], phi[idx], xref, yref, name=f"p = {resp.vehicle.p:.3g}",
                          showlegend=False, line={"color": _COLORS[r % len(_COLORS)], "width": theme.line}))
        lay[_ax(yref)].update(title=_title("φ [rad]"), range=[-1.1 * span, 1.1 * span])
        x_dom, y_dom = g.domains[(r + 1, 1)]
        annotations.append({"text": f"<b>plane {r + 1}: p = b1/b = {resp.vehicle.p:.3g}</b>", "x": x_dom[0],
                            "y": y_dom[1], "xref": "paper", "yref": "paper", "xanchor": "left",
                            "yanchor": "bottom", "showarrow": False})
        if r == n - 1:
            lay[_ax(xref)]["title"] = _title("time t [s]")
    lay.update(annotations=annotations, hovermode="x",
               legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.04, "yanchor": "bottom"})
    road = responses[0].road
    title = (f"Fig. 14 — roll angle for several mass-centre ratios, "
             f"y0 = {road.y01:g} m, ω = {road.omega:g} rad/s")
    return _figure(data, lay, title, theme, 170 * n + 120, top=70)


def amplitude_study_figure(
    study: ParameterStudy, theme: Theme = NORMAL, title: str | None = None
) -> go.Figure:
    """Separation response for several road amplitudes: body ``x/y0`` [-] and roll ``φ/y0`` [rad/m] vs ω.

    One colour per ``y0`` (with separation, solid) and its separation point S
    (dotted line); the linear ratio (dashed black) is that of the first amplitude.
    """
    g = _grid(1, 2, hspace=0.1)
    lay = g.layout
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    for col, coordinate in ((1, 0), (2, 1)):
        xref, yref = g.xy[(1, col)]
        name, label, unit = _COORDS[coordinate]
        first = study.sweeps[0]
        data.append(_line(first.omega, first.linear[:, coordinate] / first.y01, xref, yref,
                          name="linear (wheels on the road)", legendgroup="lin", showlegend=col == 1,
                          line={"color": "black", "width": theme.line * 0.8, "dash": "dash"}))
        for i, sw in enumerate(study.sweeps):
            color = _COLORS[(i + 1) % len(_COLORS)]
            data.append(_line(sw.omega, sw.separation[:, coordinate] / sw.y01, xref, yref,
                              name=f"y0 = {sw.y01:g} m, with separation", legendgroup=f"v{i}",
                              showlegend=col == 1, line={"color": color, "width": theme.line}))
            if sw.separation_omega is not None:
                shapes.append(_vline(sw.separation_omega, xref, yref, color=color, width=1.2, dash="dot"))
        lay[_ax(xref)]["title"] = _title("road frequency ω [rad/s]")
        lay[_ax(yref)].update(title=_title(f"{label} [{unit}]"), rangemode="tozero")
        x_dom, y_dom = g.domains[(1, col)]
        annotations.append({"text": f"<b>{name}</b>", "x": x_dom[0], "y": y_dom[1], "xref": "paper",
                            "yref": "paper", "xanchor": "left", "yanchor": "bottom", "showarrow": False})
    lay.update(shapes=shapes, annotations=annotations, hovermode="x unified",
               legend={"orientation": "h", "x": 0.0, "y": -0.18, "yanchor": "top"})
    s_text = ", ".join(f"{s:.1f}" if s is not None else "none" for s in study.separation_points())
    head = title or f"Road amplitude study — dotted lines: separation points S = {s_text} rad/s"
    return _figure(data, lay, head, theme, 480, top=80)
