"""A/B comparison: the baseline's URL round trip and validation, the ghosts, the metrics table.

The oracles are the baseline's own results computed here directly from its
parameters (``halfcar.simulate``, ``halfcar.sweep``, ``halfcar.linear_response``,
``halfcar.liftoff_onset``, ``ride_metrics``), not through the dashboard's
compute layer or its cache.
"""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from dash import no_update

import halfcar
from halfcar.analysis.compare import METRIC_ROWS, compare, design_metrics
from halfcar.analysis.ride import ride_metrics
from halfcar.cache import ResultCache
from halfcar.figures.theme import GHOST, GHOST_NAME
from halfcar.figures.time import time_response_figure
from halfcar.ui import baseline, callbacks, compute, ids, state, views
from halfcar.ui.views.compare import compare_csv, compare_rows, compare_view, pin_note
from halfcar.ui.views.freq import freq_view
from halfcar.ui.views.liftoff import liftoff_view
from halfcar.ui.views.phase import phase_view
from halfcar.ui.views.speed import speed_view
from halfcar.ui.views.time import time_view

#: The pinned design and the design changed to (Fig. 4's road, a stiffer, off-centre car).
BASE_QUERY = "?y0=0.1&omega=20"
CURRENT_K, CURRENT_P = 20000.0, 0.45


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("cache")))
    yield
    compute.set_cache(None)


def _pinned() -> dict:
    """The state answers of: open BASE_QUERY, pin it, move k and p."""
    first = callbacks.sync_state(None, BASE_QUERY, {}, None)
    widgets = dict(first["controls"])
    pinned = callbacks.sync_state(ids.PIN, BASE_QUERY, widgets, first["store"], base=None)
    widgets[ids.K], widgets[ids.P] = CURRENT_K, CURRENT_P
    moved = callbacks.sync_state(ids.K, pinned["search"], widgets, pinned["store"], base=pinned["baseline"])
    return {"pinned": pinned, "moved": moved, "base": pinned["baseline"], "widgets": widgets}


# --- the baseline's text, its URL, its validation ------------------------------------------------------


def test_a_pinned_design_travels_in_the_url_and_comes_back_the_same_car():
    query = "?k=15000&p=0.4&c=800&y0=0.1&omega=20&unequal=1&y02=0.05&Ix=900"
    values, warnings = state.parse_query(query)
    assert warnings == []
    text = baseline.pin(values)
    assert text == "p:0.4,k:15000,c:800,Ix:900,y0:0.1,omega:20,y02:0.05"
    got = baseline.decode(text)
    car = halfcar.VehicleParams.from_ratio(0.4, 1.45, k=15000.0, c=800.0, Ix=900.0)  # built here
    assert got.vehicle == car and got.road == halfcar.Road(0.1, 0.05, 20.0)
    assert baseline.decode(got.text) == got  # canonical
    search = baseline.with_query("?k=20000", text)
    assert search == f"?k=20000&base={text}"  # readable: ':' and ',' as they are
    assert baseline.from_query(search) == (text, [])


def test_a_pinned_phase_lag_is_part_of_the_baseline():
    """The sine road's left-right lag is part of a design's road: pinned, in the URL, and in its run."""
    values, warnings = state.parse_query("?y0=0.05&omega=20&lag=1.5707963267948966")
    assert warnings == []
    text = baseline.pin(values)
    got = baseline.decode(text)
    assert got.road.phase == pytest.approx(math.pi / 2, abs=1e-12)
    assert "lag" in baseline.summary(got)
    lagged = halfcar.simulate(got.vehicle, got.road, t_end=1.0, samples=101)
    reference = halfcar.simulate(halfcar.TABLE1, halfcar.Road(0.05, 0.05, 20.0, phase=math.pi / 2),
                                 t_end=1.0, samples=101)
    in_phase = halfcar.simulate(halfcar.TABLE1, halfcar.Road(0.05, 0.05, 20.0), t_end=1.0, samples=101)
    np.testing.assert_array_equal(lagged.q, reference.q)
    assert np.max(np.abs(lagged.q[:, 1] - in_phase.q[:, 1])) > 1e-3  # the lag rolls the body
    assert baseline.decode("y0:0.1,omega:20,lag:-3.141592653589793").road.phase == pytest.approx(-math.pi)
    with pytest.raises(ValueError, match="outside"):
        baseline.decode("y0:0.1,omega:20,lag:4")


