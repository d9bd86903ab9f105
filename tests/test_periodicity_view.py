"""The periodicity-map view: its figure against the classification and brute force, its job, in Chromium.

The grid is a module setting of :mod:`halfcar.ui.compute` (``PMAP_SIZES``,
``PMAP_OMEGA_MIN/MAX``, ``PMAP_Y0_MAX``): the tests use a small one through
the bands of Table 1 at y0 = 0.1 m (period 1 lifting a wheel at 20 rad/s,
period 2 at 45, chaos at 70, period 4 at 82.5); the cancel test a long one.
"""

from __future__ import annotations

import io
import itertools
import time

import numpy as np
import pytest
from dash import no_update

import halfcar
from halfcar import TABLE1, Road, simulate
from halfcar.cache import ResultCache
from halfcar.figures import PRESENTATION
from halfcar.figures.periodicity import CLASSES, PMAP_MARKER_TRACE, periodicity_figure
from halfcar.ui import callbacks, compute, ids, state, views
from halfcar.ui.views.periodicity import (
    PENDING,
    on_pmap_click,
    pmap_csv,
    pmap_view,
    run_pmap,
    y0_of_click,
)

TIMEOUT = 60
#: omega = 20, 32.5, 45, 57.5, 70, 82.5 rad/s; y0 = 0.05, 0.1 m.
SMALL = {"PMAP_OMEGA_MIN": 20.0, "PMAP_OMEGA_MAX": 82.5, "PMAP_Y0_MAX": 0.1}
SIZES = {"coarse": (3, 4), "medium": (6, 2), "fine": (6, 4)}


@pytest.fixture(scope="module", autouse=True)
def small_grid(tmp_path_factory):
    """A private cache and the small grids for every test here (restored afterwards)."""
    saved = {k: getattr(compute, k) for k in SMALL}
    saved_sizes = dict(compute.PMAP_SIZES)
    for k, v in SMALL.items():
        setattr(compute, k, v)
    compute.PMAP_SIZES.update(SIZES)
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("pmap-cache")))
    yield
    compute.set_cache(None)
    compute.PMAP_SIZES.update(saved_sizes)
    for k, v in saved.items():
        setattr(compute, k, v)


@pytest.fixture(scope="module")
def reference():
    """The map of the medium grid computed by the library function itself, not through the view."""
    omega = np.linspace(20.0, 82.5, 6)
    y0 = np.array([0.05, 0.1])
    return halfcar.periodicity_map(TABLE1, omega, y0, settle=compute.PMAP_SETTLE,
                                   samples=compute.PMAP_SAMPLES)


def _subs(query: str) -> dict:
    values, warnings = state.parse_query(query)
    assert warnings == []
    return state.split(state.assemble(values))


def _label(period: int, chaotic: bool, lifts: bool) -> str:
    """The class of a cell by the map's classification, read independently of the figure module."""
    if period == 0:
        return "no period, chaotic (λ > 0)" if chaotic else "no period, not chaotic"
    if period == 1:
        return "period 1 lifting a wheel" if lifts else "period 1 on the road"
    return f"period {period}"


def _boundaries():
    return compute.onset(TABLE1).result, compute.rest_onset(TABLE1).result


# --- the figure against the classification and against brute force ------------------------------------


def test_grid_is_the_small_one():
    omega, y0 = compute.pmap_grid("medium")
    np.testing.assert_allclose(omega, [20.0, 32.5, 45.0, 57.5, 70.0, 82.5])
    np.testing.assert_allclose(y0, [0.05, 0.1])
    with pytest.raises(ValueError, match="`size`"):
        compute.pmap_grid("huge")


