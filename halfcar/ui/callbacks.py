"""The state callback of the dashboard and the page-wide ones, registered with ``dash.callback`` on import.

Each callback is a thin wrapper around a plain function of the same name
without the ``on_`` prefix (``sync_state``, ``layout_mode``, …), which tests
call directly.  The views' own callbacks live in their modules
(:mod:`.views`), registered when this module imports the registry.

Flow: one callback (:func:`sync_state`) owns the URL, the presets and every
control; it writes the params store and its sub-stores by dependency
(:func:`halfcar.ui.state.split`), each only when it changes, and in the same
answer draws the views on screen whose sub-store changed (:func:`state_views`:
one round trip per control change; the frequency view answers a new car with
what is quick and fills its steady state in a second request,
:mod:`.views.freq`), so moving omega does not recompute the sweep; when only
the current point moves, the frequency response and the lift-off map get a
:class:`dash.Patch` that moves their markers instead of a new figure.  The
view callbacks read the sub-stores as State and redraw only
on a phase-pair, threshold or wavelength change, or when a view comes
into view out of date.

The display mode (presentation mode, a phone-sized screen) is part of the
state: the state callback writes it to ``ids.MODE`` and redraws the views on
screen in the new mode; every view's token names its mode, so a view drawn
in another mode is redrawn when it comes into view.  Presets and Reset keep
presentation mode (it is not a parameter).  The page's own behaviour (the
panel, the cards shown in presentation mode, scrolling to a view) is client
side, in assets/panel.js.
"""

from __future__ import annotations

import json
from typing import Any

from dash import (
    ALL,
    ClientsideFunction,
    Input,
    Output,
    State,
    callback,
    clientside_callback,
    ctx,
    html,
    no_update,
)

from . import baseline, ids
from .layout import value_label_id
from .presets import PRESETS, preset_controls
from .roads import ROAD_SLIDERS
from .state import (
    DEFAULTS,
    SLIDER_SPECS,
    Visibility,
    apply_drive,
    assemble,
    checked,
    encode_query,
    mode_of,
    parse_query,
    previous_subs,
    ride_error_of,
    settled,
    split,
    visibility,
)
from .views import STATE_OUTPUTS, VIEWS, Change, first_screen, view_tokens

__all__ = [
    "CONTROL_IDS",
    "SLIDER_SPECS",
    "from_widgets",
    "state_views",
    "sync_state",
    "to_widgets",
]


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
    ids.START,
    ids.WINDOW,
    ids.BIF_COORD,
    ids.DRIVE,
    ids.PMAP_GRID,
    ids.LAG,
    *ids.ROAD_CONTROLS,
    ids.RATTLE,
)
_CHECKS = (ids.UNEQUAL, ids.PRESENT, ids.WINDOW, ids.DRIVE)
#: Controls that are not parameters: a preset or Reset leaves them as they are.
_KEPT = (ids.PRESENT,)


def to_widgets(values: dict[str, Any]) -> dict[str, Any]:
    """Control values as the widgets hold them (checklists as lists)."""
    return {k: (["on"] if values[k] else []) if k in _CHECKS else values[k] for k in CONTROL_IDS}


def from_widgets(widgets: dict[str, Any]) -> dict[str, Any]:
    """Widget values as control values (checklists as bools)."""
    return {k: checked(widgets.get(k)) if k in _CHECKS else widgets.get(k) for k in CONTROL_IDS}


def _messages(warnings: list[str], error: str | None, ride_error: str | None = None) -> list:
    out = []
    if error:
        out.append(
            html.Div(
                ["⚠ Invalid input: ", html.Code(error), " — fix it to update the views."], className="error"
            )
        )
    elif ride_error:
        out.append(html.Div(["⚠ Road of the ride view: ", html.Code(ride_error)], className="error"))
    if warnings:
        out.append(html.Div(["URL: " + "; ".join(warnings)], className="warning"))
    return out


# --- state ---------------------------------------------------------------------------------


