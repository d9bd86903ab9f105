"""Figure builders: result objects in, labelled and decimated plotly figures out."""

from __future__ import annotations

import json
import math

import numpy as np
import plotly.graph_objects as go
import pytest

import halfcar
from halfcar import figures
from halfcar.analysis import SweepResult
from halfcar.figures.theme import COMPACT, PRESENTATION, PRESENTATION_COMPACT

GRID = halfcar.frequency_grid(1.0, 100.0, 120)


@pytest.fixture(scope="module")
def lifting():
    """Fig. 4 of the paper: y0 = 0.1 m, omega = 20 rad/s -- both wheels leave the road."""
    return halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), t_end=5.0, samples=2001)


@pytest.fixture(scope="module")
def resting():
    """Fig. 2: y0 = 0.01 m, omega = 8 rad/s -- the wheels stay on the road."""
    return halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.01, 8.0), t_end=5.0, samples=2001)


def _axes(fig: go.Figure) -> dict:
    lay = fig.to_plotly_json()["layout"]
    return {k: v for k, v in lay.items() if k.startswith(("xaxis", "yaxis"))}


def _assert_units_on_every_axis(fig: go.Figure) -> None:
    for name, ax in _axes(fig).items():
        if ax.get("visible") is False:
            continue
        title = (ax.get("title") or {}).get("text", "")
        if name.startswith("xaxis") and ax.get("showticklabels") is False:
            continue  # a shared x axis: its title is on the bottom plot
        assert "[" in title and "]" in title, f"{name} has no unit: {title!r}"
    lay = fig.to_plotly_json()["layout"]
    for name in [k for k in lay if k.startswith("scene")]:
        for axis in ("xaxis", "yaxis", "zaxis"):
            assert "[" in lay[name][axis]["title"]["text"]
    assert lay["title"]["text"]


def _points(fig: go.Figure) -> list[int]:
    return [len(tr.x) for tr in fig.data if tr.x is not None]


def test_decimation_keeps_the_extremes_of_a_dense_signal():
    t = np.linspace(0.0, 20.0, 100_001)
    y = np.sin(40 * t)
    y[31_337] = 5.0  # a one-sample spike a stride would miss
    idx = figures.decimate_indices(y, 1000)
    assert len(idx) <= 1000
    assert idx[0] == 0 and idx[-1] == len(y) - 1
    assert np.all(np.diff(idx) > 0)
    assert y[idx].max() == 5.0
    assert y[idx].min() == pytest.approx(y.min())


def test_decimation_leaves_short_signals_alone():
    assert np.array_equal(figures.decimate_indices(np.arange(10.0), 100), np.arange(10))


def test_time_response_has_three_planes_with_units_and_shaded_airborne_intervals(lifting):
    fig = figures.time_response_figure(lifting)
    _assert_units_on_every_axis(fig)
    names = [tr.name for tr in fig.data]
    for wanted in (
        "wheel x1",
        "road",
        "indicator I1",
        "wheel x2",
        "road xr2",
        "indicator I2",
        "left wheel airborne",
        "right wheel airborne",
    ):
        assert wanted in names
    assert any(n.startswith("body x") for n in names) and any(n.startswith("roll") for n in names)
    roll = next(tr for tr in fig.data if tr.name.startswith("roll"))
    body = next(tr for tr in fig.data if tr.name.startswith("body"))
    assert roll.yaxis != body.yaxis  # own axis
    # roll in degrees on its axis, radians in the hover; the zeros of the two axes are level
    lay = fig.layout
    assert "[°]" in lay[f"yaxis{roll.yaxis[1:]}"].title.text
    assert float(np.max(roll.y)) == pytest.approx(math.degrees(lifting.q[:, 1].max()), rel=1e-5)
    assert float(np.max(roll.customdata)) == pytest.approx(lifting.q[:, 1].max(), rel=1e-5)
    for ax in (lay[f"yaxis{roll.yaxis[1:]}"], lay[f"yaxis{body.yaxis[1:]}"]):
        assert ax.range[0] == pytest.approx(-ax.range[1])
    # one unit per axis: the indicators have their own strips
    for name in ("indicator I1", "indicator I2"):
        strip = next(tr for tr in fig.data if tr.name == name)
        wheel = next(tr for tr in fig.data if tr.name == f"wheel x{name[-1]}")
        assert strip.yaxis != wheel.yaxis and lay[f"yaxis{strip.yaxis[1:]}"].title.text.endswith("[-]")
        assert "[m]" in lay[f"yaxis{wheel.yaxis[1:]}"].title.text
    # one shaded rectangle per airborne interval of the left wheel
    shade = next(tr for tr in fig.data if tr.name == "left wheel airborne")
    assert sum(x is None for x in shade.x) == lifting.lift_offs(1)
    assert max(_points(fig)) <= figures.MAX_POINTS + 2