def test_figure_cells_are_the_classification_of_periodicity_map(reference):
    got = compute.periodicity_map(TABLE1, "medium")  # the view's path: row by row through the cache
    onset, rest = _boundaries()
    fig = periodicity_figure(got.result, onset, rest, 45.0, 0.1)
    heat = fig.data[0]
    assert heat.type == "heatmap"
    np.testing.assert_array_equal(np.asarray(heat.x), reference.omega)
    np.testing.assert_array_equal(np.asarray(heat.y), reference.y0)
    expected = [[_label(int(reference.period[i, j]), bool(reference.chaotic[i, j]),
                        bool(reference.lifts_off[i, j])) for j in range(6)] for i in range(2)]
    assert [list(row) for row in heat.text] == expected
    np.testing.assert_array_equal(np.asarray(heat.customdata, float), reference.lyapunov)
    # the bands of Table 1 at y0 = 0.1 m: period 1 lifting a wheel, period 2, chaos, period 4
    assert [expected[1][j] for j in (0, 2, 4, 5)] == [
        "period 1 lifting a wheel", "period 2", "no period, chaotic (λ > 0)", "period 4"]
    # one colour per class, the same in the cells and in the legend
    z = np.asarray(heat.z)
    labels = [label for _key, label, _color in CLASSES]
    legend = {tr.name: tr.marker.color for tr in fig.data
              if tr.type == "scatter" and tr.marker.symbol == "square"}
    shown = set()
    for i, j in itertools.product(range(2), range(6)):
        label = expected[i][j] if expected[i][j] in labels else "another period n"
        cls = labels.index(label)
        assert z[i, j] == cls
        assert legend[label] == heat.colorscale[2 * cls][1] == heat.colorscale[2 * cls + 1][1]
        shown.add(label)
    assert set(legend) == shown  # only the classes on the map
    assert len({c for _s, c in heat.colorscale}) == len(CLASSES)
    for part in ("ω = %{x:.2f} rad/s", "y0 = %{y:.4g} m", "%{text}", "λ = %{customdata:.3f} 1/s"):
        assert part in heat.hovertemplate
    assert fig.layout.xaxis.title.text == "road frequency ω [rad/s]"
    assert "y0 [m]" in fig.layout.yaxis.title.text
    marker = fig.data[PMAP_MARKER_TRACE]
    assert marker.x == (45.0,) and marker.y == (0.1,) and marker.name == "current (ω, y0)"
    lines = {tr.name: tr for tr in fig.data if tr.type == "scatter" and tr.mode == "lines" and tr.name}
    star, from_rest = lines["y0* steady onset"], lines["y0_rest lift-off from rest"]
    assert star.line.dash == "dashdot" and from_rest.line.dash == "dot"
    inside = onset.y0_onset < 0.125  # the top of the plot: the last row, 0.1 m, plus half a row
    np.testing.assert_allclose(np.asarray(star.y)[inside], onset.y0_onset[inside], rtol=1e-6)
    assert np.all(np.asarray(star.y)[~inside] >= 0.125)
    np.testing.assert_array_equal(np.asarray(star.x, float), onset.omega.astype(np.float32))
    inside = rest.y0_rest < 0.125
    np.testing.assert_allclose(np.asarray(from_rest.y)[inside], rest.y0_rest[inside], rtol=1e-6)
    timed = periodicity_figure(got.result, onset, rest, 45.0, 0.1, timing="computed in 1.2 s")
    assert "6 × 2 cells computed in 1.2 s" in timed.layout.title.subtitle.text
    assert "computed" not in periodicity_figure(got.result, onset, rest, 45.0, 0.1, PRESENTATION,
                                                timing="computed in 1.2 s").layout.title.subtitle.text


def _strobe(omega: float, y0: float, periods: int, initial="rest") -> np.ndarray:
    """Stroboscopic samples w(kT), k = 0..periods, of a run (from rest unless ``initial``)."""
    road = Road.equal(y0, omega)
    resp = simulate(TABLE1, road, periods * road.period, periods + 1, initial=initial)
    return np.column_stack([resp.q, resp.q_dot])


