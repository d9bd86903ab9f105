"""The frequency-response view: the steady state with lift-off, its card, status line and CSV exports.

The figure is :func:`~halfcar.figures.steady.steady_response_figure`: the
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

A new car takes the steady sweep ~0.65 s, too long for the state callback's
answer, so the view answers in two steps:

1. the answer to the change (:func:`freq_view` with ``quick``) draws what
   the cache has and what is cheap: the linear response to the road (closed
   form), S, the current-omega lines, the baseline's ghost if cached, and
   says what is still computing ("steady state with lift-off: computing…",
   in the figure and in the status line).  Such a figure carries the token
   of its inputs and ``layout.meta.filling``, and the answer writes a
   request (``ids.FREQ_FILL``: that token, the overlay);
2. the request starts :func:`on_freq_fill` (:func:`freq_fill`), a Dash
   background job in a process of its own at low priority (the workers go
   on answering slider moves; a newer request ends it), which computes the
   full figure and status -- unless the stores it reads are no longer the
   request's (a newer change: it answers nothing) -- into
   ``ids.FREQ_FILLED``; the page paints it only if the figure it expects
   then is still that one (assets/freqfill.js compares the tokens: a fill
   for an older car is dropped; one that only the current point has moved
   past is painted with its omega lines moved).

When the cache has everything, the first answer is the full figure and
nothing follows.
"""

from __future__ import annotations

import time
from typing import Any

from dash import (
    ClientsideFunction,
    Input,
    Output,
    Patch,
    State,
    callback,
    clientside_callback,
    dcc,
    html,
    no_update,
)

from ...analysis.bifurcation import NoSteadyState, check_damped
from ...figures.frequency import FREQ_OMEGA_SHAPES
from ...figures.steady import steady_response_figure
from ...figures.theme import message_figure
from .. import compute, ids
from ..baseline import recall_cached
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
from .jobs import job_process

__all__ = ["CAPTION", "COMPUTING", "VIEW", "fill_request", "freq_fill", "freq_view", "on_download_sweep",
           "on_download_window", "on_freq", "on_freq_click", "on_freq_fill", "sweep_csv", "window_csv"]

#: The line language of the figure, said once under it.
CAPTION = (
    "What you see: blue solid — linear, wheels always on the road; dashed — the steady state with "
    "lift-off a slow upward sweep settles on, coloured by period (red 1, orange 2, purple 4, brown 8, "
    "pink 16; thin: its peak in each of its road periods); red dotted — the period-1 orbit where it is "
    "unstable; clouds — no periodic steady state (near-black: chaotic; grey: not); black symbols — "
    "bifurcations (hover). S, the separation point: the lowest ω at which a run from rest lifts a wheel. "
    "Onset: the lowest ω at which the settled (steady) motion lifts one. For a new car the linear curve "
    "and S come first, the steady state a moment later. Click to set ω."
)
#: What the quick answer can still be waiting for, in words (the figure's note, the status line).
STEADY_TEXT = "steady state with lift-off"
WINDOW_TEXT = "the paper's window measurement"
BASELINE_TEXT = "the baseline's steady state"
SEPARATION_TEXT = "the separation point S"
#: Said of whatever is still being computed.
COMPUTING = "computing…"
TITLE = "Frequency response"
#: The note over the plots of a car that has no steady state (undamped).
NO_STEADY_STATE = "No steady state without damping (c = 0): nothing settles"
#: How often the page asks whether the fill is done [ms] (it takes ~0.2-2 s; each ask is a request).
FILL_POLL_MS = 250


