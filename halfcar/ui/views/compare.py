"""The comparison view: the pinned baseline against the current design, metric by metric.

*Pin this design* (control panel, ``ids.PIN``) stores the current car as the
baseline (:mod:`..baseline`; the URL carries it as ``base=``); every view then
draws it as a ghost, and this card's table gives, for both designs, the
metrics of :data:`halfcar.analysis.compare.METRIC_ROWS` -- peak amplitudes of
the time response, the separation point S and the steady onset, the
airborne fractions, and the ride and road-holding metrics of the time
response (:func:`halfcar.analysis.ride.ride_metrics`) -- with the change,
absolute (current - baseline) and relative, each row with its unit and a
one-line definition.  Both designs' results come from the same cached
compute functions as the other views (the baseline's are cache hits once
computed).  *Download comparison (CSV)* saves the table with a header that
names both designs.

The table is not a plotly graph: like the moving car, it carries its token
as ``data-token`` (assets/visibility.js reads it).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from ...analysis.compare import MetricChange, compare, design_metrics
from ...params import FIELD_LIMITS
from ...tables import parameter_header
from .. import compute, ids
from ..baseline import Baseline, summary
from ..export import csv_download
from ..state import StoreError, restore, split
from .base import (
    Change,
    View,
    baseline_of,
    baseline_run,
    draws,
    export_name,
    recall,
    restore_all,
    theme_of,
    token_of,
)

__all__ = ["CAPTION", "VIEW", "compare_csv", "compare_rows", "compare_view", "on_compare",
           "on_download_compare", "on_pin_note", "pin_note"]

CAPTION = (
    "What you see: the pinned baseline and the current design side by side — the peaks of the time "
    "response, where a wheel first leaves the road (S, steady onset), how long each wheel is in the air, "
    "and the ride and road-holding metrics of the time response (ISO 2631-1 weighted accelerations, "
    "tyre force, suspension travel) — with the change, current − baseline, absolute and in %."
)
NOTHING = ("No baseline pinned. Press “Pin this design” in the control panel: the current car becomes "
           "the baseline, every view draws it in grey, and this table compares it with the design you "
           "change to.")
#: Shown in degrees (the state and the CSV are in radians).
_DEGREES = {"peak_phi"}


def compare_rows(time_sub: Any, sweep_sub: Any, base: Any) -> tuple[tuple[MetricChange, ...], Any, Baseline]:
    """The comparison of the pinned ``base`` with the design of the ``time`` and ``sweep`` sub-stores.

    Returns
    -------
    (rows, r, baseline)
        the rows (:func:`halfcar.analysis.compare.compare`), the restored ``time`` store and the
        baseline.

    Raises
    ------
    StoreError
        a store that cannot be shown; ValueError when nothing is pinned or a result cannot be computed.
    """
    r, sw = restore_all((time_sub, "time"), (sweep_sub, "sweep"))
    b = baseline_of(base)
    if b is None:
        raise LookupError(NOTHING)
    resp = compute.time_response(r.vehicle, r.road, r.t_end, r.start).result
    b_resp = baseline_run(b, r)
    if b_resp is None:
        raise ValueError("the baseline's time response cannot be computed")

    # (the frequency views' own calls, lag and all: the table and the views show one road)
    current = design_metrics(resp, compute.sweep(sw.vehicle, sw.y01, sw.y02, sw.phase).result,
                             compute.steady_sweep(sw.vehicle, sw.y01, sw.y02, sw.phase).result)
    baseline = recall(_metrics, b.vehicle, b.road, r.t_end, r.start)
    return compare(baseline, current), r, b


class _Metrics:
    """The baseline's metrics as :func:`recall` keeps them (a ``result``)."""

    def __init__(self, vehicle, road, t_end, start):
        resp = recall(compute.time_response, vehicle, road, t_end, start)
        self.result = design_metrics(resp, recall(compute.sweep, vehicle, road.y01, road.y02, road.phase),
                                     recall(compute.steady_sweep, vehicle, road.y01, road.y02, road.phase))