def _least_period(strobe: np.ndarray, tol: float = 1e-8) -> int | None:
    """The least n <= 16 with w((k + n)T) = w(kT) over the samples, or None."""
    for n in range(1, 17):
        if np.abs(strobe[n:] - strobe[:-n]).max() < tol:
            return n
    return None


@pytest.mark.parametrize(("j", "i"), [(0, 1), (2, 1), (5, 1), (1, 0)])
def test_periodic_cells_agree_with_brute_force(j, i):
    """A long run from rest, then exact repetition of its stroboscopic samples, gives each cell's period.

    The cells lie in bands with one attractor (the up and down sweeps of the bifurcation diagram
    agree there, tests/test_bifurcation.py), so the run from rest reaches the one the map's
    upward sweep reached; where two attractors coexist (62-67 rad/s) it need not.
    """
    got = compute.periodicity_map(TABLE1, "medium").result
    omega, y0 = float(got.omega[j]), float(got.y0[i])
    settled = _strobe(omega, y0, 1500)[-1]
    strobe = _strobe(omega, y0, 64, initial=settled)
    n = _least_period(strobe)
    assert n is not None and n == got.period[i, j], (omega, y0, n, got.period[i, j])
    road = Road.equal(y0, omega)
    last = simulate(TABLE1, road, n * road.period, 2, initial=settled)
    assert (last.n_events > 0) == bool(got.lifts_off[i, j])


def test_chaotic_cell_agrees_with_brute_force():
    """At 70 rad/s, 0.1 m: no period up to 16 after a long run, and neighbouring runs separate."""
    got = compute.periodicity_map(TABLE1, "medium").result
    assert got.period[1, 4] == 0 and got.chaotic[1, 4] and got.lyapunov[1, 4] > 0
    settled = _strobe(70.0, 0.1, 1500)[-1]
    strobe = _strobe(70.0, 0.1, 200, initial=settled)
    assert _least_period(strobe, 1e-6) is None
    a = _strobe(70.0, 0.1, 240, initial=settled)
    b = _strobe(70.0, 0.1, 240, initial=settled + np.r_[1e-10, np.zeros(7)])
    gap = np.abs(a - b).max(axis=1)
    assert gap[0] < 1e-9 and gap[-20:].max() > 1e-5  # grown by more than 1e5 in 240 road periods


# --- the view function and the job ----------------------------------------------------------------------


def test_view_requests_the_job_when_not_cached_and_draws_the_map_when_it_is():
    subs = _subs("?y0=0.1&omega=45&m=425")
    expected = views.view_tokens(subs)["periodicity"]
    fig, request = pmap_view(subs["vehicle"], subs["point"], "medium")
    assert fig.layout.meta["token"] == expected  # the page counts the view as drawn
    assert request["token"] == subs["vehicle"]["token"] and request["grid"] == "medium"
    assert "Computing" in fig.layout.annotations[0].text
    assert fig.data[0].type == "heatmap" and fig.data[PMAP_MARKER_TRACE].x == (45.0,)
    # a new vehicle: the boundaries are not computed in the state answer (the job draws them)...
    assert not any(tr.name == "y0* steady onset" for tr in fig.data)
    vehicle = halfcar.VehicleParams(**subs["vehicle"]["vehicle"])
    assert compute.cached_boundaries(vehicle) is None
    compute.boundaries(vehicle)  # ...once in the cache (the lift-off map computed them), at once
    fig, request = pmap_view(subs["vehicle"], subs["point"], "medium")
    assert {"y0* steady onset", "y0_rest lift-off from rest"} <= {tr.name for tr in fig.data}
    assert request["grid"] == "medium"
    fig, request = pmap_view(subs["vehicle"], subs["point"], "medium", request=False)
    assert request is no_update and fig.layout.meta["token"] == expected + PENDING
    calls: list = []
    asked = {"token": subs["vehicle"]["token"], "grid": "medium"}
    out = run_pmap(calls.append, ids.PMAP_REQUEST, 0, asked, subs["vehicle"], subs["point"], "medium")
    assert out.layout.meta["token"] == expected and out.data[0].z is not None
    assert "y0* steady onset" in {tr.name for tr in out.data}
    assert calls[0][:2] == (0, 2) and calls[-1][:2] == (2, 2) and "done" in calls[-1][2]
    assert all(a[0] <= b[0] for a, b in itertools.pairwise(calls))
    fig, request = pmap_view(subs["vehicle"], subs["point"], "medium")
    assert request is no_update and np.asarray(fig.data[0].z).shape == (2, 6)
    # another grid is another map: not cached yet
    _, request = pmap_view(subs["vehicle"], subs["point"], "fine")
    assert request["grid"] == "fine"
    # a point move alone: a patch of the marker
    moved = _subs("?y0=0.05&omega=70&m=425")["point"]
    patch, _ = pmap_view(subs["vehicle"], moved, "medium", point_only=True)
    ops = {tuple(op["location"]): op["params"]["value"] for op in patch.to_plotly_json()["operations"]}
    assert ops[("data", PMAP_MARKER_TRACE, "x")] == [70.0] and ops[("data", PMAP_MARKER_TRACE, "y")] == [0.05]


