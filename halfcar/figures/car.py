"""The moving car: a roll-plane drawing of the half-car (SVG) and the run it is animated from.

The drawing is the model of the paper's Fig. 1 seen from the front: the body
(mass ``m``, roll inertia ``Ix``) on two suspensions (spring ``k``, damper
``c``) at ``b1`` left and ``b2`` right of its mass centre, the anti-roll bar
(``kR``), the two wheels (``m1``, ``m2``) with their tyres (``kt``) and the
road under each.  Every symbol is a label that names its control (the page
links a click on it to the slider).

:func:`car_drawing` draws it at static equilibrium and says where each part
is (:class:`CarGeometry`, pixels); :func:`car_animation` packs a time
response for ``assets/car.js``, which moves the parts in the browser: the
body by ``x`` and ``φ``, each wheel by ``x_i``, each road by ``xr_i``, the
springs, dampers and the bar between them, and colours a tyre while its
wheel is in the air (the intervals come from the located events).
Displacements can be drawn exaggerated; the factor is written on the
drawing.  Nothing here computes physics: positions are the run's, scaled
to pixels.
"""

from __future__ import annotations

import base64
import math
from dataclasses import asdict, dataclass
from html import escape
from typing import Any

import numpy as np

from ..params import VehicleParams
from ..solver import TimeResponse
from .decimate import MIN_PER_PERIOD

__all__ = ["CAR_SYMBOLS", "CarGeometry", "car_animation", "car_drawing"]

#: The labelled symbols of the drawing: symbol -> (control id it is set by, what it is).
CAR_SYMBOLS = {
    "m": ("m", "body mass"),
    "Ix": ("Ix", "roll inertia of the body"),
    "k": ("k", "suspension stiffness (each side)"),
    "c": ("c", "suspension damping (each side)"),
    "kR": ("kR", "anti-roll bar stiffness"),
    "kt": ("kt", "tyre stiffness"),
    "b1": ("p", "mass centre to the left suspension, b1 = p·b"),
    "b2": ("p", "mass centre to the right suspension, b2 = (1 − p)·b"),
    "m1": ("m1", "left wheel mass"),
    "m2": ("m2", "right wheel mass"),
    "y0": ("y0", "road amplitude"),
}
#: Samples per second of the animated run (at least; and at least MIN_PER_PERIOD per road period).
FRAME_RATE = 60.0
_W, _H = 640, 400


@dataclass(frozen=True)
class CarGeometry:
    """Where the parts of the drawing are at static equilibrium [px, y downwards], for assets/car.js.

    Parameters
    ----------
    scale : float
        pixels per metre.
    cx, cy : float
        the body's mass centre.
    wheel_x : (float, float)
        the centres of the left and right wheels across the drawing.
    wheel_y : float
        the wheels' centres.
    radius : float
        the tyre radius.
    attach : (float, float)
        the suspension points on the body, across, relative to the mass centre (y is ``attach_y``).
    attach_y : float
        their height relative to the mass centre (body frame).
    bar_y : float
        the anti-roll bar's mount on the body, relative to the mass centre (body frame, at x = the
        track's middle).
    bar_x : float
        the track's middle relative to the mass centre (body frame).
    hub : float
        how far above the wheel centre the suspension meets the wheel.
    damper_dx : float
        the damper's offset from the spring, towards the middle.
    static : (float, float)
        the tyres' static compressions x_T1, x_T2 [m].
    """

    scale: float
    cx: float
    cy: float
    wheel_x: tuple[float, float]
    wheel_y: float
    radius: float
    attach: tuple[float, float]
    attach_y: float
    bar_y: float
    bar_x: float
    hub: float
    damper_dx: float
    static: tuple[float, float]


def _geometry(vehicle: VehicleParams) -> CarGeometry:
    b1, b2 = vehicle.b1, vehicle.b2
    scale = min(200.0, 470.0 / (b1 + b2 + 0.55))
    cx = _W / 2 - 0.5 * (b2 - b1) * scale  # the track's middle in the middle of the drawing
    radius = 0.3 * scale
    return CarGeometry(
        scale=round(scale, 3), cx=round(cx, 2), cy=150.0, wheel_x=(round(cx - b1 * scale, 2),
                                                                   round(cx + b2 * scale, 2)),
        wheel_y=296.0, radius=round(radius, 2), attach=(round(-b1 * scale, 2), round(b2 * scale, 2)),
        attach_y=46.0, bar_y=62.0, bar_x=round(0.5 * (b2 - b1) * scale, 2), hub=round(0.5 * radius, 2),
        damper_dx=16.0, static=tuple(float(v) for v in vehicle.static_compressions),
    )


def _spring(n: int = 7, width: float = 14.0) -> str:
    """A zigzag from (0, 0) to (0, 1) in unit length along y, ``width`` px across (the page stretches it)."""
    pts = ["0,0", "0,0.12"]
    for i in range(2 * n):
        v = 0.12 + 0.76 * (i + 0.5) / (2 * n)
        pts.append(f"{(width / 2) * (1 if i % 2 == 0 else -1):g},{v:.4f}")
    pts += ["0,0.88", "0,1"]
    return " ".join(pts)


