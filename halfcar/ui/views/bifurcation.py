"""The bifurcation-diagram view: stroboscopic samples against omega, computed as a background job.

The diagram (:func:`halfcar.bifurcation_diagram`, an upward and a downward
sweep, ~2 s) is too long for the state callback's answer, so:

* the view function (:func:`bif_view`) draws it when the cache has it, and
  otherwise draws empty axes carrying the token of its inputs (the page
  counts the view as drawn) and writes a request (``ids.BIF_REQUEST``);
* the request, or the *Compute* button, starts :func:`on_run_bifurcation`, a
  Dash background callback (DiskcacheManager or Celery, :mod:`..background`)
  with a progress bar (``progress=``, polled every :data:`POLL_MS` ms), the
  buttons switched while it runs (``running=``) and *Cancel* (``cancel=``);
  its body is the plain function :func:`run_bifurcation`.  The result goes
  into the cache under every input (vehicle, road, grid, settling and
  sampled periods), so it is drawn at once next time;
* a request is written only while the view is on screen, so a slider moved
  with the view out of sight costs nothing; a new request replaces a job
  still running (Dash ends the old one).  On the first draw of the page,
  before it has said which views are on screen, the empty axes carry a
  *pending* token instead, so the page asks for the view again once it is
  in sight.

Clicking a point sets omega (:func:`on_bif_click`).  The coordinate (x, phi,
x1, x2) is ``coord=`` in the URL.  *Download diagram (CSV)* has the CLI's
columns ``omega,direction,sample,x,phi,x1,x2``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from dash import Input, Output, Patch, State, callback, ctx, dcc, html, no_update

from ...cache import ResultCache
from ...figures.bifurcation import BIF_OMEGA_SHAPES, bifurcation_figure, bifurcation_placeholder_figure
from ...figures.theme import message_figure
from .. import compute, ids
from ..export import csv_download
from ..state import BIF_COORDS, DEFAULTS, HELP, StoreError, restore, visibility
from .base import (
    Change,
    View,
    baseline_of,
    draws,
    export_name,
    message_for,
    ms,
    omega_of_click,
    restore_all,
    tag,
    theme_of,
    token_of,
)
from .jobs import POLL_MS, SetProgress, clicked, job_controls, job_outputs, job_settings, run_job, throttled

__all__ = [
    "CAPTION",
    "POLL_MS",
    "VIEW",
    "bif_csv",
    "bif_view",
    "on_bif",
    "on_bif_click",
    "on_download_bif",
    "on_run_bifurcation",
    "run_bifurcation",
]

TITLE = "Bifurcation diagram"
CAPTION = (
    "What you see: once per road period 2π/ω the state is sampled after the motion has settled "
    "(continuing from the previous ω, as a slow sweep would). One point per ω: period 1; n points: "
    "period n; a vertical smear: no periodic motion (hover: the Lyapunov exponent). Blue dots: upward "
    "sweep, red circles: downward sweep — where they differ, two attractors coexist (hysteresis). "
    "Click a point to set ω."
)

def _coordinate(coord: Any) -> int:
    """The index of the coordinate control's value (x by default)."""
    return BIF_COORDS.index(coord) if isinstance(coord, str) and coord in BIF_COORDS else 0


#: The progress line once a job ended without a result.
STOPPED = "cancelled \u2014 press Compute to run it again"
#: Appended to the token of the empty axes drawn before the page said the view is on screen.
PENDING = ":pending"


def _placeholder(omega: float, coord: Any, theme, running: bool = True):
    text = ("Computing the diagram for these parameters in the background (progress above)…<br>"
            "Stopped with Cancel? Press Compute to run it again." if running
            else "Not computed for these parameters yet: it starts when this view is on screen, "
                 "or press Compute.")
    lo, hi = compute.BIF_OMEGA_MIN, compute.BIF_OMEGA_MAX
    return bifurcation_placeholder_figure(text, omega, _coordinate(coord), (lo, hi), theme)


