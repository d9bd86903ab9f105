"""Subplot grids as plain layout dicts, and the names of their axes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Grid", "axis_key", "axis_title", "grid"]


@dataclass
class Grid:
    """Axes of a subplot grid as plain layout dicts (one validation at the end: fast)."""

    layout: dict
    xy: dict  # (row, col) -> (xref, yref); (row, col, 2) -> secondary yref; scenes -> "scene2"
    domains: dict  # (row, col) -> (x domain, y domain)


def grid(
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
    gaps: Sequence[float] | None = None,
) -> Grid:
    """A ``rows`` x ``cols`` grid of axes (or 3-D scenes) as layout dicts, without plotly's make_subplots.

    Parameters
    ----------
    rows, cols : int
    hspace, vspace : float
        gaps between the columns / rows [paper fraction].
    row_heights : sequence of float, optional
        relative row heights (equal by default).
    secondary : sequence of (row, col)
        cells that get a second y axis on the right (``xy[(row, col, 2)]``).
    scenes : sequence of (row, col)
        cells that are 3-D scenes instead of axes.
    shared_x : bool
        the x axes of a column follow the bottom one, without tick labels.
    right : float
        right end of the grid [paper fraction].
    gaps : sequence of float, optional
        the gap below each row but the last [paper fraction], instead of ``vspace`` everywhere.
    """
    gap = list(gaps) if gaps is not None else [vspace] * (rows - 1)
    if len(gap) != rows - 1:
        raise ValueError(f"`gaps` must have {rows - 1} values, got {len(gap)}")
    heights = np.asarray(row_heights if row_heights is not None else [1.0] * rows, dtype=float)
    heights = heights / heights.sum() * (1.0 - sum(gap))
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
        top = y_dom[0] - (gap[r - 1] if r < rows else 0.0)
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
                ax["matches"] = bottom_x[key[1]]
                ax["showticklabels"] = False
    return Grid(layout, xy, domains)


def axis_key(name: str) -> str:
    """Layout key of an axis ref: "x2" -> "xaxis2"."""
    return f"{name[0]}axis{name[1:]}"


def axis_title(text: str) -> dict:
    """An axis title: ``{"text": text}``."""
    return {"text": text}


#: The smallest text a figure draws [px]: legible on a phone held at arm's length.
MIN_TEXT = 10


def shrink_axis_titles(layout: dict, font: int, axes: tuple[str, ...] = ("yaxis",)) -> None:
    """Axis titles of stacked planes two sizes below the text (but not below :data:`MIN_TEXT`).

    On a projector or a phone the planes of a stacked figure are short: a
    title at full size would run past its plane into the next one's.
    """
    size = max(font - 2, MIN_TEXT)
    for key in list(layout):
        if key.startswith(axes) and isinstance(layout[key], dict) and "title" in layout[key]:
            layout[key]["title"] = {**layout[key]["title"], "font": {"size": size}}