def test_time_response_without_lift_off_has_no_shading(resting):
    fig = figures.time_response_figure(resting)
    assert resting.n_events == 0
    assert not any("airborne" in (tr.name or "") for tr in fig.data)
    indicator = next(tr for tr in fig.data if tr.name == "indicator I1")
    assert set(np.asarray(indicator.y).tolist()) == {0.0}


def test_time_response_keeps_48_points_per_road_period_and_a_typed_array_payload():
    resp = halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 37.0), t_end=20.0, samples=8001)
    fig = figures.time_response_figure(resp, max_points=600)
    periods = 20.0 * 37.0 / (2 * math.pi)
    x1 = next(tr for tr in fig.data if tr.name == "wheel x1")
    shown = len(x1.y)
    assert shown >= 48 * periods  # the shape floor, not the old 600 points
    assert float(np.max(x1.y)) == pytest.approx(resp.q[:, 2].max(), rel=1e-6)  # the peak survives
    payload = fig.to_json()
    assert '"bdata"' in payload  # plotly's base64 typed arrays, not lists of numbers
    assert len(payload) < 420_000  # 20 s at 37 rad/s: 118 road periods, six traces
    short = halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.05, 15.0), t_end=5.0, samples=2001)
    assert len(figures.time_response_figure(short, max_points=600).to_json()) < 80_000


def test_shape_true_decimation_has_a_floor_per_period_and_keeps_the_peaks():
    t = np.linspace(0.0, 20.0, 8001)
    y = np.sin(37 * t)
    idx = figures.decimate.shape_indices(t, y, 2 * np.pi / 37, 600)
    per_period = len(idx) / (20 * 37 / (2 * np.pi))
    assert per_period >= 48 and idx[0] == 0 and idx[-1] == 8000 and np.all(np.diff(idx) > 0)
    assert y[idx].max() == y.max() and y[idx].min() == y.min()
    # the largest chord error of the drawn curve is small (it is a sine, not a zigzag)
    drawn = np.interp(t, t[idx], y[idx])
    assert np.max(np.abs(drawn - y)) < 0.01
    slow = np.sin(2 * t)
    assert len(figures.decimate.shape_indices(t, slow, np.pi, 600)) <= 602  # a slow signal: the budget


@pytest.mark.parametrize(("pair", "symbols"), [("wheels", ("x1", "x2")), ("body", ("x", "φ"))])
def test_phase_portraits_have_two_planes_and_two_helices(lifting, pair, symbols):
    fig = figures.phase_portrait_figure(lifting, pair)
    _assert_units_on_every_axis(fig)
    kinds = [tr.type for tr in fig.data]
    assert kinds.count("scatter") == 2 and kinds.count("scatter3d") == 2
    helix = next(tr for tr in fig.data if tr.type == "scatter3d")
    assert float(helix.x[0]) == 0.0  # from the start
    plane = next(tr for tr in fig.data if tr.type == "scatter")
    steady = lifting.t >= lifting.t[-1] / 2
    i = {"x1": 2, "x": 0}[symbols[0]]
    assert float(np.max(plane.x)) == pytest.approx(lifting.q[steady, i].max(), rel=1e-6)  # steady window only
    assert float(np.max(plane.x)) < lifting.q[:, i].max() or pair == "body"
    with pytest.raises(ValueError, match="pair"):
        figures.phase_portrait_figure(lifting, "tyres")


