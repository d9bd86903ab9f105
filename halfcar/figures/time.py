"""The time-response figure (Figs. 2-4): wheels with their road, the lift-off indicators, body and roll.

Five rows sharing the time axis: left wheel ``x1`` with its road ``xr1`` [m],
a strip with its indicator ``I1`` [-] (eq. 11), the same for the right wheel
(``I2``, eq. 12), and body bounce ``x`` [m] with roll ``φ`` [deg] on a second
axis whose zero is level with the first.  Every axis carries one unit.  The
intervals in which a wheel is in the air are shaded, from the located
events.  Traces keep their shape (:func:`.decimate.shape_indices`: at least
48 points per road period); roll is in degrees on the axis, in radians in
the hover text.  A pinned baseline's run is drawn under each line as a
ghost (:func:`.traces.ghost`: light grey, the same line style).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import plotly.graph_objects as go

from ..solver import TimeResponse
from .decimate import MAX_POINTS, shape_indices
from .grid import axis_key, axis_title, grid, shrink_axis_titles
from .theme import COLORS, NORMAL, ROAD, Theme, figure, legend_names, legend_rows
from .traces import f32, ghost, line, shade_trace

__all__ = ["TIME_ROWS", "time_response_figure"]

#: The rows of the figure, top to bottom.
TIME_ROWS = ("left wheel", "I1", "right wheel", "I2", "body")
_HEIGHTS = (1.0, 0.2, 1.0, 0.2, 1.15)


def _symmetric(values: np.ndarray, floor: float) -> list[float]:
    """A range symmetric about 0 holding ``values`` (so that two such axes have their zeros level)."""
    top = float(np.max(np.abs(values))) if values.size else 0.0
    top = 1.08 * max(top, floor)
    return [-top, top]


def _timeline(t: np.ndarray, y: np.ndarray, idx: np.ndarray, xref: str, yref: str, **kw) -> dict:
    """A line of ``y(t)`` at ``idx``, on a uniform time axis (``x0``, ``dx``) when every sample is kept."""
    trace = line(t[idx], y[idx], xref, yref, **kw)
    if idx.size == t.size and t.size > 2 and np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=1e-12):
        del trace["x"]
        trace.update(x0=float(t[0]), dx=float(t[1] - t[0]))
    return trace


def time_response_figure(
    resp: TimeResponse, theme: Theme = NORMAL, max_points: int = MAX_POINTS, start: str | None = None,
    baseline: TimeResponse | None = None,
) -> go.Figure:
    """Fig. 4: left wheel, its indicator, right wheel, its indicator, body and roll.

    Parameters
    ----------
    resp : TimeResponse
    theme : Theme
    max_points : int
        points per trace below which nothing is thinned (the floor of 48 per road period holds anyway).
    start : str, optional
        how the run starts, for the title ("from rest", "on the period-2 orbit").
    baseline : TimeResponse, optional
        the pinned baseline's run (same duration and start): drawn as ghosts under the lines, its
        road too where it differs from this one, its indicators in the strips.
    """
    g = grid(5, 1, row_heights=_HEIGHTS, gaps=(0.012, 0.035, 0.012, 0.035), secondary=[(5, 1)],
             shared_x=True)
    lay = g.layout
    data: list[dict] = []
    t = resp.t
    ind = resp.indicators
    lw = theme.line
    road = resp.road
    period = 2.0 * math.pi / road.omega
    base = baseline
    b_period = 2.0 * math.pi / base.road.omega if base is not None else period
    b_road = base is not None and base.road != road
    b_shown = [False]

    def ghosted(trace: dict) -> dict:
        out = ghost(trace, theme, first=not b_shown[0])
        b_shown[0] = True
        return out

    names = (("x1", "xr1", "I1", "left"), ("x2", "xr2", "I2", "right"))
    for w in (0, 1):
        qn, rn, iname, side = names[w]
        first = w == 0  # one legend for the figure: both roads, both indicators, both airborne shades
        xref, yref = g.xy[(2 * w + 1, 1)]
        sref, sy = g.xy[(2 * w + 2, 1)]
        q = resp.q[:, 2 + w]
        xr = resp.xr[:, w]
        i_sig = ind[:, w]
        lo = float(min(q.min(), xr.min()))
        hi = float(max(q.max(), xr.max()))
        if base is not None:
            qb, xrb = base.q[:, 2 + w], base.xr[:, w]
            lo = min(lo, float(qb.min()), float(xrb.min()) if b_road else lo)
            hi = max(hi, float(qb.max()), float(xrb.max()) if b_road else hi)
        pad = 0.06 * (hi - lo or 1e-3)
        intervals = resp.airborne_intervals(w + 1)
        if intervals:
            shade = shade_trace(intervals, lo - pad, hi + pad, f"{side} wheel airborne", xref, yref, "legend")
            shade.update(legendgroup="air", showlegend=False)
            data.append(shade)
        if base is not None:
            tb = base.t
            if b_road:
                bi = shape_indices(tb, xrb, b_period, max_points)
                data.append(ghosted(_timeline(tb, xrb, bi, xref, yref, line={"dash": "dot"},
                                              hovertemplate=f"{rn} = %{{y:.4g}} m<extra></extra>")))
            bi = shape_indices(tb, qb, b_period, max_points)
            data.append(ghosted(_timeline(tb, qb, bi, xref, yref, line={"dash": "solid"},
                                          hovertemplate=f"{qn} = %{{y:.4g}} m<extra></extra>")))
            ib = base.indicators[:, w]
            e_b = np.flatnonzero(np.diff(ib)) + 1
            bi = np.unique(np.concatenate([[0, len(tb) - 1], e_b - 1, e_b]))
            data.append(ghosted(line(tb[bi], ib[bi], sref, sy, line={"shape": "hv"},
                                     hovertemplate=f"{iname} = %{{y:.2g}} (0: on the road)<extra></extra>")))
        idx = shape_indices(t, xr, period, max_points)
        data.append(_timeline(t, xr, idx, xref, yref, name="road" if first else f"road {rn}",
                              legendgroup="road", showlegend=first,
                         line={"color": ROAD, "width": lw * 0.8, "dash": "dot"},
                         hovertemplate=f"{rn} = %{{y:.4g}} m<extra></extra>"))
        idx = shape_indices(t, q, period, max_points)
        data.append(_timeline(t, q, idx, xref, yref, name=f"wheel {qn}",
                         line={"color": COLORS[w], "width": lw},
                         hovertemplate=f"{qn} = %{{y:.4g}} m<extra></extra>"))
        edges = np.flatnonzero(np.diff(i_sig)) + 1
        idx = np.unique(np.concatenate([[0, len(t) - 1], edges - 1, edges]))
        data.append(line(t[idx], i_sig[idx], sref, sy,
                         name=f"indicator {iname}", showlegend=False,
                         line={"color": COLORS[3], "width": lw * 0.8, "shape": "hv"}, fill="tozeroy",
                         fillcolor="rgba(255, 127, 14, 0.25)",
                         hovertemplate=f"{iname} = %{{y:.2g}} (0: on the road)<extra></extra>"))
        lay[axis_key(yref)].update(title=axis_title(f"{qn}, {rn} [m]"), range=[lo - pad, hi + pad])
        level = 0.05 if w == 0 else -0.05
        # on the right: its title does not run into the wheel's on the left
        lay[axis_key(sy)].update(title=axis_title(f"{iname} [-]"), range=sorted([0.0, 1.25 * level]),
                                 tickmode="array", tickvals=sorted([0.0, level]), showgrid=False,
                                 zeroline=False, side="right")
    xref, yref = g.xy[(5, 1)]
    y2 = g.xy[(5, 1, 2)]
    x, phi = resp.q[:, 0], resp.q[:, 1]
    phi_deg = np.degrees(phi)
    x_all, phi_all = x, phi_deg
    if base is not None:
        tb, xb, pb = base.t, base.q[:, 0], base.q[:, 1]
        bi = shape_indices(tb, xb, b_period, max_points)
        data.append(ghosted(_timeline(tb, xb, bi, xref, yref, line={"dash": "solid"},
                                      hovertemplate="x = %{y:.4g} m<extra></extra>")))
        bi = shape_indices(tb, pb, b_period, max_points)
        roll_b = ghosted(_timeline(tb, np.degrees(pb), bi, xref, y2, line={"dash": "solid"},
                                   hovertemplate="φ = %{y:.3g}° = %{customdata:.4g} rad<extra></extra>"))
        roll_b["customdata"] = f32(pb[bi])
        data.append(roll_b)
        x_all, phi_all = np.concatenate([x, xb]), np.concatenate([phi_deg, np.degrees(pb)])
    idx = shape_indices(t, x, period, max_points)
    data.append(_timeline(t, x, idx, xref, yref, name="body x",
                     line={"color": COLORS[2], "width": lw},
                     hovertemplate="x = %{y:.4g} m<extra></extra>"))
    idx = shape_indices(t, phi, period, max_points)
    roll = _timeline(t, phi_deg, idx, xref, y2, name="roll φ",
                line={"color": COLORS[4], "width": lw},
                hovertemplate="φ = %{y:.3g}° = %{customdata:.4g} rad<extra></extra>")
    roll["customdata"] = f32(phi[idx])
    data.append(roll)
    # both ranges symmetric about zero: the zeros of the two axes are level
    lay[axis_key(yref)].update(title=axis_title("body x [m]"), range=_symmetric(x_all, 1e-4))
    lay[axis_key(y2)].update(title=axis_title("roll φ [°]"), range=_symmetric(phi_all, 1e-3), showgrid=False,
                             tickmode="auto", nticks=6, zeroline=False)
    lay[axis_key(xref)]["title"] = axis_title("time t [s]")
    lay["legend"] = {"orientation": "h", "x": 0.0, "xanchor": "left", "y": 1.0, "yanchor": "bottom",
                     "bgcolor": "rgba(255,255,255,0)", "font": {"size": theme.font}}
    if theme.present or theme.narrow:
        lay["legend"]["font"] = {"size": theme.font - 2}
        shrink_axis_titles(lay, theme.font)
    lay["hovermode"] = "x"
    unequal = road.y02 != road.y01
    amp = f"y01 = {road.y01:g} m, y02 = {road.y02:g} m" if unequal else f"y0 = {road.y01:g} m"
    lag = f", right lags by {road.phase:.3g} rad" if road.phase else ""
    title = f"Time response — {amp}, ω = {road.omega:g} rad/s{lag}"
    sub = (f"{start + '; ' if start else ''}shaded: a wheel in the air" if theme.present or theme.narrow
           else f"{start + '; ' if start else ''}as in Fig. 4; shaded: a wheel in the air; "
                "I = 0 on the road, ±0.05 in the air")
    if base is not None:
        sub += "; grey: the pinned baseline"
    font = theme.font - 2 if theme.present or theme.narrow else theme.font
    rows = legend_rows(legend_names(data), replace(theme, font=font), theme.width * 0.7)
    return figure(data, lay, title, theme, 700, top=int(8 + 1.6 * theme.font * rows), right=70, subtitle=sub,
                  uirevision="time")
