"""The periodicity-map view: the attractor's period over (omega, y0), computed as a background job.

The map (:func:`halfcar.periodicity_map`: one upward sweep in omega per road
amplitude, the attractor classified at every cell) takes seconds, so it is
drawn like the bifurcation diagram:

* the view function (:func:`pmap_view`) draws it when the cache has every
  row of it, and otherwise the empty grid with both lift-off boundaries and
  the current point, carrying the token of its inputs, and writes a request
  (``ids.PMAP_REQUEST``) -- only while the view is on screen
  (:data:`PENDING` otherwise, so the page asks again once it is in sight);
* the request, or *Compute*, starts :func:`on_run_pmap`, a Dash background
  callback with a progress bar (rows done; the first report is written
  before any row is computed), the buttons switched while it runs and
  *Cancel*; its body is the plain function :func:`run_pmap`.  Each row goes
  into the cache on its own (:func:`..compute.periodicity_map`), so a
  cancelled map keeps the rows it finished -- *Cancel* draws them
  (:func:`on_cancel_pmap`), and so does the view until the rest is
  computed -- and a grid seen before is drawn at once.

The grid size is ``pgrid=`` in the URL (:data:`..state.PMAP_GRIDS`).
Clicking a cell sets omega and y0 (:func:`on_pmap_click`).  *Download map
(CSV)* has one row per cell, ``omega,y0,period,lyapunov,chaotic,lifts_off``,
under a header block of the vehicle and the grid.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from dash import Input, Output, Patch, State, callback, ctx, dcc, html, no_update

from ...figures.periodicity import PMAP_MARKER_TRACE, periodicity_figure
from ...figures.theme import message_figure
from ...tables import parameter_header
from .. import compute, ids
from ..export import columns_to_csv
from ..state import DEFAULTS, HELP, PMAP_GRIDS, SLIDER_SPECS, StoreError, restore
from ..state import visibility as visibility_of
from .base import Change, View, draws, message_for, ms, omega_of_click, restore_all, tag, theme_of, token_of
from .jobs import POLL_MS, SetProgress, clicked, job_controls, job_outputs, job_settings, run_job, throttled

__all__ = [
    "CAPTION",
    "PENDING",
    "POLL_MS",
    "VIEW",
    "grid_of",
    "on_cancel_pmap",
    "on_pmap",
    "on_pmap_click",
    "on_run_pmap",
    "pmap_csv",
    "pmap_view",
    "run_pmap",
    "y0_of_click",
]

TITLE = "Periodicity map"
#: The progress line once a job ended without a result.
STOPPED = "cancelled \u2014 press Compute to go on (the rows done are kept)"
#: Appended to the token of the empty map drawn before the page said the view is on screen.
PENDING = ":pending"
CAPTION = (
    "What you see: for each cell (ω, y0), what the motion settles on when ω is swept slowly upwards at "
    "that road amplitude (equal under both wheels): period 1 with the wheels on the road (white) or "
    "lifting a wheel (red), period 2, 4, 8, 16 — the period-doubling cascade — another period, or no "
    "period at all (dark grey: chaotic, the largest Lyapunov exponent λ is positive; light grey: not). "
    "Dash-dotted: the steady onset y0*, where the settled period-1 motion starts to lift a wheel; "
    "dotted: the first lift-off from rest y0_rest, lower because the transient from rest overshoots. "
    "Click a cell to set ω and y0."
)



def grid_of(value: Any) -> str:
    """The grid control's value if it is a grid size, else the default."""
    return value if isinstance(value, str) and value in PMAP_GRIDS else DEFAULTS[ids.PMAP_GRID]


def _settings() -> dict[str, int]:
    return {"settle": compute.PMAP_SETTLE, "samples": compute.PMAP_SAMPLES}


def _unfinished(vehicle, pt, size: str, theme, state: str, rows) -> Any:
    """The map as far as the cache has it (``rows``: :func:`..compute.cached_map_rows`), else the empty grid.

    ``state`` says why it is unfinished (:func:`_waiting_text`).  The boundaries are
    drawn only if the cache has them (a new vehicle waits for the job).
    """
    onset, rest = compute.cached_boundaries(vehicle) or (None, None)
    text = _waiting_text(size, state, 0 if rows is None else int(rows[1].sum()))
    if rows is None:
        return periodicity_figure(None, onset, rest, pt.omega, pt.y0, theme,
                                  grid_shape=compute.pmap_grid(size), message=text, **_settings())
    pmap, done = rows
    return periodicity_figure(pmap, onset, rest, pt.omega, pt.y0, theme, message=text, rows_done=done,
                              **_settings())


