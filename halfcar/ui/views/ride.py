"""The "Ride and road holding" view: tyre forces, suspension travel, weighted spectra, the metric table.

It drives over the road of the road selector (:mod:`..roads`; the ``ride``
sub-store): on the sine road it shows the time response's own run (one cache
entry for both), on an ISO 8608 road, a bump or a pothole the exact drive
over the profile at the selected speed (:func:`halfcar.drive`, through the
cache).  The rattle-space limit is the box in the card head (URL
``rattle``): it changes the travel plane and one metric, nothing is
recomputed.  The metric table lists every metric of
:class:`~halfcar.analysis.ride.RideMetrics` with its unit and its one-line
definition (visible, and as the row's tooltip); the CSV download has every
sample of the run behind a ``#`` header block with every parameter, the road
and the metrics (:func:`halfcar.tables.parameter_header`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from dash import Input, Output, State, callback, dcc, html, no_update

from ...analysis.ride import METRICS, RideMetrics, RideReport
from ...figures.ride import ride_figure
from ...figures.theme import message_figure
from ...tables import parameter_header, to_csv
from .. import compute, ids
from ..baseline import Baseline, baseline_of, recall
from ..roads import RideRoad, rattle_of
from ..state import DEFAULTS, HELP, Restored, StoreError, restore
from .base import Change, View, cache_text, dev, draws, message_for, ms, restore_all, tag, theme_of, token_of

__all__ = ["LABELS", "VIEW", "metric_rows", "on_download_ride", "on_ride", "ride_csv", "ride_view"]

TITLE = "Ride and road holding"
#: Points of one time trace on screen: a sine road's run as in the time response (with its floor of 48 per
#: road period), a drive over a profile a little more (MinMaxLTTB keeps every peak; the CSV has all).
SCREEN_POINTS_SINE, SCREEN_POINTS_PROFILE = 600, 800

#: The table's name of each metric of :data:`~halfcar.analysis.ride.METRICS`.
LABELS: dict[str, str] = {
    "rms_body_acc": "RMS body acceleration",
    "weighted_rms_body_acc": "weighted RMS body acceleration a_w (Wk)",
    "rms_roll_acc": "RMS roll acceleration",
    "weighted_rms_roll_acc": "weighted RMS roll acceleration (We)",
    "vdv_body": "vibration dose value VDV (Wk)",
    "dlc": "dynamic load coefficient DLC",
    "min_tyre_force": "smallest tyre force",
    "airborne_fraction": "time in the air",
    "longest_airborne": "longest flight",
    "max_travel": "largest suspension travel",
    "rms_travel": "RMS suspension travel",
    "travel_exceeded": "time beyond the rattle space",
}
#: Metrics that are fractions of the time: also written in percent.
_FRACTIONS = ("airborne_fraction", "travel_exceeded")
#: Metrics in rad/s²: also written in degrees per s² (roll is in degrees on every axis).
_ROLL = ("rms_roll_acc", "weighted_rms_roll_acc")


def _value(name: str, v: float) -> str:
    if name in _FRACTIONS:
        return f"{v:#.4g} ({v:.1%})"
    if name in _ROLL:
        return f"{v:#.4g} ({math.degrees(v):.3g} °/s²)"
    if name == "min_tyre_force":
        return f"{v:.0f}"
    return f"{v:#.4g}"


def metric_rows(metrics: RideMetrics) -> list[tuple[str, str, list[str], str, str]]:
    """Per metric: key, label, values (one, or left and right), unit, definition."""
    rows = []
    for name, (unit, definition) in METRICS.items():
        value = getattr(metrics, name)
        values = [_value(name, float(x)) for x in np.atleast_1d(value)]
        label = LABELS[name]
        if name == "travel_exceeded":
            label += f" ±{metrics.rattle_space:g} m"
        rows.append((name, label, values, unit, definition))
    return rows


def metric_table(metrics: RideMetrics) -> html.Table:
    """The metric table: metric, left, right (one value spanning both for the body), unit, definition."""
    head = html.Tr([html.Th("metric"), html.Th("left"), html.Th("right"), html.Th("unit"),
                    html.Th("what it is", className="definition")])
    body = []
    for name, label, values, unit, definition in metric_rows(metrics):
        cells = ([html.Td(values[0], colSpan=2, className="both")] if len(values) == 1
                 else [html.Td(v, className=f"side {side}") for v, side in zip(values, ("left", "right"),
                                                                               strict=True)])
        # on a phone the definition goes under the metric's name (no hover there), not in a column of its own
        name_cell = html.Td([label, html.Span(definition, className="def-inline")])
        body.append(html.Tr([name_cell, *cells, html.Td(unit), html.Td(definition, className="definition")],
                            title=f"{name} [{unit}]: {definition}", **{"data-metric": name}))
    return html.Table(className="ride-table", children=[html.Thead(head), html.Tbody(body)])


def _run(r: Restored) -> compute.Computed:
    return compute.ride_run(r.vehicle, r.ride)


def _period(road: RideRoad) -> float | None:
    return road.harmonic.period if road.kind == "sine" else None


def _baseline_report(base: Baseline | None, road: RideRoad, limit: float) -> RideReport | None:
    """The pinned baseline's report on the current road (on a sine road: its own sine road), or None."""
    if base is None:
        return None
    on = dataclasses.replace(road, harmonic=base.road) if road.kind == "sine" else road
    try:
        return recall(compute.ride, base.vehicle, on, limit)
    except ValueError:
        return None


