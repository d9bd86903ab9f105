"""The time-response figure (Figs. 2-4): wheels with their road and indicators, body and roll."""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from ..solver import TimeResponse
from .decimate import MAX_POINTS, decimate_indices
from .grid import axis_key, axis_title, grid
from .theme import COLORS, NORMAL, ROAD, Theme, figure
from .traces import line, shade_trace

__all__ = ["time_response_figure"]


def time_response_figure(
    resp: TimeResponse, theme: Theme = NORMAL, max_points: int = MAX_POINTS, start: str | None = None
) -> go.Figure:
    """Fig. 4: three stacked planes -- left wheel, right wheel, body and roll.

    Planes 1 and 2: wheel hop ``x_i`` [m], road ``xr_i`` [m] and indicator
    ``I_i`` [-] (eqs. 11-12); airborne intervals shaded from the located
    events.  Plane 3: body bounce ``x`` [m] (left axis) and roll ``phi`` [rad]
    (right axis).  ``start`` says in the title how the run starts (e.g.
    "from rest", "on the period-2 orbit"); none by default.
    """
    g = grid(3, 1, vspace=0.11, secondary=[(3, 1)], shared_x=True, right=1.0)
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
                shade_trace(intervals, lo - pad, hi + pad, f"{side} wheel airborne", xref, yref, legend)
            )
        idx = decimate_indices(xr, max_points)
        data.append(
            line(
                t[idx],
                xr[idx],
                xref,
                yref,
                name=f"road {rn} [m]",
                legend=legend,
                line={"color": ROAD, "width": lw * 0.8, "dash": "dot"},
            )
        )
        idx = decimate_indices(q, max_points)
        data.append(
            line(
                t[idx],
                q[idx],
                xref,
                yref,
                name=f"wheel {qn} [m]",
                legend=legend,
                line={"color": COLORS[w], "width": lw},
            )
        )
        edges = np.flatnonzero(np.diff(i_sig)) + 1
        idx = np.unique(np.concatenate([[0, len(t) - 1], edges - 1, edges]))
        data.append(
            line(
                t[idx],
                i_sig[idx],
                xref,
                yref,
                name=f"indicator {iname} [-]",
                legend=legend,
                line={"color": COLORS[3], "width": lw * 0.8, "shape": "hv"},
            )
        )
        lay[axis_key(yref)]["title"] = axis_title(f"{side} wheel [m], {iname} [-]")
        lay[axis_key(yref)]["range"] = [lo - pad, hi + pad]
    xref, yref = g.xy[(3, 1)]
    y2 = g.xy[(3, 1, 2)]
    for i, axis, name, color in ((0, yref, "body x [m] (left axis)", COLORS[2]),
                                 (1, y2, "roll φ [rad] (right axis)", COLORS[4])):
        idx = decimate_indices(resp.q[:, i], max_points)
        data.append(line(t[idx], resp.q[idx, i], xref, axis, name=name, legend="legend3",
                          line={"color": color, "width": lw}))
    lay[axis_key(yref)]["title"] = axis_title("body x [m]")
    # An overlaying axis syncs its ticks to the left axis by default, which
    # puts unreadable values like -0.000879 on the roll axis.
    lay[axis_key(y2)].update(title=axis_title("roll φ [rad]"), showgrid=False, tickmode="auto", nticks=5,
                        exponentformat="e", automargin=True)
    lay[axis_key(xref)]["title"] = axis_title("time t [s]")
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
    how = f", {start}" if start else ""
    title = (
        f"Time response — y01 = {road.y01:g} m, y02 = {road.y02:g} m, ω = {road.omega:g} rad/s{how} "
        f"(planes as in Fig. 4; shaded: wheel in the air)"
    )
    return figure(data, lay, title, theme, 660, top=70, right=75)