def _synthetic_sweep(y0: float = 0.1) -> SweepResult:
    n = len(GRID)
    lin = np.tile([0.5, 0.9, 1.2, 1.1], (n, 1)) * y0
    sep = lin.copy()
    sep[60:] *= 2.0
    events = np.zeros(n, dtype=np.int64)
    events[60:] = 4
    return SweepResult(
        omega=GRID,
        linear=lin,
        separation=sep,
        airborne=np.zeros((n, 2)),
        n_events=events,
        n_steps=np.ones(n, dtype=np.int64),
        t_end=np.full(n, 6.0),
        y01=y0,
        y02=y0,
        t_min=6.0,
        periods=20.0,
        initial="rest",
        compute_seconds=0.0,
    )


def test_frequency_response_marks_S_static_compression_rollover_band_and_current_omega():
    sw = _synthetic_sweep(0.1)
    fig = figures.frequency_response_figure(sw, halfcar.TABLE1, omega_now=33.0)
    _assert_units_on_every_axis(fig)
    lin = [tr for tr in fig.data if tr.name.startswith("linear")]
    sep = [tr for tr in fig.data if tr.name == "with separation"]
    assert len(lin) == 4 and len(sep) == 4
    assert all(tr.line.dash == "dash" for tr in sep)
    # ratios to y0: the body's linear ratio is 0.5
    assert float(lin[0].y[0]) == pytest.approx(0.5)
    shapes = fig.layout.shapes
    S = sw.separation_omega
    assert S == pytest.approx(GRID[60])
    assert sum(1 for s in shapes if s.type == "line" and s.x0 == pytest.approx(S)) == 4
    assert sum(1 for s in shapes if s.type == "line" and s.x0 == 33.0) == 4
    x_T1, x_T2 = halfcar.TABLE1.static_compressions
    horizontal = sorted(s.y0 for s in shapes if s.type == "line" and s.y0 == s.y1)
    assert horizontal == pytest.approx(sorted([x_T1 / 0.1, x_T2 / 0.1]))
    band = next(s for s in shapes if s.type == "rect")
    assert band.y0 == pytest.approx(math.radians(7) / 0.1) and band.y1 == pytest.approx(
        math.radians(10) / 0.1
    )
    assert any(a.text == "<b>S</b>" for a in fig.layout.annotations)


def test_frequency_response_reports_an_off_scale_rollover_band_and_no_separation():
    sw = _synthetic_sweep(0.01)
    sw = SweepResult(**{**sw.__dict__, "n_events": np.zeros(len(GRID), dtype=np.int64)})
    fig = figures.frequency_response_figure(sw, halfcar.TABLE1)
    assert not any(s.type == "rect" for s in fig.layout.shapes)
    assert any("off scale" in a.text for a in fig.layout.annotations)
    assert "no wheel leaves the road" in fig.layout.title.text


# --- the steady-state frequency response --------------------------------------------------------------


@pytest.fixture(scope="module")
def steady():
    """Table 1 at y0 = 0.1 m: period 1, a fold pair, period doubling, a cascade into chaos and back."""
    return halfcar.steady_sweep(halfcar.TABLE1, 0.1)


@pytest.fixture(scope="module")
def window():
    return halfcar.sweep(halfcar.TABLE1, 0.1)


def _named(fig, name):
    return [tr for tr in fig.data if tr.name == name]


