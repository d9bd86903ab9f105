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
        "wheel x1 [m]",
        "road xr1 [m]",
        "indicator I1 [-]",
        "wheel x2 [m]",
        "road xr2 [m]",
        "indicator I2 [-]",
        "left wheel airborne",
        "right wheel airborne",
    ):
        assert wanted in names
    assert any(n.startswith("body x") for n in names) and any(n.startswith("roll") for n in names)
    roll = next(tr for tr in fig.data if tr.name.startswith("roll"))
    assert roll.yaxis != next(tr for tr in fig.data if tr.name.startswith("body")).yaxis  # own axis
    # one shaded rectangle per airborne interval of the left wheel
    shade = next(tr for tr in fig.data if tr.name == "left wheel airborne")
    assert sum(x is None for x in shade.x) == lifting.lift_offs(1)
    assert max(_points(fig)) <= figures.MAX_POINTS + 2


def test_time_response_without_lift_off_has_no_shading(resting):
    fig = figures.time_response_figure(resting)
    assert resting.n_events == 0
    assert not any("airborne" in (tr.name or "") for tr in fig.data)
    indicator = next(tr for tr in fig.data if tr.name == "indicator I1 [-]")
    assert set(np.asarray(indicator.y).tolist()) == {0.0}


def test_time_response_payload_stays_small_for_a_long_run():
    resp = halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 30.0), t_end=20.0, samples=8001)
    fig = figures.time_response_figure(resp)
    assert len(fig.to_json()) < 250_000
    x1 = next(tr for tr in fig.data if tr.name == "wheel x1 [m]")
    assert float(np.max(x1.y)) == pytest.approx(resp.q[:, 2].max(), rel=1e-6)  # the peak survives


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
    assert all(tr.yaxis != "y" for tr in speed_traces)  # twin axis
    # eq. 13 by hand: v = 3.6 T omega / (2 pi); the legend gives each line's speed at both resonances
    for tr, T in zip(speed_traces, halfcar.WAVELENGTHS, strict=True):
        speeds = " | ".join(f"{3.6 * T * w / (2 * math.pi):.0f}" for w in res.body_peaks)
        assert tr.name == f"T = {T:g} m: {speeds}"
    assert "km/h" in fig.layout.legend.title.text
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
    assert sum(1 for s in fig.layout.shapes if s.type == "rect") == len(bands.omega)


def test_liftoff_map_marks_the_current_point_and_shades_the_region():
    on = halfcar.liftoff_onset(halfcar.TABLE1, GRID)
    speeds = halfcar.vehicle_speed(GRID, 8.0)
    fig = figures.liftoff_map_figure(on, 0.05, 20.0, speeds, float(halfcar.vehicle_speed(20.0, 8.0)), 8.0)
    _assert_units_on_every_axis(fig)
    now = [tr for tr in fig.data if tr.name == "current (ω, y0)"]
    assert [float(tr.x[0]) for tr in now] == pytest.approx([20.0, 3.6 * 8 * 20 / (2 * math.pi)])
    assert [float(tr.y[0]) for tr in now] == pytest.approx([0.05, 0.05])
    assert any(tr.fill == "tonexty" for tr in fig.data)
    assert fig.layout.yaxis.type == "log"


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
