"""The house style of the figures: text and line sizes, colours, template, the final assembly.

Every builder ends with :func:`figure`, which applies a :class:`Theme` and
validates the whole spec once (plain dicts until then: fast); a view with
nothing to plot shows a :func:`message_figure` instead.  Within
:func:`plain_figures` (the dashboard's requests) the spec is not validated:
:func:`figure` returns a :class:`PlainFigure`, the dict plotly itself would
send (numpy arrays as typed arrays, the template expanded), which reads like
a ``go.Figure`` (``fig.layout.title.text``, ``fig.data[0].name``).

Four themes: :data:`NORMAL` (desktop), :data:`PRESENTATION` (a projector:
larger text and lines, no developer details such as compute times),
:data:`COMPACT` (a phone: one column of plots, titles wrapped to the width)
and :data:`PRESENTATION_COMPACT`.  A theme's ``key`` is part of the token a
dashboard figure carries, so a figure drawn in another theme is out of date.

Line language, the same in every figure: **solid** -- the linear model
(wheels always on the road) or a measured/simulated quantity of one run;
**dashed** -- the response with separation (lift-off); **dotted** -- a
reference (the road, the paper's window measurement, an unstable orbit, a
boundary reached from rest).  A pinned baseline (the A/B comparison) is
drawn as a **ghost**: the same line style (solid, dashed, dotted) in light
grey (:data:`GHOST`), thinner, under the current design's lines, one legend
entry ("baseline") that shows or hides all of it.  Roll is drawn in degrees
(radians in the hover text and in every CSV).
"""

from __future__ import annotations

import base64
import contextvars
import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import plotly.graph_objects as go

__all__ = ["AIR", "COLORS", "COMPACT", "GHOST", "GHOST_NAME", "LIFT", "NORMAL", "PRESENTATION",
           "PRESENTATION_COMPACT", "ROAD", "TEMPLATE", "THEMES", "Figure", "PlainFigure", "Theme", "figure",
           "legend_below", "legend_names", "legend_rows", "log_ticks", "message_figure", "plain_figures",
           "theme_for", "wrap"]

#: What every builder returns (for type hints in the ui, which does not import plotly itself).
Figure = go.Figure


@dataclass(frozen=True)
class Theme:
    """Sizes of text and lines, and what the figure is for.

    Parameters
    ----------
    font : int
        base font size [px]; titles are 3 px larger.
    line : float
        line width [px].
    marker : int
        marker size [px].
    scale : float
        multiplies the figure heights (for exports; the dashboard sizes its graphs itself).
    key : str
        short name, part of a dashboard figure's token.
    present : bool
        for a lecture: no developer details (compute times, cache).
    narrow : bool
        for a phone: one column of plots.
    chars : int
        characters per title line before it is wrapped.
    width : int
        the width a figure is drawn at, about [px] (legend rows are counted on it).
    """

    font: int = 12
    line: float = 1.6
    marker: int = 7
    scale: float = 1.0
    key: str = "n"
    present: bool = False
    narrow: bool = False
    chars: int = 88
    width: int = 860


NORMAL = Theme()
#: For projectors: larger text and lines (the UI shows one view at a time).
PRESENTATION = Theme(font=17, line=3.0, marker=11, scale=1.25, key="p", present=True, chars=66, width=1000)
#: For phones: a little smaller text, one column.
COMPACT = Theme(font=11, line=1.5, marker=6, key="c", narrow=True, chars=42, width=360)
PRESENTATION_COMPACT = Theme(font=13, line=2.2, marker=8, key="pc", present=True, narrow=True, chars=34,
                             width=360)
THEMES = {t.key: t for t in (NORMAL, PRESENTATION, COMPACT, PRESENTATION_COMPACT)}


def theme_for(present: bool, narrow: bool = False) -> Theme:
    """The theme of a presentation-mode flag and a narrow-screen flag."""
    if narrow:
        return PRESENTATION_COMPACT if present else COMPACT
    return PRESENTATION if present else NORMAL


