"""The ride and road-holding figure: tyre forces, suspension travel, the weighted acceleration spectra.

Four planes on a desktop (five on a phone, one column):

* the tyre force of the left wheel ``F1`` and of the right wheel ``F2`` [N]
  against time, each with its static load ``W`` (dash-dotted) and the zero line
  (the axis' own, drawn dark): at zero the wheel is off the road, and the
  intervals in which it is in the air are shaded, from the located events, as
  in the time response;
* the suspension travel per side ``d1``, ``d2`` [m] (extension positive, from
  static) against the rattle space ``±r`` the user sets (dash-dotted; named in
  the plane's title when it is off the scale of the travel);
* the power spectral densities of the body's vertical acceleration ``x''``
  [(m/s²)²/Hz] and of its roll acceleration ``φ''`` [(°/s²)²/Hz, degrees as on
  every roll axis] against frequency [Hz], log-log: ISO 2631-1 ``Wk`` and
  ``We`` weighted solid, unweighted dotted (a reference); each plane's title
  gives the weighted RMS.

Line language as everywhere: solid -- one run's quantity; dash-dotted -- a
limit (static load, rattle space); dotted -- a reference.  The builder takes
one :class:`~halfcar.analysis.ride.RideReport`; a baseline design for an A/B
comparison would be a second report drawn through :func:`_design` in a ghost
style (not done yet).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import plotly.graph_objects as go

from ..analysis.ride import RideReport
from .decimate import shape_indices
from .grid import axis_key, axis_title, shrink_axis_titles
from .theme import COLORS, NORMAL, ROAD, Theme, figure, log_ticks
from .traces import ghost, line, shade_trace

__all__ = ["RIDE_PLANES", "SPECTRUM_BAND", "log_indices", "ride_figure"]

#: The planes of the figure, top to bottom (the spectra side by side on a wide screen).
RIDE_PLANES = ("F1", "F2", "travel", "body spectrum", "roll spectrum")
#: Frequencies the spectra are drawn over [Hz] (ISO 2631-1's weightings: 0.4-100 Hz band limits).
SPECTRUM_BAND = (0.3, 100.0)
#: Decades of PSD below the largest value that the spectrum axes show.
SPECTRUM_DECADES = 5.0
#: Buckets per decade of frequency a spectrum is thinned to (each keeps its smallest and largest value).
SPECTRUM_BUCKETS = 48
_DEG2 = (180.0 / math.pi) ** 2
_LIMIT = "#555555"


def _axes(theme: Theme) -> tuple[dict, dict]:
    """The layout's axes and the (xref, yref) of each plane; the time planes share the time axis."""
    if theme.narrow:  # each plane's head: its title, then its legend
        heights, gaps, spectra_cols = (1.0, 1.0, 1.0, 1.0, 1.0), (0.05, 0.05, 0.105, 0.09), 1
    else:  # each plane's head: its title on the left, its legend on the right
        # between travel and spectra: the time ticks and title, then the spectra's titles; larger on a
        # projector, where the figure is also shorter
        heights, gaps, spectra_cols = (1.0, 1.0, 1.0, 1.3), (0.04, 0.04, 0.22 if theme.present else 0.16), 2
    total = 1.0 - sum(gaps)
    h = np.asarray(heights) / sum(heights) * total
    doms, top = [], 1.0
    for i, hi in enumerate(h):
        doms.append([max(0.0, top - hi), top])
        top = top - hi - (gaps[i] if i < len(gaps) else 0.0)
    layout: dict = {}
    refs: dict = {}
    for i, plane in enumerate(RIDE_PLANES):
        n = "" if i == 0 else str(i + 1)
        if spectra_cols == 2 and i >= 3:
            row = doms[3]
            x_dom = [0.0, 0.44] if i == 3 else [0.56, 1.0]
        else:
            row = doms[i]
            x_dom = [0.0, 1.0]
        layout[f"xaxis{n}"] = {"anchor": f"y{n}", "domain": x_dom}
        layout[f"yaxis{n}"] = {"anchor": f"x{n}", "domain": row}
        refs[plane] = (f"x{n}", f"y{n}")
    for plane in ("F1", "F2"):  # the time axes follow the travel plane's, without tick labels
        layout[axis_key(refs[plane][0])].update(matches=refs["travel"][0], showticklabels=False)
    return layout, refs


