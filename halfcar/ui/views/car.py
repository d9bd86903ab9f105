"""The moving car: the half-car drawn from the front, animated in the browser from the time response.

The server sends the drawing and the run once per parameter set (the store
``ids.CAR_DATA``, :func:`~halfcar.figures.car.car_animation`); assets/car.js
plays it: play / pause (``ids.PLAY``), playback speed 0.1x-1x, scrubbing, and
displacements drawn exaggerated (the factor is on the drawing).  A cursor on
the time-response plot shows the time drawn.  No request goes to the server
while it plays.

*Play ω* (``ids.PLAY_OMEGA``, assets/playomega.js) steps ω across its
slider's range (or the vehicle speed, when ω is set from it), so that the
time response, the car and the markers on the frequency response and the
lift-off map follow: the frequencies are computed once, before the first
step (:func:`prefetch`, into the cache), so each step reads the cache.
The symbols of the drawing name their controls; a click on one takes you
to it (assets/panel.js).
"""

from __future__ import annotations

import math
import time
from typing import Any

from dash import ClientsideFunction, Input, Output, State, callback, clientside_callback, dcc, html, no_update

from ... import Road
from ...figures.car import car_animation
from .. import compute, ids
from ..state import SLIDER_SPECS, StoreError, checked, omega_at_speed, restore
from .base import Change, View, draws, restore_all, theme_of, token_of

__all__ = ["CAPTION", "PLAY_STEPS", "SCALES", "VIEW", "car_view", "on_car", "on_prefetch", "prefetch",
           "step_values"]

#: The exaggeration factors offered for the drawn displacements.
SCALES = (1, 2, 5, 10)
#: How many values play-omega visits across the slider's range.
PLAY_STEPS = 23
CAPTION = (
    "What you see: the car from the front (the paper's Fig. 1): the body (m, Ix) on a spring k and a "
    "damper c each side, at b1 and b2 from its mass centre, the anti-roll bar kR, the wheels m1, m2 on "
    "their tyres kt, and the road under each wheel. Press Play to see the time response move it; a tyre "
    "turns orange while its wheel is in the air. Click a symbol to go to its control."
)


def car_view(sub: dict | None, mode: Any = False) -> dict[str, Any]:
    """What assets/car.js animates: the drawing and the run of the ``time`` sub-store, or a message.

    Returns
    -------
    dict
        :func:`~halfcar.figures.car.car_animation`'s answer, or ``{"token", "message"}`` when
        the store cannot be shown.
    """
    theme = theme_of(mode)
    try:
        (r,) = restore_all((sub, "time"))
    except StoreError as exc:
        return {"token": (exc.token if exc.invalid else "None") + "|" + theme.key, "message": str(exc)}
    tok = token_of(r, theme=theme)
    try:
        resp = compute.time_response(r.vehicle, r.road, r.t_end, r.start).result
    except ValueError as exc:
        return {"token": tok, "message": f"Not computed: {exc}"}
    return car_animation(resp, tok, r.road.y01)


def _update(change: Change) -> dict[str, Any]:
    """A new simulation: the car's run, when on screen."""
    if not change.redraw(("time",)) or not change.draw["car"]:
        return {}
    return {"car": car_view(change.subs["time"], change.present)}


def _range(id_: str, lo: float, hi: float, step: float, value: float, title: str) -> dcc.Input:
    return dcc.Input(id=id_, type="range", min=lo, max=hi, step=step, value=value, className="range",
                     debounce=False, name=title)


def _tools() -> list:
    speed = html.Label(className="car-control", title="playback speed: 0.1× (slow motion) to 1× (real time)",
                       children=["speed ", _range(ids.CAR_SPEED, 0.1, 1.0, 0.05, 0.25,
                                                  "playback speed, ×real time"),
                                 html.Span("0.25×", id="car-speed-value", className="value")])
    scrub = html.Label(className="car-control scrub", title="the time shown: drag to move through the run",
                       children=["t ", _range(ids.CAR_SCRUB, 0, 1000, 1, 0, "time shown [s]")])
    scale = html.Label(className="car-control", title="draw the displacements larger (the factor is on the "
                                                     "drawing); 1: true to scale",
                       children=["displacements ×", dcc.RadioItems(
                           id=ids.CAR_SCALE, value=1, inline=True, className="radio-inline",
                           options=[{"label": f"{s}", "value": s} for s in SCALES])])
    play_omega = html.Button(
        "▶ Play ω", id=ids.PLAY_OMEGA, n_clicks=0, className="play-omega",
        title=f"step ω from {SLIDER_SPECS[ids.OMEGA].lo:g} to {SLIDER_SPECS[ids.OMEGA].hi:g} rad/s "
              f"({PLAY_STEPS} steps; the vehicle speed instead when ω is set from it): watch the wheels "
              "leave the road as the road gets faster; press again to stop")
    return [
        html.Button("▶ Play", id=ids.PLAY, n_clicks=0, className="play", title="play / pause the car",
                    **{"aria-pressed": "false"}),
        speed, scrub, scale, play_omega,
    ]