def bif_view(
    sweep_sub: dict | None,
    point: dict | None,
    coord: Any = "x",
    present: Any = False,
    point_only: bool = False,
    request: bool = True,
    base: Any = None,
) -> tuple[Any, Any]:
    """The bifurcation figure if the cache has it, else empty axes and a request to compute it.

    ``base`` is the pinned baseline: its diagram is drawn as a ghost when the cache has it (it is
    never computed for the ghost: it is there when the baseline's own diagram was drawn).

    With ``request`` False (the view may not be on screen) the empty axes
    carry the token of the inputs plus :data:`PENDING` and nothing is requested.

    Returns
    -------
    (figure, request)
        ``request`` is ``{"token": sweep token, "at": time}`` when the job is
        to run, else ``no_update``.  With ``point_only`` the figure is a
        :class:`dash.Patch` moving the current-omega line.
    """
    theme = theme_of(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme), no_update
    b = baseline_of(base)
    tok = token_of(sw, pt, theme=theme, base=b)
    if point_only:
        patch = Patch()
        for i in BIF_OMEGA_SHAPES:
            patch["layout"]["shapes"][i]["x0"] = pt.omega
            patch["layout"]["shapes"][i]["x1"] = pt.omega
        patch["layout"]["meta"] = {"token": tok}
        return patch, no_update
    got = compute.cached_bifurcation(sw.vehicle, sw.y01, sw.y02, phase=sw.phase)
    if got is None and not request:
        return tag(_placeholder(pt.omega, coord, theme, running=False), tok + PENDING), no_update
    if got is None:
        return tag(_placeholder(pt.omega, coord, theme), tok), {"token": sw.token, "at": time.time()}
    fig = bifurcation_figure(got.result, _coordinate(coord), pt.omega, theme, baseline=_cached_baseline(b))
    return tag(fig, tok), no_update


def _cached_baseline(b, cache: ResultCache | None = None):
    """The baseline's diagram if the cache has it, else None (never computed for a ghost)."""
    if b is None:
        return None
    try:
        got = compute.cached_bifurcation(b.vehicle, b.road.y01, b.road.y02, cache=cache)
    except ValueError:
        return None
    return got.result if got is not None else None


def _reporter(set_progress: SetProgress) -> Callable[[int, int], bool]:
    """A progress callback for the diagram (called from both sweeps' threads)."""
    return throttled(set_progress, lambda done, total, elapsed: (
        f"{done} of {total} sweep steps ({total // 2} frequencies, up and down), {elapsed:.1f} s"
        if done < total else f"{total} of {total} sweep steps, drawing…"))


def _triggered(trigger: Any, n_clicks: Any, request: Any, sweep_token: str) -> bool:
    """Whether the job was really asked for: a click on Compute, or a request for these parameters."""
    if trigger == ids.BIF_RUN:
        return clicked(n_clicks)
    if trigger == ids.BIF_REQUEST:
        return isinstance(request, dict) and request.get("token") == sweep_token
    return False


def run_bifurcation(set_progress: SetProgress, trigger: Any, n_clicks: Any, request: Any,
                    sweep_sub: Any, point: Any, coord: Any = "x", present: Any = False,
                    base: Any = None) -> Any:
    """The body of the background job: the diagram through the cache, with progress reports.

    Parameters
    ----------
    set_progress : callable
        ``set_progress((done, total, text))``: frequencies done of both sweeps.
    trigger : str
        the id that started the job (``ids.BIF_RUN`` or ``ids.BIF_REQUEST``).
    n_clicks, request
        the Compute button's clicks and the request store: the job runs only
        for a real click or a request for the current parameters.
    sweep_sub, point : dict
        the ``sweep`` and ``point`` sub-stores.
    coord, present
        the coordinate control and the presentation-mode control.
    base : str, optional
        the pinned baseline: its diagram, if the cache has it, is drawn as a ghost.

    Returns
    -------
    the figure (tagged with its inputs' token), a message figure for invalid
    input, or ``no_update`` when the job was not asked for.
    """
    theme = theme_of(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw, pt = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme)
    if not _triggered(trigger, n_clicks, request, sw.token):
        return no_update
    b = baseline_of(base)
    tok = token_of(sw, pt, theme=theme, base=b)
    total = 2 * len(compute.bifurcation_grid())
    set_progress((0, total, f"0 of {total} sweep steps ({total // 2} frequencies, up and down)"))
    # A connection of our own (in a worker process: diskcache or Celery), under the server's keys.
    shared = compute.get_cache()
    cache = shared.reopened()
    try:
        got = compute.bifurcation(sw.vehicle, sw.y01, sw.y02, progress=_reporter(set_progress), cache=cache,
                                  phase=sw.phase)
    except ValueError as exc:
        set_progress((0, total, "not computed (see the figure)"))
        return tag(message_figure(f"Bifurcation diagram not computed: {exc}", TITLE, theme), tok)
    where = "" if theme.present else (", from the cache" if got.hit else f", computed in {ms(got.seconds)}")
    set_progress((total, total, f"done: {total // 2} frequencies, up and down{where}"))
    fig = bifurcation_figure(got.result, _coordinate(coord), pt.omega, theme,
                             baseline=_cached_baseline(b, cache))
    return tag(fig, tok)