def _xy(tr):
    x = np.array([np.nan if v is None else v for v in tr.x], dtype=float)
    y = np.array([np.nan if v is None else v for v in tr.y], dtype=float)
    return x, y


def test_steady_response_draws_linear_solid_separation_dashed_and_the_unstable_branch_dotted(steady, window):
    fig = figures.steady_response_figure(steady, window, halfcar.TABLE1, omega_now=41.5)
    _assert_units_on_every_axis(fig)
    lin = _named(fig, "linear (wheels on the road)")
    assert len(lin) == 4 and all(tr.line.dash is None for tr in lin)  # the paper's convention: solid
    assert float(lin[0].y[0]) == pytest.approx(steady.linear[0, 0] / 0.1, rel=1e-6)
    # the unstable period-1 orbit: dotted, in branch order, every interior point of a dotted piece unstable
    br = steady.branch
    dashed = _named(fig, "period-1 orbit, unstable")
    assert len(dashed) == 4 and all(tr.line.dash == "dot" for tr in dashed)
    x, _ = _xy(dashed[0])
    pieces = np.split(np.arange(x.size), np.flatnonzero(np.isnan(x)))
    for piece in pieces:
        piece = piece[~np.isnan(x[piece])]
        for k in piece[1:-1]:  # the ends join the stable neighbours
            j = int(np.flatnonzero((br.omega == np.float32(x[k])) | np.isclose(br.omega, x[k], rtol=1e-6))[0])
            assert not br.stable[j]
    assert np.any(np.diff(x[~np.isnan(x)]) < 0)  # the backward part between the folds is there
    folds = [b.omega for b in steady.bifurcations if b.kind == "fold"]
    assert len(folds) == 2 and any(min(folds) - 1e-3 <= v <= max(folds) + 1e-3 for v in x[~np.isnan(x)])
    # the stable attractor with lift-off: dashed, one trace per period, period 1 red, cut at the fold's jump
    for n in (1, 2, 4):
        name = "steady state, period 1" if n == 1 else f"period {n}"
        (trace, *_others) = _named(fig, name)
        assert trace.line.dash == "dash" and trace.line.color == figures.steady.period_color(n)
        x, _ = _xy(trace)
        on = np.isin(np.round(steady.omega, 6), np.round(x[~np.isnan(x)], 6))
        assert on.any() and np.all(steady.period[on] == n)
    x, _ = _xy(_named(fig, "steady state, period 1")[0])
    k = int(np.searchsorted(x, max(folds)))
    assert np.isnan(x[k]) or np.isnan(x[k - 1])  # no line across the jump
    # period n >= 2: the other n - 1 per-period peaks as thin lines of the same colour (sorted levels)
    for n in (2, 4):
        (levels,) = [tr for tr in _named(fig, f"period {n}: peak in each road period") if tr.xaxis == "x"]
        assert levels.mode == "lines" and levels.line.color == figures.steady.period_color(n)
        x, y = _xy(levels)
        k = int(np.flatnonzero(steady.period == n)[0])
        at = np.flatnonzero(np.isclose(x, steady.omega[k], rtol=1e-9))
        assert at.size == n - 1
        assert sorted(y[at]) == pytest.approx(sorted(np.sort(steady.period_peaks[k][:, 0])[:-1] / 0.1))