#: The colour cycle of the traces.
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf")
#: The road input traces.
ROAD = "#7f7f7f"
#: Fill of the intervals in which a wheel is in the air.
AIR = "rgba(255, 160, 0, 0.18)"
#: The pinned baseline's lines (the ghost of the A/B comparison), in every figure.
GHOST = "#b3b3b3"
#: Its legend entry (one per figure, legend group "baseline").
GHOST_NAME = "baseline (pinned design)"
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

_TAG = re.compile(r"<[^>]+>")

# --- plain figures: the spec plotly would send, without building (and validating) a go.Figure -----------

_PLAIN: contextvars.ContextVar[bool] = contextvars.ContextVar("halfcar_plain_figures", default=False)
_TEMPLATE_JSON: dict | None = None
_SHORT_TYPES = {"f4": np.float32, "f8": np.float64, "i1": np.int8, "i2": np.int16, "i4": np.int32,
                "u1": np.uint8, "u2": np.uint16, "u4": np.uint32}


@contextmanager
def plain_figures(on: bool = True) -> Iterator[None]:
    """Within it, :func:`figure` returns a :class:`PlainFigure` (no plotly validation: ~10x faster)."""
    token = _PLAIN.set(on)
    try:
        yield
    finally:
        _PLAIN.reset(token)


def use_plain_figures(on: bool = True) -> contextvars.Token:
    """Switch plain figures on for the current context (a request); :func:`reset_plain_figures` undoes it."""
    return _PLAIN.set(on)


def reset_plain_figures(token: contextvars.Token) -> None:
    _PLAIN.reset(token)


def _read(value: Any) -> Any:
    """A spec value as a ``go.Figure`` reads it: objects by attribute, typed arrays as numpy arrays."""
    if isinstance(value, dict):
        if "bdata" in value and "dtype" in value:
            arr = np.frombuffer(base64.b64decode(value["bdata"]), dtype=_SHORT_TYPES[value["dtype"]])
            if "shape" in value:
                arr = arr.reshape(tuple(int(n) for n in str(value["shape"]).split(",")))
            return arr
        return _Node(value)
    if isinstance(value, list):
        return tuple(_read(v) for v in value)
    return value


class _Node:
    """Attribute access to one object of a plain spec: an unset property reads None (as in plotly)."""

    __slots__ = ("_d",)

    def __init__(self, d: dict):
        object.__setattr__(self, "_d", d)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return _read(self._d.get(name))

    def __setattr__(self, name: str, value: Any) -> None:
        self._d[name] = value

    def __getitem__(self, key: str) -> Any:
        return _read(self._d[key])

    def __setitem__(self, key: str, value: Any) -> None:
        self._d[key] = value

    def __contains__(self, key: object) -> bool:
        return key in self._d

    def __iter__(self):
        return iter(self._d)

    def __eq__(self, other: object) -> bool:
        return self._d == (other._d if isinstance(other, _Node) else other)

    def get(self, key: str, default: Any = None) -> Any:
        return _read(self._d.get(key, default))

    def to_plotly_json(self) -> dict:
        return self._d

    def __repr__(self) -> str:
        return f"_Node({self._d!r})"


class PlainFigure(dict):
    """A figure as the plain spec plotly sends to the browser (``go.Figure(...).to_dict()``), unvalidated.

    Dash serialises it as it is; ``fig.layout`` and ``fig.data`` read it like a
    ``go.Figure`` (attributes, None for unset properties, typed arrays as numpy
    arrays) and ``fig.layout.meta = ...`` writes it.
    """

    @property
    def layout(self) -> _Node:
        return _Node(self["layout"])

    @property
    def data(self) -> tuple[_Node, ...]:
        return tuple(_Node(t) for t in self["data"])

    def to_plotly_json(self) -> dict:
        return dict(self)

    def to_figure(self) -> go.Figure:
        """The validated ``go.Figure`` of this spec."""
        return go.Figure(dict(self))


#: Keys whose arrays plotly sends as they are (``_plotly_utils.utils.is_skipped_key``).
_KEEP_ARRAYS = frozenset(("geojson", "layer", "layers", "range"))
_TYPED = {"int8": "i1", "uint8": "u1", "int16": "i2", "uint16": "u2", "int32": "i4", "uint32": "u4",
          "float32": "f4", "float64": "f8"}


