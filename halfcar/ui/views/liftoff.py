"""The lift-off map view: its card with the wavelength of the speed axis, its figure and caption.

Two boundaries: the steady grazing onset ``y0*(omega)`` (:func:`halfcar.liftoff_onset`)
and the first lift-off from rest ``y0_rest(omega)`` (:func:`halfcar.rest_onset`);
the caption (:data:`CAPTION`) says why they differ.  When only the current
point moves, the figure gets a :class:`dash.Patch` moving its markers
instead of a new figure.
"""

from __future__ import annotations

from typing import Any

from dash import Input, Output, Patch, State, callback, html, no_update

from ... import vehicle_speed
from ...figures.liftoff import LIFTOFF_MARKER_TRACES, liftoff_map_figure
from .. import compute, ids
from ..state import HELP, StoreError, check_wavelength
from .base import Change, View, baseline_of, draws, message_for, recall, restore_all, tag, theme_of, token_of

__all__ = ["CAPTION", "VIEW", "liftoff_view", "on_liftoff"]

#: Where the two boundaries differ, and why (under the figure).
CAPTION = (
    "What you see: two boundaries. Above y0* (the steady onset; blue where the left wheel lifts first, "
    "red the right) the settled motion lifts a wheel; above y0_rest (dotted, the first lift-off from "
    "rest) a run from rest already does, within the paper's window. The transient from rest overshoots "
    "the steady state, so a "
    "wheel leaves the road from rest at a smaller y0 — and, for a fixed y0, at a lower ω (the separation "
    "point S) — than once the motion has settled (orange band). The second plot is the same against speed."
)


def liftoff_view(
    sub: dict | None,
    point: dict | None,
    wavelength: Any = 8.0,
    present: Any = False,
    point_only: bool = False,
    base: Any = None,
):
    """The lift-off map (onset amplitude per wheel vs frequency and speed).

    With ``point_only`` the answer is a :class:`dash.Patch` moving the markers.  ``base``: the
    pinned baseline, whose boundaries and (omega, y0) are drawn as ghosts.
    """
    theme = theme_of(present)
    pairs = ((sub, "vehicle"), (point, "point"))
    try:
        veh, pt = restore_all(*pairs)
        T = check_wavelength(wavelength)
    except StoreError as exc:
        return message_for(exc, pairs, "Lift-off map", theme)
    b = baseline_of(base)
    tok = token_of(veh, pt, theme=theme, base=b)
    omega, y0 = pt.omega, pt.y0
    speed = float(vehicle_speed(omega, T))
    if point_only:
        patch = Patch()
        for i, x in zip(LIFTOFF_MARKER_TRACES, (omega, speed), strict=True):
            patch["data"][i]["x"] = [x]
            patch["data"][i]["y"] = [y0]
        patch["layout"]["meta"] = {"token": tok}
        return patch
    onset = compute.onset(veh.vehicle).result
    rest = compute.rest_onset(veh.vehicle).result
    ghost = point = None
    if b is not None:
        ghost = (recall(compute.onset, b.vehicle), recall(compute.rest_onset, b.vehicle))
        point = (b.road.omega, float(vehicle_speed(b.road.omega, T)), b.y0)
    fig = liftoff_map_figure(onset, rest, y0, omega, vehicle_speed(onset.omega, T), speed, T, theme,
                             baseline=ghost, baseline_point=point)
    return tag(fig, tok)


def _update(change: Change) -> dict[str, Any]:
    """A new vehicle or point, when on screen: a patch if only the point moved and the map is up to date."""
    changed = change.changed
    if not change.redraw(("vehicle", "point", "base")) or not change.draw["liftoff"]:
        return {}
    fig = liftoff_view(
        change.subs["vehicle"],
        change.subs["point"],
        change.values.get(ids.WAVELENGTH),
        change.present,
        point_only=not changed & {"vehicle", "mode", "base"} and change.fresh["liftoff"],
        base=change.base,
    )
    return {"liftoff": fig}


def _tools() -> list:
    return [html.Span("speed axis: the road wavelength T of the Road panel", className="tool-note",
                      title=HELP[ids.WAVELENGTH])]


VIEW = View(
    key="liftoff",
    label="Lift-off map",
    stores=("vehicle", "point"),
    outputs={"liftoff": (ids.FIG_LIFTOFF, "figure")},
    update=_update,
    tools=_tools,
    height=560,
    narrow_height=900,
    caption=CAPTION,
    ghost=True,
)


@callback(
    Output(ids.FIG_LIFTOFF, "figure"),
    Input(ids.WAVELENGTH, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.STORE_POINT, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_liftoff(wavelength, visible, sub, point, present, base=None):
    (draw,) = draws(visible, "liftoff")
    if not draw:
        return no_update
    return liftoff_view(sub, point, wavelength, present, base=base)