def ride_view(sub: dict | None, rattle: Any = None, present: Any = False,
              base: Any = None) -> tuple[Any, list]:
    """The ride figure and what goes under it (metric table, notes) for the ``ride`` sub-store.

    ``base`` is the pinned baseline (``ids.BASELINE``): its run on the same road (on a sine
    road its own sine road) is drawn as a ghost.
    """
    theme = theme_of(present)
    pairs = ((sub, "ride"),)
    try:
        (r,) = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, TITLE, theme), [html.P(str(exc), className="error")]
    b = baseline_of(base)
    tok = token_of(r, theme=theme, base=b)
    limit, note = rattle_of(rattle)
    road = r.ride
    try:
        got = compute.ride(r.vehicle, road, limit)
        report = got.result
    except ValueError as exc:  # a budget, a road the solver refuses
        msg = f"Ride not computed: {str(exc)[:300]}"
        return tag(message_figure(msg, TITLE, theme), tok), [html.P(msg, className="error")]
    sine = road.kind == "sine"
    fig = ride_figure(report, road.describe(), theme,
                      max_points=SCREEN_POINTS_SINE if sine else SCREEN_POINTS_PROFILE, period=_period(road),
                      baseline=_baseline_report(b, road, limit))
    m = report.metrics
    start = f", started {'from rest' if road.start == 'rest' else 'on the steady state'}" if sine else ""
    caption = html.P(className="ride-caption", children=[
        f"Metrics over the whole run ({m.duration:.3g} s{start}); left | right per wheel or side. ",
        dev(f"Run and metrics: {ms(got.seconds)}, {cache_text(got.hit)}; {report.t.size} samples at "
            f"{1.0 / (report.t[1] - report.t[0]):.0f} Hz."),
    ])
    extra = ([html.P(note, className="warning")] if note else []) + [caption, metric_table(m)]
    return tag(fig, tok), extra