def _timeline(t: np.ndarray, y: np.ndarray, idx: np.ndarray, xref: str, yref: str, **kw) -> dict:
    """A line of ``y(t)`` at ``idx``, on a uniform time axis (``x0``, ``dx``) when every sample is kept."""
    trace = line(t[idx], y[idx], xref, yref, **kw)
    if idx.size == t.size and t.size > 2:
        del trace["x"]
        trace.update(x0=float(t[0]), dx=float(t[1] - t[0]))
    return trace


def log_indices(f: np.ndarray, y: np.ndarray, per_decade: int = SPECTRUM_BUCKETS) -> np.ndarray:
    """Indices of a spectrum to draw on a log frequency axis: per log-spaced bucket its min and max.

    The bins of an FFT are equally spaced, so on a log axis the top decade holds 90 % of them;
    this keeps about ``2 per_decade`` points per decade, every peak among them.
    """
    n = f.size
    if n <= 4 * per_decade:
        return np.arange(n)
    lo, hi = max(float(f[0]), 1e-12), float(f[-1])
    edges = np.searchsorted(f, np.geomspace(lo, hi, max(2, round(per_decade * np.log10(hi / lo))) + 1))
    keep = [np.array([0, n - 1])]
    for a, b in itertools.pairwise(edges):
        if b - a <= 2:
            keep.append(np.arange(a, b))
        elif b > a:
            seg = y[a:b]
            keep.append(np.array([a + int(np.argmin(seg)), a + int(np.argmax(seg))]))
    return np.unique(np.concatenate(keep))


def _limit(t0: float, t1: float, y: float, xref: str, yref: str, theme: Theme, **kw) -> dict:
    """A horizontal dash-dotted limit across the run (a trace, so that the legend names it)."""
    return {"type": "scatter", "mode": "lines", "x": [t0, t1], "y": [y, y], "xaxis": xref, "yaxis": yref,
            "line": {"color": _LIMIT, "width": max(1.0, 0.7 * theme.line), "dash": "dashdot"},
            "hoverinfo": "skip", **kw}


def _font(theme: Theme) -> int:
    """The size of the planes' titles and legends [px]."""
    return theme.font - (2 if theme.present or theme.narrow else 1)


def _panel_title(text: str, xref: str, yref: str, theme: Theme, above_legend: bool = False,
                 stacked: bool = False) -> dict:
    """A plane's title above its top left corner; above its legend on a phone, or when ``stacked``."""
    shift = int(1.5 * _font(theme) + 4) if above_legend and (theme.narrow or stacked) else 0
    return {"text": text, "x": 0.0, "xref": f"{xref} domain", "xanchor": "left", "y": 1.0,
            "yref": f"{yref} domain", "yanchor": "bottom", "showarrow": False, "yshift": shift,
            "font": {"size": _font(theme), "color": "#333"}}


#: The legend of each plane (plotly's multiple legends), by plane.
LEGENDS = {"F1": "legend", "F2": "legend2", "travel": "legend3", "body spectrum": "legend4",
           "roll spectrum": "legend5"}
#: Planes whose legend goes under their title on every screen (half-width planes: side by side they collide).
STACKED = ("body spectrum", "roll spectrum")