def freq_view(
    sweep_sub: dict | None,
    point: dict | None,
    present: Any = False,
    point_only: bool = False,
    draw: bool = True,
    show_window: Any = False,
    base: Any = None,
    quick: bool = False,
) -> tuple[Any, Any]:
    """The steady-state frequency-response figure and the sweep part of the status line.

    With ``point_only`` (only the current point moved) the answer is a
    :class:`dash.Patch` moving the current-omega lines, and no status change;
    with ``draw`` False only the status (the figure is ``no_update``, and the
    steady sweep is not computed).  ``show_window`` (a checklist value or a
    bool) overlays the paper's window measurement.  ``base`` is the pinned
    baseline (``ids.BASELINE``): its sweeps (from the cache once computed) are
    drawn as ghosts.

    With ``quick`` no sweep is computed: what the cache lacks (the steady
    sweep, the window sweep of the overlay, the baseline's steady sweep, S on a
    road with a left-right lag) is left out and said to be computing, the
    linear response to the road drawn in place of the steady state; such a
    figure carries ``layout.meta.filling`` (:func:`fill_request` asks for the
    rest).  When the cache has it all, the figure is the full one.
    """
    theme = theme_of(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw_in, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme), status_error(exc)
    b = baseline_of(base)
    tok = token_of(sw_in, pt, theme=theme, base=b)
    omega = pt.omega
    if point_only:
        patch = Patch()
        for i in FREQ_OMEGA_SHAPES:
            patch["layout"]["shapes"][i]["x0"] = omega
            patch["layout"]["shapes"][i]["x1"] = omega
        patch["layout"]["meta"]["token"] = tok  # a quick figure stays one (`filling` is kept)
        return patch, no_update
    road = (sw_in.vehicle, sw_in.y01, sw_in.y02, sw_in.phase)
    try:
        got = compute.cached_separation_point(*road) if quick and draw else compute.separation_point(*road)
    except ValueError as exc:
        msg = f"Sweep not computed: {exc}"
        return tag(message_figure(msg, TITLE, theme), tok), [html.Span(msg, className="error")]
    S = got.result if got is not None else None
    s_time = ms(got.seconds) if got is not None else COMPUTING
    head = f"Sweep ({compute.OMEGA_POINTS} frequencies): S {s_time}"
    s_part = _separation_item(S) if got is not None else _pending_item(SEPARATION_TEXT)
    if not draw:  # off screen: S, and the steady onset if the cache has the steady state (nothing computed)
        try:
            st = compute.cached_steady_sweep(*road)
        except (ValueError, RuntimeError):
            st = None
        onset = [_onset_item(st.result.steady_onset)] if st is not None else []
        return no_update, [html.Span(f"{head}, {cache_text(got.hit)}", className="item dev"), s_part, *onset]
    overlay = checked(show_window)
    try:
        check_damped(sw_in.vehicle)
        absent = None
    except NoSteadyState as exc:  # nothing to compute: the linear response, and the window if asked
        absent = f"Steady-state response not computed: {exc}"
    try:
        if absent is not None:
            st, linear = None, compute.linear_road(*road).result
            win = (compute.cached_sweep(*road) if quick else compute.sweep(*road)) if overlay else None
        elif quick:
            st, win = compute.cached_steady_sweep(*road), compute.cached_sweep(*road) if overlay else None
            linear = compute.linear_road(*road).result if st is None else None
        else:
            st, win = compute.steady_sweep(*road), compute.sweep(*road) if overlay else None
            linear = None
    except (ValueError, RuntimeError) as exc:  # RuntimeError: the period-1 continuation broke down
        msg = f"Steady-state response not computed: {exc}"
        return tag(message_figure(msg, TITLE, theme), tok), [
            html.Span(f"{head}, {cache_text(got is not None and got.hit)}", className="item dev"), s_part,
            html.Span(msg, className="item error"),
        ]
    b_steady, b_separation, b_missing = _baseline_sweeps(b, quick)
    pending = [text for text, missing in ((STEADY_TEXT, st is None and absent is None),
                                          (SEPARATION_TEXT, got is None),
                                          (WINDOW_TEXT, overlay and win is None), (BASELINE_TEXT, b_missing))
               if missing]
    times = [head] + [f"{what} {ms(c.seconds)}" for what, c in (("steady state", st), ("window", win))
                      if c is not None]
    hit = all(c.hit for c in (got, st, win) if c is not None)
    if st is not None:
        steady_item = _onset_item(st.result.steady_onset)
    elif absent is not None:
        steady_item = html.Span(absent, className="item error")
    else:
        steady_item = _pending_item(STEADY_TEXT)
    parts = [html.Span(", ".join([*times, cache_text(hit)]), className="item dev"), s_part, steady_item,
             *(_pending_item(text) for text in pending if text in (WINDOW_TEXT, BASELINE_TEXT))]
    fig = steady_response_figure(
        st.result if st is not None else None, win.result if win is not None else None, sw_in.vehicle, omega,
        theme, ROLLOVER_DEG, show_window=overlay, separation=S, baseline=b_steady,
        baseline_separation=b_separation, linear=linear, pending=pending, separation_known=got is not None,
        absent=NO_STEADY_STATE if absent is not None else None)
    tag(fig, tok)
    if pending:
        fig.layout.meta = {"token": tok, "filling": True}
    return fig, parts