def test_steady_response_draws_the_non_periodic_band_as_a_cloud(steady, window):
    fig = figures.steady_response_figure(steady, window, halfcar.TABLE1)
    clouds = [tr for tr in fig.data if tr.type == "heatmap"]  # the density of the per-period peaks
    nonper = np.flatnonzero(steady.period == 0)
    assert nonper.size > 10 and len(clouds) >= 4
    assert all("Lyapunov exponent" in tr.hovertemplate for tr in clouds)
    legend = [tr for tr in fig.data if tr.name == clouds[0].name and tr.type == "scatter"]
    assert any(tr.showlegend for tr in legend)  # a heatmap has no legend entry of its own
    for panel, (xref, i) in enumerate((("x", 0), ("x2", 1), ("x3", 2), ("x4", 3))):
        in_panel = [tr for tr in clouds if tr.xaxis == xref]
        assert in_panel, panel
        drawn = []
        for tr in in_panel:
            x = np.asarray(tr.x, dtype=float)
            y = np.asarray(tr.y, dtype=float)
            z = np.asarray(tr.z, dtype=float)  # (bins, columns): share of the sampled periods per bin
            filled = ~np.isnan(z).all(axis=0)
            drawn += list(x[filled])
            for col in np.flatnonzero(filled):
                k = int(np.argmin(np.abs(steady.omega - x[col])))
                assert steady.period[k] == 0
                assert np.nansum(z[:, col]) == pytest.approx(1.0, rel=1e-5)  # every sampled period counted
                peaks = steady.period_peaks[k][:, i] / 0.1 * (math.degrees(1.0) if i == 1 else 1.0)
                step = y[1] - y[0]
                assert y.min() - step <= peaks.min() and peaks.max() <= y.max() + step
        assert np.allclose(np.sort(drawn), steady.omega[nonper], rtol=1e-6)  # exactly where non-periodic
    # the chaotic band of Table 1 lies between the cascade and the reverse cascade
    assert 63.0 < steady.omega[nonper].min() and steady.omega[nonper].max() < 80.0


def test_steady_response_marks_and_names_the_bifurcations_S_and_the_onset(steady, window):
    fig = figures.steady_response_figure(steady, window, halfcar.TABLE1, omega_now=41.5)
    kinds = {b.kind for b in steady.bifurcations}
    assert {"grazing", "fold", "period doubling"} <= kinds
    for kind in kinds:
        marks = _named(fig, kind)
        assert len(marks) == 4  # one per panel
        located = sorted(b.omega for b in steady.bifurcations if b.kind == kind)
        assert sorted(marks[0].x) == pytest.approx(located)
        assert marks[0].mode == "markers"
        for text, b in zip(marks[0].text, [b for b in steady.bifurcations if b.kind == kind], strict=True):
            assert kind in text and f"ω = {b.omega:.4f} rad/s" in text and f"period {b.period}" in text
            assert b.kind == "grazing" or "multiplier" in text
    # a period doubling of the period-1 orbit sits on the branch where it loses stability
    pd = next(b for b in steady.bifurcations if b.kind == "period doubling" and b.period == 1)
    mark = _named(fig, "period doubling")[0]
    k = int(np.argmin(np.abs(np.asarray(mark.x) - pd.omega)))
    br = steady.branch
    near = np.argmin(np.abs(br.omega - pd.omega))
    assert mark.y[k] == pytest.approx(br.amplitude[near, 0] / 0.1, rel=0.05)
    # S from the window sweep (first lift-off from rest), the steady onset (first grazing), current omega
    S, onset = window.separation_omega, steady.steady_onset
    assert S is not None and onset is not None and S < onset
    shapes = fig.layout.shapes
    for i in figures.FREQ_OMEGA_SHAPES:
        assert shapes[i].x0 == 41.5
    assert sum(1 for s in shapes if s.type == "line" and s.x0 == pytest.approx(S)) == 4
    assert sum(1 for s in shapes if s.type == "line" and s.x0 == pytest.approx(onset)) == 4
    labels = [a.text for a in fig.layout.annotations]
    assert labels.count("<b>S</b>") == 4 and labels.count("<b>onset</b>") == 4
    sub = fig.layout.title.subtitle.text
    assert f"S (first lift-off from rest) at ω = {S:.1f} rad/s" in sub and f"onset at ω = {onset:.1f}" in sub