def _legends(layout: dict, refs: dict, theme: Theme) -> None:
    """One legend per plane, in its head: on the right of its title (on a phone, under it)."""
    font = {"size": _font(theme)}
    for plane, key in LEGENDS.items():
        xref, yref = (layout[axis_key(a)]["domain"] for a in refs[plane])
        under = theme.narrow or plane in STACKED
        layout[key] = {"orientation": "h", "font": font, "xref": "paper", "yref": "paper",
                       "itemwidth": 30, "tracegroupgap": 0, "bgcolor": "rgba(255,255,255,0)",
                       "x": xref[0] if under else xref[1],
                       "xanchor": "left" if under else "right",
                       "y": yref[1], "yanchor": "bottom"}


def _design(rep: RideReport, refs: dict, theme: Theme, max_points: int, period: float | None,
            layout: dict, notes: list[dict]) -> list[dict]:
    """The traces of one design's report, and its axis ranges and planes' titles written into ``layout``."""
    data: list[dict] = []
    t = rep.t
    lw = theme.line
    m = rep.metrics
    short = theme.narrow
    t0, t1 = float(t[0]), float(t[-1])
    for w, (plane, side) in enumerate((("F1", "left"), ("F2", "right"))):
        xref, yref = refs[plane]
        legend = LEGENDS[plane]
        force = rep.tyre_force[:, w]
        load = float(rep.static_load[w])
        hi = 1.08 * max(float(force.max()), load)
        lo = -0.06 * hi
        if rep.intervals[w]:
            data.append(shade_trace(rep.intervals[w], lo, hi, "in the air", xref, yref, legend))
        data.append(_limit(t0, t1, load, xref, yref, theme, legend=legend,
                           name=f"W{w + 1} static" if short else f"static load W{w + 1}",
                           hovertemplate=f"W{w + 1} = {load:.0f} N<extra></extra>"))
        idx = shape_indices(t, force, period, max_points)
        data.append(_timeline(t, force, idx, xref, yref, legend=legend,
                              name=f"F{w + 1}" if short else f"tyre force F{w + 1}",
                              line={"color": COLORS[w], "width": lw},
                              hovertemplate=f"F{w + 1} = %{{y:.0f}} N<extra></extra>"))
        layout[axis_key(yref)].update(title=axis_title(f"F{w + 1} [N]"), range=[lo, hi], zeroline=True,
                                      zerolinecolor="#333", zerolinewidth=1.5)
        air = f"{m.airborne_fraction[w]:.1%}"
        text = (f"{side} tyre: min {m.min_tyre_force[w]:.0f} N, DLC {m.dlc[w]:.2f}, air {air}" if short else
                f"{side} tyre: min {m.min_tyre_force[w]:.0f} N, DLC {m.dlc[w]:.3f}, in the air {air}")
        notes.append(_panel_title(text, xref, yref, theme, above_legend=True))
    xref, yref = refs["travel"]
    legend = LEGENDS["travel"]
    top = max(float(np.abs(rep.travel).max()) if rep.travel.size else 0.0, 1e-5)
    rattle = m.rattle_space
    shown = math.isfinite(rattle) and rattle <= 4.0 * top
    for w, side in enumerate(("left", "right")):
        d = rep.travel[:, w]
        idx = shape_indices(t, d, period, max_points)
        data.append(_timeline(t, d, idx, xref, yref, name=f"d{w + 1}" if short else f"d{w + 1} ({side})",
                              legend=legend,
                              line={"color": COLORS[w], "width": lw},
                              hovertemplate=f"d{w + 1} = %{{y:.4g}} m<extra></extra>"))
    if shown:
        for k, sign in enumerate((1.0, -1.0)):
            data.append(_limit(t0, t1, sign * rattle, xref, yref, theme, legend=legend,
                               name="rattle ±r" if short else "rattle space ±r", legendgroup="rattle",
                               showlegend=k == 0,
                               hovertemplate=f"rattle space {sign * rattle:+.3g} m<extra></extra>"))
    span = 1.1 * max(top, rattle if shown else 0.0)
    layout[axis_key(yref)].update(title=axis_title("d1, d2 [m]"), range=[-span, span])
    beyond = " | ".join(f"{x:.1%}" for x in m.travel_exceeded)
    limit = (f"±{rattle:g} m (off scale)" if math.isfinite(rattle) and not shown
             else f"±{rattle:g} m" if math.isfinite(rattle) else "no limit")
    text = (f"travel: max {m.max_travel[0]:.3g} | {m.max_travel[1]:.3g} m, beyond {limit} {beyond}" if short
            else f"suspension travel: max {m.max_travel[0]:.3g} | {m.max_travel[1]:.3g} m; "
                 f"beyond the rattle space {limit}: {beyond}")
    notes.append(_panel_title(text, xref, yref, theme, above_legend=True))
    layout[axis_key(xref)]["title"] = axis_title("time t [s]")
    s = rep.spectra
    f = s.frequency
    f_top = min(SPECTRUM_BAND[1], float(f[-1]))
    band = (f >= SPECTRUM_BAND[0]) & (f <= f_top)
    specs = (
        ("body spectrum", s.body_weighted, s.body, 1.0, COLORS[2], "Wk-weighted", "x''", "(m/s²)²/Hz",
         f"x'': a_w = {m.weighted_rms_body_acc:.3g} m/s² (Wk), RMS {m.rms_body_acc:.3g}"),
        ("roll spectrum", s.roll_weighted, s.roll, _DEG2, COLORS[4], "We-weighted", "φ''", "(°/s²)²/Hz",
         f"φ'': a_w = {math.degrees(m.weighted_rms_roll_acc):.3g} °/s² (We), "
         f"RMS {math.degrees(m.rms_roll_acc):.3g}"),
    )
    for plane, psd_w, psd, scale, color, name, sym, unit, title in specs:
        xref, yref = refs[plane]
        legend = LEGENDS[plane]
        pw, pr, fb = psd_w[band] * scale, psd[band] * scale, f[band]
        peak = float(max(pw.max(initial=0.0), pr.max(initial=0.0)))
        floor = peak * 10.0**-SPECTRUM_DECADES if peak > 0 else 1e-12
        iw, ir = log_indices(fb, pw), log_indices(fb, pr)
        data.append(line(fb[iw], np.maximum(pw[iw], floor * 1e-3), xref, yref, name=name, legend=legend,
                         line={"color": color, "width": lw},
                         hovertemplate=f"{sym} weighted: %{{y:.3g}} {unit} at %{{x:.3g}} Hz<extra></extra>"))
        data.append(line(fb[ir], np.maximum(pr[ir], floor * 1e-3), xref, yref, name="unweighted",
                         legend=legend,
                         line={"color": ROAD, "width": max(1.0, 0.8 * lw), "dash": "dot"},
                         hovertemplate=f"{sym} unweighted: %{{y:.3g}} {unit} at %{{x:.3g}} Hz"
                                       "<extra></extra>"))
        layout[axis_key(xref)].update(type="log", title=axis_title("frequency f [Hz]"),
                                      range=[math.log10(SPECTRUM_BAND[0]), math.log10(f_top)],
                                      **log_ticks(SPECTRUM_BAND[0], f_top))
        layout[axis_key(yref)].update(type="log", title=axis_title(f"{sym} PSD [{unit}]"),
                                      exponentformat="power",
                                      range=[math.log10(floor), math.log10(peak * 3.0 if peak > 0 else 1.0)])
        if peak <= 0:
            title += ": none on this road"
        notes.append(_panel_title(title, xref, yref, theme, above_legend=True, stacked=plane in STACKED))
    return data