def test_rows_are_cached_one_by_one_and_a_cancelled_map_keeps_its_finished_rows():
    vehicle = TABLE1.with_ratio(0.41)
    with pytest.raises(compute.Cancelled):
        compute.periodicity_map(vehicle, "coarse", progress=lambda done, total: done < 1)
    assert compute.cached_periodicity_map(vehicle, "coarse") is None
    omega, y0 = compute.pmap_grid("coarse")
    cache = compute.get_cache()
    kept = [cache.lookup(halfcar.analysis.bifurcation.map_row, *compute._row_args(vehicle, y, omega))[1]
            for y in y0]
    assert 1 <= sum(kept) < len(y0)
    got = compute.periodicity_map(vehicle, "coarse")
    assert not got.hit and compute.cached_periodicity_map(vehicle, "coarse").hit
    ref = halfcar.periodicity_map(vehicle, omega, y0, settle=compute.PMAP_SETTLE,
                                  samples=compute.PMAP_SAMPLES)
    np.testing.assert_array_equal(got.result.period, ref.period)
    np.testing.assert_array_equal(got.result.lyapunov, ref.lyapunov)


def test_a_cancelled_map_draws_exactly_the_rows_it_finished():
    vehicle = TABLE1.with_ratio(0.43)
    omega, y0 = compute.pmap_grid("fine")
    with pytest.raises(compute.Cancelled):
        compute.periodicity_map(vehicle, "fine", progress=lambda done, total: done < 2)
    subs = _subs("?y0=0.1&omega=45&p=0.43&pgrid=fine")
    fig, request = pmap_view(subs["vehicle"], subs["point"], "fine", stopped=True)
    assert request is no_update  # cancelled: nothing asked for again
    assert not fig["layout"]["meta"]["token"].endswith(PENDING)
    z = np.array(fig["data"][0]["z"], dtype=float)
    done = ~np.isnan(z).all(axis=1)
    assert 2 <= done.sum() < y0.size and np.isfinite(z[done]).all()
    ref = halfcar.periodicity_map(vehicle, omega, y0[done], settle=compute.PMAP_SETTLE,
                                  samples=compute.PMAP_SAMPLES)
    labels = [label for _key, label, _c in CLASSES]
    expected = [[_label(int(ref.period[i, j]), bool(ref.chaotic[i, j]), bool(ref.lifts_off[i, j]))
                 for j in range(omega.size)] for i in range(int(done.sum()))]
    got = [[labels[int(c)] if labels[int(c)] != "another period n" else f"period {int(ref.period[i, j])}"
            for j, c in enumerate(row)] for i, row in enumerate(z[done])]
    assert got == expected
    note = fig["layout"]["annotations"][0]
    assert note["text"].startswith(f"Cancelled: {int(done.sum())} of {y0.size} rows done")
    assert note["yref"] == "y" and note["y"] == pytest.approx(float(np.mean(y0[~done])))
    # drawn the same way by the view until the rest is computed, and asked for while on screen
    fig, request = pmap_view(subs["vehicle"], subs["point"], "fine")
    assert np.array_equal(np.isnan(np.array(fig["data"][0]["z"], dtype=float)), np.isnan(z))
    assert isinstance(request, dict) and request["grid"] == "fine"
    assert "computing the others" in fig["layout"]["annotations"][0]["text"]


