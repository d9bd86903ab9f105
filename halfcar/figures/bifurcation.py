"""The bifurcation diagram: stroboscopic (Poincaré) samples of one coordinate against the road frequency.

The samples come from :class:`~halfcar.analysis.BifurcationDiagram`: at each
frequency the motion settled, then ``M`` states ``w(kT)`` were recorded, in
an upward and a downward sweep.  A period-n attractor shows as n points
(its samples repeat: only the first n are drawn), a non-periodic one as a
cloud of all ``M``.  Upward sweep filled blue dots, downward sweep open red
circles, so that where the two reach different attractors (hysteresis) both
show.  Hover: the frequency, the sample, the period (or the Lyapunov
exponent where the motion is not periodic).  The current frequency is the
green line, the first shape (:data:`BIF_OMEGA_SHAPES`).  A pinned baseline's
diagram (both sweeps) shows as light-grey points under them.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from ..analysis import BifurcationDiagram
from .grid import axis_key, axis_title, grid
from .theme import COLORS, NORMAL, Theme, figure, legend_below, wrap
from .traces import f32, ghost, vline

__all__ = ["BIF_COORDS", "BIF_OMEGA_SHAPES", "bifurcation_figure", "bifurcation_placeholder_figure"]

#: Index of the current-omega line in the shapes (for partial updates).
BIF_OMEGA_SHAPES = (0,)
#: The coordinates that can be shown: (symbol, unit on the axis, name), by index in the state vector.
BIF_COORDS = (("x", "m", "body bounce"), ("φ", "°", "roll"), ("x1", "m", "left wheel"),
              ("x2", "m", "right wheel"))
#: From the state's unit to the axis's: roll in degrees (radians in the hover and the CSV).
_FACTORS = (1.0, 180.0 / np.pi, 1.0, 1.0)
#: Each sweep: legend label, colour, marker symbol.
_DIRECTIONS = {"up": ("upward sweep", COLORS[0], "circle"),
               "down": ("downward sweep", COLORS[1], "circle-open")}
_HEIGHT = 560


def _omega_line(omega_now: float | None, theme: Theme) -> dict:
    now = vline(omega_now if omega_now is not None else 0.0, "x", "y", color=COLORS[2],
                width=max(1.0, theme.line * 0.9))
    now["visible"] = omega_now is not None
    return now


def _axes(lay: dict, coordinate: int, omega_range: tuple[float, float] | None) -> None:
    symbol, unit, name = BIF_COORDS[coordinate]
    lay[axis_key("x")].update(title=axis_title("road frequency ω [rad/s]"))
    if omega_range is not None:
        lay[axis_key("x")]["range"] = list(omega_range)
    lay[axis_key("y")].update(title=axis_title(f"{name} {symbol}(kT) [{unit}]"))


def bifurcation_figure(
    diagram: BifurcationDiagram,
    coordinate: int = 0,
    omega_now: float | None = None,
    theme: Theme = NORMAL,
    baseline: BifurcationDiagram | None = None,
) -> go.Figure:
    """Stroboscopic samples of ``x, phi, x1`` or ``x2`` against omega, upward and downward sweeps.

    Parameters
    ----------
    diagram : BifurcationDiagram
    coordinate : int
        0 body ``x`` [m], 1 roll ``phi`` [rad], 2 left wheel ``x1`` [m], 3 right wheel ``x2`` [m].
    omega_now : float, optional
        the current frequency [rad/s], drawn as the green line.
    baseline : BifurcationDiagram, optional
        the pinned baseline's diagram: its samples (both sweeps) as light-grey points underneath.

    Per sweep three traces (one legend entry): periodic points (hover: the
    period), chaotic and non-chaotic non-periodic points (hover: the Lyapunov
    exponent [1/s]).
    """
    if coordinate not in range(4):
        raise ValueError(f"`coordinate` must be 0, 1, 2 or 3, got {coordinate!r}")
    symbol, unit, _name = BIF_COORDS[coordinate]
    factor = _FACTORS[coordinate]
    g = grid(1, 1)
    lay = g.layout
    data: list[dict] = []
    omega = diagram.omega
    value = ("%{y:.4g}° = %{customdata[1]:.4g} rad" if factor != 1.0 else f"%{{y:.5g}} {unit}")
    hover = f"ω = %{{x:.3f}} rad/s<br>{symbol}(kT) = {value}<br>"
    if baseline is not None:
        xs_b, ys_b = [], []
        for d in range(len(baseline.directions)):
            for k, w in enumerate(baseline.omega):
                n = int(baseline.period[d, k])
                ys = baseline.samples[d, k, : n if n > 0 else None, coordinate]
                xs_b.append(np.full(ys.size, w))
                ys_b.append(ys)
        ys_all = np.concatenate(ys_b) if ys_b else np.zeros(0)
        data.append(ghost({"type": "scattergl", "mode": "markers", "x": f32(np.concatenate(xs_b)),
                           "y": f32(ys_all * factor), "xaxis": "x", "yaxis": "y",
                           "marker": {"size": max(3, theme.marker - 3), "symbol": "circle"},
                           "hovertemplate": f"ω = %{{x:.3f}} rad/s<br>{symbol}(kT) = %{{y:.4g}} {unit}"
                                            "<extra></extra>"}, theme, first=True))
    # the downward sweep first: its open circles stay visible around the upward sweep's dots
    order = sorted(range(len(diagram.directions)), key=lambda d: diagram.directions[d] != "down")
    for d in order:
        direction = diagram.directions[d]
        label, color, marker_symbol = _DIRECTIONS[direction]
        period = diagram.period[d]
        groups: dict[str, tuple[list, list, list]] = {"periodic": ([], [], []), "chaotic": ([], [], []),
                                                      "quasi": ([], [], [])}
        for k, w in enumerate(omega):
            n = int(period[k])
            # a period-n attractor's samples repeat: its n distinct points are the first n
            ys = diagram.samples[d, k, : n if n > 0 else None, coordinate]
            key = "periodic" if n > 0 else ("chaotic" if diagram.chaotic[d, k] else "quasi")
            xs_, ys_, cd_ = groups[key]
            xs_.append(np.full(ys.size, w))
            ys_.append(ys)
            cd_.append(np.full(ys.size, n if n > 0 else diagram.lyapunov[d, k]))
        # a diagram is thousands of points: small dots (the down sweep an open ring around them),
        # only a little larger on a projector, else the chaotic bands are solid ink
        size = (4 if direction == "up" else 6) + (1 if theme.present else 0)
        shown = False
        for key, note in (
            ("periodic", "period %{customdata[0]:.0f}"),
            ("chaotic", "non-periodic, chaotic: Lyapunov exponent λ = %{customdata[0]:.3f} 1/s"),
            ("quasi", "non-periodic, not chaotic: Lyapunov exponent λ = %{customdata[0]:.3f} 1/s"),
        ):
            xs_, ys_, cd_ = groups[key]
            if not xs_:
                continue
            ys_all = np.concatenate(ys_)
            data.append({
                "type": "scattergl",
                "mode": "markers",
                "x": f32(np.concatenate(xs_)),
                "y": f32(ys_all * factor),
                "customdata": f32(np.column_stack([np.concatenate(cd_), ys_all])),
                "xaxis": "x",
                "yaxis": "y",
                "name": label,
                "legendgroup": direction,
                "showlegend": not shown,
                "legendrank": 1 if direction == "up" else 2,
                "marker": {"color": color, "size": size, "symbol": marker_symbol,
                           "line": {"color": color, "width": 1}},
                "hovertemplate": hover + f"{label}<br>{note}<extra></extra>",
            })
            shown = True
    _axes(lay, coordinate, (float(omega[0]), float(omega[-1])) if omega.size else None)
    lay.update(
        shapes=[_omega_line(omega_now, theme)],
        hovermode="closest",
        clickmode="event",
    )
    legend, bottom = legend_below(data, theme)
    lay["legend"] = legend
    y02 = "" if diagram.y02 == diagram.y01 else f", y02 = {diagram.y02:g} m"
    title = f"Bifurcation diagram — {symbol}(kT) against ω, y0 = {diagram.y01:g} m{y02}"
    sub = (f"one sample per road period 2π/ω, {diagram.n_samples} after {diagram.settle} settling "
           f"periods (from the previous ω's state); click a point to set ω")
    if baseline is not None:
        sub += "; grey: the pinned baseline"
    if not theme.present:  # a compute time is a developer's detail
        sub += f"; {omega.size} frequencies in {diagram.compute_seconds:.1f} s"
    return figure(data, lay, title, theme, _HEIGHT, top=10, subtitle=sub, uirevision="bifurcation",
                  bottom=bottom)


def bifurcation_placeholder_figure(
    message: str,
    omega_now: float | None = None,
    coordinate: int = 0,
    omega_range: tuple[float, float] = (1.0, 100.0),
    theme: Theme = NORMAL,
) -> go.Figure:
    """The diagram's empty axes with a message (not computed yet, computing, cancelled).

    It has the current-omega line as its first shape too, so the same
    partial update moves it.
    """
    if coordinate not in range(4):
        coordinate = 0
    g = grid(1, 1)
    lay = g.layout
    _axes(lay, coordinate, omega_range)
    lay[axis_key("y")]["range"] = [-1, 1]
    lay[axis_key("y")]["showticklabels"] = False
    lay.update(
        shapes=[_omega_line(omega_now, theme)],
        annotations=[{"text": "<br>".join(wrap(message, theme.chars)), "x": 0.5, "y": 0.5, "xref": "paper",
                      "yref": "paper",
                      "showarrow": False, "font": {"size": theme.font + 2, "color": "#5d6b7a"}}],
    )
    return figure([], lay, "Bifurcation diagram", theme, _HEIGHT, top=10, uirevision="bifurcation")
