"""The time-response view (Figs. 2-4): its card, its figure and status line, its CSV export.

A run starts from rest (the paper) or, with ``start=steady``, on the
converged steady state (:func:`halfcar.periodic_orbit`; where no periodic
orbit is found, on the settled motion, and the status line says so).  Its
redraw callback :func:`on_time` also draws the phase portraits (:mod:`.phase`):
both show the same simulation, so they come in one request.
"""

from __future__ import annotations

from typing import Any

from dash import Input, Output, State, callback, ctx, dcc, html, no_update

from ...figures.theme import message_figure
from ...figures.time import time_response_figure
from .. import compute, ids
from ..export import csv_download
from ..state import StoreError, restore
from .base import (
    VISIBLE_PROP,
    Change,
    View,
    baseline_of,
    baseline_run,
    cache_text,
    draws,
    export_name,
    message_for,
    ms,
    restore_all,
    run_start,
    status_error,
    tag,
    theme_of,
    token_of,
)
from .phase import phase_view

__all__ = ["SCREEN_POINTS", "VIEW", "on_download_time", "on_time", "time_csv", "time_view"]

#: Most points of one on-screen time trace (min/max buckets keep the peaks; the CSV has every sample).
SCREEN_POINTS = 600


def time_view(sub: dict | None, present: Any = False, draw: bool = True, base: Any = None
              ) -> tuple[Any, list]:
    """The time-response figure (Fig. 4 planes) and the time part of the status line.

    ``sub`` is the ``time`` sub-store (vehicle, road, t_end); with ``draw``
    False the figure is not built (``no_update``), only the status.  ``base``
    is the pinned baseline (``ids.BASELINE``): its run, with the same duration
    and start, is drawn as a ghost.
    """
    theme = theme_of(present)
    pairs = ((sub, "time"),)
    try:
        (r,) = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, "Time response", theme), status_error(exc)
    b = baseline_of(base)
    tok = token_of(r, theme=theme, base=b)
    try:
        start = run_start(r)
        got = compute.time_response(r.vehicle, r.road, r.t_end, r.start)
    except ValueError as exc:
        msg = f"Time response not computed: {exc}"
        return tag(message_figure(msg, "Time response", theme), tok), [
            html.Span(msg, className="error")
        ]
    resp = got.result
    n1, n2 = resp.lift_offs(1), resp.lift_offs(2)
    a1, a2 = resp.airborne_fraction(1), resp.airborne_fraction(2)
    parts = [
        html.Span(
            f"Time response ({resp.t[-1]:g} s): {ms(got.seconds)}, {cache_text(got.hit)}",
            className="item dev",
        ),
        html.Span(start.status, title=start.detail, className="item start"),
        html.Span(f"lift-offs: left {n1}, right {n2} on the sine road",
                  className="item lift" if n1 + n2 else "item",
                  title="a lift-off: the tyre extends past its static compression x_T, so it no longer "
                        "touches the road (indicator I = ±0.05 in the time response). Counted on the time "
                        "response's sine road (y0, ω, lag); the ride view's table has the flights on the "
                        "road selected there"),
        html.Span(f"airborne: left {a1:.1%}, right {a2:.1%}", className="item",
                  title="the share of the run each wheel spends in the air"),
    ]
    if not resp.airborne.any() and n1 + n2 == 0:  # (a run may start with a wheel already in the air)
        parts.append(html.Span("both wheels stay on the road", className="item ok"))
    if not draw:
        return no_update, parts
    fig = time_response_figure(resp, theme, max_points=SCREEN_POINTS, start=start.label,
                               baseline=baseline_run(b, r))
    return tag(fig, tok), parts


def time_csv(store: dict | None) -> dict | None:
    """The current time response as a CSV download (full resolution), or None if invalid."""
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    try:
        resp = compute.time_response(r.vehicle, r.road, r.t_end, r.start).result
    except ValueError:
        return None
    return csv_download(resp.columns(), f"halfcar_time_{export_name(r)}.csv", r.vehicle, r.road,
                        duration=f"{r.t_end!r} s, {resp.t.size} samples",
                        start="from rest (static equilibrium)" if r.start == "rest"
                        else "on the steady state (halfcar.periodic_orbit)")


def _update(change: Change) -> dict[str, Any]:
    """A new simulation: the status always, the figure when on screen (also in a new display mode)."""
    if not change.redraw(("time", "base")):
        return {}
    fig, status = time_view(change.subs["time"], change.present, draw=change.draw["time"], base=change.base)
    if "time" not in change.changed:  # only the display mode or the baseline changed
        status = no_update
    return {"time": fig, "status_time": status}


def _tools() -> list:
    return [
        html.Button(
            "Download time response (CSV)", id=ids.DOWNLOAD_TIME_BTN, n_clicks=0, className="download",
            title="every sample of the run (at least 400 per second and 64 per road period): t, x, "
                  "phi [rad], x1, x2, their rates, xr1, xr2, I1, I2 — the CLI's simulate columns",
        )
    ]


def _extra() -> list:
    return [dcc.Download(id=ids.DOWNLOAD_TIME)]


#: What the view shows, in one line under it.
CAPTION = (
    "What you see: the road under each wheel (dotted) and the wheel's motion; below each wheel its "
    "indicator I (eqs. 11–12): 0 while the tyre touches the road, ±0.05 while the wheel is in the air "
    "(shaded); at the bottom the body's bounce x and its roll φ (in degrees, right axis). The line "
    "moving across the plots is the time the car drawing shows."
)

VIEW = View(
    key="time",
    label="Time response",
    stores=("time",),
    outputs={"time": (ids.FIG_TIME, "figure"), "status_time": (ids.STATUS_TIME, "children")},
    update=_update,
    tools=_tools,
    extra=_extra,
    status=ids.STATUS_TIME,
    height=700,
    narrow_height=760,
    caption=CAPTION,
    companion="car",
    ghost=True,
)


@callback(
    Output(ids.FIG_TIME, "figure"),
    Output(ids.STATUS_TIME, "children"),
    Output(ids.FIG_PHASE, "figure"),
    Input(ids.PHASE_PAIR, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_TIME, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_time(pair, visible, sub, present, base=None):
    """Time response and phase portraits in one request: they share the simulation.

    The status line is always up to date (it is always on screen); the figures only when on screen.
    """
    draw_time, draw_phase = draws(visible, "time", "phase")
    triggered = set(ctx.triggered_prop_ids)
    if triggered == {f"{ids.PHASE_PAIR}.value"}:  # only the pair changed
        return no_update, no_update, phase_view(sub, pair, present, base) if draw_phase else no_update
    if triggered == {VISIBLE_PROP} and not (draw_time or draw_phase):
        return no_update, no_update, no_update
    fig, status = time_view(sub, present, base=base)
    if triggered == {VISIBLE_PROP}:
        status = no_update
    return (
        fig if draw_time else no_update,
        status,
        phase_view(sub, pair, present, base) if draw_phase else no_update,
    )


@callback(
    Output(ids.DOWNLOAD_TIME, "data"),
    Input(ids.DOWNLOAD_TIME_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_time(_n, store):
    return time_csv(store) or no_update
