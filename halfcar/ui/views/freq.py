"""The frequency-response view (Figs. 9-13): its card, its figure and status line, its CSV export.

When only the current point moves, the figure gets a :class:`dash.Patch`
moving its current-omega lines instead of a new figure.
"""

from __future__ import annotations

from typing import Any

from dash import Input, Output, Patch, State, callback, dcc, html, no_update

from ...figures.frequency import FREQ_OMEGA_SHAPES, frequency_response_figure
from ...figures.theme import message_figure
from .. import compute, ids
from ..export import columns_to_csv
from ..state import ROLLOVER_DEG, StoreError, restore
from .base import (
    DASH,
    Change,
    View,
    cache_text,
    draws,
    export_name,
    message_for,
    ms,
    restore_all,
    status_error,
    tag,
    theme_of,
    token_of,
)

__all__ = ["VIEW", "freq_view", "on_download_sweep", "on_freq", "sweep_csv"]


def freq_view(
    sweep_sub: dict | None,
    point: dict | None,
    present: Any = False,
    point_only: bool = False,
    draw: bool = True,
) -> tuple[Any, Any]:
    """The frequency-response figure (Figs. 9-13) and the sweep part of the status line.

    With ``point_only`` (only the current point moved) the answer is a
    :class:`dash.Patch` moving the current-omega lines, and no status change;
    with ``draw`` False only the status (the figure is ``no_update``).
    """
    theme = theme_of(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw_in, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, "Frequency response", theme), status_error(exc)
    tok = token_of(sw_in, pt)
    omega = pt.omega
    if point_only:
        patch = Patch()
        for i in FREQ_OMEGA_SHAPES:
            patch["layout"]["shapes"][i]["x0"] = omega
            patch["layout"]["shapes"][i]["x1"] = omega
        patch["layout"]["meta"] = {"token": tok}
        return patch, no_update
    try:
        got = compute.sweep(sw_in.vehicle, sw_in.y01, sw_in.y02)
    except ValueError as exc:
        msg = f"Sweep not computed: {exc}"
        return tag(message_figure(msg, "Frequency response", theme), tok), [
            html.Span(msg, className="error")
        ]
    sw = got.result
    S = sw.separation_omega
    parts = [
        html.Span(
            f"Sweep ({len(sw.omega)} frequencies): {ms(got.seconds)}, {cache_text(got.hit)}",
            className="item",
        ),
        html.Span(
            f"separation point S: ω = {S:.1f} rad/s"
            if S is not None
            else f"no separation on 1{DASH}100 rad/s",
            className="item",
        ),
    ]
    if not draw:
        return no_update, parts
    fig = frequency_response_figure(sw, sw_in.vehicle, omega, theme, ROLLOVER_DEG)
    return tag(fig, tok), parts


def sweep_csv(store: dict | None) -> dict | None:
    """The current sweep as a CSV download, or None if invalid."""
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    sw = compute.sweep(r.vehicle, r.road.y01, r.road.y02).result
    return dcc.send_string(columns_to_csv(sw.columns()), f"halfcar_sweep_{export_name(r)}.csv")


def _update(change: Change) -> dict[str, Any]:
    """A new sweep: the status always, the figure when on screen; a new point alone: a patch if it will do."""
    subs = change.subs
    if "sweep" in change.changed:
        fig, status = freq_view(subs["sweep"], subs["point"], change.present, draw=change.draw["freq"])
        return {"freq": fig, "status_sweep": status}
    if "point" in change.changed and change.draw["freq"]:
        point_only = change.fresh["freq"]
        return {"freq": freq_view(subs["sweep"], subs["point"], change.present, point_only=point_only)[0]}
    return {}


def _tools() -> list:
    return [html.Button("Download sweep (CSV)", id=ids.DOWNLOAD_SWEEP_BTN, n_clicks=0, className="download")]


def _extra() -> list:
    return [dcc.Download(id=ids.DOWNLOAD_SWEEP)]


VIEW = View(
    key="freq",
    label="Frequency response",
    stores=("sweep", "point"),
    outputs={"freq": (ids.FIG_FREQ, "figure"), "status_sweep": (ids.STATUS_SWEEP, "children")},
    update=_update,
    tools=_tools,
    extra=_extra,
    status=ids.STATUS_SWEEP,
)


@callback(
    Output(ids.FIG_FREQ, "figure"),
    Output(ids.STATUS_SWEEP, "children"),
    Input(ids.PRESENT, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    prevent_initial_call=True,
)
def on_freq(present, visible, sweep_sub, point):
    """Redraw on a theme change or when the view comes into view out of date (the state draws the rest)."""
    (draw,) = draws(visible, "freq")
    if not draw:
        return no_update, no_update
    return freq_view(sweep_sub, point, present)


@callback(
    Output(ids.DOWNLOAD_SWEEP, "data"),
    Input(ids.DOWNLOAD_SWEEP_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_sweep(_n, store):
    return sweep_csv(store) or no_update