def test_steady_response_overlays_the_paper_window_measurement_only_when_asked(steady, window):
    name = "paper's window measurement (peak, 2nd half of a run from rest)"
    assert not _named(figures.steady_response_figure(steady, window, halfcar.TABLE1), name)
    fig = figures.steady_response_figure(steady, window, halfcar.TABLE1, show_window=True)
    over = _named(fig, name)
    assert len(over) == 4 and all(tr.line.dash == "dash" for tr in over)  # with separation: dashed
    # the roll panel in degrees per metre of road, radians in the hover
    roll = np.degrees(window.separation[:, 1]) / 0.1
    assert np.allclose(np.asarray(over[1].y, dtype=float), roll, rtol=1e-5)
    assert np.allclose(np.asarray(over[1].customdata, dtype=float), window.separation[:, 1] / 0.1, rtol=1e-5)
    assert "°/m" in fig.layout.yaxis2.title.text
    assert json.loads(fig.to_json())["data"]


def test_steady_response_without_the_steady_sweep_is_its_frame_with_the_linear_curve(steady, window):
    lin = halfcar.linear_response(halfcar.TABLE1, steady.omega, 0.1, 0.1)
    pending = ["steady state with lift-off"]
    fig = figures.steady_response_figure(None, None, halfcar.TABLE1, omega_now=20.0, separation=12.5,
                                         linear=lin, pending=pending)
    full = figures.steady_response_figure(steady, window, halfcar.TABLE1, omega_now=20.0)
    _assert_units_on_every_axis(fig)
    assert [tr.name for tr in fig.data] == ["linear (wheels on the road)"] * 4
    for quick, drawn in zip(fig.data, _named(full, "linear (wheels on the road)"), strict=True):
        np.testing.assert_array_equal(quick.y, drawn.y)  # the steady sweep's own linear curve
    assert fig.layout.title.text == full.layout.title.text
    assert "Steady state with lift-off: computing…" in [a.text.replace("<b>", "").replace("</b>", "")
                                                        for a in fig.layout.annotations]
    sub = fig.layout.title.subtitle.text.replace("<br>", " ")
    assert "S (first lift-off from rest) at ω = 12.5 rad/s" in sub and "computing…" in sub
    assert "onset" not in sub
    for i in figures.FREQ_OMEGA_SHAPES:  # the current-omega lines where the full figure has them
        assert fig.layout.shapes[i].x0 == full.layout.shapes[i].x0 == 20.0
    assert sum(1 for s in fig.layout.shapes if s.x0 == 12.5 and s.line.dash == "dot") == 4  # S
    unknown = figures.steady_response_figure(None, None, halfcar.TABLE1, linear=lin, pending=pending,
                                             separation_known=False)
    assert "lift-off from rest" not in unknown.layout.title.subtitle.text  # S not said to be absent
    with pytest.raises(ValueError, match="linear"):
        figures.steady_response_figure(None, None, halfcar.TABLE1)


