"""Phase portraits (Figs. 5-6): q-dot against q over the steady window, and 3-D helices from the start."""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from ..solver import TimeResponse
from .decimate import MAX_POINTS, MAX_POINTS_3D, decimate_indices
from .grid import axis_key, axis_title, grid
from .theme import COLORS, NORMAL, Theme, figure
from .traces import f32, line

__all__ = ["phase_portrait_figure"]

#: The coordinates of each pair: (index in q, symbol, unit, label).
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
    start: str = "from rest",
    window_from: float | None = None,
    orbit: TimeResponse | None = None,
    orbit_label: str = "one orbit",
) -> go.Figure:
    """Figs. 5-6: (a, b) 2-D phase portraits over the steady window, (c, d) 3-D helices from the start.

    Parameters
    ----------
    resp : TimeResponse
    pair : {"wheels", "body"}
        ``x1, x2`` (Fig. 5) or ``x, phi`` (Fig. 6).
    start : str
        how the run starts, for the helices' titles ("from rest", "on the period-2 orbit").
    window_from : float, optional
        start of the steady window of (a, b) [s]; default the second half of
        the run, as for the sweep (a run started on its orbit is steady from 0).
    orbit : TimeResponse, optional
        a run over exactly one periodic orbit, finely sampled: then (a, b) show
        it whole instead of a window of ``resp`` (a sampled window aliases a
        closed curve into a bundle); ``orbit_label`` names it in their titles.
    """
    if pair not in _PAIRS:
        raise ValueError(f"`pair` must be one of {sorted(_PAIRS)}, got {pair!r}")
    coords = _PAIRS[pair]
    g = grid(2, 2, hspace=0.12, vspace=0.12, row_heights=[0.42, 0.58], scenes=[(2, 1), (2, 2)])
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    t = resp.t
    t_half = 0.5 * float(t[-1]) if window_from is None else float(window_from)
    steady = t >= t_half
    stride = max(1, math.ceil(len(t) / max_points_3d))
    for j, (i, name, unit, label) in enumerate(coords):
        q, v = resp.q[:, i], resp.q_dot[:, i]
        if orbit is None:
            qs, vs = q[steady], v[steady]
        else:
            qs, vs = orbit.q[:, i], orbit.q_dot[:, i]
        idx = decimate_indices(np.column_stack([qs, vs]), max_points)
        xref, yref = g.xy[(1, j + 1)]
        data.append(
            line(
                qs[idx],
                vs[idx],
                xref,
                yref,
                showlegend=False,
                name=name,
                line={"color": COLORS[j], "width": theme.line},
                hovertemplate=f"{name} = %{{x:.4g}} {unit}<br>d{name}/dt = %{{y:.4g}} {unit}/s"
                "<extra></extra>",
            )
        )
        lay[axis_key(xref)]["title"] = axis_title(f"{name} [{unit}]")
        lay[axis_key(yref)]["title"] = axis_title(f"d{name}/dt [{unit}/s]")
        scene = g.xy[(2, j + 1)]
        data.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "x": f32(t[::stride]),
                "y": f32(q[::stride]),
                "z": f32(v[::stride]),
                "scene": scene,
                "showlegend": False,
                "name": name,
                "line": {"color": COLORS[j], "width": max(2.0, theme.line * 1.3)},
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
            (1, f"({'ab'[j]}) {label}: d{name}/dt vs {name}, "
                + (f"t ≥ {t_half:g} s" if orbit is None else orbit_label)),
            (2, f"({'cd'[j]}) {label}: helix (t, {name}, d{name}/dt) {start}"),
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
    return figure(data, lay, title, theme, 780, top=70)
