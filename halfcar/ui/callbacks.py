"""Callbacks of the dashboard, registered with ``dash.callback`` on import.

Each callback is a thin wrapper around a plain function of the same name
without the ``on_`` prefix (``time_view``, ``sync_state``, …), which tests
call directly: read controls -> build params (the dataclasses validate) ->
compute through the cache (:mod:`.compute`) -> figure builders.

Flow: one callback (:func:`sync_state`) owns the URL, the presets and every
control; it writes the params store and its sub-stores by dependency
(:func:`halfcar.ui.state.split`), each only when it changes, and in the same
answer draws the views on screen whose sub-store changed (:func:`state_views`:
one round trip per control change), so moving omega does not recompute the
sweep; when only the current point moves, the frequency response and the
lift-off map get a :class:`dash.Patch` that moves their markers instead of a
new figure.  The view callbacks read the sub-stores as State and redraw only
on a theme, phase-pair, threshold or wavelength change, or when a view comes
into view out of date.
"""

from __future__ import annotations

import json
from typing import Any

from dash import ALL, Input, Output, Patch, State, callback, ctx, dcc, html, no_update

from .. import figures, speed_bands, vehicle_speed
from ..params import check_real
from . import compute, ids
from .export import columns_to_csv
from .layout import bands_table
from .state import (
    DEFAULTS,
    PRESETS,
    ROLLOVER_DEG,
    SLIDER_SPECS,
    THRESHOLD_LIMITS,
    Restored,
    StoreError,
    assemble,
    check_wavelength,
    encode_query,
    parse_query,
    preset_controls,
    previous_subs,
    restore,
    split,
    view_tokens,
    visibility,
)

#: Every control whose value the URL carries, in a fixed order.
CONTROL_IDS = (
    *ids.SLIDERS,
    *ids.MORE,
    ids.UNEQUAL,
    ids.PHASE_PAIR,
    ids.WAVELENGTH,
    ids.THRESHOLD,
    ids.PRESENT,
    ids.VIEW,
)
_CHECKS = (ids.UNEQUAL, ids.PRESENT)
DASH = "\u2013"
#: Most points of one on-screen time trace (min/max buckets keep the peaks; the CSV has every sample).
SCREEN_POINTS = 600


def _on(v: Any) -> bool:
    """A checklist value (list of ticked values) or bool as bool."""
    return bool(v) if not isinstance(v, list | tuple) else "on" in v


def to_widgets(values: dict[str, Any]) -> dict[str, Any]:
    """Control values as the widgets hold them (checklists as lists)."""
    return {k: (["on"] if values[k] else []) if k in _CHECKS else values[k] for k in CONTROL_IDS}


def from_widgets(widgets: dict[str, Any]) -> dict[str, Any]:
    """Widget values as control values (checklists as bools)."""
    return {k: _on(widgets.get(k)) if k in _CHECKS else widgets.get(k) for k in CONTROL_IDS}


def _messages(warnings: list[str], error: str | None) -> list:
    out = []
    if error:
        out.append(
            html.Div(
                ["⚠ Invalid input: ", html.Code(error), " — fix it to update the views."], className="error"
            )
        )
    if warnings:
        out.append(html.Div(["URL: " + "; ".join(warnings)], className="warning"))
    return out


# --- state ---------------------------------------------------------------------------------