def test_resonance_speed_figure_labels_every_line_once_with_both_resonance_speeds():
    v = halfcar.TABLE1
    lin = halfcar.linear_response(v, GRID)
    res = halfcar.resonances(v)
    bands = halfcar.speed_bands(GRID, lin.amplitude[:, 0], 1.2)
    lines = halfcar.vehicle_speed(GRID[:, None], res.wavelengths[None, :])
    fig = figures.resonance_speed_figure(lin, res, lines, bands, speed_max=300.0)
    _assert_units_on_every_axis(fig)
    speed_traces = [tr for tr in fig.data if (tr.name or "").startswith("T = ")]
    assert len(speed_traces) == len(halfcar.WAVELENGTHS)
    body = fig.data[0]
    assert all(tr.yaxis != body.yaxis for tr in speed_traces)  # a plot of their own, no twin axes
    assert not any(getattr(fig.layout[k], "overlaying", None) for k in fig.layout if k.startswith("yaxis"))
    # eq. 13 by hand: v = 3.6 T omega / (2 pi); the legend gives each line's speed at both resonances
    for tr, T in zip(speed_traces, halfcar.WAVELENGTHS, strict=True):
        speeds = ", ".join(f"{3.6 * T * w / (2 * math.pi):.0f} km/h at ω0{k + 1}"
                           for k, w in enumerate(res.body_peaks))
        assert tr.name == f"T = {T:g} m: {speeds}"
    assert "speed lines" in fig.layout.legend.title.text
    assert "v = 3.6·T·ω/2π" in fig.layout.title.subtitle.text  # eq. 13 written out
    # each line is labelled once with its wavelength, where it leaves the plot
    ends = [a.text for a in fig.layout.annotations if a.text.endswith(" m") and not a.showarrow]
    assert sorted(ends) == sorted(f"{T:g} m" for T in halfcar.WAVELENGTHS)
    # a marker per resonance speed on the axis; the ones above it are named on the figure
    expected = [3.6 * T * w / (2 * math.pi) for w in res.body_peaks for T in halfcar.WAVELENGTHS]
    markers = [tr for tr in fig.data if (tr.name or "").startswith("resonance")]
    assert sum(len(tr.y) for tr in markers) == sum(1 for e in expected if e <= 300.0)
    above = [e for e in expected if e > 300.0]
    assert above and "speed axis ends at 300 km/h" in fig.layout.title.subtitle.text
    assert all(f"{e:.0f}" in fig.layout.title.subtitle.text for e in above)
    assert sum(1 for s in fig.layout.shapes if s.type == "rect") == 2 * len(bands.omega)  # both plots


def test_liftoff_map_marks_the_current_point_and_shows_both_boundaries():
    on = halfcar.liftoff_onset(halfcar.TABLE1, GRID)
    rest = halfcar.rest_onset(halfcar.TABLE1, GRID)
    speeds = halfcar.vehicle_speed(GRID, 8.0)
    speed_now = float(halfcar.vehicle_speed(20.0, 8.0))
    fig = figures.liftoff_map_figure(on, rest, 0.05, 20.0, speeds, speed_now, 8.0)
    _assert_units_on_every_axis(fig)
    now = [tr for tr in fig.data if tr.name == "current (ω, y0)"]
    assert [float(tr.x[0]) for tr in now] == pytest.approx([20.0, 3.6 * 8 * 20 / (2 * math.pi)])
    assert [float(tr.y[0]) for tr in now] == pytest.approx([0.05, 0.05])
    assert [fig.data[i].name for i in figures.LIFTOFF_MARKER_TRACES] == ["current (ω, y0)"] * 2
    assert fig.layout.yaxis.type == "log"
    # both boundaries, named, in both plots: the steady onset per wheel and the first lift-off from rest
    steady = [tr for tr in fig.data if (tr.name or "").startswith("y0* steady onset")]
    from_rest = [tr for tr in fig.data if (tr.name or "").startswith("y0_rest")]
    assert len(steady) == 4 and len(from_rest) == 2
    assert np.allclose(from_rest[0].y, np.minimum(rest.y0_rest, 1.0), rtol=1e-6)
    assert from_rest[0].line.dash == "dot"
    # shaded: the steady region above y0*, and the band between y0_rest and y0* (the transient from rest)
    fills = [tr for tr in fig.data if tr.fill == "tonexty"]
    names = {"lifts a wheel in the steady state", "lifts a wheel from rest only (the transient)"}
    assert {tr.name for tr in fills} == names
    band = next(tr for tr in fills if "from rest" in tr.name)
    below = fig.data[list(fig.data).index(band) - 1]  # the band fills down to the trace before it
    assert np.all(np.asarray(below.y) <= np.asarray(band.y) * (1 + 1e-6))
    assert "y0_rest" in fig.layout.title.subtitle.text and "y0*" in fig.layout.title.subtitle.text
    # log ticks labelled in full (no bare "2" and "5" between the decades)
    assert list(fig.layout.yaxis.ticktext[:4]) == ["0.001", "0.002", "0.005", "0.01"]