def _waiting_text(size: str, state: str, done: int) -> str:
    """What a map with ``done`` rows says: ``state`` "running", "pending" (off screen) or "stopped"."""
    w, r = compute.PMAP_SIZES[size]
    if state == "running":
        if done:
            return f"{done} of {r} rows done; computing the others in the background (progress above)…"
        return (f"Computing the {w} × {r} map for this vehicle in the background (progress above)…<br>"
                "Stopped with Cancel? Press Compute to go on: the rows already done are kept.")
    if state == "stopped":
        if done:
            return f"Cancelled: {done} of {r} rows done, kept. Press Compute to go on."
        return "Cancelled before the first row was done. Press Compute to start again."
    if done:
        return f"{done} of {r} rows done: the others follow when this view is on screen, or press Compute."
    return "Not computed for this vehicle yet: it starts when this view is on screen, or press Compute."


def pmap_view(
    sub: dict | None,
    point: dict | None,
    grid: Any = "medium",
    present: Any = False,
    point_only: bool = False,
    request: bool = True,
    stopped: bool = False,
) -> tuple[Any, Any]:
    """The map if the cache has it, else the empty grid and a request to compute it.

    Parameters
    ----------
    sub, point : dict
        the ``vehicle`` and ``point`` sub-stores.
    grid : str
        the grid size (:data:`..state.PMAP_GRIDS`; anything else is the default).
    present : object
        the display mode (``ids.MODE``) or the presentation control.
    point_only : bool
        the answer is a :class:`dash.Patch` moving the current-point marker.
    request : bool
        the view is on screen: a missing map is requested (else its token gets :data:`PENDING`).
    stopped : bool
        the job was just cancelled: the rows it finished are drawn and nothing is requested.

    Returns
    -------
    (figure, request)
        ``request`` is ``{"token": vehicle token, "grid": size, "at": time}`` when the job is
        to run, else ``no_update``.
    """
    theme = theme_of(present)
    pairs = ((sub, "vehicle"), (point, "point"))
    try:
        veh, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme), no_update
    tok = token_of(veh, pt, theme=theme)
    if point_only:
        patch = Patch()
        patch["data"][PMAP_MARKER_TRACE]["x"] = [pt.omega]
        patch["data"][PMAP_MARKER_TRACE]["y"] = [pt.y0]
        patch["layout"]["meta"] = {"token": tok}
        return patch, no_update
    size = grid_of(grid)
    rows = compute.cached_map_rows(veh.vehicle, size)
    if rows is None or not rows[1].all():
        state = "stopped" if stopped else "running" if request else "pending"
        fig = _unfinished(veh.vehicle, pt, size, theme, state, rows)
        fig = tag(fig, tok + (PENDING if state == "pending" else ""))
        if state != "running":
            return fig, no_update
        return fig, {"token": veh.token, "grid": size, "at": time.time()}
    onset, rest = compute.boundaries(veh.vehicle)
    fig = periodicity_figure(rows[0], onset, rest, pt.omega, pt.y0, theme, timing="from the cache",
                             **_settings())
    return tag(fig, tok), no_update


def _reporter(set_progress: SetProgress, size: str) -> Callable[[int, int], bool]:
    """A progress callback for the map (called from two threads)."""
    w, _r = compute.PMAP_SIZES[size]
    return throttled(set_progress, lambda done, total, elapsed: (
        f"{done} of {total} amplitude rows ({w} frequencies each), {elapsed:.1f} s" if done < total
        else f"{total} of {total} rows, drawing…"))


def _triggered(trigger: Any, n_clicks: Any, request: Any, vehicle_token: str, size: str) -> bool:
    """Whether the job was really asked for: a click on Compute, or a request for these inputs."""
    if trigger == ids.PMAP_RUN:
        return clicked(n_clicks)
    if trigger == ids.PMAP_REQUEST:
        return (isinstance(request, dict) and request.get("token") == vehicle_token
                and request.get("grid") == size)
    return False