def sync_state(
    trigger: Any, search: str | None, widgets: dict[str, Any], current: dict | None
) -> dict[str, Any]:
    """Reconcile URL, presets and controls into control values, the params stores and the URL.

    Parameters
    ----------
    trigger : None | str | dict
        what fired: None (page load) or ``ids.URL`` -> parse the query;
        ``{"type": ids.PRESET, "index": name}`` -> that preset; ``ids.RESET``
        -> Table 1; a control id -> the widgets' values.
    search : str
        the URL query string.
    widgets : dict
        the current widget values by control id.
    current : dict or None
        the params store as it is (unchanged stores are not rewritten, so
        nothing is recomputed).

    Returns
    -------
    dict with ``controls`` (widget values or ``no_update`` each), ``y02_disabled``,
    ``store``, ``subs`` (the sub-stores by dependency, each or ``no_update``),
    ``tokens`` (JSON of the views' expected tokens), ``search`` and ``message``.
    """
    warnings: list[str] = []
    if trigger is None or trigger == ids.URL:
        values, warnings = parse_query(search)
        out_controls = to_widgets(values)
    elif isinstance(trigger, dict) and trigger.get("type") == ids.PRESET and trigger.get("index") in PRESETS:
        values = preset_controls(trigger["index"])
        out_controls = to_widgets(values)
    elif trigger == ids.RESET:
        values = dict(DEFAULTS)
        values[ids.Y02] = values[ids.Y0]
        out_controls = to_widgets(values)
    else:
        values = from_widgets(widgets)
        out_controls = {k: no_update for k in CONTROL_IDS}
        if not values[ids.UNEQUAL] and values[ids.Y02] != values[ids.Y0]:
            values[ids.Y02] = values[ids.Y0]
            out_controls[ids.Y02] = values[ids.Y0]
    return _state_out(values, out_controls, warnings, search, current)


def _state_out(
    values: dict[str, Any], out_controls: dict, warnings: list[str], search: str | None, current: Any
) -> dict[str, Any]:
    """The outputs of :func:`sync_state`; ``_values``, ``_subs`` and ``_old`` (private) say what changed."""
    store = assemble(values)
    subs = split(store)
    old = previous_subs(current)  # `current` went through JSON (ints for whole floats), or is forged
    new_search = encode_query(values)
    return {
        "controls": out_controls,
        "y02_disabled": not values[ids.UNEQUAL],
        "store": no_update if store == current else store,
        "subs": {k: no_update if old.get(k) == sub else sub for k, sub in subs.items()},
        "tokens": json.dumps(view_tokens(subs), sort_keys=True),
        "search": no_update if new_search == (search or "") else new_search,
        "message": _messages(warnings, store["error"]),
        "_values": values,
        "_subs": subs,
        "_old": old,
    }


_SUB_IDS = {
    "time": ids.STORE_TIME,
    "sweep": ids.STORE_SWEEP,
    "vehicle": ids.STORE_VEHICLE,
    "point": ids.STORE_POINT,
}


_VIEW_OUTPUTS = {
    "time": (ids.FIG_TIME, "figure"),
    "status_time": (ids.STATUS_TIME, "children"),
    "phase": (ids.FIG_PHASE, "figure"),
    "freq": (ids.FIG_FREQ, "figure"),
    "status_sweep": (ids.STATUS_SWEEP, "children"),
    "speed": (ids.FIG_SPEED, "figure"),
    "bands": (ids.BANDS_TABLE, "children"),
    "liftoff": (ids.FIG_LIFTOFF, "figure"),
}


def state_views(
    values: dict[str, Any], subs: dict[str, dict], old: dict[str, dict], visible: Any
) -> dict[str, Any]:
    """The views whose inputs changed with the state, drawn in the same answer (one round trip).

    A view off screen (``visible``, from assets/visibility.js) is left as it is
    and drawn when it comes into view; the status lines are always current.
    When only the current point moved, the frequency response and the lift-off
    map on screen (and up to date) get a :class:`dash.Patch` moving their markers.
    Every sub-store is validated again by the views (:func:`.state.restore`).
    """
    out: dict[str, Any] = {k: no_update for k in _VIEW_OUTPUTS}
    changed = {k for k, sub in subs.items() if old.get(k) != sub}
    if not changed:
        return out
    vis = visibility(visible)
    draw = {v: vis.draws(v, False) for v in ids.VIEWS}
    fresh = {v: draw[v] and v not in vis.stale for v in ids.VIEWS}  # drawn at the previous step
    present = values.get(ids.PRESENT)
    if "time" in changed:
        out["time"], out["status_time"] = time_view(subs["time"], present, draw=draw["time"])
        if draw["phase"]:
            out["phase"] = phase_view(subs["time"], values.get(ids.PHASE_PAIR), present)
    if "sweep" in changed:
        out["freq"], out["status_sweep"] = freq_view(subs["sweep"], subs["point"], present, draw=draw["freq"])
    elif "point" in changed and draw["freq"]:
        out["freq"] = freq_view(subs["sweep"], subs["point"], present, point_only=fresh["freq"])[0]
    if "vehicle" in changed and draw["speed"]:
        out["speed"], out["bands"] = speed_view(subs["vehicle"], values.get(ids.THRESHOLD), present)
    if ("vehicle" in changed or "point" in changed) and draw["liftoff"]:
        out["liftoff"] = liftoff_view(
            subs["vehicle"],
            subs["point"],
            values.get(ids.WAVELENGTH),
            present,
            point_only="vehicle" not in changed and fresh["liftoff"],
        )
    return out


