"""The lift-off map view: its card with the wavelength of the speed axis, its figure and caption.

Two boundaries: the steady grazing onset ``y0*(omega)`` (:func:`halfcar.liftoff_onset`)
and the first lift-off from rest ``y0_rest(omega)`` (:func:`halfcar.rest_onset`);
the caption (:data:`CAPTION`) says why they differ.  When only the current
point moves, the figure gets a :class:`dash.Patch` moving its markers
instead of a new figure.
"""

from __future__ import annotations

from typing import Any

from dash import Input, Output, Patch, State, callback, dcc, html, no_update

from ... import WAVELENGTHS, vehicle_speed
from ...figures.liftoff import LIFTOFF_MARKER_TRACES, liftoff_map_figure
from .. import compute, ids
from ..state import DEFAULTS, StoreError, check_wavelength
from .base import Change, View, caption, draws, message_for, restore_all, tag, theme_of, token_of

__all__ = ["CAPTION", "VIEW", "liftoff_view", "on_liftoff"]

#: Where the two boundaries differ, and why (under the figure).
CAPTION = (
    "Two boundaries: above y0* (solid, dashed: left, right wheel) the steady motion lifts a wheel; above "
    "y0_rest (dotted) a run from rest already does, within the paper's window. The transient from rest "
    "overshoots the steady state, so a wheel leaves the road from rest at a smaller y0 — and, for a fixed "
    "y0, at a lower ω (the paper's separation point S) — than once the motion has settled (orange band)."
)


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
    theme = theme_of(present)
    pairs = ((sub, "vehicle"), (point, "point"))
    try:
        veh, pt = restore_all(*pairs)
        T = check_wavelength(wavelength)
    except StoreError as exc:
        return message_for(exc, pairs, "Lift-off map", theme)
    tok = token_of(veh, pt)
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
    fig = liftoff_map_figure(onset, rest, y0, omega, vehicle_speed(onset.omega, T), speed, T, theme)
    return tag(fig, tok)


def _update(change: Change) -> dict[str, Any]:
    """A new vehicle or point, when on screen: a patch if only the point moved and the map is up to date."""
    changed = change.changed
    if not ("vehicle" in changed or "point" in changed) or not change.draw["liftoff"]:
        return {}
    fig = liftoff_view(
        change.subs["vehicle"],
        change.subs["point"],
        change.values.get(ids.WAVELENGTH),
        change.present,
        point_only="vehicle" not in changed and change.fresh["liftoff"],
    )
    return {"liftoff": fig}


def _tools() -> list:
    return [
        html.Label(
            [
                "speed axis for wavelength T ",
                dcc.Dropdown(
                    id=ids.WAVELENGTH,
                    value=DEFAULTS[ids.WAVELENGTH],
                    clearable=False,
                    options=[{"label": f"{w:g} m", "value": w} for w in WAVELENGTHS],
                    className="dropdown",
                ),
            ]
        )
    ]


def _extra() -> list:
    return [caption("liftoff", CAPTION)]


VIEW = View(
    key="liftoff",
    label="Lift-off map",
    stores=("vehicle", "point"),
    outputs={"liftoff": (ids.FIG_LIFTOFF, "figure")},
    update=_update,
    tools=_tools,
    extra=_extra,
)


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
    (draw,) = draws(visible, "liftoff")
    if not draw:
        return no_update
    return liftoff_view(sub, point, wavelength, present)