def run_pmap(set_progress: SetProgress, trigger: Any, n_clicks: Any, request: Any, sub: Any, point: Any,
             grid: Any = "medium", present: Any = False) -> Any:
    """The body of the background job: the map row by row through the cache, with progress reports.

    Parameters
    ----------
    set_progress : callable
        ``set_progress((done, total, text))``: amplitude rows done.
    trigger : str
        the id that started the job (``ids.PMAP_RUN`` or ``ids.PMAP_REQUEST``).
    n_clicks, request
        the Compute button's clicks and the request store: the job runs only
        for a real click or a request for the current vehicle and grid.
    sub, point : dict
        the ``vehicle`` and ``point`` sub-stores.
    grid, present
        the grid control and the display mode.

    Returns
    -------
    the figure (tagged with its inputs' token), a message figure for invalid
    input, or ``no_update`` when the job was not asked for.
    """
    theme = theme_of(present)
    pairs = ((sub, "vehicle"), (point, "point"))
    try:
        veh, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme)
    size = grid_of(grid)
    if not _triggered(trigger, n_clicks, request, veh.token, size):
        return no_update
    tok = token_of(veh, pt, theme=theme)
    total = compute.PMAP_SIZES[size][1]
    set_progress((0, total, f"0 of {total} amplitude rows: started"))
    # A connection of our own (in a worker process: diskcache or Celery), under the server's keys.
    shared = compute.get_cache()
    cache = shared.reopened()
    try:
        got = compute.periodicity_map(veh.vehicle, size, progress=_reporter(set_progress, size), cache=cache)
    except ValueError as exc:
        set_progress((0, total, "not computed (see the figure)"))
        return tag(message_figure(f"Periodicity map not computed: {exc}", TITLE, theme), tok)
    where = "" if theme.present else (", from the cache" if got.hit else f", computed in {ms(got.seconds)}")
    set_progress((total, total, f"done: {total} rows{where}"))
    onset, rest = compute.boundaries(veh.vehicle, cache=cache)
    timing = "from the cache" if got.hit else f"computed in {ms(got.seconds)}"
    fig = periodicity_figure(got.result, onset, rest, pt.omega, pt.y0, theme, timing=timing, **_settings())
    return tag(fig, tok)


def pmap_csv(sub: Any, grid: Any) -> dict | None:
    """The map as a CSV download (one row per cell, a header block), or None if invalid or not computed."""
    try:
        veh = restore(sub, "vehicle")
    except StoreError:
        return None
    size = grid_of(grid)
    got = compute.cached_periodicity_map(veh.vehicle, size)
    if got is None:
        return None
    m = got.result
    w, y = np.meshgrid(m.omega, m.y0)
    cols = {"omega": w.ravel(), "y0": y.ravel(), "period": m.period.ravel().astype(np.int64),
            "lyapunov": m.lyapunov.ravel(), "chaotic": m.chaotic.ravel(), "lifts_off": m.lifts_off.ravel()}
    header = parameter_header(
        veh.vehicle,
        f"harmonic, equal under both wheels, y0 = {m.y0[0]:g}-{m.y0[-1]:g} m ({m.y0.size} values), "
        f"omega = {m.omega[0]:g}-{m.omega[-1]:g} rad/s ({m.omega.size} values)",
        grid=f"{size}: one upward sweep in omega per y0, {compute.PMAP_SETTLE} road periods settled and "
             f"{compute.PMAP_SAMPLES} sampled per cell (halfcar.periodicity_map)",
        columns="omega [rad/s], y0 [m], period [road periods; 0 = no periodic attractor], "
                "lyapunov [1/s] (largest exponent), chaotic [0/1], lifts_off [0/1] (a wheel leaves the road)",
    )
    return dcc.send_string(columns_to_csv(cols, header=header),
                           f"halfcar_periodicity_{size}_{veh.token}.csv")


def y0_of_click(click: Any) -> float | None:
    """The road amplitude of a clicked cell (``clickData``), to 0.1 mm, inside the y0 slider, or None."""
    points = click.get("points") if isinstance(click, dict) else None
    if not isinstance(points, list) or not points or not isinstance(points[0], dict):
        return None
    y = points[0].get("y")
    if isinstance(y, bool) or not isinstance(y, int | float) or not math.isfinite(y):
        return None
    spec = SLIDER_SPECS[ids.Y0]
    y = round(float(y), 4)
    return y if spec.lo < y <= spec.hi else None


def _update(change: Change) -> dict[str, Any]:
    """A new vehicle or display mode: the map from the cache, or a request; a new point alone: a patch."""
    if not change.draw["periodicity"]:
        return {}
    grid = change.values.get(ids.PMAP_GRID)
    subs = change.subs
    if change.redraw(("vehicle",)) or ("point" in change.changed and not change.fresh["periodicity"]):
        fig, request = pmap_view(subs["vehicle"], subs["point"], grid, change.present,
                                 request=change.seen("periodicity"))
        return {"periodicity": fig, "pmap_request": request}
    if "point" in change.changed:
        fig, _ = pmap_view(subs["vehicle"], subs["point"], grid, change.present, point_only=True)
        return {"periodicity": fig}
    return {}