def _metrics(vehicle, road, t_end, start) -> _Metrics:
    return _Metrics(vehicle, road, t_end, start)


def _fmt(v: float | None, signed: bool = False) -> str:
    if v is None or not math.isfinite(v):
        return "—"
    text = f"{v:+.4g}" if signed else f"{v:.4g}"
    return text.replace("-", "−")


def _shown(row: MetricChange) -> tuple[str, float]:
    """The unit a row is shown in and the factor from its own unit."""
    return ("°", 180.0 / math.pi) if row.key in _DEGREES else (row.unit, 1.0)


def _scaled(v: float | None, k: float) -> float | None:
    return None if v is None else v * k


def _differences(r: Any, b: Baseline) -> str:
    """What differs between the baseline and the current design, in words ("k: 10000 → 15000 N/m")."""
    out = []
    for obj_b, obj_c in ((b.vehicle, r.vehicle), (b.road, r.road)):
        for f in dataclasses.fields(obj_c):
            vb, vc = getattr(obj_b, f.name), getattr(obj_c, f.name)
            if vb != vc:
                unit = FIELD_LIMITS.get(f.name, (0, 0, 0, 0, ""))[4]
                out.append(f"{f.name}: {vb:.6g} → {vc:.6g} {unit}".rstrip())
    return "; ".join(out) if out else "none: the current design is the baseline"


def _table(rows: tuple[MetricChange, ...]) -> html.Table:
    head = html.Tr([html.Th(h) for h in ("quantity", "unit", "baseline", "current", "change", "change [%]",
                                         "definition")])
    body = []
    for row in rows:
        unit, k = _shown(row)
        worse = row.delta is not None and row.delta != 0
        body.append(html.Tr(
            className="changed" if worse else None,
            title=row.definition,
            children=[
                html.Td(row.label, className="name"),
                html.Td(unit, className="unit"),
                html.Td(_fmt(_scaled(row.base, k)), className="num"),
                html.Td(_fmt(_scaled(row.current, k)), className="num"),
                html.Td(_fmt(_scaled(row.delta, k), signed=True), className="num delta",
                        **{"data-key": row.key}),
                html.Td(_fmt(row.percent, signed=True), className="num pct"),
                html.Td(row.definition, className="definition"),
            ]))
    return html.Table(className="compare-table", children=[html.Thead(head), html.Tbody(body)])


def compare_view(time_sub: Any, sweep_sub: Any, base: Any, present: Any = False) -> tuple[list, str]:
    """The card's content (a table, or why there is none) and the token it carries."""
    theme = theme_of(present)
    try:
        rows, r, b = compare_rows(time_sub, sweep_sub, base)
    except StoreError as exc:
        toks = []
        for sub, kind in ((time_sub, "time"), (sweep_sub, "sweep")):
            try:
                toks.append(restore(sub, kind).token)
            except StoreError as e:
                toks.append(e.token)
        return [html.P(str(exc), className="error")], ":".join(toks) + "|" + theme.key
    except LookupError as exc:
        r, sw = restore_all((time_sub, "time"), (sweep_sub, "sweep"))
        return [html.P(str(exc), className="compare-empty")], token_of(r, sw, theme=theme)
    except ValueError as exc:
        r, sw = restore_all((time_sub, "time"), (sweep_sub, "sweep"))
        return ([html.P(f"Comparison not computed: {exc}", className="error")],
                token_of(r, sw, theme=theme, base=baseline_of(base)))
    sw = restore(sweep_sub, "sweep")
    start = "from rest" if r.start == "rest" else "on the steady state"
    head = [
        html.P([html.B("Baseline: "), summary(b)], className="compare-base"),
        html.P([html.B("Changed since: "), _differences(r, b)], className="compare-diff"),
        html.P(f"Time responses over {r.t_end:g} s, both {start}; change = current − baseline; roll in "
               "degrees (radians in the CSV).", className="compare-note"),
    ]
    return [*head, _table(rows)], token_of(r, sw, theme=theme, base=b)