@callback(
    output={
        "controls": {k: Output(k, "value") for k in CONTROL_IDS},
        "y02_disabled": Output(ids.Y02, "disabled"),
        "store": Output(ids.STORE, "data"),
        "subs": {k: Output(v, "data") for k, v in _SUB_IDS.items()},
        "tokens": Output(ids.VIEW_TOKENS, "children"),
        "search": Output(ids.URL, "search"),
        "message": Output(ids.STATUS_PARAMS, "children"),
        "views": {k: Output(i, p, allow_duplicate=True) for k, (i, p) in _VIEW_OUTPUTS.items()},
    },
    inputs={
        "search": Input(ids.URL, "search"),
        "widgets": {k: Input(k, "value") for k in CONTROL_IDS},
        "presets": Input({"type": ids.PRESET, "index": ALL}, "n_clicks"),
        "reset": Input(ids.RESET, "n_clicks"),
        "current": State(ids.STORE, "data"),
        "visible": State(ids.VISIBLE, "data"),
    },
    prevent_initial_call="initial_duplicate",
)
def on_state(search, widgets, presets, reset, current, visible):
    """The state and, in the same answer, the views on screen whose inputs changed."""
    out = sync_state(ctx.triggered_id, search, widgets, current)
    values, subs, old = out.pop("_values"), out.pop("_subs"), out.pop("_old")
    out["views"] = state_views(values, subs, old, visible)
    return out


def layout_mode(present: Any, view: str, order: list[str]) -> tuple[str, list[str]]:
    """Root class and card classes: in presentation mode only the chosen view is shown."""
    on = _on(present)
    classes = ["card" if not on or v == view else "card hidden" for v in order]
    return ("app present" if on else "app"), classes


@callback(
    Output(ids.ROOT, "className"),
    Output({"type": ids.CARD, "index": ALL}, "className"),
    Input(ids.PRESENT, "value"),
    Input(ids.VIEW, "value"),
)
def on_layout_mode(present, view):
    order = [o["id"]["index"] for o in ctx.outputs_list[1]]
    return layout_mode(present, view, order)


# --- views ---------------------------------------------------------------------------------


def _theme(present: Any) -> figures.Theme:
    return figures.PRESENTATION if _on(present) else figures.NORMAL


def _restore(*pairs: tuple[Any, str]) -> list[Restored]:
    """The stores a view reads, validated (:func:`.state.restore`); raises StoreError."""
    return [restore(sub, kind) for sub, kind in pairs]


def _tag(fig, token: str):
    """Stamp the figure with the token of the inputs it shows (tests and the benchmark wait for it)."""
    fig.layout.meta = {"token": token}
    return fig


def _token(*stores: Restored) -> str:
    return ":".join(r.token for r in stores)


def _refused(exc: StoreError, pairs: tuple[tuple[Any, str], ...]) -> str:
    """The token a view carries while it shows a message: what :func:`.state.view_tokens` expects."""
    toks = []
    for sub, kind in pairs:
        try:
            toks.append(restore(sub, kind).token)
        except StoreError as e:
            toks.append(e.token)
    return ":".join(toks)


def _message(exc: StoreError, pairs, title: str, theme):
    return _tag(figures.message_figure(str(exc), title, theme), _refused(exc, pairs))


def _status_error(exc: StoreError) -> list:
    return [html.Span(str(exc), className="error")] if exc.invalid and exc.token == "malformed" else []


def _ms(seconds: float) -> str:
    return f"{1e3 * seconds:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def _cache_text(hit: bool) -> str:
    return "cache hit" if hit else "cache miss, computed"