def bif_csv(store: dict | None) -> dict | None:
    """The diagram as a CSV download (the CLI's columns, one row per sample), or None if invalid."""
    try:
        r = restore(store, "store")
        diagram = compute.bifurcation(r.vehicle, r.road.y01, r.road.y02, phase=r.road.phase).result
    except ValueError:  # StoreError is one
        return None
    cols = diagram.columns()
    cols["direction"] = np.array(diagram.directions)[cols["direction"]]
    road = (f"harmonic, y01 = {r.road.y01!r} m, y02 = {r.road.y02!r} m, omega {compute.BIF_OMEGA_MIN:g}-"
            f"{compute.BIF_OMEGA_MAX:g} rad/s ({compute.BIF_POINTS} frequencies)")
    return csv_download(cols, f"halfcar_bifurcation_{export_name(r)}.csv", r.vehicle, road,
                        settling=f"{compute.BIF_SETTLE} road periods",
                        samples=f"{compute.BIF_SAMPLES} per omega")


def _update(change: Change) -> dict[str, Any]:
    """New parameters on screen: the diagram from the cache, or a request; a new point alone: a patch."""
    subs = change.subs
    if not change.draw["bifurcation"]:
        return {}
    coord = change.values.get(ids.BIF_COORD)
    if change.redraw(("sweep", "base")) or ("point" in change.changed and not change.fresh["bifurcation"]):
        fig, request = bif_view(subs["sweep"], subs["point"], coord, change.present,
                                request=change.seen("bifurcation"), base=change.base)
        return {"bifurcation": fig, "bif_request": request}
    if "point" in change.changed:
        fig, _ = bif_view(subs["sweep"], subs["point"], coord, change.present, point_only=True,
                          base=change.base)
        return {"bifurcation": fig}
    return {}


def _tools() -> list:
    return [
        html.Div(title=HELP[ids.BIF_COORD], children=dcc.RadioItems(
            id=ids.BIF_COORD,
            value=DEFAULTS[ids.BIF_COORD],
            inline=True,
            options=[{"label": f" {label}", "value": value}
                     for value, label in zip(BIF_COORDS, ("x", "φ", "x1", "x2"), strict=True)],
        )),
        *job_controls(ids.BIF_RUN, ids.BIF_CANCEL, ids.BIF_PROGRESS, ids.BIF_PROGRESS_TEXT,
                      "compute the diagram for these parameters (a background job of a few seconds)",
                      "stop the job"),
        html.Button("Download diagram (CSV)", id=ids.DOWNLOAD_BIF_BTN, n_clicks=0, className="download",
                    title="one row per sample: omega, direction, sample, x, phi [rad], x1, x2 (the CLI's)"),
    ]


def _extra() -> list:
    return [dcc.Store(id=ids.BIF_REQUEST), dcc.Download(id=ids.DOWNLOAD_BIF)]


VIEW = View(
    key="bifurcation",
    label="Bifurcation diagram",
    stores=("sweep", "point"),
    outputs={"bifurcation": (ids.FIG_BIF, "figure"), "bif_request": (ids.BIF_REQUEST, "data")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=580,
    narrow_height=620,
    caption=CAPTION,
    ghost=True,
)


@callback(
    Output(ids.FIG_BIF, "figure"),
    Output(ids.BIF_REQUEST, "data", allow_duplicate=True),
    Input(ids.BIF_COORD, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_bif(coord, visible, sweep_sub, point, present, base=None):
    """Redraw on a coordinate change, or when the view comes into view out of date."""
    (draw,) = draws(visible, "bifurcation")
    if not draw:
        return no_update, no_update
    seen = visibility(visible).visible
    return bif_view(sweep_sub, point, coord, present, request=seen is not None and "bifurcation" in seen,
                    base=base)


@callback(
    Output(ids.FIG_BIF, "figure", allow_duplicate=True),
    *job_outputs(ids.BIF_PROGRESS, ids.BIF_PROGRESS_TEXT),
    Input(ids.BIF_RUN, "n_clicks"),
    Input(ids.BIF_REQUEST, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.BIF_COORD, "value"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    **job_settings(ids.BIF_RUN, ids.BIF_CANCEL, ids.BIF_PROGRESS, ids.BIF_PROGRESS_TEXT, STOPPED),
    prevent_initial_call=True,
)
def on_run_bifurcation(set_progress, n_clicks, request, sweep_sub, point, coord, present, base=None):
    """Background job: the diagram with progress reports (:func:`run_bifurcation`), and its last report."""
    return run_job(run_bifurcation, set_progress, ctx.triggered_id, n_clicks, request, sweep_sub, point,
                   coord, present, base)


@callback(
    Output(ids.OMEGA, "value", allow_duplicate=True),
    Input(ids.FIG_BIF, "clickData"),
    prevent_initial_call=True,
)
def on_bif_click(click):
    """A click on a sample sets omega (the state callback follows the slider)."""
    omega = omega_of_click(click)
    return no_update if omega is None else omega


@callback(
    Output(ids.DOWNLOAD_BIF, "data"),
    Input(ids.DOWNLOAD_BIF_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_bif(_n, store):
    return bif_csv(store) or no_update
