"""The periodicity map: what the motion settles on over a grid of road frequency and amplitude.

The cells come from :class:`~halfcar.analysis.PeriodicityMap` (one upward
sweep in omega per amplitude, the attractor classified at each cell): a
categorical heatmap, one colour per class (:data:`CLASSES`) -- period 1 with
the wheels on the road, period 1 lifting a wheel, 2, 4, 8, 16 (the colours
of the frequency response's periods), another period, non-periodic and
chaotic (largest Lyapunov exponent clearly positive), non-periodic and not
chaotic.  The two lift-off boundaries of the lift-off map are drawn over it
in the line language: the steady onset ``y0*`` dash-dotted (as the *onset*
line of the frequency response), the first lift-off from rest ``y0_rest``
dotted (a boundary reached from rest), each over a white line so that it
reads on any colour.  The black cross is the current (omega, y0), the trace
:data:`PMAP_MARKER_TRACE` (for partial updates).  Hover a cell: omega, y0,
its class and its exponent [1/s].
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from ..analysis import OnsetResult, PeriodicityMap, RestOnset
from .grid import axis_key, axis_title, grid
from .liftoff import REST_COLOR
from .steady import PERIOD_COLORS
from .theme import COLORS, NORMAL, Theme, figure, legend_below, wrap
from .traces import line

__all__ = ["CLASSES", "PMAP_MARKER_TRACE", "cell_classes", "periodicity_figure"]

#: Index of the current-point marker in the traces (for partial updates).
PMAP_MARKER_TRACE = 1
#: The classes of a cell, in their heatmap order: (key, legend label, colour).
CLASSES = (
    ("road", "period 1 on the road", "#f4f4f4"),
    ("p1", "period 1 lifting a wheel", PERIOD_COLORS[1]),
    ("p2", "period 2", PERIOD_COLORS[2]),
    ("p4", "period 4", PERIOD_COLORS[4]),
    ("p8", "period 8", PERIOD_COLORS[8]),
    ("p16", "period 16", PERIOD_COLORS[16]),
    ("pn", "another period n", COLORS[7]),
    ("chaos", "no period, chaotic (λ > 0)", "#3a3a3a"),
    ("quasi", "no period, not chaotic", "#a9a9a9"),
)
_PERIODS = {1: 1, 2: 2, 4: 3, 8: 4, 16: 5}
#: How much of the class colour a cell shows (over white): the lines over it stay legible.
_STRENGTH = 0.78
_HEIGHT = 600


def _tint(color: str, strength: float = _STRENGTH) -> str:
    r, g, b = (int(color[i : i + 2], 16) for i in (1, 3, 5))
    mix = (round(255 - strength * (255 - c)) for c in (r, g, b))
    return "#" + "".join(f"{c:02x}" for c in mix)


def cell_classes(pmap: PeriodicityMap) -> np.ndarray:
    """The class of every cell, an index into :data:`CLASSES`, shape ``(len(y0), len(omega))``.

    Read off the map's own classification (period, chaotic, lifts_off): nothing is computed.
    """
    period = np.asarray(pmap.period)
    out = np.full(period.shape, 6, dtype=np.int64)  # another period n
    for n, k in _PERIODS.items():
        out[period == n] = k
    out[(period == 1) & ~np.asarray(pmap.lifts_off, bool)] = 0
    out[period == 0] = np.where(np.asarray(pmap.chaotic, bool)[period == 0], 7, 8)
    return out


def _axes(lay: dict, omega_range: tuple[float, float], y0_range: tuple[float, float]) -> None:
    lay[axis_key("x")].update(title=axis_title("road frequency ω [rad/s]"), range=list(omega_range))
    lay[axis_key("y")].update(title=axis_title("road amplitude y0 [m]"), range=list(y0_range))


def _boundary(x, y, name: str, dash: str, symbol: str, meaning: str, theme: Theme) -> list[dict]:
    """A boundary over a white line of its own (legible on every class colour)."""
    lw = theme.line
    under = line(x, y, "x", "y", line={"color": "white", "width": lw + 3}, showlegend=False,
                 hoverinfo="skip", legendgroup=symbol)
    over = line(x, y, "x", "y", name=name, legendgroup=symbol,
                line={"color": REST_COLOR, "width": lw, "dash": dash},
                hovertemplate=f"ω = %{{x:.2f}} rad/s<br>{symbol} = %{{y:.4g}} m: {meaning}<extra></extra>")
    return [under, over]


def periodicity_figure(
    pmap: PeriodicityMap | None,
    onset: OnsetResult | None,
    rest: RestOnset | None,
    omega_now: float,
    y0_now: float,
    theme: Theme = NORMAL,
    *,
    grid_shape: tuple[np.ndarray, np.ndarray] | None = None,
    message: str | None = None,
    settle: int | None = None,
    samples: int | None = None,
    timing: str | None = None,
    rows_done: np.ndarray | None = None,
) -> go.Figure:
    """The periodicity map with both lift-off boundaries and the current point.

    Parameters
    ----------
    pmap : PeriodicityMap or None
        the classified cells; None draws the axes of ``grid_shape`` with ``message``
        (not computed yet, computing, cancelled) and the boundaries.
    onset : OnsetResult or None
        the steady grazing onset ``y0*(omega)`` (its ``y0_onset``, the lower of the two wheels);
        None: not drawn (not computed yet).
    rest : RestOnset or None
        the first lift-off from rest ``y0_rest(omega)``; None: not drawn.
    omega_now, y0_now : float
        the current frequency [rad/s] and amplitude [m], the black cross.
    grid_shape : (omega, y0) arrays, optional
        the grid to frame when ``pmap`` is None [rad/s], [m].
    message : str, optional
        written over the plot (with ``pmap`` None), or over its blank rows (``rows_done``).
    settle, samples : int, optional
        road periods settled and sampled per cell, for the subtitle.
    timing : str, optional
        how the map was obtained ("computed in 3.4 s", "from the cache"), for the subtitle;
        a developer's detail, left out in presentation mode.
    rows_done : bool array over ``pmap.y0``, optional
        the amplitude rows computed (a map cancelled part way): the others are left blank and
        ``message`` is written over them.
    """
    if pmap is None and grid_shape is None:
        raise ValueError("give `pmap` or `grid_shape`")
    omega, y0 = (pmap.omega, pmap.y0) if pmap is not None else grid_shape
    omega, y0 = np.asarray(omega, float), np.asarray(y0, float)
    dw = float(omega[1] - omega[0]) if omega.size > 1 else 1.0
    dy = float(y0[1] - y0[0]) if y0.size > 1 else float(y0[0])
    w_range = (float(omega[0]) - dw / 2, float(omega[-1]) + dw / 2)
    y_range = (max(0.0, float(y0[0]) - dy / 2), float(y0[-1]) + dy / 2)
    g = grid(1, 1)
    lay = g.layout
    data: list[dict] = []
    k = len(CLASSES)
    scale = []
    for i, (_key, _label, color) in enumerate(CLASSES):
        scale += [[i / k, _tint(color)], [(i + 1) / k, _tint(color)]]
    heat: dict = {"type": "heatmap", "x": omega, "y": y0, "xaxis": "x", "yaxis": "y", "zmin": -0.5,
                  "zmax": k - 0.5, "colorscale": scale, "showscale": False, "name": "periodicity map"}
    present: list[int] = []
    if pmap is not None:
        classes = cell_classes(pmap)
        labels = np.array([label for _key, label, _c in CLASSES], dtype=object)
        text = labels[classes].copy()
        other = classes == 6
        text[other] = [f"period {int(n)}" for n in np.asarray(pmap.period)[other]]
        done = np.ones(y0.size, bool) if rows_done is None else np.asarray(rows_done, bool)
        z = np.where(done[:, None], classes, np.nan)
        heat.update(z=z, text=text, customdata=np.asarray(pmap.lyapunov, float), hoverongaps=False,
                    hovertemplate="ω = %{x:.2f} rad/s<br>y0 = %{y:.4g} m<br>%{text}<br>"
                                  "largest Lyapunov exponent λ = %{customdata:.3f} 1/s<extra></extra>")
        present = sorted(set(np.unique(classes[done]).tolist()))
    else:
        heat.update(z=np.full((y0.size, omega.size), np.nan), hoverinfo="skip")
    data.append(heat)
    data.append({
        "type": "scatter", "mode": "markers", "x": [float(omega_now)], "y": [float(y0_now)],
        "xaxis": "x", "yaxis": "y", "name": "current (ω, y0)", "legendrank": 2000,
        "marker": {"color": "black", "size": theme.marker + 6, "symbol": "x",
                   "line": {"color": "white", "width": 1.5}},
        "hovertemplate": "current: ω = %{x:.2f} rad/s, y0 = %{y:.4g} m<extra></extra>",
    })
    for i in present:  # the legend of the classes: a square per class on the map
        _key, label, color = CLASSES[i]
        data.append({"type": "scatter", "mode": "markers", "x": [None], "y": [None], "xaxis": "x",
                     "yaxis": "y", "name": label, "legendrank": 100 + i, "hoverinfo": "skip",
                     "marker": {"symbol": "square", "size": theme.marker + 5, "color": _tint(color),
                                "line": {"color": "#666", "width": 1}}})
    top = y_range[1] * 1.5  # clipped by the axis; an infinite onset (never lifts) is not drawn
    if onset is not None:
        y_star = np.where(np.isfinite(onset.y0_onset), np.minimum(onset.y0_onset, top), np.nan)
        data += _boundary(onset.omega, y_star, "y0* steady onset", "dashdot", "y0*",
                          "the steady period-1 orbit grazes the road", theme)
    if rest is not None:
        y_rest = np.where(np.isfinite(rest.y0_rest), np.minimum(rest.y0_rest, top), np.nan)
        data += _boundary(rest.omega, y_rest, "y0_rest lift-off from rest", "dot", "y0_rest",
                          "a run from rest lifts a wheel within the paper's window", theme)
    _axes(lay, w_range, y_range)
    lay.update(hovermode="closest", clickmode="event")
    if message:
        where = {"y": 0.5, "yref": "paper"}
        if pmap is not None and rows_done is not None and not np.all(rows_done):
            # over the blank rows
            where = {"y": float(np.mean(y0[~np.asarray(rows_done, bool)])), "yref": "y"}
        lay["annotations"] = [{"text": "<br>".join(wrap(message, theme.chars)), "x": 0.5, **where,
                               "xref": "paper", "showarrow": False,
                               "bgcolor": "rgba(255, 255, 255, 0.85)",
                               "font": {"size": theme.font + 2, "color": "#5d6b7a"}}]
    legend, bottom = legend_below(data, theme)
    lay["legend"] = legend
    title = "Periodicity map — what the motion settles on"
    sub = "equal road y0 under both wheels; each row a slow upward sweep in ω"
    if settle is not None and samples is not None and not theme.present:
        sub += f" ({settle} road periods settled, {samples} sampled per cell)"
    sub += "; click a cell to set ω and y0"
    if timing and not theme.present:  # a compute time is a developer's detail
        sub += f"; {omega.size} × {y0.size} cells {timing}"
    return figure(data, lay, title, theme, _HEIGHT, top=10, subtitle=sub, uirevision="periodicity",
                  bottom=bottom)
