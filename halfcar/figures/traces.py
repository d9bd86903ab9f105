"""Traces and shapes the figures are made of: lines, shaded intervals, reference lines, bands."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .theme import AIR, GHOST, GHOST_NAME, Theme

__all__ = ["band_note", "f32", "ghost", "hline", "line", "shade_trace", "vline", "zone_shape"]


def f32(a: NDArray) -> NDArray[np.float32]:
    """Half the payload of float64 at display precision."""
    return np.asarray(a, dtype=np.float32)


def vline(x: float, xref: str, yref: str, **line) -> dict:
    """A vertical line at ``x`` across the plot of ``(xref, yref)``; ``line`` is its style."""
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


def hline(y: float, xref: str, yref: str, **line) -> dict:
    """A horizontal line at ``y`` across the plot of ``(xref, yref)``; ``line`` is its style."""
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


def shade_trace(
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
        "fillcolor": AIR,
        "mode": "lines",
        "line": {"width": 0},
        "name": name,
        "hoverinfo": "skip",
        "legend": legend,
        "xaxis": xref,
        "yaxis": yref,
    }


def line(x, y, xref: str, yref: str, **kw) -> dict:
    """A line trace of ``y`` against ``x`` in float32; ``kw`` are its other trace properties."""
    return {
        "type": "scatter",
        "mode": "lines",
        "x": f32(x),
        "y": f32(y),
        "xaxis": xref,
        "yaxis": yref,
        **kw,
    }


_ZONE_ALPHA = 0.16


def _rgba(color: str, alpha: float) -> str:
    r, g, b = (int(color[i : i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r}, {g}, {b}, {alpha})"


def zone_shape(lo: float, hi: float, xref: str, yref: str, color: str, name: str) -> dict:
    """A band ``[lo, hi]`` of x across the plot, shaded in a light ``color`` with dotted edges."""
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


def band_note(lo: float, hi: float, top: float, unit: str) -> str | None:
    """None if a band ``[lo, hi]`` is within 1.5x the plotted top, else a note saying where it is."""
    return None if lo <= 1.5 * top else f"rollover band ≥ {lo:.3g} {unit}, off scale"


def ghost(trace: dict, theme: Theme, first: bool = False) -> dict:
    """``trace`` (a line of the pinned baseline) as a ghost: light grey, thinner, its own dash kept.

    All ghosts of a figure share the legend group "baseline"; ``first`` gives the group its legend
    entry.  The hover text starts with "baseline".
    """
    style = dict(trace.get("line") or {})
    style.update(color=GHOST, width=max(1.0, 0.85 * theme.line))
    out = {**trace, "line": style, "legendgroup": "baseline", "showlegend": first, "name": GHOST_NAME}
    if "marker" in out:
        out["marker"] = {**out["marker"], "color": GHOST, "line": {"color": GHOST, "width": 1}}
    if isinstance(out.get("hovertemplate"), str):
        out["hovertemplate"] = "baseline · " + out["hovertemplate"]
    for key in ("fill", "fillcolor", "legendrank", "legend"):
        out.pop(key, None)
    return out