def compare_csv(store: Any, base: Any) -> dict | None:
    """The comparison as a CSV download (SI units, roll in rad), with both designs in its header."""
    try:
        cur = restore(store, "store")
        subs = split(store)
        rows, _, b = compare_rows(subs["time"], subs["sweep"], base)
    except (ValueError, LookupError):  # StoreError is a ValueError
        return None
    def col(attr: str) -> np.ndarray:
        return np.array([np.nan if getattr(x, attr) is None else getattr(x, attr) for x in rows], dtype=float)

    cols = {"metric": np.array([x.key for x in rows]), "unit": np.array([x.unit for x in rows]),
            "baseline": col("base"), "current": col("current"), "change": col("delta"),
            "change_percent": col("percent")}
    baseline_lines = "; ".join(parameter_header(b.vehicle, b.road)[1:])
    return csv_download(cols, f"halfcar_compare_{export_name(cur)}.csv", cur.vehicle, cur.road,
                        duration=f"{cur.t_end!r} s", start=cur.start, baseline=f"base={b.text}",
                        baseline_parameters=baseline_lines)


def _update(change: Change) -> dict[str, Any]:
    """New inputs or a new baseline, when on screen: the table and its token."""
    if not change.redraw(("time", "sweep", "base")) or not change.draw["compare"]:
        return {}
    children, tok = compare_view(change.subs["time"], change.subs["sweep"], change.base, change.present)
    return {"compare": children, "compare_token": tok}


def _graph() -> html.Div:
    return html.Div(id=ids.COMPARE_TABLE, className="compare-stage", role="region",
                    **{"data-token": "", "aria-label": "the baseline and the current design compared"})


def _tools() -> list:
    return [html.Button("Download comparison (CSV)", id=ids.DOWNLOAD_COMPARE_BTN, n_clicks=0,
                        className="download", title="the table in SI units (roll in rad), with every "
                                                    "parameter of both designs in its header")]


def _extra() -> list:
    return [dcc.Download(id=ids.DOWNLOAD_COMPARE)]


VIEW = View(
    key="compare",
    label="Compare with the baseline",
    stores=("time", "sweep"),
    outputs={"compare": (ids.COMPARE_TABLE, "children"), "compare_token": (ids.COMPARE_TABLE, "data-token")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=560,
    narrow_height=900,
    caption=CAPTION,
    graph=_graph,
    ghost=True,
    images=False,  # a table: its CSV is the export
)


@callback(
    Output(ids.COMPARE_TABLE, "children"),
    Output(ids.COMPARE_TABLE, "data-token"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_TIME, "data"),
    State(ids.STORE_SWEEP, "data"),
    State(ids.BASELINE, "data"),
    State(ids.MODE, "data"),
    prevent_initial_call=True,
)
def on_compare(visible, time_sub, sweep_sub, base, present):
    """The table when it comes into view out of date (the state callback draws the rest)."""
    (draw,) = draws(visible, "compare")
    return compare_view(time_sub, sweep_sub, base, present) if draw else (no_update, no_update)


def pin_note(base: Any) -> tuple[Any, bool]:
    """The control panel's line about the baseline, and whether *Unpin* is disabled."""
    b = baseline_of(base)
    if b is None:
        return "Nothing pinned: pin the current design to compare the next ones with it.", True
    return [html.B("Pinned: "), summary(b), " — ", html.A("compare ↓", href=f"#{ids.COMPARE_TABLE}")], False


@callback(
    Output(ids.PIN_NOTE, "children"),
    Output(ids.UNPIN, "disabled"),
    Input(ids.BASELINE, "data"),
)
def on_pin_note(base):
    return pin_note(base)


@callback(
    Output(ids.DOWNLOAD_COMPARE, "data"),
    Input(ids.DOWNLOAD_COMPARE_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_download_compare(_n, store, base):
    return compare_csv(store, base) or no_update


# "Copy link": the page's full address (every control and the baseline are in it) to the clipboard.
clientside_callback(
    "function(n) { return n ? window.location.href : window.dash_clientside.no_update; }",
    Output(ids.COPY_LINK, "content"),
    Input(ids.COPY_LINK, "n_clicks"),
    prevent_initial_call=True,
)
