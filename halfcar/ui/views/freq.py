"""The frequency-response view: the steady state with lift-off, its card, status line and CSV exports.

The figure is :func:`~halfcar.figures.frequency.steady_response_figure`: the
attractor of a slow upward sweep per frequency (:func:`halfcar.steady_sweep`),
the unstable period-1 orbit, the non-periodic clouds and the bifurcations;
the paper's window measurement (:func:`halfcar.sweep`) is an optional
overlay (``window=1`` in the URL), computed only for it.  The steady sweep is
computed only when the view is drawn; the status line always has the window
sweep's separation point S, found without the sweep
(:func:`halfcar.analysis.separation_point`, the same grid frequency).
Clicking the figure sets omega.  When only the current point moves, the
figure gets a :class:`dash.Patch` moving its current-omega lines instead of
a new figure.
"""

from __future__ import annotations

from typing import Any

from dash import Input, Output, Patch, State, callback, dcc, html, no_update

from ...figures.frequency import FREQ_OMEGA_SHAPES, steady_response_figure
from ...figures.theme import message_figure
from .. import compute, ids
from ..export import csv_download
from ..state import DEFAULTS, HELP, ROLLOVER_DEG, StoreError, checked, restore
from .base import (
    DASH,
    Change,
    View,
    baseline_of,
    cache_text,
    draws,
    export_name,
    message_for,
    ms,
    omega_of_click,
    recall,
    restore_all,
    status_error,
    tag,
    theme_of,
    token_of,
)

__all__ = ["CAPTION", "VIEW", "freq_view", "on_download_sweep", "on_download_window", "on_freq",
           "on_freq_click", "sweep_csv", "window_csv"]

#: The line language of the figure, said once under it.
CAPTION = (
    "What you see: blue solid — linear, wheels always on the road; dashed — the steady state with "
    "lift-off a slow upward sweep settles on, coloured by period (red 1, orange 2, purple 4, brown 8, "
    "pink 16; thin: its peak in each of its road periods); red dotted — the period-1 orbit where it is "
    "unstable; grey cloud — no periodic steady state (dark: chaotic); black symbols — bifurcations "
    "(hover). S, the separation point: the lowest ω at which a run from rest lifts a wheel. Onset: the "
    "lowest ω at which the settled (steady) motion lifts one. Click to set ω."
)


def freq_view(
    sweep_sub: dict | None,
    point: dict | None,
    present: Any = False,
    point_only: bool = False,
    draw: bool = True,
    show_window: Any = False,
    base: Any = None,
) -> tuple[Any, Any]:
    """The steady-state frequency-response figure and the sweep part of the status line.

    With ``point_only`` (only the current point moved) the answer is a
    :class:`dash.Patch` moving the current-omega lines, and no status change;
    with ``draw`` False only the status (the figure is ``no_update``, and the
    steady sweep is not computed).  ``show_window`` (a checklist value or a
    bool) overlays the paper's window measurement.  ``base`` is the pinned
    baseline (``ids.BASELINE``): its sweeps (from the cache once computed) are
    drawn as ghosts.
    """
    theme = theme_of(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw_in, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, "Frequency response", theme), status_error(exc)
    b = baseline_of(base)
    tok = token_of(sw_in, pt, theme=theme, base=b)
    omega = pt.omega
    if point_only:
        patch = Patch()
        for i in FREQ_OMEGA_SHAPES:
            patch["layout"]["shapes"][i]["x0"] = omega
            patch["layout"]["shapes"][i]["x1"] = omega
        patch["layout"]["meta"] = {"token": tok}
        return patch, no_update
    try:
        got = compute.separation_point(sw_in.vehicle, sw_in.y01, sw_in.y02, sw_in.phase)
    except ValueError as exc:
        msg = f"Sweep not computed: {exc}"
        return tag(message_figure(msg, "Frequency response", theme), tok), [
            html.Span(msg, className="error")
        ]
    S = got.result
    head = f"Sweep ({compute.OMEGA_POINTS} frequencies): S {ms(got.seconds)}"
    s_part = html.Span(
        f"separation point S (first lift-off from rest): ω = {S:.1f} rad/s"
        if S is not None
        else f"no separation on 1{DASH}100 rad/s",
        className="item",
        title="S: the lowest road frequency at which a run from rest (the paper's measurement) lifts a wheel",
    )
    if not draw:
        return no_update, [html.Span(f"{head}, {cache_text(got.hit)}", className="item dev"), s_part]
    overlay = checked(show_window)
    try:
        st = compute.steady_sweep(sw_in.vehicle, sw_in.y01, sw_in.y02, sw_in.phase)
        win = compute.sweep(sw_in.vehicle, sw_in.y01, sw_in.y02, sw_in.phase) if overlay else None
    except (ValueError, RuntimeError) as exc:  # RuntimeError: the period-1 continuation broke down
        msg = f"Steady-state response not computed: {exc}"
        return tag(message_figure(msg, "Frequency response", theme), tok), [
            html.Span(f"{head}, {cache_text(got.hit)}", className="item dev"), s_part,
            html.Span(msg, className="item error"),
        ]
    onset = st.result.steady_onset
    window = f", window {ms(win.seconds)}" if win is not None else ""
    hit = got.hit and st.hit and (win is None or win.hit)
    parts = [
        html.Span(f"{head}, steady state {ms(st.seconds)}{window}, {cache_text(hit)}", className="item dev"),
        s_part,
        html.Span(f"steady onset: ω = {onset:.1f} rad/s" if onset is not None
                  else f"the steady orbit stays on the road on 1{DASH}100 rad/s", className="item",
                  title="the steady onset: the lowest road frequency at which the settled periodic motion "
                        "lifts a wheel (it grazes the road there)"),
    ]
    b_steady = b_separation = None
    if b is not None:
        try:
            b_steady = recall(compute.steady_sweep, b.vehicle, b.road.y01, b.road.y02, b.road.phase)
            b_separation = recall(compute.separation_point, b.vehicle, b.road.y01, b.road.y02,
                                  b.road.phase)
        except (ValueError, RuntimeError):
            b_steady = None
    fig = steady_response_figure(st.result, win.result if win is not None else None, sw_in.vehicle, omega,
                                 theme, ROLLOVER_DEG, show_window=overlay, separation=S, baseline=b_steady,
                                 baseline_separation=b_separation)
    return tag(fig, tok), parts