def test_exact_values_round_trip_bit_for_bit():
    values = dict(state.DEFAULTS)
    values[ids.P] = 0.1 + 0.2 + 0.1  # not a short decimal: repr keeps every bit
    values[ids.OMEGA] = 20.0 / 3.0
    got = baseline.decode(baseline.pin(values))
    assert got.values[ids.P] == values[ids.P] and got.road.omega == values[ids.OMEGA]
    assert got.vehicle == halfcar.VehicleParams.from_ratio(values[ids.P], state.DEFAULTS[ids.B])


def test_pin_unpin_presets_and_reload_through_the_state_callback():
    run = _pinned()
    pinned, moved, base = run["pinned"], run["moved"], run["base"]
    assert base == "y0:0.1,omega:20"
    assert pinned["search"] == "?y0=0.1&omega=20&base=y0:0.1,omega:20"
    assert moved["baseline"] is no_update  # a slider keeps the baseline
    assert moved["search"].endswith("&base=y0:0.1,omega:20") and "k=20000" in moved["search"]
    reloaded = callbacks.sync_state(None, moved["search"], {}, None)  # the link opened elsewhere
    assert reloaded["baseline"] == base and reloaded["message"] == []
    assert reloaded["controls"][ids.K] == CURRENT_K
    preset = callbacks.sync_state({"type": ids.PRESET, "index": "fig13"}, moved["search"],
                                  dict(run["widgets"]), moved["store"], base=base)
    assert preset["baseline"] is no_update and preset["search"].endswith("&base=y0:0.1,omega:20")
    gone = callbacks.sync_state(ids.UNPIN, moved["search"], dict(run["widgets"]), moved["store"],
                                base=base)
    assert gone["baseline"] is None and "base=" not in gone["search"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("k:abc", r"`k:abc` is not a number"),
        ("k:1e9", r"`k:1e9` is outside \[5000, 40000\] \[N/m\]"),
        ("y0:nan,omega:20", r"`y0:nan` is outside"),
        ("zz:1", r"unknown key `zz`"),
        ("k:15000,k:16000", r"`k` is given twice"),
        ("k15000", r"`k15000` is not a key:value item"),
        ("", r"the baseline is empty"),
        ("y0:0,omega:20", r"`y0:0` is outside \[0.001, 0.15\] \[m\]"),
        ("x" * 700, r"over 600 characters"),
    ],
)
def test_a_bad_baseline_is_reported_and_dropped(text, message):
    with pytest.raises(ValueError, match=message):
        baseline.decode(text)
    out = callbacks.sync_state(None, f"?k=12000&base={text}", {}, None)
    assert out["_base"] is None and out["baseline"] is no_update  # none pinned, none before
    words = json.dumps(out["message"], default=lambda c: c.to_plotly_json())
    assert "dropped" in words and "base=" not in (out["search"] or "")
    assert out["controls"][ids.K] == 12000.0  # the rest of the link still holds


@pytest.mark.parametrize("forged", [{"k": 1}, ["y0:0.1"], "k:-5", 42])
@pytest.mark.parametrize("trigger", [ids.K, ids.RESET, {"type": ids.PRESET, "index": "fig4"}])
def test_a_forged_baseline_store_is_dropped_not_crashed(forged, trigger):
    first = callbacks.sync_state(None, "", {}, None)
    out = callbacks.sync_state(trigger, "", dict(first["controls"]), first["store"], base=forged)
    assert out["baseline"] is None and (out["search"] is no_update or "base=" not in out["search"])
    assert baseline.baseline_of(forged) is None
    fig, _ = time_view(first["_subs"]["time"], base=forged)  # a view ignores it
    assert not [t for t in fig.data if t.legendgroup == "baseline"]


def test_pinning_an_invalid_design_is_refused_with_a_message():
    first = callbacks.sync_state(None, "", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.IX] = -5.0
    out = callbacks.sync_state(ids.PIN, "", widgets, first["store"], base=None)
    assert out["baseline"] is no_update  # nothing was pinned before, nothing is now
    assert "cannot pin an invalid design" in json.dumps(out["message"], default=lambda c: c.to_plotly_json())


def test_the_tokens_of_the_views_that_show_the_baseline_name_it():
    run = _pinned()
    subs = run["moved"]["_subs"]
    with_base = json.loads(run["moved"]["tokens"])
    without = views.view_tokens(subs)
    assert with_base["car"] == without["car"]  # the moving car draws no ghost
    for key in ("time", "phase", "freq", "bifurcation", "speed", "liftoff", "compare"):
        assert with_base[key] != without[key] and with_base[key].startswith(without[key]), key


