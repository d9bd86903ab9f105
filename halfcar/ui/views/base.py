"""What every view is made of: its registry entry (:class:`View`), its card, the steps of drawing it.

A view function reads the sub-stores it shows (validated again: they come
from the browser, :func:`.state.restore`), computes through the cache
(:mod:`..compute`) and returns a figure stamped with the token of its inputs
and of the display mode it is drawn in (:func:`tag`, :func:`token_of`), or a
message figure carrying the token the page expects (:func:`message_for`), so
that the page can tell an up-to-date view from a stale one.  The display
mode (presentation mode, a phone-sized screen) is one store, ``ids.MODE``,
that every view reads: a view drawn in another mode is out of date like one
drawn for other parameters, and is redrawn when it comes into view.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from dash import ctx, dcc, html

from ...figures.theme import Figure, Theme, message_figure, theme_for
from .. import compute, ids
from ..baseline import Baseline, baseline_of, recall
from ..state import SLIDER_SPECS, Restored, StoreError, checked, restore, visibility

__all__ = [
    "DASH",
    "GRAPH_CONFIG",
    "VISIBLE_PROP",
    "Baseline",
    "Change",
    "Start",
    "View",
    "base_suffix",
    "baseline_of",
    "baseline_run",
    "cache_text",
    "caption",
    "dev",
    "draws",
    "export_buttons",
    "export_name",
    "message_for",
    "ms",
    "omega_of_click",
    "recall",
    "restore_all",
    "run_start",
    "status_error",
    "tag",
    "theme_of",
    "token_of",
]

DASH = "\u2013"
#: Plotly's toolbar on every view (PNG export at twice the resolution, no lasso).
GRAPH_CONFIG = {
    "displaylogo": False,
    "toImageButtonOptions": {"format": "png", "scale": 2},
    # a short toolbar (export, zoom, pan, reset) so that it does not cover the title
    "modeBarButtonsToRemove": ["lasso2d", "select2d", "zoomIn2d", "zoomOut2d", "autoScale2d",
                               "toggleSpikelines", "hoverClosestCartesian", "hoverCompareCartesian",
                               "tableRotation", "resetCameraLastSave3d", "hoverClosest3d", "zoom3d", "pan3d"],
}


@dataclass(frozen=True)
class Change:
    """What the state callback tells the views when the parameters changed (one round trip).

    Parameters
    ----------
    values : dict
        the control values by control id.
    subs : dict
        the sub-stores by dependency (:func:`.state.split`).
    changed : frozenset of str
        the sub-stores that changed.
    draw : dict
        per view key, whether the view is to be drawn (on screen, :class:`.state.Visibility`).
    fresh : dict
        per view key, whether it is drawn and was up to date before (so a patch will do).
    on_screen : dict, optional
        per view key, whether the page has reported it on screen (False for
        every view until the page has measured it: then all are drawn, but a
        view may want to wait before starting a long job).
    """

    values: dict[str, Any]
    subs: dict[str, dict]
    changed: frozenset[str]
    draw: dict[str, bool]
    fresh: dict[str, bool]
    on_screen: dict[str, bool] | None = None
    mode: dict[str, Any] | None = None
    base: Any = None  # the pinned design's text (ids.BASELINE), or None

    def seen(self, view: str) -> bool:
        """Whether the page has reported ``view`` on screen."""
        return bool(self.on_screen and self.on_screen.get(view))

    @property
    def present(self) -> Any:
        """The display mode the views are drawn in (``ids.MODE``; the presentation control if unset)."""
        return self.mode if self.mode is not None else self.values.get(ids.PRESENT)

    def redraw(self, stores: tuple[str, ...]) -> bool:
        """Whether a view showing ``stores`` is out of date: one of them, or the display mode, changed."""
        return "mode" in self.changed or any(s in self.changed for s in stores)


def _nothing() -> list:
    return []


@dataclass(frozen=True)
class View:
    """One view of the dashboard: what the layout and the state callback need to know of it.

    Parameters
    ----------
    key : str
        its key in :data:`.ids.VIEWS` (the name of its module).
    label : str
        the title of its card and its label in the presentation-mode selector.
    stores : tuple of str
        the sub-stores it shows; its figure's token is their tokens joined by ":".
    outputs : dict
        ``{name: (component id, property)}`` it writes in the state callback's answer.
    update : callable
        ``update(change: Change) -> {name: value}``: its part of that answer, the
        outputs to write now (the others are left as they are).
    tools : callable, optional
        the widgets in its card's head (controls, download button).
    extra : callable, optional
        components below its graph (a table, a ``dcc.Download``).
    status : str, optional
        the id of its part of the status line, if it has one.
    height, narrow_height : int
        the height of its graph on a desktop and on a phone [px] (in presentation mode it fills the
        screen).
    caption : str
        its "what you see" line, under the graph.
    companion : str, optional
        a view shown beside it (side by side on a wide screen, both in presentation mode).
    graph : callable, optional
        its graph component, if not a ``dcc.Graph`` (the moving car).
    ghost : bool
        it shows the pinned baseline (a ghost trace): its token then names the baseline too.
    images : bool
        its card head has the PNG / SVG export buttons (assets/export.js): a plotly graph, or an
        SVG drawing (the moving car).
    """

    key: str
    label: str
    stores: tuple[str, ...]
    outputs: dict[str, tuple[str, str]]
    update: Callable[[Change], dict[str, Any]]
    tools: Callable[[], list] = _nothing
    extra: Callable[[], list] = _nothing
    status: str | None = None
    height: int = 560
    narrow_height: int = 560
    caption: str = ""
    companion: str | None = None
    graph: Callable[[], Any] | None = None
    ghost: bool = False
    images: bool = True

    @property
    def figure_id(self) -> str:
        """The id of its graph."""
        return ids.figure_id(self.key)

    def token(self, subs: dict[str, dict[str, Any]], theme: str = "n", base: str | None = None) -> str:
        """The token its figure carries (``layout.meta.token``) once it shows ``subs`` in theme ``theme``.

        ``base`` is the token of the pinned baseline, if any: a view that shows it (``ghost``) and
        has valid inputs names it too (:func:`base_suffix`).
        """
        tok = ":".join(subs[s]["token"] for s in self.stores) + "|" + theme
        if self.ghost and base and not any(subs[s].get("error") for s in self.stores):
            tok += base_suffix(base)
        return tok

    def card(self) -> html.Section:
        """Its card: head with the label and the tools, the graph, its caption, the extra components."""
        sizes = {"--h": f"{self.height}px", "--hn": f"{self.narrow_height}px"}
        if self.graph is not None:
            graph = self.graph()
            graph.style = {**sizes, **(getattr(graph, "style", None) or {})}
        else:  # the graph fills a box whose height the page sets (fixed, or the screen in presentation mode)
            graph = html.Div(className="graph", style=sizes, children=dcc.Graph(
                id=self.figure_id,
                responsive=True,
                config={
                    **GRAPH_CONFIG,
                    "toImageButtonOptions": {
                        **GRAPH_CONFIG["toImageButtonOptions"],
                        "filename": f"halfcar-{self.key}",
                    },
                },
                className="graph-inner",
                style={"height": "100%"},
            ))
        return html.Section(
            id={"type": ids.CARD, "index": self.key},
            className=f"card card-{self.key}",
            children=[
                html.Div(
                    className="card-head",
                    children=[html.H2(self.label), html.Div(
                        [*self.tools(), *(export_buttons(self.key) if self.images else [])],
                        className="tools")],
                ),
                graph,
                *([caption(self.key, self.caption)] if self.caption else []),
                *self.extra(),
            ],
        )


# --- drawing a view ----------------------------------------------------------------------------


def theme_of(mode: Any) -> Theme:
    """The figure theme of the display mode (``ids.MODE``'s value) or of a presentation-mode value.

    ``mode`` comes from the browser: a dict ``{"present": bool, "narrow": bool}``, or the
    presentation check box's value (a list, a bool); anything else is the desktop theme.
    """
    if isinstance(mode, dict):
        return theme_for(mode.get("present") is True, mode.get("narrow") is True)
    return theme_for(checked(mode))


def restore_all(*pairs: tuple[Any, str]) -> list[Restored]:
    """The stores a view reads, validated (:func:`.state.restore`); raises StoreError."""
    return [restore(sub, kind) for sub, kind in pairs]


def tag(fig: Figure, token: str) -> Figure:
    """Stamp the figure with the token of the inputs it shows (tests and the benchmark wait for it)."""
    fig.layout.meta = {"token": token}
    return fig


def token_of(*stores: Restored, theme: Theme, base: Baseline | None = None) -> str:
    """The token of a figure showing ``stores`` in ``theme`` (and the pinned ``base``, if any)."""
    return ":".join(r.token for r in stores) + "|" + theme.key + (base_suffix(base.token) if base else "")


def base_suffix(base_token: str) -> str:
    """What a view showing the baseline of token ``base_token`` appends to its token."""
    return f"|base-{base_token}"


def export_buttons(view: str) -> list:
    """The card's PNG and SVG buttons: assets/export.js downloads the figure as the page shows it."""
    return [html.Span(className="export-pair", children=[
        html.Button(fmt.upper(), className=ids.EXPORT, n_clicks=0, **{"data-format": fmt, "data-view": view},
                    title=f"download this figure as {fmt.upper()} (halfcar-{view}.{fmt}; "
                          + ("twice the screen resolution)" if fmt == "png" else "vector graphics)"))
        for fmt in ("png", "svg")])]


def _refused(exc: StoreError, pairs: tuple[tuple[Any, str], ...], theme: Theme) -> str:
    """The token a view carries while it shows a message: what :meth:`View.token` expects."""
    toks = []
    for sub, kind in pairs:
        try:
            toks.append(restore(sub, kind).token)
        except StoreError as e:
            toks.append(e.token)
    return ":".join(toks) + "|" + theme.key


def message_for(exc: StoreError, pairs: tuple[tuple[Any, str], ...], title: str, theme: Theme) -> Figure:
    """The message figure of a store that cannot be shown, with the token the page expects."""
    return tag(message_figure(str(exc), title, theme), _refused(exc, pairs, theme))


def status_error(exc: StoreError) -> list:
    """The status-line part of a refused store: a malformed (forged) one is named there."""
    return [html.Span(str(exc), className="error")] if exc.invalid and exc.token == "malformed" else []


def ms(seconds: float) -> str:
    """A compute time for the status line: ``12.3 ms`` or ``1.25 s``."""
    return f"{1e3 * seconds:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def cache_text(hit: bool) -> str:
    """Whether the result came from the cache, for the status line."""
    return "cache hit" if hit else "cache miss, computed"


def dev(text: str) -> html.Span:
    """A developer's detail in the status line (a compute time, the cache): hidden in presentation mode."""
    return html.Span(text, className="dev")


#: The visibility store as a triggered prop id (assets/visibility.js writes it).
VISIBLE_PROP = f"{ids.VISIBLE}.data"


def draws(visible: Any, *views: str) -> list[bool]:
    """Per view, whether to draw it now: views off screen wait until they come into view.

    When only the visibility fired, only the views that came into view out of
    date are drawn (in full: a view drawn after a pause never gets a patch).
    """
    vis = visibility(visible)
    only = set(ctx.triggered_prop_ids) == {VISIBLE_PROP}
    return [vis.draws(v, only) for v in views]


def export_name(r: Restored) -> str:
    """The part of a CSV file name that says which inputs it holds."""
    road = r.road
    return f"y01-{road.y01:g}_y02-{road.y02:g}_omega-{road.omega:g}_{r.token}"


def caption(view: str, text: str) -> html.P:
    """A view's one-line "what you see" caption (under its figure)."""
    return html.P(text, id={"type": ids.CAPTION, "index": view}, className="caption")


def omega_of_click(click: Any) -> float | None:
    """The frequency of a clicked point (``clickData`` of a graph), to 0.01 rad/s, or None.

    Anything but a point with a finite ``x`` inside the omega slider's range
    (the browser may send anything) gives None.
    """
    points = click.get("points") if isinstance(click, dict) else None
    if not isinstance(points, list) or not points or not isinstance(points[0], dict):
        return None
    x = points[0].get("x")
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        return None
    spec = SLIDER_SPECS[ids.OMEGA]
    x = round(float(x), 2)
    return x if spec.lo <= x <= spec.hi else None


@dataclass(frozen=True)
class Start:
    """How the run of a ``time`` store starts, in words.

    Parameters
    ----------
    label : str
        for the figures: "from rest", "on the period-2 orbit", ...
    status : str
        for the status line.
    detail : str
        the orbit search's own message (a tooltip), or "".
    steady : bool
        the whole run is steady (it starts on the orbit or on the settled motion).
    period : int or None
        the period of the orbit it starts on [road periods], if it does.
    """

    label: str
    status: str
    detail: str = ""
    steady: bool = False
    period: int | None = None


def run_start(r: Restored) -> Start:
    """How the run of the ``time`` store ``r`` starts (its orbit from the cache for a steady start)."""
    if r.start != "steady":
        return Start("from rest", "start: from rest")
    orbit = compute.start_orbit(r.vehicle, r.road).result
    if orbit.period is not None:
        n = orbit.period
        return Start(f"on the period-{n} orbit", f"start: on the stable period-{n} orbit (steady state)",
                     orbit.message, True, n)
    return Start("from the settled motion (no periodic orbit found)",
                 "start: no stable periodic orbit found — from the settled motion instead",
                 orbit.message, True)


def baseline_run(base: Baseline | None, r: Restored) -> Any:
    """The pinned baseline's time response with the duration and start of the ``time`` store ``r``
    (through the cache), or None: none pinned, or not computable."""
    if base is None:
        return None
    try:
        return recall(compute.time_response, base.vehicle, base.road, r.t_end, r.start)
    except ValueError:
        return None
