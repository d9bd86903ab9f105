"""The resonance-speed view (Fig. 8, eqs. 13-14): its card with the threshold, its figure, its band table."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from dash import Input, Output, State, callback, dcc, html, no_update

from ... import vehicle_speed
from ...figures.speed import resonance_speed_figure
from ...figures.theme import message_figure
from ...params import check_real
from .. import compute, ids
from ..state import DEFAULTS, HELP, THRESHOLD_LIMITS, StoreError
from .base import (
    DASH,
    Change,
    View,
    baseline_of,
    draws,
    message_for,
    recall,
    restore_all,
    status_error,
    tag,
    theme_of,
    token_of,
)

__all__ = ["VIEW", "bands_table", "on_speed", "speed_view"]


def bands_table(rows: Sequence[tuple[float, Sequence[float], str]], peaks: Sequence[float]) -> html.Table:
    """The speed-band table: per wavelength, the speed at each resonance and the bands to avoid.

    Parameters
    ----------
    rows : sequence of (wavelength [m], speeds at each resonance [km/h], bands text)
    peaks : the resonance frequencies [rad/s], for the column heads
    """
    head = html.Tr(
        [
            html.Th("T [m]"),
            *[html.Th(f"v at ω0{k + 1} = {w:.2f} rad/s [km/h]") for k, w in enumerate(peaks)],
            html.Th("speeds to avoid [km/h]"),
        ]
    )
    body = [
        html.Tr([html.Td(f"{T:g}"), *[html.Td(f"{v:.1f}") for v in speeds], html.Td(text)])
        for T, speeds, text in rows
    ]
    return html.Table(className="bands-table", children=[html.Thead(head), html.Tbody(body)])


def _span(lo: float, hi: float, digits: int) -> str:
    """``lo–hi`` with ``digits`` decimals, or as many more as it takes for the two ends to differ."""
    while digits < 4 and f"{lo:.{digits}f}" == f"{hi:.{digits}f}":
        digits += 1
    return f"{lo:.{digits}f}{DASH}{hi:.{digits}f}"


def speed_view(sub: dict | None, threshold: Any = None, present: Any = False, base: Any = None
               ) -> tuple[Any, Any]:
    """The resonance-speed figure (Fig. 8) and the table of speed bands to avoid (``vehicle`` sub-store).

    ``base``: the pinned baseline, whose linear response and resonances are drawn as ghosts.
    """
    theme = theme_of(present)
    pairs = ((sub, "vehicle"),)
    try:
        (r,) = restore_all(*pairs)
    except StoreError as exc:
        return message_for(exc, pairs, "Resonance speed", theme), status_error(exc)
    b = baseline_of(base)
    tok = token_of(r, theme=theme, base=b)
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
        lin = compute.speed_curve(vehicle).result
        res = compute.resonances(vehicle).result
        bands = compute.speed_bands(vehicle, thr).result
    except ValueError as exc:  # numpy's LinAlgError too: e.g. a denormal inertia passes the field checks
        msg = f"Resonance speeds not computed: {str(exc)[:200]}"
        return tag(message_figure(msg, "Resonance speed", theme), tok), [
            html.P(msg, className="error")
        ]
    lines = vehicle_speed(lin.omega[:, None], res.wavelengths[None, :])
    b_lin = b_res = None
    if b is not None:
        try:
            b_lin, b_res = recall(compute.linear, b.vehicle), recall(compute.resonances, b.vehicle)
        except ValueError:
            b_lin = b_res = None
    fig = resonance_speed_figure(lin, res, lines, bands, theme, baseline=b_lin, baseline_resonances=b_res)
    rows = []
    for j, T in enumerate(res.wavelengths):
        text = ", ".join(_span(lo, hi, 0) for lo, hi in bands.speeds[j]) or "none"
        rows.append((float(T), [float(v) for v in res.speeds[:, j]], text))
    omega_bands = ", ".join(_span(lo, hi, 1) for lo, hi in bands.omega) or "none"
    table = [
        html.P(
            f"Speed bands where the body response x/y0 exceeds {thr:g} "
            f"(linear; ω bands {omega_bands} rad/s):",
            className="bands-caption",
        ),
        bands_table(rows, [float(w) for w in res.body_peaks]),
    ]
    return tag(fig, tok), ([note] if note else []) + table


def _update(change: Change) -> dict[str, Any]:
    """A new vehicle (or display mode): the figure and the table, when on screen."""
    if not change.redraw(("vehicle", "base")) or not change.draw["speed"]:
        return {}
    fig, table = speed_view(change.subs["vehicle"], change.values.get(ids.THRESHOLD), change.present,
                            change.base)
    return {"speed": fig, "bands": table}


def _tools() -> list:
    return [
        html.Label(
            title=HELP[ids.THRESHOLD],
            children=[
                "avoid x/y0 above ",
                dcc.Input(
                    id=ids.THRESHOLD,
                    type="number",
                    value=DEFAULTS[ids.THRESHOLD],
                    min=0.01,
                    step="any",  # (a step from min would make the default 1.2 "invalid", drawn red)
                    debounce=True,
                    className="number-input short",
                ),
            ],
        )
    ]


def _extra() -> list:
    return [html.Div(id=ids.BANDS_TABLE, className="bands")]


VIEW = View(
    key="speed",
    label="Resonance speed",
    stores=("vehicle",),
    outputs={"speed": (ids.FIG_SPEED, "figure"), "bands": (ids.BANDS_TABLE, "children")},
    update=_update,
    tools=_tools,
    extra=_extra,
    height=640,
    narrow_height=880,
    caption=("What you see: top, how much the body moves per metre of road (linear) against the road "
             "frequency ω, with its resonances ω01, ω02, …; bottom, the speed at which each road "
             "wavelength T gives that frequency, eq. 13: v = 3.6·T·ω/2π [km/h]. Where a line meets a "
             "resonance is a speed to avoid on that road; the shaded bands are where x/y0 exceeds the "
             "threshold."),
    ghost=True,
)


@callback(
    Output(ids.FIG_SPEED, "figure"),
    Output(ids.BANDS_TABLE, "children"),
    Input(ids.THRESHOLD, "value"),
    Input(ids.VISIBLE, "data"),
    State(ids.STORE_VEHICLE, "data"),
    State(ids.MODE, "data"),
    State(ids.BASELINE, "data"),
    prevent_initial_call=True,
)
def on_speed(threshold, visible, sub, present, base=None):
    (draw,) = draws(visible, "speed")
    return speed_view(sub, threshold, present, base) if draw else (no_update, no_update)
