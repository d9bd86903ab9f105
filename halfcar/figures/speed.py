"""Resonance speeds (Fig. 8, eqs. 13-14): the body response above, the eq. 13 speed lines below.

Two plots sharing the frequency axis, one unit each (no twin axes): the
linear body response ``x/y0`` [-] with the threshold and the bands above it,
and the vehicle speed ``v = 3.6·T·ω/2π`` [km/h] on each road wavelength T,
each line labelled with its wavelength where it leaves the plot and marked
where it meets a body resonance.  The legend names every line with its
speeds at both resonances, in words.  A pinned baseline shows as a ghost:
its body response (light grey) and its resonances (grey dotted lines).
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..analysis import LinearResponse, Resonances, SpeedBands
from .grid import axis_key, axis_title, grid
from .theme import COLORS, GHOST, LIFT, NORMAL, Theme, figure, legend_below
from .traces import ghost, hline, line, vline

__all__ = ["EQ13", "resonance_speed_figure"]

#: Narrowest band drawn, as a share of the frequency axis (the band table gives the exact edges).
BAND_MIN_WIDTH = 0.004
#: A threshold up to this many times the highest response widens the top plot to show it.
THRESHOLD_REACH = 3.0

#: Eq. 13 as the figure writes it.
EQ13 = "eq. 13: v = 3.6·T·ω/2π [km/h], T the road wavelength [m], ω [rad/s]"


def _speed_text(v: float) -> str:
    return f"{v:.0f} km/h"


def resonance_speed_figure(
    lin: LinearResponse,
    res: Resonances,
    speed_lines: NDArray[np.float64],
    bands: SpeedBands,
    theme: Theme = NORMAL,
    speed_max: float = 300.0,
    baseline: LinearResponse | None = None,
    baseline_resonances: Resonances | None = None,
) -> go.Figure:
    """Fig. 8: body response ``|x/y0|`` (top) and the eq. 13 speed lines (bottom) against ω.

    Parameters
    ----------
    lin : LinearResponse
        per metre of equal road (``y01 = y02 = 1``), so ``|X_x| / y01`` is ``x/y0``.
    res : Resonances
        body peaks and their speeds on each wavelength, labelled on the lines.
    speed_lines : ndarray, shape (n, w)
        eq. 13 speed [km/h] at each ``lin.omega`` on each ``res.wavelengths``.
    bands : SpeedBands
        frequency bands above the threshold, shaded in both plots (at least
        :data:`BAND_MIN_WIDTH` of the axis wide, so that a narrow one shows); the top plot
        reaches up to a threshold of at most :data:`THRESHOLD_REACH` times the response,
        a higher one is named instead.
    theme : Theme
    speed_max : float
        top of the speed axis [km/h]; the figure names the resonance speeds above it (the
        legend gives every line's speeds at both resonances, the table too).
    baseline : LinearResponse, optional
        the pinned baseline's linear response (per metre of equal road), drawn as a ghost in the top
        plot; ``baseline_resonances`` its body resonances, grey dotted lines in both plots.
    """
    g = grid(2, 1, row_heights=[0.42, 0.58], vspace=0.07, shared_x=True)
    lay = g.layout
    (xb, yb), (xs, ys) = g.xy[(1, 1)], g.xy[(2, 1)]
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    x_end = float(lin.omega[-1])
    least = BAND_MIN_WIDTH * x_end  # a band narrower than this (a light wheel-hop peak) is drawn this wide
    for lo, hi in bands.omega:
        if hi - lo < least:
            lo, hi = 0.5 * (lo + hi) - 0.5 * least, 0.5 * (lo + hi) + 0.5 * least
        for xref, yref in ((xb, yb), (xs, ys)):
            shapes.append({"type": "rect", "xref": xref, "x0": float(lo), "x1": float(hi),
                           "yref": f"{yref} domain", "y0": 0, "y1": 1, "fillcolor": LIFT,
                           "line": {"width": 0}, "layer": "below"})
    body = lin.amplitude[:, 0] / lin.y01
    data.append(line(lin.omega, body, xb, yb, name="body x/y0, linear (top plot)",
                     line={"color": "black", "width": theme.line * 1.3},
                     hovertemplate="ω = %{x:.2f} rad/s<br>x/y0 = %{y:.3f}<extra></extra>"))
    body_top = _finite_top(body)
    if baseline is not None:
        body_b = baseline.amplitude[:, 0] / baseline.y01
        body_top = max(body_top, _finite_top(body_b))
        under = ghost(line(baseline.omega, body_b, xb, yb, line={"dash": "solid"},
                           hovertemplate="ω = %{x:.2f} rad/s<br>x/y0 = %{y:.3f}<extra></extra>"),
                      theme, first=True)
        under["legendrank"] = 2000  # drawn first (under the lines), listed last
        data.insert(0, under)
    for wp in (baseline_resonances.body_peaks if baseline_resonances is not None else ()):
        for xref, yref in ((xb, yb), (xs, ys)):
            shapes.append(vline(float(wp), xref, yref, color=GHOST, width=1.2, dash="dot"))
    thr = float(bands.threshold)
    if thr <= THRESHOLD_REACH * body_top:
        body_top = max(body_top, 1.05 * thr)
        shapes.append(hline(thr, xb, yb, color=COLORS[1], width=1.2, dash="dash"))
        annotations.append({"text": f"threshold x/y0 = {thr:g}", "x": 1.0, "xref": f"{xb} domain",
                            "y": thr, "yref": yb, "showarrow": False, "xanchor": "right",
                            "yanchor": "bottom", "font": {"size": theme.font, "color": COLORS[1]}})
    else:  # far above the response: said, not drawn (the curve would flatten to the axis)
        annotations.append({"text": f"threshold x/y0 = {thr:g}, far above the response: no band",
                            "x": 1.0, "xref": f"{xb} domain", "y": 1.0, "yref": f"{yb} domain",
                            "showarrow": False, "xanchor": "right", "yanchor": "bottom",
                            "font": {"size": theme.font, "color": COLORS[1]}})
    for j, T in enumerate(res.wavelengths):
        color = COLORS[(j + 1) % len(COLORS)]
        at = ", ".join(f"{_speed_text(v)} at ω0{k + 1}" for k, v in enumerate(res.speeds[:, j]))
        data.append(line(lin.omega, speed_lines[:, j], xs, ys, name=f"T = {T:g} m: {at}",
                         legendgroup=f"T{j}", line={"color": color, "width": theme.line * 0.8},
                         hovertemplate=f"T = {T:g} m<br>ω = %{{x:.2f}} rad/s<br>v = %{{y:.1f}} km/h"
                                       "<extra></extra>"))
        v_end = float(speed_lines[-1, j])
        top = v_end > speed_max
        annotations.append({"text": f"{T:g} m", "x": x_end * speed_max / v_end if top else x_end,
                            "y": speed_max if top else v_end, "xref": xs, "yref": ys, "showarrow": False,
                            "xanchor": "left" if top else "right", "yanchor": "top" if top else "bottom",
                            "xshift": 3 if top else -2, "bgcolor": "rgba(255,255,255,0.8)",
                            "font": {"size": theme.font - 1, "color": color}})
    for k, wp in enumerate(res.body_peaks):
        on = [j for j, v in enumerate(res.speeds[k]) if v <= speed_max]
        data.append({"type": "scatter", "mode": "markers", "x": [float(wp)] * len(on),
                     "y": [float(res.speeds[k, j]) for j in on], "xaxis": xs, "yaxis": ys,
                     "showlegend": False,
                     "marker": {"color": [COLORS[(j + 1) % len(COLORS)] for j in on], "size": theme.marker},
                     "name": f"resonance ω0{k + 1}", "text": [f"T = {res.wavelengths[j]:g} m" for j in on],
                     "hovertemplate": f"%{{text}} meets ω0{k + 1}<br>ω = %{{x:.2f}} rad/s<br>"
                                      "v = %{y:.1f} km/h<extra></extra>"})
    above = [
        f"T = {res.wavelengths[j]:g} m at ω0{k + 1}: {v:.0f}"
        for k in range(len(res.body_peaks))
        for j, v in enumerate(res.speeds[k])
        if v > speed_max
    ]
    labels = []
    for k, (wp, ratio) in enumerate(zip(res.body_peaks, res.body_peak_ratio, strict=True)):
        for xref, yref in ((xb, yb), (xs, ys)):
            shapes.append(vline(float(wp), xref, yref, color="#666", width=1, dash="dot"))
        peak = f"{ratio:.2f}" if np.isfinite(ratio) else "∞ (no damping)"
        text = f"ω0{k + 1} = {wp:.1f}" if theme.narrow else f"ω0{k + 1} = {wp:.2f} rad/s, x/y0 = {peak}"
        labels.append((float(wp), text, float(wp) > 0.5 * x_end))
    # Close resonances (a lightly damped car's pairs) get labels one under the other, not on top.
    width = 0.56 * theme.font / max(theme.width - 60.0, 1.0) * x_end  # one character (~0.56 em), in rad/s
    spans = [(wp - len(text) * width, wp) if right else (wp, wp + len(text) * width)
             for wp, text, right in labels]
    for (wp, text, right), row in zip(labels, _rows(spans), strict=True):
        annotations.append({"text": text, "x": wp,
                            "xref": xb, "y": 1.0, "yref": f"{yb} domain", "showarrow": False,
                            "xanchor": "right" if right else "left", "yanchor": "top",
                            "xshift": -4 if right else 4, "yshift": -1.4 * theme.font * row})
    lay[axis_key(xs)].update(title=axis_title("road frequency ω [rad/s]"), range=[0, x_end])
    lay[axis_key(xb)].update(range=[0, x_end])
    lay[axis_key(yb)].update(title=axis_title("body x/y0 [-]"), range=[0, 1.12 * body_top])
    lay[axis_key(ys)].update(title=axis_title("speed v [km/h]"), range=[0, speed_max], tickmode="linear",
                             tick0=0, dtick=50)
    lay.update(
        shapes=shapes,
        annotations=annotations,
        hovermode="closest",
    )
    legend, bottom = legend_below(data, theme, title=True)
    lay["legend"] = {**legend, "title": {"text": "speed lines (bottom plot):", "side": "top"}}
    if theme.present or theme.narrow:  # the lines are labelled at their ends; the speeds are in the table
        lay["showlegend"] = False
        bottom = int(3.4 * theme.font + 14)
        sub = f"{EQ13}; the speed of each line at each resonance is in the table below"
    else:
        sub = (f"{EQ13}; markers: the speed at which a line meets a resonance; "
               "shaded: x/y0 above the threshold")
        if above:
            sub += f"; speed axis ends at {speed_max:g} km/h; above it: " + ", ".join(above) + " km/h"
    if baseline is not None:
        sub += "; grey: the pinned baseline and its resonances"
    return figure(data, lay, "Resonance speeds (Fig. 8)", theme, 620, top=4, right=20, subtitle=sub,
                  uirevision="speed", bottom=bottom)


def _finite_top(values: np.ndarray) -> float:
    """The largest finite value (an undamped response is infinite on a natural frequency), or 1."""
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else 1.0


def _rows(spans: list[tuple[float, float]]) -> list[int]:
    """A row for each ``(lo, hi)`` span, the first in which it overlaps none placed before it."""
    placed: list[list[tuple[float, float]]] = []
    rows = []
    for lo, hi in spans:
        free = (i for i, taken in enumerate(placed) if all(hi < a or lo > b for a, b in taken))
        row = next(free, len(placed))
        if row == len(placed):
            placed.append([])
        placed[row].append((lo, hi))
        rows.append(row)
    return rows