def _baseline_sweeps(b: Any, quick: bool) -> tuple[Any, float | None, bool]:
    """The pinned baseline's steady sweep and S (through :func:`recall`), and whether they are missing.

    With ``quick`` they are only what the cache has: ``(None, None, True)`` when it lacks one.
    """
    if b is None:
        return None, None, False
    args = (b.vehicle, b.road.y01, b.road.y02, b.road.phase)
    try:
        if not quick:
            return recall(compute.steady_sweep, *args), recall(compute.separation_point, *args), False
        found, steady = recall_cached(compute.steady_sweep, compute.cached_steady_sweep, *args)
        found_s, separation = recall_cached(compute.separation_point, compute.cached_separation_point, *args)
    except (ValueError, RuntimeError):
        return None, None, False
    if not (found and found_s):
        return None, None, True
    return steady, separation, False


def _separation_item(S: float | None) -> html.Span:
    return html.Span(
        f"separation point S (first lift-off from rest): ω = {S:.1f} rad/s" if S is not None
        else f"no separation on 1{DASH}100 rad/s",
        className="item",
        title="S: the lowest road frequency at which a run from rest (the paper's measurement) lifts a wheel",
    )


def _onset_item(onset: float | None) -> html.Span:
    return html.Span(f"steady onset: ω = {onset:.1f} rad/s" if onset is not None
                     else f"the steady orbit stays on the road on 1{DASH}100 rad/s", className="item",
                     title="the steady onset: the lowest road frequency at which the settled periodic motion "
                           "lifts a wheel (it grazes the road there)")


def _pending_item(what: str) -> html.Span:
    return html.Span(f"{what}: {COMPUTING}", className="item pending",
                     title="computed now, after the rest of the answer: it replaces this in a moment")


def fill_request(fig: Any, show_window: Any) -> Any:
    """The request for the rest of a quick figure (``ids.FREQ_FILL``'s data), or ``no_update``.

    A figure that carries ``layout.meta.filling`` (:func:`freq_view` with ``quick``) gets
    ``{"token": its token, "window": the overlay, "at": time}``; anything else (a full figure,
    a message, a patch, ``no_update``) needs nothing.
    """
    if isinstance(fig, Patch) or fig is no_update:
        return no_update
    meta = fig.layout.meta
    if not meta or not meta.get("filling"):
        return no_update
    return {"token": meta["token"], "window": checked(show_window), "at": time.time()}