def test_cache_key_has_the_vehicle_and_the_run_lengths():
    vehicle = TABLE1
    compute.periodicity_map(vehicle, "medium")
    assert compute.cached_periodicity_map(vehicle, "medium") is not None
    assert compute.cached_periodicity_map(vehicle.with_ratio(0.45), "medium") is None
    for key, value in (("PMAP_SETTLE", 101), ("PMAP_SAMPLES", 33), ("PMAP_OMEGA_MAX", 83.0)):
        saved = getattr(compute, key)
        setattr(compute, key, value)
        try:
            assert compute.cached_periodicity_map(vehicle, "medium") is None, key
        finally:
            setattr(compute, key, saved)


@pytest.mark.parametrize(("trigger", "clicks", "asked"), [
    (ids.PMAP_RUN, 0, None), (ids.PMAP_RUN, True, None), (ids.PMAP_RUN, "5", None),
    (ids.PMAP_REQUEST, 1, {"token": "forged", "grid": "medium"}), (ids.PMAP_REQUEST, 1, "x"),
    (ids.PMAP_REQUEST, 1, "grid"), (None, 3, None),
])
def test_the_job_runs_only_when_really_asked(trigger, clicks, asked):
    subs = _subs("?y0=0.1&omega=45")
    calls: list = []
    assert run_pmap(calls.append, trigger, clicks, asked, subs["vehicle"], subs["point"]) is no_update
    assert calls == []


def test_a_request_for_another_grid_does_not_run_the_job():
    subs = _subs("?y0=0.1&omega=45")
    calls: list = []
    asked = {"token": subs["vehicle"]["token"], "grid": "coarse"}
    assert run_pmap(calls.append, ids.PMAP_REQUEST, 0, asked, subs["vehicle"], subs["point"], "fine") \
        is no_update


def test_the_job_refuses_an_invalid_store_with_a_message():
    calls: list = []
    fig = run_pmap(calls.append, ids.PMAP_RUN, 1, None, {"vehicle": "heavy"}, None)
    assert "Invalid input" in fig.layout.annotations[0].text and calls == []


def test_csv_has_a_header_block_and_one_row_per_cell(reference):
    subs = _subs("?y0=0.1&omega=45")
    compute.periodicity_map(TABLE1, "medium")
    text = pmap_csv(subs["vehicle"], "medium")["content"]
    lines = text.splitlines()
    header = [line for line in lines if line.startswith("#")]
    assert header[0].startswith("# halfcar ") and any("kt = 200000.0 [N/m]" in h for h in header)
    assert any("100 road periods settled and 32 sampled" in h for h in header)
    table = lines[len(header):]
    assert table[0] == "omega,y0,period,lyapunov,chaotic,lifts_off"
    data = np.loadtxt(io.StringIO(text), delimiter=",", comments="#", skiprows=len(header) + 1)
    assert data.shape == (12, 6)
    w, y = np.meshgrid(reference.omega, reference.y0)
    np.testing.assert_array_equal(data[:, 0], w.ravel())
    np.testing.assert_array_equal(data[:, 1], y.ravel())
    np.testing.assert_array_equal(data[:, 2], reference.period.ravel())
    np.testing.assert_array_equal(data[:, 3], reference.lyapunov.ravel())  # repr: exact
    np.testing.assert_array_equal(data[:, 4], reference.chaotic.ravel())
    np.testing.assert_array_equal(data[:, 5], reference.lifts_off.ravel())
    assert pmap_csv({"error": "bad"}, "medium") is None
    assert pmap_csv(_subs("?m=600")["vehicle"], "medium") is None  # not computed: nothing to download