def time_view(sub: dict | None, present: Any = False, draw: bool = True) -> tuple[Any, list]:
    """The time-response figure (Fig. 4 planes) and the time part of the status line.

    ``sub`` is the ``time`` sub-store (vehicle, road, t_end); with ``draw``
    False the figure is not built (``no_update``), only the status.
    """
    theme = _theme(present)
    pairs = ((sub, "time"),)
    try:
        (r,) = _restore(*pairs)
    except StoreError as exc:
        return _message(exc, pairs, "Time response", theme), _status_error(exc)
    tok = _token(r)
    try:
        got = compute.time_response(r.vehicle, r.road, r.t_end)
    except ValueError as exc:
        msg = f"Time response not computed: {exc}"
        return _tag(figures.message_figure(msg, "Time response", theme), tok), [
            html.Span(msg, className="error")
        ]
    resp = got.result
    n1, n2 = resp.lift_offs(1), resp.lift_offs(2)
    a1, a2 = resp.airborne_fraction(1), resp.airborne_fraction(2)
    parts = [
        html.Span(
            f"Time response ({resp.t[-1]:g} s): {_ms(got.seconds)}, {_cache_text(got.hit)}", className="item"
        ),
        html.Span(f"lift-offs: left {n1}, right {n2}", className="item lift" if n1 + n2 else "item"),
        html.Span(f"airborne: left {a1:.1%}, right {a2:.1%}", className="item"),
    ]
    if n1 + n2 == 0:
        parts.append(html.Span("both wheels stay on the road", className="item ok"))
    if not draw:
        return no_update, parts
    return _tag(figures.time_response_figure(resp, theme, max_points=SCREEN_POINTS), tok), parts


