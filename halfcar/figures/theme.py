"""The house style of the figures: text and line sizes, colours, template, the final assembly.

Every builder ends with :func:`figure`, which applies a :class:`Theme` and
validates the whole spec once (plain dicts until then: fast); a view with
nothing to plot shows a :func:`message_figure` instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import plotly.graph_objects as go

__all__ = ["AIR", "COLORS", "LIFT", "NORMAL", "PRESENTATION", "ROAD", "TEMPLATE", "Figure", "Theme", "figure",
           "message_figure"]

#: What every builder returns (for type hints in the ui, which does not import plotly itself).
Figure = go.Figure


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

#: The colour cycle of the traces.
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf")
#: The road input traces.
ROAD = "#7f7f7f"
#: Fill of the intervals in which a wheel is in the air.
AIR = "rgba(255, 160, 0, 0.18)"
#: Fill of the regions to avoid: lift-off, rollover band, speed bands above the threshold.
LIFT = "rgba(214, 39, 40, 0.12)"

# A small template instead of plotly_white: the full template is ~10 kB per figure.
TEMPLATE = go.layout.Template(
    layout=dict(
        paper_bgcolor="white",
        plot_bgcolor="white",
        colorway=list(COLORS),
        xaxis=dict(
            gridcolor="#e6e6e6", zerolinecolor="#c8c8c8", linecolor="#888", showline=True, ticks="outside"
        ),
        yaxis=dict(
            gridcolor="#e6e6e6", zerolinecolor="#c8c8c8", linecolor="#888", showline=True, ticks="outside"
        ),
        hovermode="x unified",
    )
)


def figure(
    data: list[dict], layout: dict, title: str, theme: Theme, height: int, top: int = 60, right: int = 30
) -> go.Figure:
    """Apply the house style (template, title, fonts, margins) and validate the whole spec once.

    Parameters
    ----------
    data : list of dict
        the traces, as plain dicts.
    layout : dict
        axes, shapes, annotations, legends; annotations without a font get the theme's.
    title : str
    theme : Theme
    height : int
        figure height [px] at ``theme.scale`` 1.
    top, right : int
        top and right margins [px] (the top grows with the font).
    """
    base = {
        "template": TEMPLATE,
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
    return figure([], layout, title or "Nothing to show", theme, height)