def ride_csv(sub: dict | None, rattle: Any = None) -> dict | None:
    """Every sample of the ride run as a CSV download behind the parameter header, or None if invalid."""
    try:
        r = restore(sub, "ride")
    except StoreError:
        return None
    limit, _ = rattle_of(rattle)
    road = r.ride
    try:
        resp = _run(r).result
        report = compute.ride(r.vehicle, road, limit).result
    except ValueError:
        return None
    extra = {}
    if road.kind == "sine":
        extra["run"] = f"{road.t_end:g} s, from {'rest' if road.start == 'rest' else 'the steady state'}"
        header_road = road.harmonic
    else:
        header_road = resp.road.profile
        extra["speed"] = f"{road.speed!r} km/h"
        extra["run"] = f"{resp.t[-1]:.6g} s, from static equilibrium at rest"
    extra["rattle_space"] = f"{limit!r} m"
    extra["columns"] = ("t [s], xr1 xr2 road [m], F1 F2 tyre force [N], d1 d2 suspension travel [m], "
                        "x_ddot [m/s^2] phi_ddot [rad/s^2] body accelerations, x_ddot_wk phi_ddot_we "
                        "the same ISO 2631-1 weighted, I1 I2 lift-off indicators")
    header = parameter_header(r.vehicle, header_road, **extra)
    for key, value in report.metrics.as_dict().items():  # the CLI's JSON keys
        text = ", ".join(repr(v) for v in value) if isinstance(value, list) else repr(value)
        pair = " (left, right)" if isinstance(value, list) else ""
        header.append(f"metric {key} = {text} [{METRICS[key][0]}]{pair}")
    name = f"halfcar_ride_{road.kind}_{r.token}.csv"
    return dcc.send_string(to_csv(report.columns(), header=header), name)


def _update(change: Change) -> dict[str, Any]:
    """A new road or vehicle (or display mode): the figure and the table, when on screen."""
    if not change.redraw(("ride",)) or not change.draw["ride"]:
        return {}
    fig, extra = ride_view(change.subs["ride"], change.values.get(ids.RATTLE), change.present, change.base)
    return {"ride": fig, "ride_table": extra}


def _tools() -> list:
    return [
        html.Label(
            title=HELP[ids.RATTLE],
            children=[
                "rattle space ±r [m] ",
                dcc.Input(id=ids.RATTLE, type="number", value=DEFAULTS[ids.RATTLE],  # checked on the server
                          step=0.005, debounce=True, className="number-input short"),
            ],
        ),
        html.Button(
            "Download ride (CSV)", id=ids.DOWNLOAD_RIDE_BTN, n_clicks=0, className="download",
            title="every sample of the run: t, road, tyre forces, suspension travel, body accelerations (raw "
                  "and ISO 2631-1 weighted), lift-off indicators, behind a # header with every parameter, "
                  "the road and the metrics",
        ),
    ]


def _extra() -> list:
    return [html.Div(id=ids.RIDE_TABLE, className="ride-metrics"), dcc.Download(id=ids.DOWNLOAD_RIDE)]


#: What the view shows, in one line under it.
CAPTION = (
    "What you see: the tyre force of each wheel (solid) against its static load W (dash-dotted) and zero "
    "(the dark line: the wheel leaves the road there; shaded while it is in the air); the suspension "
    "travel of each side against the rattle space ±r you set (dash-dotted); the spectra (PSD) of the "
    "body's vertical and roll acceleration, ISO 2631-1 weighted (solid: Wk, We — what a seated person "
    "feels) and unweighted (dotted). The table lists every metric with its unit and what it means. "
    "The road is the one of the road selector (Road panel)."
)

VIEW = View(
    key="ride",
    label=TITLE,
    stores=("ride",),
    outputs={"ride": (ids.FIG_RIDE, "figure"), "ride_table": (ids.RIDE_TABLE, "children")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=760,
    narrow_height=1100,
    caption=CAPTION,
    ghost=True,
)


@callback(
    Output(ids.FIG_RIDE, "figure"),
    Output(ids.RIDE_TABLE, "children"),
    Input(ids.RATTLE, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_RIDE, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_ride(rattle, visible, sub, present, base):
    """A new rattle space, or the view came into view out of date: redraw (the state answer does the rest)."""
    (draw,) = draws(visible, "ride")
    return ride_view(sub, rattle, present, base) if draw else (no_update, no_update)


@callback(
    Output(ids.DOWNLOAD_RIDE, "data"),
    Input(ids.DOWNLOAD_RIDE_BTN, "n_clicks"),
    State(ids.STORE_RIDE, "data"),
    State(ids.RATTLE, "value"),
    prevent_initial_call=True,
)
def on_download_ride(_n, sub, rattle):
    return ride_csv(sub, rattle) or no_update