def _ghosts(base: RideReport, refs: dict, theme: Theme, max_points: int, period: float | None,
            layout: dict) -> list[dict]:
    """The baseline's tyre forces, travel and weighted spectra as ghosts; the planes widened to them."""
    data: list[dict] = []
    t = base.t
    planes = (("F1", base.tyre_force[:, 0], "F1", "N", ".0f"),
              ("F2", base.tyre_force[:, 1], "F2", "N", ".0f"),
              ("travel", base.travel[:, 0], "d1", "m", ".4g"),
              ("travel", base.travel[:, 1], "d2", "m", ".4g"))
    for plane, y, sym, unit, fmt in planes:
        xref, yref = refs[plane]
        idx = shape_indices(t, y, period, max_points)
        data.append(_timeline(t, y, idx, xref, yref, line={"width": theme.line},
                              hovertemplate=f"{sym} = %{{y:{fmt}}} {unit}<extra></extra>"))
        axis = layout[axis_key(yref)]
        lo, hi = axis["range"]
        if plane == "travel":
            span = max(hi, 1.1 * float(np.abs(y).max(initial=0.0)))
            axis["range"] = [-span, span]
        else:
            axis["range"] = [lo, max(hi, 1.08 * float(y.max(initial=0.0)))]
    s = base.spectra
    band = (s.frequency >= SPECTRUM_BAND[0]) & (s.frequency <= SPECTRUM_BAND[1])
    for plane, psd, scale, sym, unit in (("body spectrum", s.body_weighted, 1.0, "x''", "(m/s²)²/Hz"),
                                         ("roll spectrum", s.roll_weighted, _DEG2, "φ''", "(°/s²)²/Hz")):
        xref, yref = refs[plane]
        fb, pw = s.frequency[band], psd[band] * scale
        keep = pw > 0
        iw = log_indices(fb[keep], pw[keep])
        data.append(line(fb[keep][iw], pw[keep][iw], xref, yref, line={"width": theme.line},
                         hovertemplate=f"{sym} weighted: %{{y:.3g}} {unit} at %{{x:.3g}} Hz<extra></extra>"))
    return [ghost(tr, theme, first=i == 0) for i, tr in enumerate(data)]


