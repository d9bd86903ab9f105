"""Phase portraits (Figs. 5-6): q-dot against q over the steady window, and 3-D helices from the start.

The 2-D portraits are drawn at full resolution (the run has at least 64
samples per road period), the helices with a stride that keeps at least 48
points per road period (:func:`.decimate.stride_indices`).  Roll and its
rate are in degrees on the axes, in radians in the hover text.  The 3-D
camera and the 2-D zoom are the user's: ``uirevision`` keeps them over
every redraw (a double click resets a plot; each scene has its own home).
A pinned baseline is drawn as a ghost (light grey) in every plot: its
portrait over the same window (or its own orbit) and its helix.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from ..solver import TimeResponse
from .decimate import MAX_POINTS, MAX_POINTS_3D, stride_indices
from .grid import axis_key, axis_title, grid
from .theme import COLORS, NORMAL, Theme, figure
from .traces import f32, ghost, line

__all__ = ["HELIX_CAMERA", "phase_portrait_figure"]

#: The coordinates of each pair: (index in q, symbol, unit on the axes, label, factor to that unit).
_PAIRS = {
    "wheels": ((2, "x1", "m", "left wheel", 1.0), (3, "x2", "m", "right wheel", 1.0)),
    "body": ((0, "x", "m", "body bounce", 1.0), (1, "φ", "°", "roll", 180.0 / math.pi)),
}
#: The helices' initial camera: the time axis across, the whole box and all three axis titles in
#: the cell (closer, the box's top and the q and q' titles fell outside it).
HELIX_CAMERA = {"eye": {"x": 1.0, "y": -2.5, "z": 1.1}, "center": {"x": -0.03, "y": 0.0, "z": -0.15}}
#: The helices' box: long in time, short enough to leave room for the side titles.
HELIX_ASPECT = {"x": 1.55, "y": 1.0, "z": 0.85}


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
    baseline: TimeResponse | None = None,
    baseline_orbit: TimeResponse | None = None,
    baseline_from: float | None = None,
) -> go.Figure:
    """Figs. 5-6: (a, b) 2-D phase portraits over the steady window, (c, d) 3-D helices from the start.

    Parameters
    ----------
    resp : TimeResponse
    pair : {"wheels", "body"}
        ``x1, x2`` (Fig. 5) or ``x, phi`` (Fig. 6).
    theme : Theme
        with ``theme.narrow`` the four plots are stacked in one column.
    max_points : int
        unused (the portraits are drawn at full resolution); kept for callers.
    max_points_3d : int
        points of a helix below which it is not thinned.
    start : str
        how the run starts, for the helices' titles ("from rest", "on the period-2 orbit").
    window_from : float, optional
        start of the steady window of (a, b) [s]; default the second half of
        the run, as for the sweep (a run started on its orbit is steady from 0).
    orbit : TimeResponse, optional
        a run over exactly one periodic orbit, finely sampled: then (a, b) show
        it whole instead of a window of ``resp`` (a sampled window aliases a
        closed curve into a bundle); ``orbit_label`` names it in their titles.
    baseline : TimeResponse, optional
        the pinned baseline's run, drawn as a ghost: (a, b) over its steady window
        (``baseline_from`` [s], default the second half of its run) or its one orbit
        ``baseline_orbit``, (c, d) its helix.
    """
    if pair not in _PAIRS:
        raise ValueError(f"`pair` must be one of {sorted(_PAIRS)}, got {pair!r}")
    del max_points
    coords = _PAIRS[pair]
    if theme.narrow:
        g = grid(4, 1, vspace=0.05, row_heights=[0.9, 0.9, 1.1, 1.1], scenes=[(3, 1), (4, 1)])
        cells = (((1, 1), (3, 1)), ((2, 1), (4, 1)))
    else:
        # room between a plane's x title and the helix title below it (more for a projector's fonts)
        g = grid(2, 2, hspace=0.11, vspace=0.17 if theme.present else 0.14, row_heights=[0.44, 0.56],
                 scenes=[(2, 1), (2, 2)])
        cells = (((1, 1), (2, 1)), ((1, 2), (2, 2)))
    lay = g.layout
    data: list[dict] = []
    annotations: list[dict] = []
    t = resp.t
    t_half = 0.5 * float(t[-1]) if window_from is None else float(window_from)
    steady = t >= t_half
    period = 2.0 * math.pi / resp.road.omega
    every = stride_indices(len(t), float(t[-1] - t[0]), period, max_points_3d)
    tick = {"size": max(9, theme.font - 2)}
    if baseline is not None:
        tb = baseline.t
        b_steady = tb >= (0.5 * float(tb[-1]) if baseline_from is None else float(baseline_from))
        b_every = stride_indices(len(tb), float(tb[-1] - tb[0]), 2.0 * math.pi / baseline.road.omega,
                                 max_points_3d)
    for j, (i, name, unit, label, factor) in enumerate(coords):
        q, v = resp.q[:, i], resp.q_dot[:, i]
        if orbit is None:
            qs, vs = q[steady], v[steady]
        else:
            qs, vs = orbit.q[:, i], orbit.q_dot[:, i]
        flat, helix = cells[j]
        xref, yref = g.xy[flat]
        si = "rad" if unit == "°" else unit
        hover = (f"{name} = %{{customdata[0]:.4g}} {si}<br>d{name}/dt = %{{customdata[1]:.4g}} {si}/s"
                 "<extra></extra>")
        if baseline is not None:
            if baseline_orbit is None:
                qb, vb = baseline.q[b_steady, i], baseline.q_dot[b_steady, i]
            else:
                qb, vb = baseline_orbit.q[:, i], baseline_orbit.q_dot[:, i]
            trace = ghost(line(qb * factor, vb * factor, xref, yref, line={"dash": "solid"},
                               hovertemplate=hover), theme, first=j == 0)
            trace["customdata"] = f32(np.column_stack([qb, vb]))
            data.append(trace)
            qh, vh = baseline.q[b_every, i], baseline.q_dot[b_every, i]
            data.append(ghost({
                "type": "scatter3d", "mode": "lines", "x": f32(tb[b_every]), "y": f32(qh * factor),
                "z": f32(vh * factor), "customdata": f32(np.column_stack([qh, vh])), "scene": g.xy[helix],
                "line": {"dash": "solid"},
                "hovertemplate": f"t = %{{x:.3f}} s<br>{name} = %{{customdata[0]:.4g}} {si}<br>"
                                 f"d{name}/dt = %{{customdata[1]:.4g}} {si}/s<extra></extra>",
            }, theme))
        trace = line(qs * factor, vs * factor, xref, yref, showlegend=False, name=name,
                     line={"color": COLORS[j], "width": theme.line}, hovertemplate=hover)
        trace["customdata"] = f32(np.column_stack([qs, vs]))
        data.append(trace)
        lay[axis_key(xref)]["title"] = axis_title(f"{name} [{unit}]")
        lay[axis_key(yref)]["title"] = axis_title(f"d{name}/dt [{unit}/s]")
        scene = g.xy[helix]
        data.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "x": f32(t[every]),
                "y": f32(q[every] * factor),
                "z": f32(v[every] * factor),
                "customdata": f32(np.column_stack([q[every], v[every]])),
                "scene": scene,
                "showlegend": False,
                "name": name,
                "line": {"color": COLORS[j], "width": max(2.0, theme.line * 1.3)},
                "hovertemplate": f"t = %{{x:.3f}} s<br>{name} = %{{customdata[0]:.4g}} {si}<br>"
                f"d{name}/dt = %{{customdata[1]:.4g}} {si}/s<extra></extra>",
            }
        )
        axis3d = {"nticks": 4, "tickfont": tick, "title": {"font": tick}}
        lay[scene].update(
            xaxis={**axis3d, "title": {"text": "t [s]", "font": tick}},
            yaxis={**axis3d, "title": {"text": f"{name} [{unit}]", "font": tick}},
            zaxis={**axis3d, "title": {"text": f"d{name}/dt [{unit}/s]", "font": tick}},
            aspectmode="manual",
            aspectratio=HELIX_ASPECT,
            camera=HELIX_CAMERA,
            uirevision=f"helix-{j}",
        )
        for cell, text in (
            (flat, f"({'ab'[j]}) {label}: d{name}/dt vs {name}, "
                   + (f"t ≥ {t_half:g} s" if orbit is None else orbit_label)),
            (helix, f"({'cd'[j]}) {label}: helix (t, {name}, d{name}/dt) {start}"),
        ):
            x_dom, y_dom = g.domains[cell]
            annotations.append(
                {
                    "text": text,
                    "x": x_dom[0] if theme.narrow else 0.5 * (x_dom[0] + x_dom[1]),
                    "y": y_dom[1],
                    "xref": "paper",
                    "yref": "paper",
                    "xanchor": "left" if theme.narrow else "center",
                    "yanchor": "bottom",
                    "showarrow": False,
                    "font": {"size": theme.font},
                }
            )
    lay.update(hovermode="closest", annotations=annotations)
    road = resp.road
    title = (
        f"Phase portraits ({'Fig. 5, wheels' if pair == 'wheels' else 'Fig. 6, body and roll'}) — "
        f"y0 = {road.y01:g} m, ω = {road.omega:g} rad/s"
    )
    sub = "drag a helix to turn it (kept when the parameters change); double-click resets"
    if baseline is not None:
        sub += "; grey: the pinned baseline"
    lay["showlegend"] = False
    return figure(data, lay, title, theme, 1400 if theme.narrow else 800, top=24, subtitle=sub,
                  uirevision=f"phase-{pair}")