def _typed(v: np.ndarray) -> Any:
    """A numpy array as plotly.js's typed array spec (as ``_plotly_utils.utils.to_typed_array_spec``)."""
    if v.size == 0:
        return v
    if v.dtype == np.int64 or v.dtype == np.uint64:
        lo, hi = v.min(), v.max()
        kinds = (np.int8, np.int16, np.int32) if v.dtype == np.int64 else (np.uint8, np.uint16, np.uint32)
        for kind in kinds:
            info = np.iinfo(kind)
            if info.min <= lo and hi <= info.max:
                v = v.astype(kind)
                break
        else:
            return v
    short = _TYPED.get(str(v.dtype))
    if short is None:
        return v
    spec = {"dtype": short, "bdata": base64.b64encode(np.ascontiguousarray(v)).decode("ascii")}
    if v.ndim > 1:
        spec["shape"] = str(v.shape)[1:-1]
    return spec


def _plain(d: dict, typed: bool = True) -> dict:
    """An object of a spec as ``go.Figure(...).to_dict()`` gives it: None-valued properties unset (plotly's
    meaning of None), numpy arrays as typed arrays (:func:`_typed`), in every nested object."""
    out = {}
    for key, value in d.items():
        if value is None:
            continue
        keep = typed and key not in _KEEP_ARRAYS
        if isinstance(value, np.ndarray):
            value = _typed(value) if keep else value
        elif isinstance(value, dict):
            value = _plain(value, keep)
        elif isinstance(value, list | tuple) and value and (
                isinstance(value[0], dict) or isinstance(value[-1], dict)):
            # lists of objects (traces, shapes, annotations) are lists of objects throughout
            value = [_plain(v, keep) if isinstance(v, dict) else v for v in value]
        out[key] = value
    return out


def _template_json() -> dict:
    global _TEMPLATE_JSON
    if _TEMPLATE_JSON is None:
        _TEMPLATE_JSON = go.Figure(layout={"template": TEMPLATE}).to_dict()["layout"]["template"]
    return _TEMPLATE_JSON
#: Where a title may be broken: after these separators, never inside "y0 = 0.1 m".
_BREAKS = re.compile(r"(?<=[,;:])\s+|\s+(?=[—(])")


def wrap(text: str, chars: int) -> list[str]:
    """``text`` cut into lines of at most about ``chars`` visible characters.

    Lines are broken only after ``,`` ``;`` ``:`` or before ``—`` ``(``, so that a
    quantity with its value and unit (``y0 = 0.1 m``) always stays on one line;
    existing ``<br>`` breaks are kept.
    """
    lines: list[str] = []
    for part in text.split("<br>"):
        pieces = _BREAKS.split(part)
        current = ""
        for piece in pieces:
            trial = f"{current} {piece}" if current else piece
            if current and len(_TAG.sub("", trial)) > chars:
                lines.append(current)
                current = piece
            else:
                current = trial
        lines.append(current)
    return lines