def _label(symbol: str, x: float, y: float, values: dict[str, str], anchor: str = "middle",
           cls: str = "sym") -> str:
    control, what = CAR_SYMBOLS[symbol]
    value = values.get(symbol, "")
    tip = f"{symbol} — {what}{': ' + value if value else ''} (the control {control}; click to go there)"
    # a symbol with a subscript: b1, m2, kR, kt, Ix, y0
    text = escape(symbol) if len(symbol) == 1 else (
        f"{escape(symbol[0])}<tspan baseline-shift='sub' font-size='70%'>{escape(symbol[1:])}</tspan>")
    return (f'<text class="{cls}" data-control="{escape(control)}" x="{x:g}" y="{y:g}" '
            f'text-anchor="{anchor}">{text}<title>{escape(tip)}</title></text>')


def _values(vehicle: VehicleParams, y0: float | None) -> dict[str, str]:
    v = vehicle
    out = {"m": f"{v.m:g} kg", "Ix": f"{v.Ix:g} kg m²", "k": f"{v.k:g} N/m", "c": f"{v.c:g} N s/m",
           "kR": f"{v.kR:g} N m/rad", "kt": f"{v.kt:g} N/m", "b1": f"{v.b1:.3g} m", "b2": f"{v.b2:.3g} m",
           "m1": f"{v.m1:g} kg", "m2": f"{v.m2:g} kg"}
    if y0 is not None:
        out["y0"] = f"{y0:g} m"
    return out