def ride_figure(rep: RideReport, road: str, theme: Theme = NORMAL, max_points: int = 2000,
                period: float | None = None, baseline: RideReport | None = None) -> go.Figure:
    """The ride and road-holding figure of one run.

    Parameters
    ----------
    rep : RideReport
        the run's traces, metrics (with the rattle space) and spectra.
    road : str
        the road in words, for the title.
    theme : Theme
    max_points : int
        points per time trace below which nothing is thinned (MinMaxLTTB keeps the peaks).
    period : float, optional
        the road period of a sine road [s]: at least 48 points per period are kept.
    baseline : RideReport, optional
        the pinned baseline's report on the same road (its own sine road on a sine road): its tyre
        forces, travel and weighted spectra drawn as ghosts (light grey) under the current lines.
    """
    layout, refs = _axes(theme)
    notes: list[dict] = []
    data = _design(rep, refs, theme, max_points, period, layout, notes)
    if baseline is not None:
        data = _ghosts(baseline, refs, theme, max_points, period, layout) + data
    layout["annotations"] = notes
    _legends(layout, refs, theme)
    small = theme.present or theme.narrow
    if small:
        shrink_axis_titles(layout, theme.font, ("xaxis", "yaxis"))
    layout["hovermode"] = "closest"
    m = rep.metrics
    title = f"Ride and road holding — {road}"
    sub = (f"a_w = {m.weighted_rms_body_acc:.3g} m/s² (Wk), VDV {m.vdv_body:.3g} m/s^1.75; "
           f"DLC {m.dlc[0]:.3f} | {m.dlc[1]:.3f} (left | right); shaded: a wheel in the air")
    if small:
        sub = (f"a_w = {m.weighted_rms_body_acc:.3g} m/s², DLC {m.dlc[0]:.2f} | {m.dlc[1]:.2f}; "
               "shaded: in the air")
    # room above the first plane: its head (title, and on a phone its legend under it)
    head = (2 if theme.narrow else 1) * (1.5 * _font(theme) + 4)
    return figure(data, layout, title, theme, 760, top=int(head + 4), right=30, subtitle=sub,
                  uirevision="ride")