def _tools() -> list:
    return [
        html.Div(title=HELP[ids.PMAP_GRID], children=dcc.RadioItems(
            id=ids.PMAP_GRID,
            value=DEFAULTS[ids.PMAP_GRID],
            inline=True,
            options=[{"label": f" {name} {w}×{r}", "value": name}
                     for name, (w, r) in compute.PMAP_SIZES.items()],
        )),
        *job_controls(ids.PMAP_RUN, ids.PMAP_CANCEL, ids.PMAP_PROGRESS, ids.PMAP_PROGRESS_TEXT,
                      "compute the map for this vehicle and grid (a background job of seconds; "
                      "rows already computed come from the cache)",
                      "stop the job (the rows done so far stay cached)"),
        html.Button("Download map (CSV)", id=ids.DOWNLOAD_PMAP_BTN, n_clicks=0, className="download",
                    title="one row per cell: omega [rad/s], y0 [m], period (0: none), lyapunov [1/s], "
                          "chaotic, lifts_off, under a header of the vehicle and the grid"),
    ]


def _extra() -> list:
    return [dcc.Store(id=ids.PMAP_REQUEST), dcc.Download(id=ids.DOWNLOAD_PMAP)]


VIEW = View(
    key="periodicity",
    label="Periodicity map",
    stores=("vehicle", "point"),
    outputs={"periodicity": (ids.FIG_PMAP, "figure"), "pmap_request": (ids.PMAP_REQUEST, "data")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=600,
    narrow_height=640,
    caption=CAPTION,
)


@callback(
    Output(ids.FIG_PMAP, "figure"),
    Output(ids.PMAP_REQUEST, "data", allow_duplicate=True),
    Input(ids.PMAP_GRID, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    prevent_initial_call=True,
)
def on_pmap(grid, visible, sub, point, present):
    """Redraw on a grid change, or when the view comes into view out of date."""
    (draw,) = draws(visible, "periodicity")
    if not draw:
        return no_update, no_update
    seen = visibility_of(visible).visible
    return pmap_view(sub, point, grid, present, request=seen is not None and "periodicity" in seen)


@callback(
    Output(ids.FIG_PMAP, "figure", allow_duplicate=True),
    *job_outputs(ids.PMAP_PROGRESS, ids.PMAP_PROGRESS_TEXT),
    Input(ids.PMAP_RUN, "n_clicks"),
    Input(ids.PMAP_REQUEST, "data"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.PMAP_GRID, "value"),
    State(ids.MODE, "data"),
    **job_settings(ids.PMAP_RUN, ids.PMAP_CANCEL, ids.PMAP_PROGRESS, ids.PMAP_PROGRESS_TEXT, STOPPED),
    prevent_initial_call=True,
)
def on_run_pmap(set_progress, n_clicks, request, sub, point, grid, present):
    """Background job: the map with progress reports (see :func:`run_pmap`), and its last report."""
    return run_job(run_pmap, set_progress, ctx.triggered_id, n_clicks, request, sub, point, grid, present)


@callback(
    Output(ids.FIG_PMAP, "figure", allow_duplicate=True),
    Input(ids.PMAP_CANCEL, "n_clicks"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.PMAP_GRID, "value"),
    State(ids.MODE, "data"),
    prevent_initial_call=True,
)
def on_cancel_pmap(n_clicks, sub, point, grid, present):
    """Cancel: draw the rows the job finished (they are in the cache), with a word on how to go on."""
    if not clicked(n_clicks):
        return no_update
    return pmap_view(sub, point, grid, present, stopped=True)[0]


@callback(
    Output(ids.OMEGA, "value", allow_duplicate=True),
    Output(ids.Y0, "value", allow_duplicate=True),
    Input(ids.FIG_PMAP, "clickData"),
    prevent_initial_call=True,
)
def on_pmap_click(click):
    """A click on a cell sets omega and y0 (the state callback follows the sliders)."""
    omega, y0 = omega_of_click(click), y0_of_click(click)
    if omega is None or y0 is None:
        return no_update, no_update
    return omega, y0


@callback(
    Output(ids.DOWNLOAD_PMAP, "data"),
    Output(ids.PMAP_PROGRESS_TEXT, "children", allow_duplicate=True),
    Input(ids.DOWNLOAD_PMAP_BTN, "n_clicks"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.PMAP_GRID, "value"),
    prevent_initial_call=True,
)
def on_download_pmap(_n, sub, grid):
    """The CSV of the map on screen; if it is not computed yet, say so instead."""
    got = pmap_csv(sub, grid)
    if got is None:
        return no_update, "nothing to download yet: compute the map first"
    return got, no_update