def _graph() -> html.Div:
    return html.Div(id=ids.CAR_ANIMATION, className="car-stage", role="img",
                    **{"aria-label": "the half-car drawn from the front"})


def _extra() -> list:
    return [dcc.Store(id=ids.CAR_DATA), dcc.Store(id=ids.CAR_CLOCK), dcc.Store(id=ids.OMEGA_PREFETCH),
            dcc.Store(id=ids.OMEGA_PLAN)]


VIEW = View(
    key="car",
    label="The car, moving",
    stores=("time",),
    outputs={"car": (ids.CAR_DATA, "data")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=400,
    narrow_height=300,
    caption=CAPTION,
    companion="time",
    graph=_graph,
)


@callback(
    Output(ids.CAR_DATA, "data"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_TIME, "data"),
    State(ids.MODE, "data"),
    prevent_initial_call=True,
)
def on_car(visible, sub, mode):
    """The car's run when it comes into view out of date (the state callback sends the rest)."""
    (draw,) = draws(visible, "car")
    return car_view(sub, mode) if draw else no_update


clientside_callback(
    ClientsideFunction(namespace="car", function_name="load"),
    Output(ids.CAR_CLOCK, "data"),
    Input(ids.CAR_DATA, "data"),
)


# --- play omega ------------------------------------------------------------------------------------------


def step_values(control: str) -> list[float]:
    """The values play-omega visits: :data:`PLAY_STEPS` across the slider of ``control`` (ω or v)."""
    spec = SLIDER_SPECS[control]
    n = PLAY_STEPS
    out = []
    for i in range(n):
        v = spec.lo + (spec.hi - spec.lo) * i / (n - 1)
        out.append(round(round(v / spec.step) * spec.step, 6))
    return list(dict.fromkeys(out))


def prefetch(request: Any, store: Any, drive: Any = None, wavelength: Any = None) -> dict[str, Any] | None:
    """Compute (into the cache) the time responses play-omega will show; the plan for the page.

    Parameters
    ----------
    request : dict
        from the page: ``{"at": time}`` (echoed, so the page knows its answer).
    store : dict
        the params store: vehicle, road amplitudes, duration and start of the runs.
    drive : list or bool
        the speed-input check box: then the vehicle speed v is stepped and ω follows by eq. 13.
    wavelength : float
        the road wavelength T [m] of eq. 13.

    Returns
    -------
    ``{"control", "values", "omegas", "at", "seconds"}``, or None for a request that is not one.
    """
    if not isinstance(request, dict):
        return None
    try:
        r = restore(store, "store")
    except StoreError:
        return None
    control = ids.SPEED if checked(drive) else ids.OMEGA
    values = step_values(control)
    omegas = values
    if control == ids.SPEED:
        T = wavelength
        if isinstance(T, bool) or not isinstance(T, int | float) or not math.isfinite(T) or T <= 0:
            return None
        lo, hi = SLIDER_SPECS[ids.OMEGA].lo, SLIDER_SPECS[ids.OMEGA].hi
        omegas = [round(min(max(omega_at_speed(v, T), lo), hi), 2) for v in values]
    start = time.perf_counter()
    for w in omegas:
        road = Road(y01=r.road.y01, y02=r.road.y02, omega=float(w), phase=r.road.phase)
        try:
            compute.time_response(r.vehicle, road, r.t_end, r.start)
        except ValueError:
            continue
    return {"control": control, "values": values, "omegas": omegas, "at": request.get("at"),
            "seconds": time.perf_counter() - start}


@callback(
    Output(ids.OMEGA_PLAN, "data"),
    Input(ids.OMEGA_PREFETCH, "data"),
    State(ids.STORE, "data"),
    State(ids.DRIVE, "value"),
    State(ids.WAVELENGTH, "value"),
    prevent_initial_call=True,
)
def on_prefetch(request, store, drive, wavelength):
    """Prepare play-omega's steps (see :func:`prefetch`)."""
    return prefetch(request, store, drive, wavelength) or no_update


clientside_callback(
    ClientsideFunction(namespace="playomega", function_name="start"),
    Output(ids.PLAY_OMEGA, "title"),
    Input(ids.OMEGA_PLAN, "data"),
    State(ids.PLAY_OMEGA, "title"),
    prevent_initial_call=True,
)