def test_a_new_baseline_redraws_the_views_on_screen_that_show_it():
    run = _pinned()
    out = run["pinned"]
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_subs"], None, base=run["base"],
                                  base_changed=True)  # the parameters did not change, the baseline did
    for name in ("time", "phase", "freq", "speed", "liftoff", "compare"):
        assert drawn[name] is not no_update, name
    assert drawn["car"] is no_update and drawn["status_time"] is no_update


# --- the ghosts: the baseline's own results, computed here ----------------------------------------------


def _ghosts(fig) -> list:
    return [t for t in fig.data if t.legendgroup == "baseline"]


def _xy(trace) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(trace.y, dtype=float)
    if trace.x is None:  # a uniform time axis
        return trace.x0 + trace.dx * np.arange(y.size), y
    return np.asarray(trace.x, dtype=float), y


def _on(t: np.ndarray, values: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    """Every ghost point (x, y) is a sample of ``values`` at time / frequency ``x`` (float32 display)."""
    k = np.searchsorted(t, x - 1e-6)
    assert np.allclose(t[k], x, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(y, values[k].astype(np.float32), rtol=1e-6, atol=1e-9)


BASE_CAR = halfcar.TABLE1
BASE_ROAD = halfcar.Road.equal(0.1, 20.0)


def test_time_view_draws_the_baselines_own_run_as_a_ghost():
    run = _pinned()
    fig, _ = time_view(run["moved"]["_subs"]["time"], base=run["base"])
    oracle = halfcar.simulate(BASE_CAR, BASE_ROAD, t_end=5.0, samples=2001)
    current = halfcar.simulate(halfcar.VehicleParams.from_ratio(CURRENT_P, 1.45, k=CURRENT_K), BASE_ROAD,
                               t_end=5.0, samples=2001)
    ghosts = _ghosts(fig)
    assert sum(bool(t.showlegend) for t in ghosts) == 1 and ghosts[0].name == GHOST_NAME
    assert all(t.line.color == GHOST for t in ghosts)
    by_axis = {(t.xaxis, t.yaxis): t for t in ghosts if t.line.shape != "hv"}
    body = next(t for t in fig.data if t.name == "body x")
    _on(oracle.t, oracle.q[:, 0], *_xy(by_axis[(body.xaxis, body.yaxis)]))
    roll = next(t for t in fig.data if t.name == "roll φ")
    _on(oracle.t, np.degrees(oracle.q[:, 1]), *_xy(by_axis[(roll.xaxis, roll.yaxis)]))
    for col, name in ((2, "wheel x1"), (3, "wheel x2")):
        trace = next(t for t in fig.data if t.name == name)
        _on(oracle.t, oracle.q[:, col], *_xy(by_axis[(trace.xaxis, trace.yaxis)]))
        _on(current.t, current.q[:, col], *_xy(trace))  # and the current design its own
    indicators = [t for t in ghosts if t.line.shape == "hv"]
    assert len(indicators) == 2
    _on(oracle.t, oracle.indicators[:, 0], *_xy(indicators[0]))
    plain, _ = time_view(run["moved"]["_subs"]["time"])
    assert not _ghosts(plain)


def test_the_baselines_road_is_drawn_only_where_it_differs():
    resp = halfcar.simulate(BASE_CAR, BASE_ROAD, t_end=1.0, samples=401)
    other = halfcar.simulate(BASE_CAR, halfcar.Road.equal(0.05, 12.0), t_end=1.0, samples=401)
    same = _ghosts(time_response_figure(resp, baseline=resp))
    assert not [t for t in same if t.line.dash == "dot"]
    dotted = [t for t in _ghosts(time_response_figure(resp, baseline=other)) if t.line.dash == "dot"]
    assert len(dotted) == 2
    _on(other.t, other.xr[:, 0], *_xy(dotted[0]))


def test_phase_view_draws_the_baselines_portrait_and_helix():
    run = _pinned()
    fig = phase_view(run["moved"]["_subs"]["time"], "wheels", base=run["base"])
    oracle = halfcar.simulate(BASE_CAR, BASE_ROAD, t_end=5.0, samples=2001)
    flat = [t for t in _ghosts(fig) if t.type == "scatter"]
    helices = [t for t in _ghosts(fig) if t.type == "scatter3d"]
    assert len(flat) == 2 and len(helices) == 2
    steady = oracle.t >= 2.5
    np.testing.assert_allclose(flat[0].x, oracle.q[steady, 2].astype(np.float32))
    np.testing.assert_allclose(flat[0].y, oracle.q_dot[steady, 2].astype(np.float32))


def test_freq_view_draws_the_baselines_linear_and_steady_response():
    run = _pinned()
    subs = run["moved"]["_subs"]
    fig, _ = freq_view(subs["sweep"], subs["point"], base=run["base"])
    grid = compute.omega_grid()
    lin = halfcar.linear_response(BASE_CAR, grid, 0.1, 0.1)  # the closed-form steady state
    ghosts = _ghosts(fig)
    solid = [t for t in ghosts if t.line.dash == "solid"]
    dashed = [t for t in ghosts if t.line.dash == "dash"]
    assert len(solid) == 4 and len(dashed) == 4  # one of each per panel
    np.testing.assert_allclose(np.asarray(solid[0].y, float), lin.amplitude[:, 0] / 0.1, rtol=1e-5)
    np.testing.assert_allclose(np.asarray(solid[2].y, float), lin.amplitude[:, 2] / 0.1, rtol=1e-5)
    np.testing.assert_allclose(np.asarray(solid[1].y, float), np.degrees(lin.amplitude[:, 1]) / 0.1,
                               rtol=1e-5)
    window = halfcar.sweep(BASE_CAR, 0.1, omega=grid)
    S = window.separation_omega
    grey = [s for s in fig.layout.shapes if s.line.color == GHOST]
    assert any(s.x0 == pytest.approx(S) and s.line.dash == "dot" for s in grey)
    # below the first lift-off from rest the steady peak is the linear one
    xs, ys = np.asarray(dashed[0].x, float), np.asarray(dashed[0].y, float)
    below = (xs < S - 1.0) & np.isfinite(ys)
    assert below.any()
    np.testing.assert_allclose(ys[below], np.interp(xs[below], grid, lin.amplitude[:, 0]) / 0.1, rtol=1e-3)


def test_speed_and_liftoff_views_draw_the_baselines_curves():
    run = _pinned()
    subs = run["moved"]["_subs"]
    grid = compute.omega_grid()
    fig, _ = speed_view(subs["vehicle"], 1.2, base=run["base"])
    lin = halfcar.linear_response(BASE_CAR, grid, 1.0, 1.0)
    (body,) = [t for t in _ghosts(fig) if t.type == "scatter"]
    np.testing.assert_allclose(np.asarray(body.y, float), lin.amplitude[:, 0], rtol=1e-5)
    peaks = halfcar.resonances(BASE_CAR).body_peaks
    grey = [s.x0 for s in fig.layout.shapes if s.line.color == GHOST]
    assert all(any(abs(x - w) < 1e-9 for x in grey) for w in peaks)
    fig = liftoff_view(subs["vehicle"], subs["point"], 8.0, base=run["base"])
    onset = halfcar.liftoff_onset(BASE_CAR, grid)
    ghosts = _ghosts(fig)
    np.testing.assert_allclose(np.asarray(ghosts[0].y, float), np.minimum(onset.boundary(1), 1.0),
                               rtol=1e-5)  # the left part of the boundary (NaN where the right lifts first)
    cross = [t for t in ghosts if t.mode == "markers"]
    assert cross[0].x == (20.0,) and cross[0].y == (0.1,)
    # the current-point markers keep their indices (the patch moves them)
    from halfcar.figures.liftoff import LIFTOFF_MARKER_TRACES
    assert all(fig.data[i].name == "current (ω, y0)" for i in LIFTOFF_MARKER_TRACES)


# --- the table: current - baseline of results computed here --------------------------------------------


def test_the_table_gives_current_minus_baseline_of_independently_computed_results():
    run = _pinned()
    subs = run["moved"]["_subs"]
    rows, _, _ = compare_rows(subs["time"], subs["sweep"], run["base"])
    grid = compute.omega_grid()
    current_car = halfcar.VehicleParams.from_ratio(CURRENT_P, 1.45, k=CURRENT_K)
    expected = {}
    for which, car in (("base", BASE_CAR), ("current", current_car)):
        resp = halfcar.simulate(car, BASE_ROAD, t_end=5.0, samples=2001)
        ride = ride_metrics(resp)
        expected[which] = {
            "peak_x": np.abs(resp.q[:, 0]).max(), "peak_phi": np.abs(resp.q[:, 1]).max(),
            "peak_x1": np.abs(resp.q[:, 2]).max(), "peak_x2": np.abs(resp.q[:, 3]).max(),
            "separation_omega": halfcar.sweep(car, 0.1, omega=grid).separation_omega,
            "airborne_left": resp.airborne_fraction(1), "airborne_right": resp.airborne_fraction(2),
            "dlc_left": ride.dlc[0], "min_tyre_force_right": ride.min_tyre_force[1],
            "weighted_rms_body_acc": ride.weighted_rms_body_acc, "rms_travel_left": ride.rms_travel[0],
        }
    by_key = {r.key: r for r in rows}
    assert [r.key for r in rows] == [key for key, *_ in METRIC_ROWS]
    for key in expected["base"]:
        b, c = expected["base"][key], expected["current"][key]
        row = by_key[key]
        assert row.base == pytest.approx(b, rel=1e-9) and row.current == pytest.approx(c, rel=1e-9), key
        assert row.delta == pytest.approx(c - b, rel=1e-9, abs=1e-15), key
        if b:
            assert row.percent == pytest.approx(100 * (c - b) / abs(b), rel=1e-9), key
    assert all(r.unit and r.definition for r in rows)  # every row says what it is
    assert by_key["peak_x"].delta != 0  # the designs differ


def test_the_rendered_table_shows_the_changes_and_the_csv_holds_them():
    run = _pinned()
    subs = run["moved"]["_subs"]
    rows, _, _ = compare_rows(subs["time"], subs["sweep"], run["base"])
    children, tok = compare_view(subs["time"], subs["sweep"], run["base"])
    assert tok == json.loads(run["moved"]["tokens"])["compare"]
    text = json.dumps([c.to_plotly_json() for c in children], default=lambda c: c.to_plotly_json(),
                      ensure_ascii=False)
    assert "k: 10000 → 20000 N/m" in text  # what changed since the pin
    peak = next(r for r in rows if r.key == "peak_x")
    assert f"{peak.delta:+.4g}".replace("-", "−") in text
    download = compare_csv(run["moved"]["store"], run["base"])
    lines = download["content"].splitlines()
    assert lines[0] == f"# halfcar {halfcar.__version__}" and "# baseline: base=y0:0.1,omega:20" in lines
    n_head = sum(line.startswith("#") for line in lines)
    table = np.genfromtxt(io.StringIO(download["content"]), delimiter=",", names=True, dtype=None,
                          encoding="utf-8", skip_header=n_head)
    assert list(table.dtype.names) == ["metric", "unit", "baseline", "current", "change", "change_percent"]
    got = table[table["metric"] == "peak_x"][0]
    assert got["change"] == peak.delta and got["baseline"] == peak.base


def test_no_baseline_no_table_but_a_message():
    first = callbacks.sync_state(None, BASE_QUERY, {}, None)
    children, tok = compare_view(first["_subs"]["time"], first["_subs"]["sweep"], None)
    assert "No baseline pinned" in children[0].children
    assert tok == views.view_tokens(first["_subs"])["compare"]
    note, disabled = pin_note(None)
    assert disabled and "Nothing pinned" in note
    note, disabled = pin_note("k:15000,y0:0.1,omega:20")
    assert not disabled and "k = 15000 N/m" in json.dumps(note, default=lambda c: c.to_plotly_json(),
                                                            ensure_ascii=False)


def test_compare_refuses_metrics_that_do_not_match():
    resp = halfcar.simulate(BASE_CAR, BASE_ROAD, t_end=1.0, samples=401)
    one = design_metrics(resp)
    assert one[4].key == "separation_omega" and one[4].value is None  # no sweep given: not known
    rows = compare(one, one)
    assert all(r.delta in (0.0, None) for r in rows)
    with pytest.raises(ValueError, match="same metrics"):
        compare(one[:3], one)


def test_bifurcation_figure_draws_the_baselines_points_under_the_current_ones():
    from halfcar.figures.bifurcation import bifurcation_figure

    grid = halfcar.frequency_grid(20.0, 45.0, 6)
    current = halfcar.bifurcation_diagram(halfcar.TABLE1, 0.1, 0.1, grid, settle=40, samples=8)
    other = halfcar.bifurcation_diagram(halfcar.TABLE1.with_ratio(0.45), 0.1, 0.1, grid, settle=40, samples=8)
    fig = bifurcation_figure(current, 2, 30.0, baseline=other)
    (g,) = _ghosts(fig)
    assert g is fig.data[0] and g.marker.color == GHOST  # drawn first: under the current points
    expected_x, expected_y = [], []
    for d in range(len(other.directions)):
        for k, w in enumerate(other.omega):
            n = int(other.period[d, k])
            ys = other.samples[d, k, : n if n > 0 else None, 2]
            expected_x += [w] * ys.size
            expected_y += list(ys)
    np.testing.assert_allclose(np.asarray(g.x, float), np.float32(expected_x), rtol=1e-6)
    np.testing.assert_allclose(np.asarray(g.y, float), np.float32(expected_y), rtol=1e-6)
    assert not _ghosts(bifurcation_figure(current, 2, 30.0))


def test_an_invalid_current_design_shows_its_message_with_the_token_the_page_expects():
    run = _pinned()
    widgets = dict(run["widgets"])
    widgets[ids.IX] = -5.0
    out = callbacks.sync_state(ids.IX, run["moved"]["search"], widgets, run["moved"]["store"],
                               base=run["base"])
    expected = json.loads(out["tokens"])
    subs = out["_subs"]
    fig, _ = time_view(subs["time"], base=run["base"])
    assert "Invalid input" in fig.layout.annotations[0].text and fig.layout.meta["token"] == expected["time"]
    children, tok = compare_view(subs["time"], subs["sweep"], run["base"])
    assert "Invalid input" in children[0].children and tok == expected["compare"]
    assert out["_base"] == run["base"]  # the baseline stays pinned meanwhile


def test_ride_view_draws_the_baselines_drive_over_the_same_road():
    """Pinned Table 1, current k = 20 kN/m, a bump: the ghosts are Table 1's own drive over that bump."""
    from halfcar.analysis.ride import suspension_travel, tyre_forces
    from halfcar.ui.views.ride import ride_view

    road = "&road=bump&bump_h=0.1&speed=60"
    values, warnings = state.parse_query("?y0=0.1&omega=20" + road)
    assert warnings == []
    base = baseline.pin(values)
    values[ids.K] = CURRENT_K
    subs = state.split(state.assemble(values))
    r = state.restore(subs["ride"], "ride")
    fig, _ = ride_view(subs["ride"], None, False, base)
    oracle = halfcar.drive(BASE_CAR, r.ride.profile(BASE_CAR.b), r.ride.speed)  # the baseline drive itself
    assert oracle.n_events >= 2  # the bump throws Table 1's wheels too
    ghosts = _ghosts(fig)
    assert sum(bool(t.showlegend) for t in ghosts) == 1 and all(t.line.color == GHOST for t in ghosts)
    force, travel = tyre_forces(oracle), suspension_travel(oracle)
    for name, sym, values_, col in (("tyre force F1", "F1", force, 0), ("tyre force F2", "F2", force, 1),
                                    ("d1 (left)", "d1", travel, 0), ("d2 (right)", "d2", travel, 1)):
        current = next(t for t in fig.data if t.name == name)
        ghost_ = next(t for t in ghosts if (t.xaxis, t.yaxis) == (current.xaxis, current.yaxis)
                      and t.hovertemplate.startswith(f"baseline · {sym} ="))
        _on(oracle.t, values_[:, col], *_xy(ghost_))
    plain, _ = ride_view(subs["ride"])
    assert not _ghosts(plain)
    assert plain.layout.meta["token"] != fig.layout.meta["token"]  # the baseline is part of the token


def test_the_table_and_its_baseline_measure_s_and_the_onset_on_the_lagged_road():
    """With a lag between the tracks, S and the steady onset in the table are the lagged road's --
    what halfcar.sweep says for it, not the in-phase road's (the time rows were already lagged)."""
    values = {**state.DEFAULTS, ids.LAG: math.pi / 2, ids.Y0: 0.05}
    store = state.assemble(values)
    subs = state.split(store)
    rows, r, _ = compare_rows(subs["time"], subs["sweep"], baseline.pin(values))
    row = {x.key: x for x in rows}
    road = r.road
    lagged = halfcar.sweep(r.vehicle, road.y01, road.y02, phase=road.phase).separation_omega
    in_phase = halfcar.sweep(r.vehicle, road.y01, road.y02).separation_omega
    onset = halfcar.steady_sweep(r.vehicle, road.y01, road.y02, phase=road.phase).steady_onset
    assert abs(lagged - in_phase) > 0.5  # the lag matters here
    assert row["separation_omega"].current == lagged and row["separation_omega"].base == lagged
    assert row["steady_onset"].current == pytest.approx(onset, abs=1e-12)
    assert row["steady_onset"].base == pytest.approx(onset, abs=1e-12)