def figure(
    data: list[dict],
    layout: dict,
    title: str,
    theme: Theme,
    height: int,
    top: int = 20,
    right: int = 30,
    subtitle: str | None = None,
    uirevision: str | None = None,
    bottom: int = 55,
) -> go.Figure | PlainFigure:
    """Apply the house style (template, title, fonts, margins) and validate the whole spec once.

    Parameters
    ----------
    data : list of dict
        the traces, as plain dicts.
    layout : dict
        axes, shapes, annotations, legends; annotations without a font get the theme's.
    title : str
        wrapped to the theme's width (:func:`wrap`).
    theme : Theme
    height : int
        figure height [px] at ``theme.scale`` 1 (the dashboard sizes its graphs to the screen instead).
    top : int
        room above the plot besides the title [px]: legends or panel heads.
    right : int
        right margin [px].
    subtitle : str, optional
        a smaller second part of the title, wrapped too.
    uirevision : str, optional
        what the user did (zoom, pan, 3-D camera, hidden traces) is kept over every redraw with the
        same value: the view's key; a double click resets.
    bottom : int
        bottom margin [px].
    """
    head = wrap(title, int(theme.chars * 0.85))
    sub = wrap(subtitle, theme.chars) if subtitle else []
    title_px = 1.4 * (theme.font + 3) * len(head) + (1.4 * theme.font * len(sub) + 6 if sub else 0)
    base = {
        "template": TEMPLATE,
        "title": {"text": "<br>".join(head), "x": 0.01, "xanchor": "left", "y": 1.0, "yanchor": "top",
                  "yref": "container", "pad": {"t": 14}, "font": {"size": theme.font + 3}},
        "font": {"size": theme.font},
        "height": int(height * theme.scale),
        "margin": {"l": 50 if theme.narrow else 70, "r": min(right, 50) if theme.narrow else right,
                   "t": int(22 + title_px + top), "b": bottom},
    }
    if sub:
        base["title"]["subtitle"] = {"text": "<br>".join(sub), "font": {"size": theme.font, "color": "#444"}}
    if uirevision is not None:
        base["uirevision"] = uirevision
    for ann in layout.get("annotations", ()):
        ann.setdefault("font", {"size": theme.font})
    for key, ax in layout.items():
        # every axis here is numeric: saying so spares plotly.js guessing the type from the data on each draw
        if key[:5] in ("xaxis", "yaxis") and isinstance(ax, dict):
            ax.setdefault("type", "linear")
            ax.setdefault("automargin", True)
    base.update(layout)
    if _PLAIN.get():
        base["template"] = _template_json()
        return PlainFigure({"data": [_plain(t) for t in data], "layout": _plain(base)})
    return go.Figure({"data": data, "layout": base})


def legend_names(data: list[dict]) -> list[str]:
    """The entries a horizontal legend will show: the named line and marker traces not hidden from it."""
    out = []
    for d in data:
        shown = d.get("showlegend", d.get("type") in ("scatter", "scattergl", None))
        if shown and d.get("name") and d.get("type", "scatter") in ("scatter", "scattergl"):
            out.append(str(d["name"]))
    return out


def legend_rows(names: list[str], theme: Theme, width: float | None = None) -> int:
    """How many rows a horizontal legend of ``names`` takes at the theme's font on ``width`` px."""
    room = width or theme.width
    rows, x = 1, 0.0
    for name in names:
        item = 44 + 0.6 * theme.font * len(_TAG.sub("", name))
        if x > 0 and x + item > room:
            rows, x = rows + 1, item
        else:
            x += item
    return rows


def legend_below(data: list[dict], theme: Theme, axis: float = 3.2,
                 title: bool = False) -> tuple[dict, int]:
    """A horizontal legend at the bottom of the figure, under the x-axis title, and the margin it needs.

    Parameters
    ----------
    data : list of dict
        the traces (their legend entries are counted).
    theme : Theme
    axis : float
        the room of the tick labels and the x-axis title, in font sizes.
    title : bool
        the legend has a title row of its own.
    """
    rows = legend_rows(legend_names(data), theme) + int(title)
    legend = {"orientation": "h", "x": 0.0, "xanchor": "left", "xref": "container", "y": 0.0,
              "yanchor": "bottom", "yref": "container", "font": {"size": theme.font}}
    return legend, int(axis * theme.font + 1.55 * theme.font * rows + 14)


def log_ticks(lo: float, hi: float) -> dict:
    """Ticks of a log axis on ``[lo, hi]`` at 1, 2 and 5 of each decade, each labelled in full.

    Plotly's own log ticks label the minor values "2" and "5" without their decade; these say
    0.002, 0.005, 0.01 ...
    """
    vals = []
    for e in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1):
        for m in (1, 2, 5):
            v = m * 10.0**e
            if lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9):
                vals.append(v)
    return {"tickmode": "array", "tickvals": vals, "ticktext": [f"{v:g}" for v in vals]}


def message_figure(message: str, title: str = "", theme: Theme = NORMAL, height: int = 300) -> go.Figure:
    """A figure that says why there is nothing to plot (never a blank figure)."""
    layout = {
        "annotations": [
            {
                "text": "<br>".join(wrap(message, theme.chars)),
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
