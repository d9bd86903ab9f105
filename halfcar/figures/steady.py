"""The steady-state frequency response with lift-off: the dashboard's frequency view.

:func:`steady_response_figure` draws a :class:`~halfcar.analysis.SteadySweep` in
the four panels of :mod:`.frequency`: the stable periodic orbits dashed
(coloured by period), the unstable period-1 orbit dotted, the non-periodic
motion as a density cloud of per-period peaks, the located bifurcations, the
pinned baseline as a ghost, and the paper's window measurement as an optional
overlay.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..analysis import Bifurcation, LinearResponse, SteadySweep, SweepResult
from ..params import VehicleParams
from .frequency import CELLS, CELLS_NARROW, COORDS, DEG, frame, largest
from .grid import grid
from .theme import COLORS, GHOST, NORMAL, Theme, figure, legend_below, message_figure
from .traces import f32, ghost, line, vline

__all__ = ["BIFURCATION_SYMBOLS", "PERIOD_COLORS", "period_color", "steady_response_figure"]

#: Colour of a stable periodic orbit by its period [road periods]; other periods: :func:`period_color`.
PERIOD_COLORS = {1: COLORS[1], 2: COLORS[3], 4: COLORS[4], 8: COLORS[5], 16: COLORS[6]}
#: Marker symbol of each bifurcation kind.
BIFURCATION_SYMBOLS = {"grazing": "diamond", "fold": "square", "period doubling": "triangle-down",
                       "torus": "star"}
#: Rows of the density image of a non-periodic cloud (bins of the per-period peaks over their range),
#: and the share of the sampled periods in one bin at which its colour is full.
CLOUD_BINS = 48
CLOUD_FULL = 0.08
#: The paper's window measurement (overlay) and the non-periodic clouds.
WINDOW_COLOR = "#4d4d4d"
CHAOS_COLOR = "rgba(30, 30, 30, 0.85)"
QUASI_COLOR = "rgba(120, 120, 120, 0.45)"


def period_color(n: int) -> str:
    """The colour of a stable period-``n`` orbit (the cascade's periods have their own)."""
    return PERIOD_COLORS.get(int(n), COLORS[7])


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``[start, stop)`` index ranges where ``mask`` is True."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _joined(x: NDArray, y: NDArray, ranges: Sequence[tuple[int, int]]) -> tuple[list, list]:
    """The pieces ``x[a:b], y[a:b]`` in one trace, separated by gaps (None)."""
    xs: list = []
    ys: list = []
    for a, b in ranges:
        if xs:
            xs.append(None)
            ys.append(None)
        xs += [float(v) for v in x[a:b]]
        ys += [float(v) for v in y[a:b]]
    return xs, ys


def _breaks(omega: NDArray, bifurcations: Sequence[Bifurcation]) -> NDArray[np.bool_]:
    """Per grid interval ``(omega_k, omega_k+1)``, whether the attractor jumps there (a fold inside it)."""
    out = np.zeros(max(len(omega) - 1, 0), dtype=bool)
    for b in bifurcations:
        if b.kind == "fold":
            k = int(np.searchsorted(omega, b.omega)) - 1
            if 0 <= k < out.size:
                out[k] = True
    return out


def _period_ranges(period: NDArray, n: int, jumps: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges where the attractor has period ``n``, cut where it jumps."""
    out = []
    for a, b in _runs(period == n):
        cut = [a] + [k + 1 for k in range(a, b - 1) if jumps[k]] + [b]
        out += list(itertools.pairwise(cut))
    return out


def _alpha(rgba: str, alpha: float) -> str:
    """An ``rgba(r, g, b, a)`` colour with its alpha replaced."""
    r, g, b = rgba[rgba.index("(") + 1 : rgba.rindex(")")].split(",")[:3]
    return f"rgba({r.strip()}, {g.strip()}, {b.strip()}, {alpha:g})"


def _cloud(omega: NDArray, peaks: Sequence[NDArray], lyapunov: NDArray, ks: Sequence[int], i: int,
           y0: float) -> dict:
    """The per-period peaks of coordinate ``i`` at the frequencies ``ks``, binned for a density image.

    Columns are the grid frequencies from the first to the last of ``ks`` (the others empty), rows
    :data:`CLOUD_BINS` bins of the ratio to ``y0`` over the peaks' range; ``z`` is the share of the
    sampled road periods whose peak falls in the bin (NaN where none does).
    """
    ks = np.asarray(ks)
    cols = np.arange(ks.min(), ks.max() + 1)
    values = [np.asarray(peaks[k][:, i], dtype=float) / y0 for k in ks]
    lo = min(float(v.min()) for v in values)
    hi = max(float(v.max()) for v in values)
    span = hi - lo if hi > lo else max(abs(hi), 1e-12) * 1e-3
    edges = np.linspace(lo - 0.5 * span / CLOUD_BINS, hi + 0.5 * span / CLOUD_BINS, CLOUD_BINS + 1)
    z = np.full((CLOUD_BINS, cols.size), np.nan)
    lam = np.full((CLOUD_BINS, cols.size), np.nan)
    for k, v in zip(ks, values, strict=True):
        counts = np.histogram(v, edges)[0].astype(float)
        column = np.where(counts > 0, counts / v.size, np.nan)
        z[:, k - cols[0]] = column
        lam[:, k - cols[0]] = lyapunov[k]
    return {"x": omega[cols], "y": 0.5 * (edges[:-1] + edges[1:]), "z": z, "lyapunov": lam,
            "y_range": np.array([lo, hi])}


def _rad(ys, k: float) -> NDArray[np.float32]:
    """Values shown in degrees per metre (``ys``, None for a gap) back in radians per metre, for the hover."""
    return f32(np.array([np.nan if v is None else v / k for v in ys], dtype=float))


def _trace(mode: str, x, y, xref: str, yref: str, **kw) -> dict:
    """A scatter trace of ``mode`` ("lines", "markers"); ``kw`` are its other properties."""
    return {"type": "scatter", "mode": mode, "x": x, "y": y, "xaxis": xref, "yaxis": yref, **kw}


def _levels(omega: NDArray, peaks: Sequence[NDArray], i: int, n: int,
            ranges: Sequence[tuple[int, int]]) -> tuple[list, list]:
    """The n per-period peaks of a period-n orbit as n - 1 lines across ``ranges`` (the top one is the
    orbit's peak, drawn already): at each frequency sorted, so that level k joins level k."""
    xs: list = []
    ys: list = []
    for a, b in ranges:
        level = np.full((b - a, n), np.nan)  # (b - a, n): NaN where an orbit has fewer peaks than n
        for r, k in enumerate(range(a, b)):
            got = np.sort(np.asarray(peaks[k][:, i], dtype=float))[:n]
            level[r, : got.size] = got
        for j in range(n - 1):
            if xs:
                xs.append(None)
                ys.append(None)
            xs += [float(w) for w in omega[a:b]]
            ys += [None if np.isnan(v) else float(v) for v in level[:, j]]
    return xs, ys


def _bifurcation_height(steady: SteadySweep, b: Bifurcation, i: int) -> float:
    """Where to draw the marker of ``b`` in coordinate ``i``: on the curve it belongs to [m or rad].

    A bifurcation of the period-1 orbit sits on the branch, at the branch point
    nearest in omega among those where the stability changes (a fold has two
    sheets there); grazing anywhere on the branch; one of a period-n orbit on
    the attractor's curve of that period.
    """
    br = steady.branch
    if b.period == 1 and br.omega.size:
        idx = np.arange(br.omega.size)
        if b.kind != "grazing" and br.omega.size > 1:
            change = np.flatnonzero(br.stable[1:] != br.stable[:-1])
            if change.size:
                idx = np.unique(np.concatenate([change, change + 1]))
        j = idx[np.argmin(np.abs(br.omega[idx] - b.omega))]
        return float(br.amplitude[j, i])
    idx = np.flatnonzero(steady.period == b.period)
    if not idx.size:
        idx = np.arange(steady.omega.size)
    k = idx[np.argmin(np.abs(steady.omega[idx] - b.omega))]
    return float(steady.amplitude[k, i])


def _multiplier_text(mu: complex) -> str:
    if not (math.isfinite(mu.real) and math.isfinite(mu.imag)):
        return ""
    if abs(mu.imag) < 1e-9 * max(1.0, abs(mu)):
        return f"<br>critical multiplier μ = {mu.real:+.6f}"
    return f"<br>critical multiplier μ = {mu.real:+.4f} {mu.imag:+.4f}i (|μ| = {abs(mu):.6f})"


def _bifurcation_text(b: Bifurcation) -> str:
    """The hover text of a bifurcation marker: kind, omega, period, multiplier."""
    if b.kind == "grazing":
        wheel = {1: "the left wheel", 2: "the right wheel"}.get(b.wheel, "a wheel")
        what = (f"grazing: the period-1 orbit stops lifting {wheel}" if b.gain
                else f"grazing: the period-1 orbit starts to lift {wheel}")
    else:
        change = "gains" if b.gain else "loses"
        what = f"{b.kind}: the period-{b.period} orbit {change} stability"
    return f"<b>{what}</b><br>ω = {b.omega:.4f} rad/s<br>period {b.period}{_multiplier_text(b.multiplier)}"


def steady_response_figure(
    steady: SteadySweep | None,
    window: SweepResult | None,
    vehicle: VehicleParams,
    omega_now: float | None = None,
    theme: Theme = NORMAL,
    rollover_deg: tuple[float, float] = (7.0, 10.0),
    show_window: bool = False,
    baseline: SteadySweep | None = None,
    baseline_separation: float | None = None,
    separation: float | None = None,
    linear: LinearResponse | None = None,
    pending: Sequence[str] = (),
    separation_known: bool = True,
    absent: str | None = None,
) -> go.Figure:
    """The steady-state frequency response with lift-off: ``x/y0, phi/y0, x1/y0, x2/y0`` vs omega.

    Line language (the same in every panel, and in every figure: solid linear, dashed with
    separation, dotted a reference or an unstable orbit):

    * blue solid -- linear, the wheels on the road (the paper's Fig. 7);
    * dashed, coloured by period (:data:`PERIOD_COLORS`, period 1 red) -- the
      stable periodic orbit with lift-off a slow upward sweep settles on: its peak, and for
      period n >= 2 thin dashed lines at the other peaks within its n road periods
      (sorted at each frequency, so a period doubling shows as a curve
      splitting in two); cut where the sweep jumps (at a fold).  The stable period-1 branch is drawn
      thin dashed in red too (between the folds: the coexisting sheet);
    * red dotted -- the period-1 orbit where it is unstable, in branch order
      (the backward part between two folds included);
    * dark / light grey cloud -- no periodic attractor: the peaks within the
      sampled road periods as a density image (:data:`CLOUD_BINS` bins per
      frequency; darker: more periods peak there), chaotic (Lyapunov
      exponent > 0) / not;
    * black symbols (:data:`BIFURCATION_SYMBOLS`) -- the located bifurcations
      (hover: kind, omega, period, multiplier);
    * grey thin dashed (``show_window``) -- the paper's window measurement (peak over
      the second half of a run from rest, ``window``).

    Roll is in degrees per metre of road on its axis (radians in the hover).  With
    ``theme.narrow`` the four panels are stacked in one column.

    Vertical lines: **S**, the first lift-off from rest (``window.separation_omega``,
    dotted), and the steady onset (first grazing of the period-1 orbit,
    dash-dotted); the green line is ``omega_now``.

    Without ``steady`` (still being computed) the figure is the same frame with
    the linear response of ``linear`` only, and ``pending`` says what is still
    to come; the figure that replaces it is the full one on the same axes.

    Parameters
    ----------
    steady : SteadySweep or None
        None: not computed yet (then ``linear`` is required).
    window : SweepResult or None
        the paper's window sweep on the same road: its separation point S, and
        the overlay.
    vehicle : VehicleParams
        for the static compressions ``x_Ti`` [m] on the wheel panels.
    omega_now : float, optional
        the current frequency [rad/s].
    rollover_deg : (float, float)
        the rollover band [deg], drawn as ``phi/y0`` on the roll panel.
    show_window : bool
        overlay the window measurement (when ``window`` is given).
    baseline : SteadySweep, optional
        the pinned baseline's steady sweep, drawn as a ghost (light grey, ratios to its own y0):
        its linear response solid, its stable periodic orbit's peak dashed; its steady onset
        and its S (``baseline_separation`` [rad/s]) as grey vertical lines of the same dashes.
    baseline_separation : float, optional
        the baseline's separation point S [rad/s] (None: it does not separate, or no baseline).
    separation : float, optional
        S [rad/s] when no ``window`` is given (:func:`halfcar.analysis.onset.separation_point`).
    linear : LinearResponse, optional
        the linear response to the same road (:func:`halfcar.analysis.linear_response`), drawn when
        ``steady`` is None (the steady sweep carries its own).
    pending : sequence of str
        what is still being computed, in words ("the steady state with lift-off"): said in a
        note over the plots and in the subtitle.
    separation_known : bool
        False: S is still being computed (it is neither marked nor said to be absent).
    absent : str, optional
        why there is no ``steady`` sweep to come (e.g. an undamped car has no
        steady state): said in the note over the plots, instead of ``pending``.
    """
    if steady is None and linear is None:
        raise ValueError("`linear` is required when there is no `steady` sweep")
    y0 = steady.y01 if steady is not None else linear.y01
    y02_road = steady.y02 if steady is not None else linear.y02
    if y0 <= 0:
        return message_figure("The road amplitude y0 is 0: no ratio to show.", "Frequency response", theme)
    cells = CELLS_NARROW if theme.narrow else CELLS
    g = (grid(4, 1, vspace=0.045, shared_x=True) if theme.narrow
         else grid(2, 2, hspace=0.1, vspace=0.15, shared_x=True))
    lay = g.layout
    data: list[dict] = []
    omega = steady.omega if steady is not None else linear.omega
    linear_amp = steady.linear if steady is not None else linear.amplitude
    lw = theme.line
    tops = []
    for i, cell in enumerate(cells):
        xref, yref = g.xy[cell]
        first = i == 0
        _, label, unit = COORDS[i]
        k = DEG if i == 1 else 1.0  # roll in degrees on the axis, radians in the hover
        y0i = y0 / k
        unit_txt = "" if unit == "-" else f" {unit}"
        hover = (f"ω = %{{x:.3f}} rad/s<br>{label} = %{{y:.4g}} °/m = %{{customdata:.4g}} rad/m" if i == 1
                 else f"ω = %{{x:.3f}} rad/s<br>{label} = %{{y:.4g}}{unit_txt}")

        def rad(ys, k=k):
            return _rad(ys, k) if k != 1.0 else None

        lin = linear_amp[:, i] / y0i
        data.append(line(omega, lin, xref, yref, name="linear (wheels on the road)", legendgroup="lin",
                         showlegend=first, line={"color": COLORS[0], "width": lw}, customdata=rad(lin),
                         hovertemplate=hover + "<br>linear, wheels on the road<extra></extra>"))
        plotted = [lin]
        if steady is not None:
            plotted += _orbit_traces(data, steady, i, xref, yref, first, theme, hover, rad, y0i)
        if baseline is not None:
            plotted += _baseline_traces(data, baseline, i, xref, yref, first, theme, hover, rad, k)
        if steady is not None:
            plotted += _cloud_traces(data, steady, i, xref, yref, first, theme, label, unit_txt, y0i)
        if show_window and window is not None:
            sep = window.separation[:, i] * k / window.y01
            plotted.append(sep)
            data.append(line(window.omega, sep, xref, yref, legendgroup="window", showlegend=first,
                             name="paper's window measurement (peak, 2nd half of a run from rest)",
                             customdata=rad(sep),
                             line={"color": WINDOW_COLOR, "width": max(1.0, 0.7 * lw), "dash": "dash"},
                             hovertemplate=hover + "<br>paper's window measurement<extra></extra>"))
        if steady is not None:
            _bifurcation_traces(data, steady, i, xref, yref, first, theme, y0i)
        tops.append(largest(*plotted))
    S = window.separation_omega if window is not None else separation
    onset = steady.steady_onset if steady is not None else None
    marks = []
    if S is not None:
        marks.append((S, "S", "dot", "left"))
    if onset is not None:
        marks.append((onset, "onset", "dashdot", "right"))
    frame(g, vehicle, y0, omega_now, theme, rollover_deg, tops, marks, roll_deg=True, cells=cells)
    if baseline is not None:  # its S and onset: grey, after the current-omega lines (patched by index)
        b_marks = [(w, dash) for w, dash in (
            (baseline_separation, "dot"),
            (baseline.steady_onset, "dashdot")) if w is not None]
        lay["shapes"] += [vline(w, *g.xy[cell], color=GHOST, width=1.2, dash=dash)
                          for cell in cells for w, dash in b_marks]
    note = absent or (f"{', '.join(pending)}: computing…" if pending else None)
    if note:
        note = note[0].upper() + note[1:]
        if theme.narrow:  # inside the first plot, above its curve (the gaps are too narrow for it)
            x_dom, y_dom = g.domains[cells[0]]
            where = (0.5 * (x_dom[0] + x_dom[1]), y_dom[0] + 0.6 * (y_dom[1] - y_dom[0]))
        else:  # in the gap between the four plots
            where = (0.5, 0.5)
        lay["annotations"].append(_pending_note(note, theme, *where))
    legend, bottom = legend_below(data, theme)
    lay.update(hovermode="closest", legend=legend)
    if S is not None:
        parts = [f"S (first lift-off from rest) at ω = {S:.1f} rad/s"]
    else:
        parts = ["no lift-off from rest on this range"] if separation_known or window is not None else []
    if steady is not None:
        parts.append(f"steady onset at ω = {onset:.1f} rad/s" if onset is not None
                     else "the steady orbit never lifts a wheel on this range")
    if note:
        parts.append(note[0].lower() + note[1:])
    parts.append("green line: current ω")
    if baseline is not None:
        parts.append("grey: the pinned baseline (its S and onset the grey vertical lines)")
    y02 = "" if y02_road == y0 else f", y02 = {y02_road:g} m"
    title = f"Steady-state frequency response with lift-off — y0 = {y0:g} m{y02}"
    return figure(data, lay, title, theme, 1500 if theme.narrow else 780, top=2 * theme.font + 4,
                  subtitle="; ".join(parts), uirevision="freq", bottom=bottom)


def _pending_note(text: str, theme: Theme, x: float, y: float) -> dict:
    """The note of what is still being computed, centred on ``(x, y)`` [paper coordinates]."""
    return {"text": f"<b>{text}</b>", "x": x, "y": y, "xref": "paper", "yref": "paper",
            "xanchor": "center", "yanchor": "middle", "showarrow": False,
            "bgcolor": "rgba(255, 255, 255, 0.92)", "bordercolor": "#777", "borderwidth": 1, "borderpad": 8,
            "font": {"size": theme.font + 2}}


def _orbit_traces(data: list[dict], steady: SteadySweep, i: int, xref: str, yref: str, first: bool,
                  theme: Theme, hover: str, rad, y0i: float) -> list[NDArray]:
    """The period-1 branch and the attractor by period in panel ``i``, appended to ``data``; the values
    plotted (for the axis range)."""
    plotted: list[NDArray] = []
    omega, lw, br = steady.omega, theme.line, steady.branch
    jumps = _breaks(omega, steady.bifurcations)
    # the period-1 branch: stable thin dashed, unstable dotted (each unstable piece joined to its ends)
    if br.omega.size:
        amp_b = br.amplitude[:, i] / y0i
        plotted.append(amp_b)
        xs, ys = _joined(br.omega, amp_b, _runs(br.stable))
        if xs:
            data.append(_trace("lines", xs, ys, xref, yref, name="period-1 orbit, stable (branch)",
                               legendgroup="p1", showlegend=False, customdata=rad(ys),
                               line={"color": period_color(1), "width": max(1.0, 0.6 * lw),
                                     "dash": "dash"},
                               hovertemplate=hover + "<br>period-1 orbit, stable<extra></extra>"))
        unstable = [(max(a - 1, 0), min(b + 1, br.omega.size)) for a, b in _runs(~br.stable)]
        xs, ys = _joined(br.omega, amp_b, unstable)
        if xs:
            data.append(_trace("lines", xs, ys, xref, yref, name="period-1 orbit, unstable",
                               legendgroup="p1u", showlegend=first, customdata=rad(ys),
                               line={"color": period_color(1), "width": lw, "dash": "dot"},
                               hovertemplate=hover + "<br>period-1 orbit, unstable<extra></extra>"))
    # the attractor of the upward sweep, by period
    amp = steady.amplitude[:, i] / y0i
    for n in sorted(int(n) for n in np.unique(steady.period) if n > 0):
        ranges = _period_ranges(steady.period, n, jumps)
        xs, ys = _joined(omega, amp, ranges)
        color = period_color(n)
        name = f"steady state, period {n}" if n == 1 else f"period {n}"
        data.append(_trace("lines", xs, ys, xref, yref, name=name, legendgroup=f"p{n}", showlegend=first,
                           line={"color": color, "width": lw, "dash": "dash"}, customdata=rad(ys),
                           hovertemplate=hover + f"<br>stable period-{n} orbit (peak)<extra></extra>"))
        if n >= 2:
            xs, ys = _levels(omega, steady.period_peaks, i, n, ranges)
            plotted.append(np.asarray([v for v in ys if v is not None], dtype=float) / y0i)
            ys = [None if v is None else v / y0i for v in ys]
            data.append(_trace("lines", xs, ys, xref, yref, customdata=rad(ys),
                               name=f"period {n}: peak in each road period", legendgroup=f"p{n}",
                               showlegend=False,
                               line={"color": color, "width": max(1.0, 0.6 * lw), "dash": "dash"},
                               hovertemplate=hover + f"<br>period {n}: peak in one of its road periods"
                                                     "<extra></extra>"))
    plotted.append(amp[steady.period > 0])
    return plotted


def _baseline_traces(data: list[dict], baseline: SteadySweep, i: int, xref: str, yref: str, first: bool,
                     theme: Theme, hover: str, rad, k: float) -> list[NDArray]:
    """The pinned baseline's linear response and stable orbits in panel ``i`` as ghosts, appended to
    ``data``; the values plotted."""
    yb = baseline.y01 / k
    lin_b = baseline.linear[:, i] / yb
    data.append(ghost(line(baseline.omega, lin_b, xref, yref, customdata=rad(lin_b),
                           line={"dash": "solid"},
                           hovertemplate=hover + "<br>linear, wheels on the road<extra></extra>"),
                      theme, first=first))
    amp_b = baseline.amplitude[:, i] / yb
    b_jumps = _breaks(baseline.omega, baseline.bifurcations)
    ranges = [r for n in sorted(int(n) for n in np.unique(baseline.period) if n > 0)
              for r in _period_ranges(baseline.period, n, b_jumps)]
    xs, ys = _joined(baseline.omega, amp_b, sorted(ranges))
    if xs:  # typed arrays, gaps as NaN: a fraction of the validation time of lists
        xs, ys = (f32(np.array([np.nan if v is None else v for v in a], dtype=float))
                  for a in (xs, ys))
        data.append(ghost(_trace("lines", xs, ys, xref, yref, customdata=rad(ys),
                                 line={"dash": "dash"},
                                 hovertemplate=hover + "<br>stable periodic orbit (peak)"
                                                       "<extra></extra>"), theme))
    return [lin_b, amp_b[baseline.period > 0]]


def _cloud_traces(data: list[dict], steady: SteadySweep, i: int, xref: str, yref: str, first: bool,
                  theme: Theme, label: str, unit_txt: str, y0i: float) -> list[NDArray]:
    """Where there is no periodic attractor, the cloud of per-period peaks in panel ``i``, appended to
    ``data`` as their density (one image, not thousands of markers: those are what makes a figure slow
    to draw and to repaint); the ranges plotted."""
    plotted: list[NDArray] = []
    nonper = np.flatnonzero(steady.period == 0)
    chaotic = [k for k in nonper if steady.chaotic[k]]
    quasi = [k for k in nonper if not steady.chaotic[k]]
    for ks, name, color, group, note in (
        (chaotic, "chaotic: peaks in the road periods", CHAOS_COLOR, "chaos", "chaotic"),
        (quasi, "non-periodic, not chaotic: peaks in the road periods", QUASI_COLOR, "quasi",
         "non-periodic, not chaotic"),
    ):
        if not ks:
            continue
        cloud = _cloud(steady.omega, steady.period_peaks, steady.lyapunov, ks, i, y0i)
        plotted.append(cloud["y_range"])
        data.append({"type": "heatmap", "x": f32(cloud["x"]), "y": f32(cloud["y"]), "z": f32(cloud["z"]),
                     "customdata": f32(cloud["lyapunov"]), "xaxis": xref, "yaxis": yref, "name": name,
                     "legendgroup": group, "showscale": False, "zmin": 0.0, "zmax": CLOUD_FULL,
                     "colorscale": [[0.0, _alpha(color, 0.45)], [1.0, _alpha(color, 1.0)]],
                     "hoverongaps": False,
                     "hovertemplate": f"ω = %{{x:.3f}} rad/s<br>{label} ≈ %{{y:.3g}}"
                                      f"{' °/m' if i == 1 else unit_txt}<br>"
                                      f"{note}: %{{z:.0%}} of the sampled road periods peak here"
                                      "<br>Lyapunov exponent λ = %{customdata:.3f} 1/s<extra></extra>"})
        # its legend swatch: a broad bar (a marker square would read as the fold's symbol)
        data.append(_trace("lines", [None], [None], xref, yref, name=name, legendgroup=group,
                           showlegend=first, hoverinfo="skip",
                           line={"color": _alpha(color, 0.8), "width": theme.marker + 4}))
    return plotted


def _bifurcation_traces(data: list[dict], steady: SteadySweep, i: int, xref: str, yref: str, first: bool,
                        theme: Theme, y0i: float) -> None:
    """The located bifurcations in panel ``i``, one marker trace per kind, appended to ``data``."""
    for kind in BIFURCATION_SYMBOLS:
        items = [b for b in steady.bifurcations if b.kind == kind]
        if not items:
            continue
        data.append(_trace("markers", [b.omega for b in items],
                           [_bifurcation_height(steady, b, i) / y0i for b in items], xref, yref,
                           text=[_bifurcation_text(b) for b in items], name=kind,
                           legendgroup=f"bif-{kind}", showlegend=first,
                           marker={"color": "black", "symbol": BIFURCATION_SYMBOLS[kind],
                                   "size": theme.marker + 2, "line": {"color": "white", "width": 1}},
                           hovertemplate="%{text}<extra></extra>"))