@pytest.mark.parametrize(("click", "omega", "y0"), [
    ({"points": [{"x": 45.0, "y": 0.1}]}, 45.0, 0.1),
    ({"points": [{"x": 32.51234, "y": 0.049996}]}, 32.51, 0.05),
    ({"points": [{"x": 45.0, "y": 0.2}]}, None, None),
    ({"points": [{"x": 45.0, "y": 0.0}]}, None, None),
    ({"points": [{"x": 45.0, "y": "0.1"}]}, None, None),
    ({"points": [{"x": 45.0, "y": float("inf")}]}, None, None),
    ({"points": [{"x": 450.0, "y": 0.1}]}, None, None),
    ({"points": [{"x": 45.0}]}, None, None),
    ({"points": []}, None, None),
    (None, None, None),
    ("garbage", None, None),
])
def test_a_click_sets_omega_and_y0_inside_the_slider_ranges_only(click, omega, y0):
    out = on_pmap_click(click)
    if omega is None:
        assert out == (no_update, no_update)
    else:
        assert out == (omega, y0) and y0_of_click(click) == y0


@pytest.mark.parametrize(("query", "grid", "warned"), [
    ("?pgrid=fine", "fine", False), ("?pgrid=coarse", "coarse", False), ("", "medium", False),
    ("?pgrid=huge", "medium", True), ("?pgrid=", "medium", True),
])
def test_the_grid_is_a_url_key_validated_like_the_others(query, grid, warned):
    values, warnings = state.parse_query(query)
    assert values[ids.PMAP_GRID] == grid
    assert bool(warnings) == warned
    if warned:
        assert "`pgrid=" in warnings[0] and "coarse, medium, fine" in warnings[0]
    assert state.encode_query(values) == ("" if grid == "medium" else f"?pgrid={grid}")


def test_state_answer_asks_for_the_job_only_with_the_view_on_screen():
    first = callbacks.sync_state(None, "?y0=0.1&omega=45&p=0.47", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.KR] = 20000.0
    out = callbacks.sync_state(ids.KR, "", widgets, first["store"])
    off = callbacks.state_views(out["_values"], out["_subs"], out["_old"], {"visible": ["time"], "stale": []})
    assert off["periodicity"] is no_update and off["pmap_request"] is no_update
    on = {"visible": ["periodicity"], "stale": []}
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_old"], on)
    assert drawn["pmap_request"]["token"] == out["_subs"]["vehicle"]["token"]
    assert drawn["periodicity"].layout.meta["token"] == views.view_tokens(out["_subs"])["periodicity"]


# --- in the browser ------------------------------------------------------------------------------------


def _wait(dash_duo, predicate, timeout=TIMEOUT):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(dash_duo.driver, timeout, poll_frequency=0.02).until(lambda _d: predicate())


def _js(dash_duo, code, *args):
    return dash_duo.driver.execute_script(code, *args)


_GD = "var gd = document.querySelector('#fig-periodicity .js-plotly-plot');"


def _open(dash_duo, query):
    pytest.importorskip("dash.testing")
    from app import app

    halfcar.sweep(halfcar.TABLE1, 0.1, omega=halfcar.frequency_grid(10.0, 20.0, 4))  # compile first
    dash_duo.start_server(app)
    dash_duo.wait_for_page(url=dash_duo.server_url + "/" + query, timeout=TIMEOUT)
    _wait(dash_duo, lambda: _js(dash_duo, "var e = document.getElementById('view-tokens'); "
                                          "return !!(e && e.textContent);"))