def sweep_csv(store: dict | None) -> dict | None:
    """The current steady-state sweep as a CSV download (``SteadySweep.columns()``), or None if invalid."""
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    try:
        st = compute.steady_sweep(r.vehicle, r.road.y01, r.road.y02, r.road.phase).result
    except (ValueError, RuntimeError):
        return None
    return csv_download(st.columns(), f"halfcar_steady_sweep_{export_name(r)}.csv", r.vehicle,
                        _sweep_road(r), response="steady (halfcar.steady_sweep)")


def window_csv(store: dict | None) -> dict | None:
    """The paper's window sweep as a CSV download (``SweepResult.columns()``), or None if invalid."""
    try:
        r = restore(store, "store")
        sw = compute.sweep(r.vehicle, r.road.y01, r.road.y02, r.road.phase).result
    except ValueError:  # StoreError is one
        return None
    return csv_download(sw.columns(), f"halfcar_window_sweep_{export_name(r)}.csv", r.vehicle, _sweep_road(r),
                        response="window (halfcar.sweep: peak over the second half of a run from rest)")


def _sweep_road(r: Any) -> str:
    """The road of a sweep on the dashboard's grid, in words (for the CSV header)."""
    return (f"harmonic, y01 = {r.road.y01!r} m, y02 = {r.road.y02!r} m, phase = {r.road.phase!r} rad, omega "
            f"{compute.OMEGA_MIN:g}-{compute.OMEGA_MAX:g} rad/s ({compute.OMEGA_POINTS} frequencies)")


def _update(change: Change) -> dict[str, Any]:
    """A new sweep: the status always, the figure when on screen; a new point alone: a patch if it will do."""
    subs = change.subs
    window = change.values.get(ids.WINDOW)
    if "sweep" in change.changed:
        fig, status = freq_view(subs["sweep"], subs["point"], change.present, draw=change.draw["freq"],
                                show_window=window, base=change.base)
        return {"freq": fig, "status_sweep": status}
    if ("mode" in change.changed or "base" in change.changed) and change.draw["freq"]:
        fig, _ = freq_view(subs["sweep"], subs["point"], change.present, show_window=window, base=change.base)
        return {"freq": fig}
    if "point" in change.changed and change.draw["freq"]:
        point_only = change.fresh["freq"]
        fig, _ = freq_view(subs["sweep"], subs["point"], change.present, point_only=point_only,
                           show_window=window, base=change.base)
        return {"freq": fig}
    return {}


def _tools() -> list:
    return [
        html.Div(title=HELP[ids.WINDOW], children=dcc.Checklist(
            id=ids.WINDOW,
            options=[{"label": " overlay the paper's window measurement", "value": "on"}],
            value=["on"] if DEFAULTS[ids.WINDOW] else [],
            className="checklist",
        )),
        html.Button("Download steady sweep (CSV)", id=ids.DOWNLOAD_SWEEP_BTN, n_clicks=0,
                    className="download", title="the steady state per frequency (amplitudes in m and rad, "
                                                "period, stability): the CLI's sweep --response steady"),
        html.Button("Download window sweep (CSV)", id=ids.DOWNLOAD_WINDOW_BTN, n_clicks=0,
                    className="download", title="the paper's measurement per frequency (peak over the second "
                                                "half of a run from rest): the CLI's sweep"),
    ]


def _extra() -> list:
    return [dcc.Download(id=ids.DOWNLOAD_SWEEP), dcc.Download(id=ids.DOWNLOAD_WINDOW)]


VIEW = View(
    key="freq",
    label="Frequency response",
    stores=("sweep", "point"),
    outputs={"freq": (ids.FIG_FREQ, "figure"), "status_sweep": (ids.STATUS_SWEEP, "children")},
    update=_update,
    tools=_tools,
    extra=_extra,
    status=ids.STATUS_SWEEP,
    height=780,
    narrow_height=1500,
    caption=CAPTION,
    ghost=True,
)


@callback(
    Output(ids.FIG_FREQ, "figure"),
    Output(ids.STATUS_SWEEP, "children"),
    Input(ids.WINDOW, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_freq(window, visible, sweep_sub, point, present, base=None):
    """Redraw on an overlay change, or when the view comes into view out of date.

    (The state callback draws the rest.)
    """
    (draw,) = draws(visible, "freq")
    if not draw:
        return no_update, no_update
    return freq_view(sweep_sub, point, present, show_window=window, base=base)


@callback(
    Output(ids.OMEGA, "value", allow_duplicate=True),
    Input(ids.FIG_FREQ, "clickData"),
    prevent_initial_call=True,
)
def on_freq_click(click):
    """A click on the figure sets omega (the state callback follows the slider)."""
    omega = omega_of_click(click)
    return no_update if omega is None else omega


@callback(
    Output(ids.DOWNLOAD_SWEEP, "data"),
    Input(ids.DOWNLOAD_SWEEP_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_sweep(_n, store):
    return sweep_csv(store) or no_update



@callback(
    Output(ids.DOWNLOAD_WINDOW, "data"),
    Input(ids.DOWNLOAD_WINDOW_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_window(_n, store):
    return window_csv(store) or no_update
