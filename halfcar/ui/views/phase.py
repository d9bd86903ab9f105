"""The phase-portrait view (Figs. 5-6): its card with the pair selector, and its figure.

The figure is redrawn by :func:`.time.on_time`, in the same request as the
time response: both show the same simulation (the ``time`` sub-store).
With a steady start on a periodic orbit, (a, b) show that one orbit, finely
sampled (:func:`..compute.orbit_run`), and the helices the run.
"""

from __future__ import annotations

from typing import Any

from dash import dcc, html

from ...figures.phase import phase_portrait_figure
from ...figures.theme import message_figure
from .. import compute, ids
from ..state import DEFAULTS, HELP, PHASE_PAIRS, StoreError
from .base import (
    Change,
    View,
    baseline_of,
    baseline_run,
    message_for,
    recall,
    restore_all,
    run_start,
    tag,
    theme_of,
    token_of,
)

__all__ = ["VIEW", "phase_view"]


def phase_view(sub: dict | None, pair: str = "wheels", present: Any = False, base: Any = None):
    """The phase-portrait figure (Figs. 5-6) from the ``time`` sub-store (the pinned ``base`` a ghost)."""
    theme = theme_of(present)
    pairs = ((sub, "time"),)
    try:
        (r,) = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, "Phase portraits", theme)
    b = baseline_of(base)
    tok = token_of(r, theme=theme, base=b)
    try:
        start = run_start(r)
        resp = compute.time_response(r.vehicle, r.road, r.t_end, r.start).result
    except ValueError as exc:
        return tag(message_figure(f"Not computed: {exc}", "Phase portraits", theme), tok)
    pair = pair if pair in PHASE_PAIRS else "wheels"
    window_from = 0.0 if start.steady else None  # a run started on its steady state is steady from t = 0
    one = compute.orbit_run(r.vehicle, r.road) if start.period is not None else None
    orbit = one.result if one is not None else None
    b_run = baseline_run(b, r)
    b_orbit, b_from = None, None
    if b_run is not None and r.start == "steady":  # the baseline's steady window, as for the current one
        b_from = 0.0
        b_orbit = recall(_orbit_run, b.vehicle, b.road)
    fig = phase_portrait_figure(resp, pair, theme, start=start.label, window_from=window_from, orbit=orbit,
                                orbit_label=f"one period-{start.period} orbit", baseline=b_run,
                                baseline_orbit=b_orbit, baseline_from=b_from)
    return tag(fig, tok)


class _Found:
    """:func:`..compute.orbit_run`'s answer with a ``result`` always (None: no orbit), for :func:`recall`."""

    def __init__(self, got):
        self.result = got.result if got is not None else None


def _orbit_run(vehicle, road) -> _Found:
    return _Found(compute.orbit_run(vehicle, road))


def _update(change: Change) -> dict[str, Any]:
    """A new simulation (or display mode): the figure when on screen."""
    if not change.redraw(("time", "base")) or not change.draw["phase"]:
        return {}
    return {"phase": phase_view(change.subs["time"], change.values.get(ids.PHASE_PAIR), change.present,
                                change.base)}


def _tools() -> list:
    return [
        html.Div(title=HELP[ids.PHASE_PAIR], children=dcc.RadioItems(
            id=ids.PHASE_PAIR,
            value=DEFAULTS[ids.PHASE_PAIR],
            inline=True,
            options=[
                {"label": " wheels x1, x2 (Fig. 5)", "value": "wheels"},
                {"label": " body x, roll φ (Fig. 6)", "value": "body"},
            ],
        ))
    ]


VIEW = View(
    key="phase",
    label="Phase portraits",
    stores=("time",),
    outputs={"phase": (ids.FIG_PHASE, "figure")},
    update=_update,
    tools=_tools,
    height=800,
    narrow_height=1400,
    caption=("What you see: (a, b) each coordinate's velocity against its position once the motion has "
             "settled — an ellipse while the wheels stay on the road, a distorted loop (several, for "
             "period n) when they leave it; (c, d) the same from the start, unrolled along time: the "
             "helix shows the transient dying out. Drag a helix to turn it; the view is kept."),
    ghost=True,
)