def freq_fill(
    request: Any,
    sweep_sub: dict | None,
    point: dict | None,
    present: Any = False,
    show_window: Any = False,
    base: Any = None,
) -> Any:
    """The second step of a quick figure: the full figure and status line, or ``no_update`` if stale.

    Parameters
    ----------
    request : dict
        ``ids.FREQ_FILL``'s data (:func:`fill_request`); from the browser, so possibly forged.
    sweep_sub, point, present, show_window, base
        the stores and controls as they are now (as for :func:`freq_view`).

    Returns
    -------
    dict or no_update
        ``no_update`` when the stores are no longer those of the request (a newer change has its
        own answer) or the request is not one; else ``{"token", "head", "tail", "window",
        "omega_shapes", "figure", "status"}``: the figure and status of :func:`freq_view` (a
        message figure if the sweep cannot be computed), its token, the parts of it before and
        after the current point's token and the indices of the current-omega lines (so that the
        page can paint it after a move of omega alone, assets/freqfill.js).
    """
    if not isinstance(request, dict) or not isinstance(request.get("token"), str):
        return no_update
    theme = theme_of(present)
    try:
        sw_in, pt = restore_all((sweep_sub, "sweep"), (point, "point"))
    except StoreError:
        return no_update  # the state callback shows the message itself
    tok = token_of(sw_in, pt, theme=theme, base=baseline_of(base))
    overlay = checked(show_window)
    if request["token"] != tok or request.get("window") is not overlay:
        return no_update
    fig, status = freq_view(sweep_sub, point, present, show_window=overlay, base=base)
    head = f"{sw_in.token}:"
    return {"token": tok, "head": head, "tail": tok[len(head) + len(pt.token):], "window": overlay,
            "omega_shapes": list(FREQ_OMEGA_SHAPES), "figure": fig, "status": status}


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
    """A new sweep: the status always, the figure when on screen; a new point alone: a patch if it will do.

    The figure is the quick one (:func:`freq_view` with ``quick``): with the request for the rest
    when the cache lacks something.
    """
    subs = change.subs
    window = change.values.get(ids.WINDOW)
    if "sweep" in change.changed:
        fig, status = freq_view(subs["sweep"], subs["point"], change.present, draw=change.draw["freq"],
                                show_window=window, base=change.base, quick=True)
        return {"freq": fig, "status_sweep": status, "freq_fill": fill_request(fig, window)}
    if ("mode" in change.changed or "base" in change.changed) and change.draw["freq"]:
        fig, _ = freq_view(subs["sweep"], subs["point"], change.present, show_window=window, base=change.base,
                           quick=True)
        return {"freq": fig, "freq_fill": fill_request(fig, window)}
    if "point" in change.changed and change.draw["freq"]:
        point_only = change.fresh["freq"]
        fig, _ = freq_view(subs["sweep"], subs["point"], change.present, point_only=point_only,
                           show_window=window, base=change.base, quick=True)
        return {"freq": fig} if point_only else {"freq": fig, "freq_fill": fill_request(fig, window)}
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
    return [dcc.Download(id=ids.DOWNLOAD_SWEEP), dcc.Download(id=ids.DOWNLOAD_WINDOW),
            dcc.Store(id=ids.FREQ_FILL), dcc.Store(id=ids.FREQ_FILLED)]


VIEW = View(
    key="freq",
    label="Frequency response",
    stores=("sweep", "point"),
    outputs={"freq": (ids.FIG_FREQ, "figure"), "status_sweep": (ids.STATUS_SWEEP, "children"),
             "freq_fill": (ids.FREQ_FILL, "data")},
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
    Output(ids.FREQ_FILL, "data", allow_duplicate=True),
    Input(ids.WINDOW, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_freq(window, visible, sweep_sub, point, present, base=None):
    """Redraw on an overlay change, or when the view comes into view out of date (quick, then filled).

    (The state callback draws the rest.)
    """
    (draw,) = draws(visible, "freq")
    if not draw:
        return no_update, no_update, no_update
    fig, status = freq_view(sweep_sub, point, present, show_window=window, base=base, quick=True)
    return fig, status, fill_request(fig, window)


@callback(
    Output(ids.FREQ_FILLED, "data"),
    Input(ids.FREQ_FILL, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    State(ids.WINDOW, "value"),
    background=True,
    interval=FILL_POLL_MS,
    prevent_initial_call=True,
)
def on_freq_fill(request, sweep_sub, point, present, base, window):
    """The steady state after the quick answer (see :func:`freq_fill`); the page paints it if still wanted.

    A background job at low priority, in a job slot (:func:`~.jobs.job_process`):
    the server's workers go on answering slider moves meanwhile, and a newer
    request ends it (the page names the job it replaces).
    """
    with job_process():
        return freq_fill(request, sweep_sub, point, present, window, base)


# the fill reaches the figure and the status line only if the page still expects it (assets/freqfill.js)
clientside_callback(
    ClientsideFunction(namespace="freq", function_name="fill"),
    Output(ids.FIG_FREQ, "figure", allow_duplicate=True),
    Output(ids.STATUS_SWEEP, "children", allow_duplicate=True),
    Input(ids.FREQ_FILLED, "data"),
    State(ids.VIEW_TOKENS, "children"),
    State(ids.STORE_POINT, "data"),
    State(ids.WINDOW, "value"),
    prevent_initial_call=True,
)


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