def test_message_figure_is_never_blank():
    fig = figures.message_figure("`m` must be > 0 [kg], got -1.0", "Time response")
    assert "must be > 0" in fig.layout.annotations[0].text
    assert fig.layout.title.text == "Time response"


def test_presentation_theme_enlarges_text_and_lines(lifting):
    small = figures.time_response_figure(lifting, figures.NORMAL)
    big = figures.time_response_figure(lifting, figures.PRESENTATION)
    assert big.layout.font.size > small.layout.font.size
    assert big.data[1].line.width > small.data[1].line.width
    assert big.layout.height > small.layout.height


def test_figures_serialise_to_json(lifting):
    for fig in (figures.time_response_figure(lifting), figures.phase_portrait_figure(lifting, "body")):
        assert json.loads(fig.to_json())["data"]


def test_a_grazing_markers_hover_names_the_wheel():
    from halfcar.analysis.continuation import Bifurcation
    from halfcar.figures.steady import _bifurcation_text

    left = _bifurcation_text(Bifurcation("grazing", 17.6005, 1, complex(np.nan, np.nan), wheel=1))
    right = _bifurcation_text(Bifurcation("grazing", 16.63, 1, complex(np.nan, np.nan), gain=True, wheel=2))
    assert "starts to lift the left wheel" in left and "stops lifting the right wheel" in right


def test_an_undamped_cars_resonances_are_labelled_unbounded_on_a_finite_axis():
    v = halfcar.VehicleParams(c=0.0)
    res = halfcar.resonances(v)
    grid = np.sort(np.concatenate([GRID, res.body_peaks]))  # the curve passes through the poles
    lin = halfcar.linear_response(v, grid)
    assert np.isinf(lin.amplitude[:, 0]).sum() == len(res.body_peaks)
    bands = halfcar.speed_bands(grid, lin.amplitude[:, 0], 1.2)
    for w in res.body_peaks:  # every pole lies in a band, whose edges err wide (at the grid's neighbours)
        assert any(lo < w < hi for lo, hi in bands.omega)
    lines = halfcar.vehicle_speed(grid[:, None], res.wavelengths[None, :])
    fig = figures.resonance_speed_figure(lin, res, lines, bands, speed_max=300.0)
    labels = [a.text for a in fig.layout.annotations if a.text.startswith("ω0")]
    assert len(labels) == len(res.body_peaks) and all("x/y0 = ∞ (no damping)" in t for t in labels)
    # two pairs of close resonances (6.52, 6.75 and 62.95, 62.96 rad/s): each pair's labels stacked
    rows = {a.text[:4]: a.yshift for a in fig.layout.annotations if a.text.startswith("ω0")}
    assert rows["ω01 "] != rows["ω02 "] and rows["ω03 "] != rows["ω04 "]
    body_axis = fig.layout[f"yaxis{fig.data[0].yaxis[1:]}"]
    finite = lin.amplitude[np.isfinite(lin.amplitude[:, 0]), 0]
    assert body_axis.range[1] == pytest.approx(1.12 * finite.max())


@pytest.mark.parametrize("theme", [COMPACT, PRESENTATION, PRESENTATION_COMPACT])
def test_stacked_axis_titles_stay_legible_on_phones_and_projectors(lifting, theme):
    """The stacked planes' titles are smaller than the text, but never under 10 px (8 px was
    unreadable on a phone), and on a projector no more than two sizes below the tick labels."""
    fig = figures.time_response_figure(lifting, theme).to_plotly_json()
    sizes = [axis["title"]["font"]["size"] for key, axis in fig["layout"].items()
             if key.startswith("yaxis") and "title" in axis and "font" in axis["title"]]
    assert sizes and min(sizes) >= 10 and min(sizes) >= theme.font - 2