def _text(dash_duo, component_id: str) -> str:
    return dash_duo.find_element(f"#{component_id}").text


def _cells(dash_duo) -> int:
    """Cells of the heatmap drawn (0 while it is the empty grid)."""
    return _js(dash_duo, _GD + "if (!gd || !gd._fullData || !gd._fullData.length) return -1;"
                               "var z = gd._fullData[0].z; if (!z) return 0; var n = 0;"
                               "for (var i = 0; i < z.length; i++) for (var j = 0; j < z[i].length; j++)"
                               "  if (z[i][j] !== null && !isNaN(z[i][j])) n++;"
                               "return n;")


def _watch_progress(dash_duo) -> None:
    """Record every text the progress line shows, with its time after now [ms] (``window.__seen``),
    and when the job started (the Compute button says so: ``window.__started``)."""
    _js(dash_duo, f"""
        var el = document.getElementById('{ids.PMAP_PROGRESS_TEXT}');
        var run = document.getElementById('{ids.PMAP_RUN}');
        var t0 = performance.now();
        window.__seen = [];
        window.__started = null;
        new MutationObserver(function() {{ window.__seen.push([performance.now() - t0, el.textContent]); }})
            .observe(el, {{childList: true, characterData: true, subtree: true}});
        new MutationObserver(function() {{
            if (window.__started === null && run.disabled) {{ window.__started = performance.now() - t0; }}
        }}).observe(run, {{attributes: true, childList: true, subtree: true}});
    """)


def _scroll_to_map(dash_duo):
    _js(dash_duo, "document.getElementById('fig-periodicity').closest('.card')"
                  ".scrollIntoView({block: 'start'});")


def test_browser_map_runs_with_progress_and_a_click_sets_omega_and_y0(dash_duo, tmp_path, monkeypatch):
    # the dashboard's coarse grid: a job of seconds, long enough for progress reports
    monkeypatch.setitem(compute.PMAP_SIZES, "medium", (40, 15))
    monkeypatch.setattr(compute, "PMAP_OMEGA_MIN", 1.0)
    monkeypatch.setattr(compute, "PMAP_OMEGA_MAX", 100.0)
    monkeypatch.setattr(compute, "PMAP_Y0_MAX", 0.15)
    omega, y0 = compute.pmap_grid("medium")
    _open(dash_duo, "?y0=0.1&omega=30&m=430")
    _watch_progress(dash_duo)
    _scroll_to_map(dash_duo)  # on screen and not cached: the job starts by itself
    _wait(dash_duo, lambda: "done" in _text(dash_duo, ids.PMAP_PROGRESS_TEXT))
    _wait(dash_duo, lambda: _cells(dash_duo) == 600)
    seen = _js(dash_duo, "return window.__seen;")
    reports = [(t, text) for t, text in seen if " of " in text]
    assert reports and reports[0][0] < seen[-1][0], seen  # a progress report was shown before the result
    started = _js(dash_duo, "return window.__started;")
    print(f"job started {started:.0f} ms and progress shown {reports[0][0]:.0f} ms after the scroll: "
          f"{[text for _t, text in seen]}")
    dash_duo.driver.save_screenshot(str(tmp_path / "pmap.png"))
    print("screenshot", tmp_path / "pmap.png")
    assert dash_duo.find_element(f"#{ids.PMAP_PROGRESS}").get_attribute("value") == "15"
    assert dash_duo.find_element(f"#{ids.PMAP_RUN}").is_enabled()
    assert not dash_duo.find_element(f"#{ids.PMAP_CANCEL}").is_enabled()
    assert "Periodicity map" in dash_duo.find_element("#fig-periodicity .gtitle").text
    legend = dash_duo.find_element("#fig-periodicity .legend").text
    assert "period 2" in legend and "chaotic" in legend and "y0* steady onset" in legend
    # a click on a cell sets omega and y0: the sliders, the URL, the marker follow
    w, y = float(omega[22]), float(y0[4])  # 56.85 rad/s, 0.05 m
    _js(dash_duo, _GD + f"gd.emit('plotly_click', {{points: [{{x: {w!r}, y: {y!r}, curveNumber: 0, "
                        "pointNumber: [4, 22]}]});")
    _wait(dash_duo, lambda: f"omega={w:.2f}" in dash_duo.driver.current_url
          and "y0=0.05" in dash_duo.driver.current_url)
    slider = dash_duo.find_element(f"#{ids.OMEGA} [role=slider]")
    assert float(slider.get_attribute("aria-valuenow")) == pytest.approx(round(w, 2))
    _wait(dash_duo, lambda: dash_duo.find_element("#y0-value").text == "0.050 m")
    _wait(dash_duo, lambda: _js(dash_duo, _GD + f"return gd.data[{PMAP_MARKER_TRACE}].y[0];")
          == pytest.approx(0.05))
    assert _cells(dash_duo) == 600  # the map stays (the vehicle did not change)
    # another grid: a new job (the URL says which)
    dash_duo.find_element(f"#{ids.PMAP_GRID} input[value='coarse']").click()
    _wait(dash_duo, lambda: "pgrid=coarse" in dash_duo.driver.current_url)
    _wait(dash_duo, lambda: _cells(dash_duo) == 12 and "done" in _text(dash_duo, ids.PMAP_PROGRESS_TEXT)
          and _js(dash_duo, _GD + "return gd._fullData[0].z.length;") == 4)
    dash_duo.driver.save_screenshot(str(tmp_path / "pmap-coarse.png"))
    assert dash_duo.get_logs() == []