def car_drawing(vehicle: VehicleParams, y0: float | None = None) -> tuple[str, CarGeometry]:
    """The SVG of the half-car at static equilibrium and where its parts are.

    Parameters
    ----------
    vehicle : VehicleParams
        its geometry (b1, b2) places the wheels; its values are in the symbols' tooltips.
    y0 : float, optional
        the road amplitude [m], for the road's tooltip.

    Returns
    -------
    svg : str
        the drawing; the moving parts are groups with ids ``car-body``, ``car-wheel-1``,
        ``car-wheel-2``, ``car-road-1``, ``car-road-2``, ``car-spring-1`` ... (see assets/car.js).
    geometry : CarGeometry
    """
    g = _geometry(vehicle)
    vals = _values(vehicle, y0)
    # the body, in its own frame: the mass centre at (0, 0)
    mid = g.bar_x
    half = 0.5 * (vehicle.b * g.scale) + 0.28 * g.scale
    body = [
        f'<path class="body-shell" d="M {mid - half:.1f},{g.attach_y} L {mid - half:.1f},-8 '
        f'Q {mid - half:.1f},-30 {mid - half + 26:.1f},-32 L {mid - half * 0.55:.1f},-34 '
        f'L {mid - half * 0.32:.1f},-86 L {mid + half * 0.36:.1f},-86 L {mid + half * 0.6:.1f},-34 '
        f'L {mid + half - 26:.1f},-32 Q {mid + half:.1f},-30 {mid + half:.1f},-8 '
        f'L {mid + half:.1f},{g.attach_y} Z"/>',
        f'<path class="body-glass" d="M {mid - half * 0.5:.1f},-38 L {mid - half * 0.3:.1f},-80 '
        f'L {mid - 4:.1f},-80 L {mid - 4:.1f},-38 Z M {mid + 4:.1f},-38 L {mid + 4:.1f},-80 '
        f'L {mid + half * 0.34:.1f},-80 L {mid + half * 0.55:.1f},-38 Z"/>',
        # the mass centre
        '<circle class="cg" r="9"/><path class="cg-fill" d="M 0,0 L 9,0 A 9 9 0 0 1 0,9 Z '
        'M 0,0 L -9,0 A 9 9 0 0 1 0,-9 Z"/>',
        # the roll arrow around it
        '<path class="roll-arrow" d="M -26,-6 A 26 26 0 0 1 22,-14" marker-end="url(#car-arrow)"/>',
        _label("m", -34, 16, vals, "end"),
        _label("Ix", 32, -22, vals, "start"),
        # b1, b2: dimension lines from the mass centre to the suspensions
        f'<path class="dim" d="M {g.attach[0]},{g.attach_y + 16} L {g.attach[1]},{g.attach_y + 16} '
        f'M {g.attach[0]},{g.attach_y + 10} v 12 M 0,{g.attach_y + 10} v 12 '
        f'M {g.attach[1]},{g.attach_y + 10} v 12"/>',
        _label("b1", g.attach[0] / 2, g.attach_y + 32, vals),
        _label("b2", g.attach[1] / 2, g.attach_y + 32, vals),
        # the anti-roll bar's mount and its torsion coil
        f'<path class="bar-mount" d="M {mid - 10},{g.bar_y - 16} h 20 M {mid},{g.bar_y - 16} v 10"/>',
        f'<circle class="bar-coil" cx="{mid}" cy="{g.bar_y}" r="6"/>',
        _label("kR", mid + 12, g.bar_y - 6, vals, "start"),
    ]
    parts = []
    for w in (0, 1):
        n = w + 1
        wx = g.wheel_x[w]
        parts.append(
            f'<g id="car-road-{n}" class="road" transform="translate({wx},0)">'
            f'<rect x="{-1.25 * g.radius:.1f}" y="0" width="{2.5 * g.radius:.1f}" height="44"/>'
            f'<path class="road-top" d="M {-1.25 * g.radius:.1f},0 h {2.5 * g.radius:.1f}"/>'
            + (_label("y0", -1.25 * g.radius - 4, 18, vals, "end") if w == 0 else "")
            + "</g>"
        )
    wheels = []
    for w in (0, 1):
        n = w + 1
        wheels.append(
            f'<g id="car-wheel-{n}" class="wheel" transform="translate({g.wheel_x[w]},{g.wheel_y})">'
            f'<circle class="tyre" r="{g.radius:.1f}"/><circle class="rim" r="{0.55 * g.radius:.1f}"/>'
            f'<circle class="hub" r="5"/>'
            + _label(f"m{n}", 0, 0.3 * g.radius + 6, vals)
            + (_label("kt", -g.radius - 6, g.radius - 4, vals, "end") if w == 0 else "")
            + f'<text class="air-note" y="{g.radius + 62:.1f}" text-anchor="middle">in the air</text>'
            + "</g>"
        )
    links = []
    for w in (0, 1):
        n = w + 1
        links.append(f'<polyline id="car-spring-{n}" class="spring" points="{_spring()}"/>')
        links.append(f'<g id="car-damper-{n}" class="damper"><rect x="-6" y="0" width="12" height="34"/>'
                     f'<path d="M -6,0 h 12"/></g>')
        links.append(f'<line id="car-rod-{n}" class="rod"/>')
    links.append('<polyline id="car-bar" class="bar"/>')
    side = 1 if g.attach[0] < 0 else -1
    mid_y = 0.5 * (g.cy + g.attach_y + g.wheel_y - g.hub)
    labels_k = (_label("k", g.wheel_x[0] - 14 * side, mid_y + 6, vals, "end")
                + _label("c", g.wheel_x[0] + side * (g.damper_dx + 10), mid_y - 8, vals, "start"))
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" class="car-svg" viewBox="0 0 {_W} {_H}" '
        f'role="img" aria-label="the half-car seen from the front, moving with the time response">'
        '<defs><marker id="car-arrow" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="7" markerHeight="7" '
        'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z"/></marker></defs>'
        + "".join(parts)
        + "".join(wheels)
        + "".join(links)
        + f'<g id="car-body" transform="translate({g.cx},{g.cy})">' + "".join(body) + "</g>"
        + f'<g class="fixed-labels">{labels_k}</g>'
        + '<text id="car-time" class="car-text" x="10" y="22">t = 0.000 s</text>'
        + f'<text id="car-scale-note" class="car-text" x="{_W - 10}" y="22" text-anchor="end">'
          'displacements true to scale</text>'
        + "</svg>"
    )
    return svg, g


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def car_animation(resp: TimeResponse, token: str, y0: float | None = None) -> dict[str, Any]:
    """The run for assets/car.js: the drawing, its geometry and the motion at a uniform time step.

    Parameters
    ----------
    resp : TimeResponse
        a run on a uniform time grid.
    token : str
        the token of its inputs (the page tells a current animation from a stale one by it).
    y0 : float, optional
        the road amplitude [m], for the road's tooltip.

    Returns
    -------
    dict, JSON-able: ``svg``, ``geometry`` (:class:`CarGeometry` as a dict), ``t0``, ``dt`` [s],
    ``n``, the float32 base64 series ``x`` [m], ``phi`` [rad], ``x1``, ``x2``, ``xr1``, ``xr2`` [m],
    the airborne intervals ``air1``, ``air2`` [[start, end], ...] [s], ``period`` [s] and ``token``.
    """
    t = resp.t
    duration = float(t[-1] - t[0])
    period = 2.0 * math.pi / resp.road.omega
    want = max(FRAME_RATE * duration, MIN_PER_PERIOD * duration / period)
    k = max(1, int(len(t) // max(want, 1.0)))
    idx = np.arange(0, len(t), k)
    svg, geometry = car_drawing(resp.vehicle, y0)
    q, xr = resp.q, resp.xr
    return {
        "token": token,
        "svg": svg,
        "geometry": asdict(geometry),
        "t0": float(t[0]),
        "dt": float(t[k] - t[0]) if len(t) > k else 1.0,
        "n": int(idx.size),
        "x": _b64(q[idx, 0]),
        "phi": _b64(q[idx, 1]),
        "x1": _b64(q[idx, 2]),
        "x2": _b64(q[idx, 3]),
        "xr1": _b64(xr[idx, 0]),
        "xr2": _b64(xr[idx, 1]),
        "air1": [[float(a), float(b)] for a, b in resp.airborne_intervals(1)],
        "air2": [[float(a), float(b)] for a, b in resp.airborne_intervals(2)],
        "period": period,
    }