def sync_state(
    trigger: Any, search: str | None, widgets: dict[str, Any], current: dict | None, screen: Any = None,
    old_mode: Any = None, base: Any = None,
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
    screen : dict, optional
        ``{"narrow": bool}`` from the page (assets/panel.js): a phone-sized screen.
    old_mode : dict, optional
        the display mode the views were drawn in (``ids.MODE``).
    base : str, optional
        the pinned design the page holds (``ids.BASELINE``, :mod:`.baseline`); ``ids.PIN`` pins the
        current controls, ``ids.UNPIN`` clears it, the URL's ``base=`` sets it on a page load; presets
        and Reset keep it.

    Returns
    -------
    dict with ``controls`` (widget values or ``no_update`` each), ``y02_disabled``,
    ``omega_disabled`` (ω follows the vehicle speed), ``store``, ``subs`` (the sub-stores by
    dependency, each or ``no_update``), ``mode`` (the display mode or ``no_update``), ``tokens``
    (JSON of the views' expected tokens), ``search``, ``message`` and ``baseline`` (the pinned
    design's text, None or ``no_update``).
    """
    warnings: list[str] = []
    old_base = base
    kept = {k: from_widgets(widgets or {}).get(k) for k in _KEPT}
    kept = {k: bool(v) for k, v in kept.items() if v is not None}
    if trigger is None or trigger == ids.URL:
        values, warnings = parse_query(search)
        out_controls = to_widgets(values)
        base, base_warnings = baseline.from_query(search)
        warnings += base_warnings
    elif isinstance(trigger, dict) and trigger.get("type") == ids.PRESET and trigger.get("index") in PRESETS:
        values = preset_controls(trigger["index"], kept)
        out_controls = to_widgets(values)
    elif trigger == ids.RESET:
        values = dict(DEFAULTS)
        values.update(kept)
        values[ids.Y02] = values[ids.Y0]
        out_controls = to_widgets(values)
    else:
        values = from_widgets(widgets)
        out_controls = {k: no_update for k in CONTROL_IDS}
        if not values[ids.UNEQUAL] and values[ids.Y02] != values[ids.Y0]:
            values[ids.Y02] = values[ids.Y0]
            out_controls[ids.Y02] = values[ids.Y0]
        before = values.get(ids.OMEGA)
        note = apply_drive(values)
        if note:
            warnings.append(note)
        if values.get(ids.OMEGA) != before:
            out_controls[ids.OMEGA] = values[ids.OMEGA]
    if widgets:  # a control the page already shows is not set again: its callbacks would fire for nothing
        out_controls = {k: no_update if k in widgets and widgets[k] == v else v
                        for k, v in out_controls.items()}
    if trigger is not None and trigger != ids.URL:
        base, note = _pinned(trigger, values, base)
        if note:
            warnings.append(note)
    out = _state_out(values, out_controls, warnings, search, current, mode_of(values[ids.PRESENT], screen),
                     old_mode, base)
    out["baseline"] = no_update if base == old_base else base
    out["_base_changed"] = base != old_base
    return out


def _pinned(trigger: Any, values: dict[str, Any], base: Any) -> tuple[str | None, str | None]:
    """The baseline after ``trigger``: the current design (Pin), none (Unpin), else the one held.

    The one held comes from the browser: one that is not a valid baseline is dropped and reported.
    """
    if trigger == ids.PIN:
        try:
            return baseline.pin(values), None
        except ValueError as exc:
            held = baseline.baseline_of(base)
            return (held.text if held else None), f"cannot pin an invalid design: {exc}"
    if trigger == ids.UNPIN or base is None:
        return None, None
    held = baseline.baseline_of(base)
    if held is None:
        return None, "the pinned design held by the page is not a valid one; dropped"
    return held.text, None


def _state_out(
    values: dict[str, Any], out_controls: dict, warnings: list[str], search: str | None, current: Any,
    mode: dict[str, Any] | None = None, old_mode: Any = None, base: str | None = None,
) -> dict[str, Any]:
    """The outputs of :func:`sync_state`; ``_values``, ``_subs``, ``_old`` and ``_mode_changed``
    (private) say what changed."""
    mode = mode or mode_of(values.get(ids.PRESENT), None)
    store = assemble(values)
    subs = split(store)
    old = previous_subs(current)  # `current` went through JSON (ints for whole floats), or is forged
    new_search = baseline.with_query(encode_query(values), base)
    base_token = b.token if (b := baseline.baseline_of(base)) else None
    same_mode = isinstance(old_mode, dict) and old_mode.get("key") == mode["key"]
    return {
        "controls": out_controls,
        "y02_disabled": not values[ids.UNEQUAL],
        "omega_disabled": bool(values.get(ids.DRIVE)),
        "store": no_update if store == current else store,
        "subs": {k: no_update if old.get(k) == sub else sub for k, sub in subs.items()},
        "mode": no_update if same_mode else mode,
        "tokens": json.dumps(view_tokens(subs, mode["key"], base_token), sort_keys=True),
        "search": no_update if new_search == (search or "") else new_search,
        "message": _messages(warnings, store["error"], ride_error_of(store)),
        "_values": values,
        "_subs": subs,
        "_old": old,
        "_mode": mode,
        "_mode_changed": not same_mode and old_mode is not None,
        "_base": base,
    }


_SUB_IDS = {
    "time": ids.STORE_TIME,
    "sweep": ids.STORE_SWEEP,
    "vehicle": ids.STORE_VEHICLE,
    "point": ids.STORE_POINT,
    "ride": ids.STORE_RIDE,
}


def state_views(
    values: dict[str, Any], subs: dict[str, dict], old: dict[str, dict], visible: Any,
    mode: dict[str, Any] | None = None, mode_changed: bool = False, base: Any = None,
    base_changed: bool = False, first: frozenset[str] | None = None,
) -> dict[str, Any]:
    """The views whose inputs changed with the state, drawn in the same answer (one round trip).

    A view off screen (``visible``, from assets/visibility.js) is left as it is
    and drawn when it comes into view; the status lines are always current.
    Before the page has measured what it shows (``visible`` unset), every view
    is drawn, except at a page load given ``first``: then only those views
    (:func:`.views.first_screen`), so that the browser paints the first one
    without drawing every figure of the page before it.
    When only the current point moved, the frequency response and the lift-off
    map on screen (and up to date) get a :class:`dash.Patch` moving their markers.
    Every sub-store is validated again by the views (:func:`.state.restore`);
    what each view draws is its ``update`` (:class:`.views.View`).  A new
    display mode (``mode_changed``) redraws every view on screen in it; a new baseline
    (``base``, ``base_changed``: pinned, unpinned) the views that show it.
    """
    out: dict[str, Any] = {k: no_update for k in STATE_OUTPUTS}
    changed = {k for k, sub in subs.items() if old.get(k) != sub}
    if mode_changed:
        changed.add("mode")
    if base_changed:
        changed.add("base")
    if not changed:
        return out
    vis = visibility(visible)
    if first is not None and vis.visible is None:
        vis = Visibility(first, frozenset())
    draw = {v: vis.draws(v, False) for v in ids.VIEWS}
    fresh = {v: draw[v] and v not in vis.stale for v in ids.VIEWS}  # drawn at the previous step
    on_screen = {v: vis.visible is not None and v in vis.visible for v in ids.VIEWS}
    change = Change(values, subs, frozenset(changed), draw, fresh, on_screen, mode, base)
    for view in VIEWS:
        out.update(view.update(change))
    return out


@callback(
    output={
        "controls": {k: Output(k, "value") for k in CONTROL_IDS},
        "y02_disabled": Output(ids.Y02, "disabled"),
        "omega_disabled": Output(ids.OMEGA, "disabled"),
        "store": Output(ids.STORE, "data"),
        "subs": {k: Output(v, "data") for k, v in _SUB_IDS.items()},
        "mode": Output(ids.MODE, "data"),
        "tokens": Output(ids.VIEW_TOKENS, "children"),
        "search": Output(ids.URL, "search"),
        "message": Output(ids.STATUS_PARAMS, "children"),
        "baseline": Output(ids.BASELINE, "data"),
        "views": {k: Output(i, p, allow_duplicate=True) for k, (i, p) in STATE_OUTPUTS.items()},
        "first": Output(ids.FIRST_DRAWN, "children"),
    },
    inputs={
        "search": Input(ids.URL, "search"),
        "widgets": {k: Input(k, "value") for k in CONTROL_IDS},
        "presets": Input({"type": ids.PRESET, "index": ALL}, "n_clicks"),
        "reset": Input(ids.RESET, "n_clicks"),
        "screen": Input(ids.SCREEN, "data"),
        "pin": Input(ids.PIN, "n_clicks"),
        "unpin": Input(ids.UNPIN, "n_clicks"),
        "current": State(ids.STORE, "data"),
        "base": State(ids.BASELINE, "data"),
        "visible": State(ids.VISIBLE, "data"),
        "old_mode": State(ids.MODE, "data"),
        "drawn": State(ids.SETTLED, "data"),
    },
    prevent_initial_call="initial_duplicate",
)
def on_state(search, widgets, presets, reset, screen, pin, unpin, current, base, visible, old_mode,
             drawn=None):
    """The state and, in the same answer, the views on screen whose inputs (or display mode) changed."""
    visible = settled(visible, drawn)
    out = sync_state(ctx.triggered_id, search, widgets, current, screen, old_mode, base)
    values, subs, old = out.pop("_values"), out.pop("_subs"), out.pop("_old")
    mode, mode_changed = out.pop("_mode"), out.pop("_mode_changed")
    load = visibility(visible).visible is None and ctx.triggered_id in (None, ids.URL)
    first = first_screen(values.get(ids.VIEW), mode["present"]) if load else None
    out["views"] = state_views(values, subs, old, visible, mode, mode_changed, out.pop("_base"),
                               out.pop("_base_changed"), first)
    out["first"] = json.dumps(_drawn(first, out["views"])) if first is not None else no_update
    return out


def _drawn(first: frozenset[str], views: dict[str, Any]) -> list[str]:
    """The views of ``first`` that the answer ``views`` draws (a status line alone is not a drawing)."""
    return sorted(v.key for v in VIEWS if v.key in first and any(
        views.get(name) is not no_update for name, (cid, _prop) in v.outputs.items() if cid != v.status))


# --- the page: panel, cards in presentation mode, scrolling to a view (client side, assets/panel.js) ----

clientside_callback(
    ClientsideFunction(namespace="page", function_name="screen"),
    Output(ids.SCREEN, "data"),
    Input(ids.URL, "pathname"),
)

clientside_callback(
    ClientsideFunction(namespace="page", function_name="panel"),
    Output(ids.PANEL, "data"),
    Input(ids.PANEL_TOGGLE, "n_clicks"),
    Input(ids.PANEL_CLOSE, "n_clicks"),
    Input(ids.PANEL_SHADE, "n_clicks"),
    Input(ids.PRESENT, "value"),
    Input(ids.SCREEN, "data"),
    Input({"type": ids.PRESET, "index": ALL}, "n_clicks"),
    State(ids.PANEL, "data"),
)

clientside_callback(
    ClientsideFunction(namespace="page", function_name="layout"),
    Output(ids.ROOT, "className"),
    Output({"type": ids.CARD, "index": ALL}, "className"),
    Input(ids.PRESENT, "value"),
    Input(ids.VIEW, "value"),
    Input(ids.PANEL, "data"),
    Input(ids.SCREEN, "data"),
)

# the road selector shows the inputs of the selected road (assets/style.css: .road-select.kind-<kind>)
clientside_callback(
    """function(kind) { return 'control road-select kind-' + (kind || 'sine'); }""",
    Output(ids.ROAD_SELECT, "className"),
    Input(ids.ROAD, "value"),
)

clientside_callback(
    ClientsideFunction(namespace="page", function_name="omegaReadout"),
    Output(ids.OMEGA_READOUT, "children"),
    Input(ids.SPEED, "drag_value"),
    Input(ids.SPEED, "value"),
    Input(ids.WAVELENGTH, "value"),
    Input(ids.DRIVE, "value"),
)


# --- value labels (client side: they follow the thumb while dragging) ---------------------------


def _register_value_labels() -> None:
    for key, spec in {**SLIDER_SPECS, **ROAD_SLIDERS}.items():
        decimals = len(spec.fmt.format(spec.step).split(".")[1]) if "." in spec.fmt.format(spec.step) else 0
        unit = "" if spec.unit == "-" else " " + spec.unit
        clientside_callback(
            f"""function(drag, value) {{
                var v = (drag === undefined || drag === null) ? value : drag;
                if (v === undefined || v === null) {{ return ''; }}
                var s = Number(v).toFixed({decimals});
                // a value off the step (a preset, a click on a figure) shows its own digits
                if (Math.abs(Number(s) - Number(v)) > 1e-9) {{
                    s = String(Number(Number(v).toFixed({decimals + 2})));
                }}
                return s + '{unit}';
            }}""",
            Output(value_label_id(key), "children"),
            Input(key, "drag_value"),
            Input(key, "value"),
        )


_register_value_labels()


# --- presets and view= links bring their view into sight (client side) ---------------------------------

clientside_callback(
    ClientsideFunction(namespace="page", function_name="scrollToView"),
    Output(ids.PRESET_SCROLL, "data"),
    Input(ids.VIEW, "value"),
    Input({"type": ids.PRESET, "index": ALL}, "n_clicks"),
    Input(ids.RESET, "n_clicks"),  # Reset brings the chosen view (Table 1's: the time response) back
    prevent_initial_call=True,
)