def test_browser_map_can_be_cancelled_and_keeps_the_rows_it_finished(dash_duo, monkeypatch):
    monkeypatch.setitem(compute.PMAP_SIZES, "medium", (40, 60))  # a long job: tens of seconds
    monkeypatch.setattr(compute, "PMAP_OMEGA_MIN", 1.0)
    monkeypatch.setattr(compute, "PMAP_OMEGA_MAX", 100.0)
    _open(dash_duo, "?y0=0.1&omega=30&m=440")
    _scroll_to_map(dash_duo)
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.PMAP_CANCEL}").is_enabled())
    _wait(dash_duo, lambda: _text(dash_duo, ids.PMAP_PROGRESS_TEXT).split(" of ")[0].isdigit()
          and int(_text(dash_duo, ids.PMAP_PROGRESS_TEXT).split(" of ")[0]) >= 2)
    reported = int(_text(dash_duo, ids.PMAP_PROGRESS_TEXT).split(" of ")[0])
    dash_duo.find_element(f"#{ids.PMAP_CANCEL}").click()
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.PMAP_RUN}").is_enabled())
    assert not dash_duo.find_element(f"#{ids.PMAP_CANCEL}").is_enabled()
    _wait(dash_duo, lambda: "cancelled" in _text(dash_duo, ids.PMAP_PROGRESS_TEXT))
    _wait(dash_duo, lambda: _cells(dash_duo) > 0)
    time.sleep(3.0)  # a job that was not stopped would report on or finish
    assert "cancelled" in _text(dash_duo, ids.PMAP_PROGRESS_TEXT)
    vehicle = state.restore(_subs("?y0=0.1&omega=30&m=440")["vehicle"], "vehicle").vehicle
    kept = int(compute.cached_map_rows(vehicle, "medium")[1].sum())
    cells = _cells(dash_duo)
    assert cells % 40 == 0 and 40 * reported <= cells <= 40 * kept < 40 * 60, (reported, cells, kept)
    note = _js(dash_duo, _GD + "return gd.layout.annotations[0].text;")
    assert note.startswith("Cancelled: ") and "Press Compute to go on" in note
    assert "Compute" in dash_duo.find_element(f"#{ids.PMAP_RUN}").text
    assert dash_duo.get_logs() == []