def phase_view(sub: dict | None, pair: str = "wheels", present: Any = False):
    """The phase-portrait figure (Figs. 5-6) from the ``time`` sub-store."""
    theme = _theme(present)
    pairs = ((sub, "time"),)
    try:
        (r,) = _restore(*pairs)
    except StoreError as exc:
        return _message(exc, pairs, "Phase portraits", theme)
    tok = _token(r)
    try:
        resp = compute.time_response(r.vehicle, r.road, r.t_end).result
    except ValueError as exc:
        return _tag(figures.message_figure(f"Not computed: {exc}", "Phase portraits", theme), tok)
    pair = pair if pair in ("wheels", "body") else "wheels"
    return _tag(figures.phase_portrait_figure(resp, pair, theme), tok)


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
    theme = _theme(present)
    pairs = ((sweep_sub, "sweep"), (point, "point"))
    try:
        sw_in, pt = _restore(*pairs)
    except StoreError as exc:
        return _message(exc, pairs, "Frequency response", theme), _status_error(exc)
    tok = _token(sw_in, pt)
    omega = pt.omega
    if point_only:
        patch = Patch()
        for i in figures.FREQ_OMEGA_SHAPES:
            patch["layout"]["shapes"][i]["x0"] = omega
            patch["layout"]["shapes"][i]["x1"] = omega
        patch["layout"]["meta"] = {"token": tok}
        return patch, no_update
    try:
        got = compute.sweep(sw_in.vehicle, sw_in.y01, sw_in.y02)
    except ValueError as exc:
        msg = f"Sweep not computed: {exc}"
        return _tag(figures.message_figure(msg, "Frequency response", theme), tok), [
            html.Span(msg, className="error")
        ]
    sw = got.result
    S = sw.separation_omega
    parts = [
        html.Span(
            f"Sweep ({len(sw.omega)} frequencies): {_ms(got.seconds)}, {_cache_text(got.hit)}",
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
    fig = figures.frequency_response_figure(sw, sw_in.vehicle, omega, theme, ROLLOVER_DEG)
    return _tag(fig, tok), parts


def speed_view(sub: dict | None, threshold: Any = None, present: Any = False) -> tuple[Any, Any]:
    """The resonance-speed figure (Fig. 8) and the table of speed bands to avoid (``vehicle`` sub-store)."""
    theme = _theme(present)
    pairs = ((sub, "vehicle"),)
    try:
        (r,) = _restore(*pairs)
    except StoreError as exc:
        return _message(exc, pairs, "Resonance speed", theme), _status_error(exc)
    tok = _token(r)
    note = None
    try:
        thr = check_real("threshold", threshold, THRESHOLD_LIMITS)
    except ValueError as exc:
        thr = DEFAULTS[ids.THRESHOLD]
        note = html.P(
            f"The threshold must be a number > 0 and <= {THRESHOLD_LIMITS[2]:g} ({str(exc)[:120]}); "
            f"using {thr:g}.",
            className="warning",
        )
    vehicle = r.vehicle
    try:
        lin = compute.linear(vehicle).result
        res = compute.resonances(vehicle).result
    except ValueError as exc:  # numpy's LinAlgError too: e.g. a denormal inertia passes the field checks
        msg = f"Resonance speeds not computed: {str(exc)[:200]}"
        return _tag(figures.message_figure(msg, "Resonance speed", theme), tok), [
            html.P(msg, className="error")
        ]
    body = lin.amplitude[:, 0] / lin.y01
    bands = speed_bands(lin.omega, body, thr, res.wavelengths)
    lines = vehicle_speed(lin.omega[:, None], res.wavelengths[None, :])
    fig = figures.resonance_speed_figure(lin, res, lines, bands, theme)
    rows = []
    for j, T in enumerate(res.wavelengths):
        text = ", ".join(f"{lo:.0f}{DASH}{hi:.0f}" for lo, hi in bands.speeds[j]) or "none"
        rows.append((float(T), [float(v) for v in res.speeds[:, j]], text))
    omega_bands = ", ".join(f"{lo:.1f}{DASH}{hi:.1f}" for lo, hi in bands.omega) or "none"
    table = [
        html.P(
            f"Speed bands where the body response x/y0 exceeds {thr:g} "
            f"(linear; ω bands {omega_bands} rad/s):",
            className="bands-caption",
        ),
        bands_table(rows, [float(w) for w in res.body_peaks]),
    ]
    return _tag(fig, tok), ([note] if note else []) + table


def liftoff_view(
    sub: dict | None,
    point: dict | None,
    wavelength: Any = 8.0,
    present: Any = False,
    point_only: bool = False,
):
    """The lift-off map (onset amplitude per wheel vs frequency and speed).

    With ``point_only`` the answer is a :class:`dash.Patch` moving the markers.
    """
    theme = _theme(present)
    pairs = ((sub, "vehicle"), (point, "point"))
    try:
        veh, pt = _restore(*pairs)
        T = check_wavelength(wavelength)
    except StoreError as exc:
        return _message(exc, pairs, "Lift-off map", theme)
    tok = _token(veh, pt)
    omega, y0 = pt.omega, pt.y0
    speed = float(vehicle_speed(omega, T))
    if point_only:
        patch = Patch()
        for i, x in zip(figures.LIFTOFF_MARKER_TRACES, (omega, speed), strict=True):
            patch["data"][i]["x"] = [x]
            patch["data"][i]["y"] = [y0]
        patch["layout"]["meta"] = {"token": tok}
        return patch
    onset = compute.onset(veh.vehicle).result
    fig = figures.liftoff_map_figure(onset, y0, omega, vehicle_speed(onset.omega, T), speed, T, theme)
    return _tag(fig, tok)


_VISIBLE = f"{ids.VISIBLE}.data"


def _draws(visible: Any, *views: str) -> list[bool]:
    """Per view, whether to draw it now: views off screen wait until they come into view.

    When only the visibility fired, only the views that came into view out of
    date are drawn (in full: a view drawn after a pause never gets a patch).
    """
    vis = visibility(visible)
    only = set(ctx.triggered_prop_ids) == {_VISIBLE}
    return [vis.draws(v, only) for v in views]


@callback(
    Output(ids.FIG_TIME, "figure"),
    Output(ids.STATUS_TIME, "children"),
    Output(ids.FIG_PHASE, "figure"),
    Input(ids.PHASE_PAIR, "value"),
    Input(ids.PRESENT, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_TIME, "data"),
    prevent_initial_call=True,
)
def on_time(pair, present, visible, sub):
    """Time response and phase portraits in one request: they share the simulation.

    The status line is always up to date (it is always on screen); the figures only when on screen.
    """
    draw_time, draw_phase = _draws(visible, "time", "phase")
    triggered = set(ctx.triggered_prop_ids)
    if triggered == {f"{ids.PHASE_PAIR}.value"}:  # only the pair changed
        return no_update, no_update, phase_view(sub, pair, present) if draw_phase else no_update
    if triggered == {_VISIBLE} and not (draw_time or draw_phase):
        return no_update, no_update, no_update
    fig, status = time_view(sub, present)
    if triggered == {_VISIBLE}:
        status = no_update
    return (
        fig if draw_time else no_update,
        status,
        phase_view(sub, pair, present) if draw_phase else no_update,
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
    (draw,) = _draws(visible, "freq")
    if not draw:
        return no_update, no_update
    return freq_view(sweep_sub, point, present)


@callback(
    Output(ids.FIG_SPEED, "figure"),
    Output(ids.BANDS_TABLE, "children"),
    Input(ids.THRESHOLD, "value"),
    Input(ids.PRESENT, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_VEHICLE, "data"),
    prevent_initial_call=True,
)
def on_speed(threshold, present, visible, sub):
    (draw,) = _draws(visible, "speed")
    return speed_view(sub, threshold, present) if draw else (no_update, no_update)


@callback(
    Output(ids.FIG_LIFTOFF, "figure"),
    Input(ids.WAVELENGTH, "value"),
    Input(ids.PRESENT, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.STORE_POINT, "data"),
    prevent_initial_call=True,
)
def on_liftoff(wavelength, present, visible, sub, point):
    (draw,) = _draws(visible, "liftoff")
    if not draw:
        return no_update
    return liftoff_view(sub, point, wavelength, present)


# --- export ----------------------------------------------------------------------------------


def _name(r: Restored) -> str:
    road = r.road
    return f"y01-{road.y01:g}_y02-{road.y02:g}_omega-{road.omega:g}_{r.token}"


def time_csv(store: dict | None) -> dict | None:
    """The current time response as a CSV download (full resolution), or None if invalid."""
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    resp = compute.time_response(r.vehicle, r.road, r.t_end).result
    return dcc.send_string(columns_to_csv(resp.columns()), f"halfcar_time_{_name(r)}.csv")


def sweep_csv(store: dict | None) -> dict | None:
    """The current sweep as a CSV download, or None if invalid."""
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    sw = compute.sweep(r.vehicle, r.road.y01, r.road.y02).result
    return dcc.send_string(columns_to_csv(sw.columns()), f"halfcar_sweep_{_name(r)}.csv")


@callback(
    Output(ids.DOWNLOAD_TIME, "data"),
    Input(ids.DOWNLOAD_TIME_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_time(_n, store):
    return time_csv(store) or no_update


@callback(
    Output(ids.DOWNLOAD_SWEEP, "data"),
    Input(ids.DOWNLOAD_SWEEP_BTN, "n_clicks"),
    State(ids.STORE, "data"),
    prevent_initial_call=True,
)
def on_download_sweep(_n, store):
    return sweep_csv(store) or no_update


__all__ = [
    "CONTROL_IDS",
    "SLIDER_SPECS",
    "freq_view",
    "from_widgets",
    "layout_mode",
    "liftoff_view",
    "phase_view",
    "speed_view",
    "sweep_csv",
    "sync_state",
    "time_csv",
    "time_view",
    "to_widgets",
]


# --- value labels (client side: they follow the thumb while dragging) ---------------------------


def _register_value_labels() -> None:
    from dash import clientside_callback

    from .layout import value_label_id

    for key, spec in SLIDER_SPECS.items():
        decimals = len(spec.fmt.format(spec.step).split(".")[1]) if "." in spec.fmt.format(spec.step) else 0
        unit = "" if spec.unit == "-" else " " + spec.unit
        clientside_callback(
            f"""function(drag, value) {{
                var v = (drag === undefined || drag === null) ? value : drag;
                return (v === undefined || v === null) ? '' : Number(v).toFixed({decimals}) + '{unit}';
            }}""",
            Output(value_label_id(key), "children"),
            Input(key, "drag_value"),
            Input(key, "value"),
        )


_register_value_labels()
